// "Nothing lost": `dcservo run` killed with SIGKILL mid-way leaves an earlier
// summary.json in DIR intact (byte for byte, valid JSON) and no truncated file
// in DIR; the partial output lives only in a hidden sibling staging folder.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {
std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = read(e.path());
  return out;
}
void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }
const char* kScenario = R"(name = "%NAME%"
duration_s = %DURATION%
[sensor]
model = "encoder"
[reference]
type = "sine"
[[controller]]
type = "smc-adaptive"
name = "smc"
[controller.estimator]
method = "robust"
[[controller]]
type = "pid"
)";
std::string scenario(const std::string& name, const std::string& duration) {
  std::string s = kScenario;
  s.replace(s.find("%NAME%"), 6, name);
  s.replace(s.find("%DURATION%"), 10, duration);
  return s;
}
}  // namespace

TEST(AtomicOutput, KilledRunKeepsEarlierResults) {
  const fs::path base = fs::temp_directory_path() / ("dcservo-atomic-" + std::to_string(::getpid()));
  fs::remove_all(base);
  fs::create_directories(base);
  const fs::path dir = base / "out";
  write(base / "short.toml", scenario("short", "1.0"));
  // About 30 s of work on an idle machine (16·10⁶ samples × controllers, under
  // the default bound): long enough that both kills land mid-run.
  write(base / "long.toml", scenario("long", "8000.0"));
  ASSERT_EQ(std::system((std::string(DCSERVO_CLI) + " run " + (base / "short.toml").string() + " --out " + dir.string() + " --quiet").c_str()), 0);
  const auto before = snapshot(dir);
  ASSERT_TRUE(before.count("summary.json"));
  ASSERT_EQ(nlohmann::json::parse(before.at("summary.json"))["scenario"]["name"], "short");

  for (int delay_ms : {300, 1500}) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::execl(DCSERVO_CLI, DCSERVO_CLI, "run", (base / "long.toml").c_str(), "--out", dir.c_str(), "--quiet", nullptr);
      ::_exit(127);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    int status = 0;
    const bool still_running = ::waitpid(pid, &status, WNOHANG) == 0;
    ASSERT_TRUE(still_running) << "the long run finished before it was killed; make it longer";
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status));

    const auto after = snapshot(dir);
    EXPECT_EQ(after, before) << "DIR changed after a killed run (delay " << delay_ms << " ms)";
    EXPECT_NO_THROW({ const auto parsed = nlohmann::json::parse(after.at("summary.json")); (void)parsed; });
    for (const auto& e : fs::directory_iterator(base)) {
      const std::string name = e.path().filename().string();
      EXPECT_TRUE(name == "out" || name == "short.toml" || name == "long.toml" || name == ".out.lock" ||
                  name.rfind(".out.partial-", 0) == 0)
          << "unexpected " << name;
    }
  }
  fs::remove_all(base);
}
