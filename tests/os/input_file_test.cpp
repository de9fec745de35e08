// Tests of input_file.hpp: one bounded, regular-file reader for every input of
// every command. /dev/zero and a FIFO (with no writer: an open or read would
// block) are refused at once, a file beyond the bound is refused by its size,
// and every command — run, tune, excite, sweep (the sweep file and its base),
// identify (the log), sweep merge (summary.json and runs.csv) — exits 2 for
// them. The CLI runs under `timeout`, so a command that blocks fails the test
// (status 124) instead of hanging it.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "dcservo/os/config_error.hpp"
#include "dcservo/os/input_file.hpp"
#include "test_files.hpp"

namespace {

namespace fs = std::filesystem;
using namespace dcservo::io;

const char* cli() {
  const char* env = std::getenv("DCSERVO_CLI_UNDER_TEST");  // to show a test fails on another build
  return env ? env : DCSERVO_CLI;
}

/// `timeout 20 dcservo ARGS` (shell words), its status and stderr.
dcservo::test::CliResult run(const std::string& args, const fs::path& dir) {
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = "timeout -s KILL 20 \"" + std::string(cli()) + "\" " + args + " > \"" + out.string() +
                          "\" 2> \"" + err.string() + "\" < /dev/null";
  const int raw = std::system(cmd.c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, dcservo::test::read(out), dcservo::test::read(err)};
}

std::string q(const fs::path& p) { return "\"" + p.string() + "\""; }

std::string refusal(const fs::path& p, const InputKind& kind) {
  try {
    (void)read_input_file(p, kind);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

const char* kScenario = "duration_s = 0.2\n[[controller]]\ntype = \"pid\"\n";

}  // namespace

TEST(InputFile, DevZeroFifoFolderAndSizeAreRefusedUnread) {
  const fs::path dir = dcservo::test::fresh_test_folder("input_file_test");
  EXPECT_NE(refusal("/dev/zero", kScenarioInput).find("not a regular file"), std::string::npos);
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  EXPECT_NE(refusal(dir / "fifo", kLogInput).find("not a regular file"), std::string::npos);  // returns: no writer needed
  EXPECT_NE(refusal(dir, kSweepInput).find("is a folder"), std::string::npos);
  std::ofstream(dir / "big.csv") << "x";
  fs::resize_file(dir / "big.csv", kLogInput.max_bytes + 1);  // sparse: nothing is written
  EXPECT_NE(refusal(dir / "big.csv", kLogInput).find("bytes (allowed: at most 268435456"), std::string::npos)
      << refusal(dir / "big.csv", kLogInput);
  std::ofstream(dir / "ok.toml") << kScenario;
  EXPECT_EQ(read_input_file(dir / "ok.toml", kScenarioInput), kScenario);
  // Every file opened is noted: an output folder may not hold it.
  clear_inputs_read();
  (void)read_input_file(dir / "ok.toml", kScenarioInput);
  ASSERT_EQ(inputs_read().size(), 1u);
  EXPECT_EQ(inputs_read()[0], fs::canonical(dir / "ok.toml"));
}

TEST(InputFile, EveryCommandRefusesDevZeroAndAFifoAtOnce) {
  const fs::path dir = dcservo::test::fresh_test_folder("input_file_test");
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  std::ofstream(dir / "ok.toml") << kScenario;
  std::ofstream(dir / "sweep_fifo.toml") << "scenario = \"fifo\"\nruns = 2\n";
  std::ofstream(dir / "sweep_zero.toml") << "scenario = \"/dev/zero\"\nruns = 2\n";
  fs::create_directories(dir / "shard");
  fs::create_symlink(dir / "fifo", dir / "shard" / "summary.json");
  for (const std::string& bad : std::vector<std::string>{"/dev/zero", (dir / "fifo").string()}) {
    for (const std::string& args : std::vector<std::string>{"run " + q(bad), "tune " + q(bad) + " --no-plots", "excite " + q(bad),
                                    "sweep " + q(bad) + " --no-plots", "identify " + q(bad) + " --no-plots",
                                    "tune " + q(dir / "ok.toml") + " --against " + q(bad) + " --no-plots"}) {
      const auto r = run(args + " --out " + q(dir / "out"), dir);
      EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
      EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << args << "\n" << r.err;
    }
  }
  for (const char* sweep : {"sweep_fifo.toml", "sweep_zero.toml"}) {  // the base scenario
    const auto r = run("sweep " + q(dir / sweep) + " --no-plots --out " + q(dir / "out"), dir);
    EXPECT_EQ(r.status, 2) << sweep << "\n" << r.err;
    EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(std::string(sweep) + ":1"), std::string::npos) << "names the sweep file's line: " << r.err;
  }
  const auto m = run("sweep merge " + q(dir / "shard") + " --no-plots --out " + q(dir / "out"), dir);
  EXPECT_EQ(m.status, 2) << m.err;
  EXPECT_NE(m.err.find("not a regular file"), std::string::npos) << m.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(InputFile, ALogBeyondTheBoundIsRefusedByItsSize) {
  const fs::path dir = dcservo::test::fresh_test_folder("input_file_test");
  std::ofstream(dir / "huge.csv") << "t_s,voltage_v,angle_rad\n";
  fs::resize_file(dir / "huge.csv", kLogInput.max_bytes + 1);  // sparse
  const auto r = run("identify " + q(dir / "huge.csv") + " --no-plots --out " + q(dir / "out"), dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("bytes (allowed: at most"), std::string::npos) << r.err;
}
