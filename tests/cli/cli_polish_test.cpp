// The dcservo CLI talks like a good one: a mistyped subcommand or key gets a
// suggestion, a folder given to `run` is named as such, `keys --no-markdown`
// prints a plain table, `paper` prints a short headline and where its files
// are, and a progress line appears on stderr only when stderr is a terminal
// (a pty made by script(1)), never with --quiet, in CI or into a file.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "dcservo/scenario/scenario_schema.hpp"

#include "test_files.hpp"

namespace {

namespace fs = std::filesystem;

using Result = dcservo::test::CliResult;
using dcservo::test::read;

class CliPolish : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = dcservo::test::fresh_test_folder("cli_polish_test");
  }
  // `env_prefix` goes before the program ("env -u CI").
  Result run(const std::string& args, const std::string& env_prefix = "env -u CI") const {
    return dcservo::test::run_cli(args, dir_, env_prefix);
  }
  // Runs the CLI with stderr on a pseudo-terminal (script(1)); stdout goes to a file.
  // Returns what the terminal showed (the typescript).
  std::string on_terminal(const std::string& args, const std::string& env = "env -u CI TERM=xterm") const {
    const fs::path log = dir_ / "typescript.txt", out = dir_ / "tty_stdout.txt";
    const std::string inner = env + " '" + std::string(DCSERVO_CLI) + "' " + args + " > '" + out.string() + "'";
    const std::string cmd = "script -q -e -c \"" + inner + "\" '" + log.string() + "' > /dev/null 2>&1 < /dev/null";
    const int raw = std::system(cmd.c_str());
    EXPECT_TRUE(WIFEXITED(raw) && WEXITSTATUS(raw) == 0) << cmd;
    return read(log);
  }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  fs::path dir_;
};

const char* kScenario = "duration_s = 0.5\n[[controller]]\ntype = \"pid\"\n[[controller]]\ntype = \"lqr\"\n";

TEST_F(CliPolish, UnknownSubcommandSuggestsTheClosest) {
  Result r = run("rnu x.toml");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown subcommand 'rnu' (did you mean 'run'?)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("run, paper, keys"), std::string::npos) << "lists the subcommands:\n" << r.err;
  r = run("frobnicate");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown subcommand 'frobnicate'"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("did you mean"), std::string::npos) << "nothing close, nothing offered:\n" << r.err;
  r = run("");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("no subcommand given"), std::string::npos) << r.err;
  EXPECT_EQ(run("--version").status, 0);
}

TEST_F(CliPolish, UnknownKeySuggestsTheClosest) {
  const fs::path s = write("typo.toml", "duraton_s = 1.0\n[[controller]]\ntype = \"pid\"\n");
  const Result r = run("run '" + s.string() + "' --out '" + (dir_ / "o").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("typo.toml:1:1: key 'duraton_s': unknown key (did you mean 'duration_s'?)"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "o"));
  const fs::path c = write("ctl.toml", "[[controller]]\ntype = \"pid\"\nkpp = 3.0\n");
  const Result rc = run("run '" + c.string() + "' --out '" + (dir_ / "o").string() + "'");
  EXPECT_EQ(rc.status, 2);
  EXPECT_NE(rc.err.find("did you mean 'kp"), std::string::npos) << rc.err;
}

TEST_F(CliPolish, FolderGivenToRunIsNamed) {
  fs::create_directories(dir_ / "scenarios");
  const Result r = run("run '" + (dir_ / "scenarios").string() + "' --out '" + (dir_ / "o").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("is a folder"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("[[controller]]"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "o"));
}

TEST_F(CliPolish, KeysNoMarkdownPrintsOnePlainTable) {
  const Result md = run("keys");
  const Result plain = run("keys --no-markdown");
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_NE(md.out, plain.out);
  EXPECT_EQ(plain.out.find("\n|"), std::string::npos) << "no Markdown table rows";
  EXPECT_EQ(plain.out.find("| `"), std::string::npos) << "no Markdown table cells";
  EXPECT_EQ(plain.out.find("## "), std::string::npos) << "no Markdown headings";
  for (const auto& s : dcservo::io::scenario_schema()) {
    const std::string key = s.section.empty() ? std::string(s.key) : std::string(s.section) + "." + std::string(s.key);
    EXPECT_NE(plain.out.find("\n" + key + " "), std::string::npos) << key;
  }
  EXPECT_EQ(run("keys --markdown").out, md.out);
  // Long cells wrap: no line is wider than a wide terminal (code points).
  std::size_t start = 0, widest = 0;
  while (start < plain.out.size()) {
    const std::size_t end = std::min(plain.out.find('\n', start), plain.out.size());
    std::size_t width = 0;
    for (std::size_t i = start; i < end; ++i) width += (static_cast<unsigned char>(plain.out[i]) & 0xC0) != 0x80;
    widest = std::max(widest, width);
    start = end + 1;
  }
  EXPECT_LE(widest, 200u);
  const Result help = run("keys --help");
  EXPECT_EQ(help.out.find("{false}"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("--no-markdown"), std::string::npos) << help.out;
}

TEST_F(CliPolish, PaperPrintsAShortHeadlineAndWhereTheFilesAre) {
  const fs::path out = dir_ / "paper";
  const Result r = run("paper --duration 0.05 --no-plots --out '" + out.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  std::size_t lines = 0, widest = 0;
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);) {
    ++lines;
    if (line.find(out.string()) == std::string::npos) widest = std::max(widest, line.size());
  }
  EXPECT_LE(lines, 50U) << r.out;
  EXPECT_LE(widest, 110U) << r.out;
  EXPECT_NE(r.out.find((out / "tables.md").string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("RMS error"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("claims"), std::string::npos) << r.out;
  const std::string full = read(out / "tables.md");
  EXPECT_GT(full.size(), r.out.size()) << "the full tables are in the file";
  EXPECT_TRUE(r.err.empty()) << "no progress line into a file:\n" << r.err;
  const Result quiet = run("paper --quiet --allow-divergence --duration 0.05 --no-plots --out '" + out.string() + "'");
  EXPECT_EQ(quiet.status, 0) << quiet.err;
  EXPECT_TRUE(quiet.out.empty());
  EXPECT_TRUE(quiet.err.empty()) << "nothing diverged, nothing said:\n" << quiet.err;
}

TEST_F(CliPolish, ProgressLineOnlyOnATerminal) {
  const fs::path s = write("s.toml", kScenario);
  const std::string args = "run '" + s.string() + "' --out '" + (dir_ / "o").string() + "'";
  const std::string tty = on_terminal(args);
  EXPECT_NE(tty.find("\rrun ["), std::string::npos) << tty;
  EXPECT_NE(tty.find("2/2"), std::string::npos) << tty;
  EXPECT_NE(tty.find("\r\x1b[K"), std::string::npos) << "the line is erased at the end:\n" << tty;
  EXPECT_EQ(on_terminal(args + " --quiet").find("run ["), std::string::npos);
  EXPECT_EQ(on_terminal(args, "env CI=true TERM=xterm").find("run ["), std::string::npos);
  EXPECT_EQ(on_terminal(args, "env -u CI TERM=dumb").find("run ["), std::string::npos);
  const Result file = run(args);
  EXPECT_EQ(file.status, 0);
  EXPECT_TRUE(file.err.empty()) << file.err;

  const std::string paper = on_terminal("paper --duration 0.05 --no-plots --out '" + (dir_ / "p").string() + "'");
  EXPECT_NE(paper.find("\rpaper ["), std::string::npos) << paper;
  EXPECT_NE(paper.find("8/8"), std::string::npos) << paper;
}

}  // namespace
