// The output folder as one result (src/os/output_folder.cpp, docs/scenario.md
// "Output files"), through the dcservo CLI started without a shell:
// SIGKILL at random points leaves DIR holding exactly one complete result;
// concurrent runs refuse (status 2) or wait; a folder dcservo did not write is
// never replaced; earlier CSVs do not survive a run with other controllers;
// stale staging of dead runs is removed, live staging is not; SIGINT/SIGTERM
// clean up; no shell sees --out or --python; mount points, symlinks to other
// file systems and read-only parents are handled before the work; an --out
// that is or holds an input of the command, or holds files its manifest does
// not list (without --force), or is a dangling symlink is refused before the
// work; without the atomic exchange (a seam) a kill between the two renames
// leaves the old result recoverable and the next run restores it.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

extern char** environ;

#include "test_files.hpp"

namespace {

namespace fs = std::filesystem;

using dcservo::test::read;
void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

/// The CLI under test (DCSERVO_CLI_UNDER_TEST overrides it, to show a test fails on another build).
const char* cli() {
  const char* env = std::getenv("DCSERVO_CLI_UNDER_TEST");
  return env ? env : DCSERVO_CLI;
}

/// Starts the CLI with exactly these arguments (no shell), stdout/stderr to files.
pid_t start(const std::vector<std::string>& args, const fs::path& out, const fs::path& err) {
  std::vector<std::string> argv{cli()};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> a;
  for (auto& s : argv) a.push_back(s.data());
  a.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  posix_spawn(&pid, cli(), &fa, nullptr, a.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}
int wait_status(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string scenario(const std::string& name, double duration, const std::vector<std::string>& controllers) {
  std::string s = "name = \"" + name + "\"\nduration_s = " + std::to_string(duration) + "\n[reference]\ntype = \"sine\"\n";
  for (const auto& c : controllers) s += "[[controller]]\ntype = \"pid\"\nname = \"" + c + "\"\n";
  return s;
}

/// DIR is one complete result: the manifest lists exactly the files present,
/// summary.json parses, and the CSVs are exactly those of its controllers.
::testing::AssertionResult complete(const fs::path& dir) {
  if (!fs::is_directory(dir)) return ::testing::AssertionFailure() << dir << " is missing";
  std::set<std::string> present;
  for (const auto& e : fs::recursive_directory_iterator(dir)) present.insert(fs::relative(e.path(), dir).string());
  if (!present.count(".dcservo-manifest.json")) return ::testing::AssertionFailure() << "no manifest in " << dir;
  std::set<std::string> listed{".dcservo-manifest.json"};
  const auto manifest = nlohmann::json::parse(read(dir / ".dcservo-manifest.json"));
  for (const auto& f : manifest["files"]) listed.insert(f.get<std::string>());
  if (listed != present) return ::testing::AssertionFailure() << "manifest and files differ in " << dir;
  std::set<std::string> expected{".dcservo-manifest.json", "summary.json"};
  const auto summary = nlohmann::json::parse(read(dir / "summary.json"));
  for (const auto& c : summary["controllers"])
    expected.insert(c["name"].get<std::string>() + ".csv");
  if (expected != present) return ::testing::AssertionFailure() << "summary.json and CSVs differ in " << dir;
  return ::testing::AssertionSuccess();
}

int count_staging(const fs::path& parent) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(parent)) n += e.path().filename().string().find(".partial-") != std::string::npos;
  return n;
}

class OutputFolder : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(DCSERVO_BINARY_DIR) / "output_folder_test" / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  struct Run {
    int status;
    std::string out, err;
  };
  Run run(const std::vector<std::string>& args) const {
    const pid_t pid = start(args, dir_ / "stdout", dir_ / "stderr");
    const int status = wait_status(pid);
    return {status, read(dir_ / "stdout"), read(dir_ / "stderr")};
  }
  fs::path file(const std::string& name, const std::string& text) const {
    write(dir_ / name, text);
    return dir_ / name;
  }
  fs::path dir_;
};

}  // namespace

TEST_F(OutputFolder, EarlierFilesDoNotSurviveARunWithOtherControllers) {
  const fs::path out = dir_ / "out";
  ASSERT_EQ(run({"run", file("a.toml", scenario("a", 0.2, {"p1", "p2"})), "--out", out, "--quiet"}).status, 0);
  ASSERT_TRUE(fs::exists(out / "p2.csv"));
  ASSERT_EQ(run({"run", file("b.toml", scenario("b", 0.2, {"q1"})), "--out", out, "--quiet"}).status, 0);
  EXPECT_TRUE(complete(out));
  EXPECT_FALSE(fs::exists(out / "p1.csv"));
  EXPECT_FALSE(fs::exists(out / "p2.csv"));
  EXPECT_EQ(count_staging(dir_), 0);
}

TEST_F(OutputFolder, RandomKillsLeaveOneCompleteResult) {
  const fs::path out = dir_ / "out";
  const fs::path a = file("a.toml", scenario("a", 2.0, {"p1", "p2", "p3"}));
  const fs::path b = file("b.toml", scenario("b", 2.0, {"q1"}));
  ASSERT_EQ(run({"run", a, "--out", out, "--quiet"}).status, 0);
  std::mt19937 rng(17);
  std::uniform_int_distribution<int> delay_us(0, 350000);  // covers start, load, run, write and commit (a run takes ≈ 0.1–0.3 s)
  int killed = 0, finished = 0;
  for (int k = 0; k < 20; ++k) {
    const std::string before = read(out / "summary.json");
    const pid_t pid = start({"run", k % 2 ? a.string() : b.string(), "--out", out.string(), "--quiet"}, dir_ / "o", dir_ / "e");
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us(rng)));
    ::kill(pid, SIGKILL);
    const int status = wait_status(pid);
    (status == 128 + SIGKILL ? killed : finished) += 1;
    ASSERT_TRUE(complete(out)) << "after kill " << k;
    const std::string after = read(out / "summary.json");
    EXPECT_TRUE(after == before || nlohmann::json::parse(after)["scenario"]["name"] == (k % 2 ? "a" : "b"));
  }
  EXPECT_GT(killed, 0);
  // The next run removes the staging folders the killed runs left.
  ASSERT_EQ(run({"run", b, "--out", out, "--quiet"}).status, 0);
  EXPECT_TRUE(complete(out));
  EXPECT_EQ(count_staging(dir_), 0);
  std::cout << "[ info ] " << killed << " runs killed, " << finished << " finished first\n";
}

TEST_F(OutputFolder, ConcurrentRunsRefuseOrWait) {
  const fs::path out = dir_ / "out";
  std::vector<fs::path> scenarios;
  for (int n = 0; n < 4; ++n) scenarios.push_back(file("s" + std::to_string(n) + ".toml", scenario("s" + std::to_string(n), 3.0, {"c" + std::to_string(n)})));
  for (const bool wait : {false, true}) {
    std::vector<pid_t> pids;
    for (int n = 0; n < 4; ++n) {
      std::vector<std::string> args{"run", scenarios[n], "--out", out, "--quiet"};
      if (wait) args.push_back("--wait");
      pids.push_back(start(args, dir_ / ("o" + std::to_string(n)), dir_ / ("e" + std::to_string(n))));
    }
    std::set<std::string> succeeded;
    for (int n = 0; n < 4; ++n) {
      const int status = wait_status(pids[n]);
      if (status == 0) succeeded.insert("s" + std::to_string(n));
      else {
        EXPECT_FALSE(wait) << "with --wait every run finishes";
        EXPECT_EQ(status, 2);
        EXPECT_NE(read(dir_ / ("e" + std::to_string(n))).find("another dcservo run is writing"), std::string::npos);
      }
    }
    ASSERT_FALSE(succeeded.empty());
    if (wait) EXPECT_EQ(succeeded.size(), 4u);
    ASSERT_TRUE(complete(out));
    EXPECT_TRUE(succeeded.count(nlohmann::json::parse(read(out / "summary.json"))["scenario"]["name"].get<std::string>()));
  }
}

TEST_F(OutputFolder, FolderWithoutManifestIsNeverReplaced) {
  const fs::path out = dir_ / "mine";
  fs::create_directories(out);
  write(out / "thesis.tex", "precious");
  const Run r = run({"run", file("a.toml", scenario("a", 0.1, {"p"})), "--out", out});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("dcservo did not write"), std::string::npos) << r.err;
  EXPECT_EQ(read(out / "thesis.tex"), "precious");
  EXPECT_EQ(count_staging(dir_), 0);
  // An empty folder is replaced; a file where the folder should be is refused.
  fs::create_directories(dir_ / "empty");
  EXPECT_EQ(run({"run", dir_ / "a.toml", "--out", dir_ / "empty", "--quiet"}).status, 0);
  write(dir_ / "plain", "x");
  const Run f = run({"run", dir_ / "a.toml", "--out", dir_ / "plain"});
  EXPECT_EQ(f.status, 2);
  EXPECT_NE(f.err.find("not a folder"), std::string::npos) << f.err;
  EXPECT_EQ(f.err.find("filesystem error"), std::string::npos) << f.err;
  EXPECT_EQ(run({"run", dir_ / "a.toml", "--out", ""}).status, 2);
}

TEST_F(OutputFolder, StaleStagingIsRemovedLiveStagingIsNot) {
  const fs::path out = dir_ / "out";
  fs::create_directories(dir_ / ".out.partial-dead01");
  write(dir_ / ".out.partial-dead01" / "big.csv", std::string(1000, 'x'));
  fs::create_directories(dir_ / ".out.partial-live01");
  const int fd = ::open((dir_ / ".out.partial-live01").c_str(), O_RDONLY | O_DIRECTORY);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);  // a live owner
  EXPECT_EQ(run({"run", file("a.toml", scenario("a", 0.1, {"p"})), "--out", out, "--quiet"}).status, 0);
  EXPECT_FALSE(fs::exists(dir_ / ".out.partial-dead01"));
  EXPECT_TRUE(fs::exists(dir_ / ".out.partial-live01"));
  ::close(fd);
}

TEST_F(OutputFolder, SigintAndSigtermRemoveTheStaging) {
  const fs::path out = dir_ / "out";
  const fs::path a = file("a.toml", scenario("a", 0.1, {"p"}));
  ASSERT_EQ(run({"run", a, "--out", out, "--quiet"}).status, 0);
  const std::string before = read(out / "summary.json");
  const fs::path slow = file("slow.toml", scenario("slow", 2000.0, {"p"}));
  for (const int sig : {SIGINT, SIGTERM}) {
    const pid_t pid = start({"run", slow, "--out", out, "--quiet"}, dir_ / "o", dir_ / "e");
    while (count_staging(dir_) == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));  // the run has started
    ::kill(pid, sig);
    EXPECT_EQ(wait_status(pid), 128 + sig) << "ends by the signal";
    EXPECT_EQ(count_staging(dir_), 0) << "signal " << sig;
    EXPECT_EQ(read(out / "summary.json"), before);
  }
}

TEST_F(OutputFolder, NoShellForOutOrPython) {
  const std::string evil = "x'; touch PWNED; echo '";
  const fs::path out = dir_ / evil;
  // `true` stands for the plotting interpreter: it gets the staging folder as one argument.
  const pid_t pid = [&] {
    const fs::path cwd = fs::current_path();
    fs::current_path(dir_);
    const pid_t p = start({"paper", "--duration", "0.02", "--out", out, "--python", "/bin/true"}, dir_ / "o", dir_ / "e");
    fs::current_path(cwd);
    return p;
  }();
  EXPECT_EQ(wait_status(pid), 0) << read(dir_ / "e");
  EXPECT_TRUE(fs::exists(out / ".dcservo-manifest.json"));
  EXPECT_TRUE(fs::exists(out / "ideal" / "case-1-1" / "pid.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "PWNED"));
  EXPECT_FALSE(fs::exists(fs::path(DCSERVO_BINARY_DIR) / "PWNED"));
  // A --python with shell syntax is one program name that does not exist: the
  // figures are not drawn (exit 1, as any plot failure) and the results are kept.
  const Run r = run({"paper", "--duration", "0.02", "--out", dir_ / "p2", "--python", "/bin/true; touch " + (dir_ / "PWNED2").string()});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "PWNED2"));
  EXPECT_TRUE(fs::exists(dir_ / "p2" / "summary.json"));
  EXPECT_NE(r.err.find("plotting failed"), std::string::npos) << r.err;
  // A name with a quote works end to end.
  EXPECT_EQ(run({"run", file("a.toml", scenario("a", 0.1, {"p"})), "--out", dir_ / "bob's results", "--quiet"}).status, 0);
  EXPECT_TRUE(complete(dir_ / "bob's results"));
}

TEST_F(OutputFolder, MountPointsSymlinksAndReadOnlyParents) {
  const fs::path mnt = dir_ / "mnt", ro = dir_ / "ro";
  fs::create_directories(mnt);
  fs::create_directories(ro);
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=16m") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno) << "); needs root";
  const bool have_ro = ::mount("tmpfs", ro.c_str(), "tmpfs", MS_RDONLY, "size=1m") == 0;
  const fs::path a = file("a.toml", scenario("a", 0.1, {"p"}));
  // The mount point itself cannot be replaced by a rename: refused before the work.
  Run r = run({"run", a, "--out", mnt});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("mount point"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  // A symlink to a folder on the other file system: staged there, the link stays.
  fs::create_directories(mnt / "res");  // (a link to nothing is refused: DanglingSymlinkIsRefused)
  fs::create_symlink(mnt / "res", dir_ / "link");
  EXPECT_EQ(run({"run", a, "--out", dir_ / "link", "--quiet"}).status, 0);
  EXPECT_EQ(run({"run", a, "--out", dir_ / "link", "--quiet"}).status, 0) << "replaced across the link";
  EXPECT_TRUE(fs::is_symlink(dir_ / "link"));
  EXPECT_TRUE(complete(mnt / "res"));
  EXPECT_EQ(count_staging(mnt), 0);
  if (have_ro) {
    r = run({"run", a, "--out", ro / "res"});
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("not writable"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << "refused before the work";
    ::umount(ro.c_str());
  }
  ::umount(mnt.c_str());
  if (!have_ro) GTEST_SKIP() << "read-only tmpfs refused; the mount-point and symlink cases ran";
}

TEST_F(OutputFolder, AnOutThatHoldsAnInputIsRefused) {
  // run r17/scenario.toml --out r17 (after `sweep --run 17 --out r17`): the scenario would be deleted.
  fs::create_directories(dir_ / "r17");
  const std::string text = scenario("r17", 0.1, {"p"});
  write(dir_ / "r17" / "scenario.toml", text);
  Run r = run({"run", dir_ / "r17" / "scenario.toml", "--out", dir_ / "r17"});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("an input of this command"), std::string::npos) << r.err;
  EXPECT_EQ(read(dir_ / "r17" / "scenario.toml"), text);
  EXPECT_EQ(run({"run", dir_ / "r17" / "scenario.toml", "--out", dir_, "--force"}).status, 2) << "a parent too, --force or not";
  // A base scenario it extends is an input too.
  fs::create_directories(dir_ / "bases");
  write(dir_ / "bases" / "base.toml", text);
  write(dir_ / "child.toml", "extends = \"bases/base.toml\"\nname = \"child\"\n");
  EXPECT_EQ(run({"run", dir_ / "child.toml", "--out", dir_ / "bases"}).status, 2);
  EXPECT_TRUE(fs::exists(dir_ / "bases" / "base.toml"));
  // identify lab/log.csv --out lab: the only copy of the log.
  ASSERT_EQ(run({"excite", file("plant.toml", scenario("plant", 0.1, {"p"})), "--duration-s", "1", "--out", dir_ / "lab", "--quiet"}).status, 0);
  const std::string log = read(dir_ / "lab" / "log.csv");
  ASSERT_FALSE(log.empty());
  r = run({"identify", dir_ / "lab" / "log.csv", "--no-plots", "--out", dir_ / "lab"});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(read(dir_ / "lab" / "log.csv"), log);
  // tune's scenario, --against, a sweep file and its base.
  EXPECT_EQ(run({"tune", dir_ / "r17" / "scenario.toml", "--no-plots", "--out", dir_ / "r17"}).status, 2);
  EXPECT_EQ(run({"tune", dir_ / "plant.toml", "--against", dir_ / "r17" / "scenario.toml", "--no-plots", "--out", dir_ / "r17"}).status, 2);
  fs::create_directories(dir_ / "sw");
  write(dir_ / "sw" / "sweep.toml", "scenario = \"../bases/base.toml\"\nruns = 2\n");
  EXPECT_EQ(run({"sweep", dir_ / "sw" / "sweep.toml", "--no-plots", "--out", dir_ / "sw"}).status, 2);
  EXPECT_EQ(run({"sweep", dir_ / "sw" / "sweep.toml", "--no-plots", "--out", dir_ / "bases"}).status, 2);
  EXPECT_TRUE(fs::exists(dir_ / "sw" / "sweep.toml"));
  EXPECT_TRUE(fs::exists(dir_ / "bases" / "base.toml"));
  // sweep merge into one of its shards.
  ASSERT_EQ(run({"sweep", dir_ / "sw" / "sweep.toml", "--no-plots", "--quiet", "--out", dir_ / "whole"}).status, 0);
  r = run({"sweep", "merge", dir_ / "whole", "--no-plots", "--out", dir_ / "whole"});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "whole" / "runs.csv"));
  EXPECT_EQ(count_staging(dir_), 0);
}

TEST_F(OutputFolder, FilesNotInTheManifestAreNamedAndKeptUnlessForce) {
  const fs::path out = dir_ / "out";
  const fs::path a = file("a.toml", scenario("a", 0.1, {"p"}));
  ASSERT_EQ(run({"run", a, "--out", out, "--quiet"}).status, 0);
  write(out / "notes.txt", "mine");
  fs::create_directories(out / "sub");
  write(out / "sub" / "plot.svg", "mine too");
  const std::string before = read(out / "summary.json");
  for (const std::vector<std::string>& cmd :
       {std::vector<std::string>{"run", a.string()}, {"excite", a.string(), "--duration-s", "1"},
        {"sweep", file("s.toml", "scenario = \"a.toml\"\nruns = 2\n").string(), "--no-plots"}}) {
    std::vector<std::string> args = cmd;
    args.insert(args.end(), {"--out", out.string()});
    const Run r = run(args);
    EXPECT_EQ(r.status, 2) << cmd[0] << ": " << r.err;
    EXPECT_NE(r.err.find("'notes.txt'"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("'sub/plot.svg'"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << "refused before the work";
  }
  EXPECT_EQ(read(out / "notes.txt"), "mine");
  EXPECT_EQ(read(out / "summary.json"), before);
  EXPECT_EQ(count_staging(dir_), 0);
  ASSERT_EQ(run({"run", a, "--out", out, "--quiet", "--force"}).status, 0);
  EXPECT_TRUE(complete(out));
  EXPECT_FALSE(fs::exists(out / "notes.txt"));
  // --force never replaces a folder without a manifest.
  fs::create_directories(dir_ / "thesis");
  write(dir_ / "thesis" / "ch1.tex", "x");
  EXPECT_EQ(run({"run", a, "--out", dir_ / "thesis", "--force"}).status, 2);
  EXPECT_EQ(read(dir_ / "thesis" / "ch1.tex"), "x");
}

TEST_F(OutputFolder, WithoutTheAtomicExchangeAKillBetweenTheRenamesLosesNothing) {
  const fs::path out = dir_ / "out";
  const fs::path a = file("a.toml", scenario("a", 0.1, {"p"})), b = file("b.toml", scenario("b", 0.1, {"q"}));
  ASSERT_EQ(run({"run", a, "--out", out, "--quiet"}).status, 0);
  ::setenv("DCSERVO_TEST_NO_RENAME_EXCHANGE", "1", 1);
  // The two-rename fallback on its own: a complete result, nothing left beside it.
  EXPECT_EQ(run({"run", b, "--out", out, "--quiet"}).status, 0);
  EXPECT_TRUE(complete(out));
  EXPECT_EQ(nlohmann::json::parse(read(out / "summary.json"))["scenario"]["name"], "b");
  EXPECT_FALSE(fs::exists(dir_ / ".out.previous"));
  // Killed between the renames: the old result is whole, beside the folder, under a name no cleanup removes.
  ::setenv("DCSERVO_TEST_KILL_BETWEEN_RENAMES", "1", 1);
  EXPECT_EQ(run({"run", a, "--out", out, "--quiet"}).status, 128 + SIGKILL);
  ::unsetenv("DCSERVO_TEST_KILL_BETWEEN_RENAMES");
  EXPECT_FALSE(fs::exists(out));
  ASSERT_TRUE(complete(dir_ / ".out.previous"));
  EXPECT_EQ(nlohmann::json::parse(read(dir_ / ".out.previous" / "summary.json"))["scenario"]["name"], "b");
  // The next command to take the folder restores it first: here a tune that then finds no feasible
  // gains (exit 3, nothing written) leaves the restored result in place ...
  const fs::path starved = file("starved.toml", "duration_s = 0.3\n[plant]\nvoltage_limit_v = 0.01\n[reference]\n"
                                                "type = \"ramp\"\n[[controller]]\ntype = \"pid\"\n");
  const Run r = run({"tune", starved, "--global-evaluations-per-gain", "2", "--local-evaluations-per-gain", "0", "--no-plots", "--out", out});
  EXPECT_EQ(r.status, 3) << r.err;
  ASSERT_TRUE(complete(out)) << "restored";
  EXPECT_EQ(nlohmann::json::parse(read(out / "summary.json"))["scenario"]["name"], "b");
  // ... and a finished run replaces it as usual.
  EXPECT_EQ(run({"run", a, "--out", out, "--quiet"}).status, 0);
  EXPECT_TRUE(complete(out));
  EXPECT_EQ(nlohmann::json::parse(read(out / "summary.json"))["scenario"]["name"], "a");
  EXPECT_FALSE(fs::exists(dir_ / ".out.previous"));
  EXPECT_EQ(count_staging(dir_), 0);
  ::unsetenv("DCSERVO_TEST_NO_RENAME_EXCHANGE");
}

TEST_F(OutputFolder, DanglingSymlinkIsRefused) {
  fs::create_symlink(dir_ / "nowhere" / "deeper", dir_ / "link");
  const Run r = run({"run", file("a.toml", scenario("a", 0.1, {"p"})), "--out", dir_ / "link"});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "nowhere")) << "the link's target and its parents are not created";
  EXPECT_TRUE(fs::is_symlink(dir_ / "link"));
}
