// Helpers the tests share for files and the CLI: the whole content of a file,
// a fresh scratch folder per test under the build tree, and one run of the
// dcservo CLI (DCSERVO_CLI) with its status, stdout and stderr.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace dcservo::test {

/// The whole content of `p` ("" if it cannot be read).
inline std::string read(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// <build>/<suite>/<current test's name>, emptied and created.
inline std::filesystem::path fresh_test_folder(const std::string& suite) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info->name();
  for (char& c : name)
    if (c == '/') c = '_';
  const std::filesystem::path dir = std::filesystem::path(DCSERVO_BINARY_DIR) / suite / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// What a run of the CLI gave: the exit status (-1 if it did not exit), stdout and stderr.
struct CliResult {
  int status;
  std::string out, err;
};

/// Runs `<env_prefix> DCSERVO_CLI <args>` through the shell (so `args` are
/// shell words: quote paths), stdout and stderr into files in `dir`.
/// DCSERVO_CLI_UNDER_TEST, if set, names another build of the CLI (to show a test fails on it).
inline CliResult run_cli(const std::string& args, const std::filesystem::path& dir, const std::string& env_prefix = "") {
  const std::filesystem::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const char* other = std::getenv("DCSERVO_CLI_UNDER_TEST");
  const std::string cmd = env_prefix + " \"" + (other ? other : DCSERVO_CLI) + "\" " + args + " > \"" + out.string() + "\" 2> \"" +
                          err.string() + "\"";
  const int raw = std::system(cmd.c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, read(out), read(err)};
}

}  // namespace dcservo::test
