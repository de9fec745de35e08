#include "dcservo/os/process.hpp"

#include <cerrno>
#include <csignal>
#include <cstring>
#include <stdexcept>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "dcservo/os/interrupt.hpp"
#include "dcservo/paper/paper.hpp"
#include "dcservo/os/safe_text.hpp"

extern char** environ;

namespace dcservo::io {

int run_process(const std::vector<std::string>& argv, const std::vector<std::string>& env) {
  if (argv.empty()) throw std::invalid_argument("run_process: empty argument vector");
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::vector<std::string> merged;
  for (char** e = environ; e && *e; ++e) {
    const std::string entry = *e;
    const std::string name = entry.substr(0, entry.find('='));
    bool replaced = false;
    for (const auto& x : env) replaced = replaced || x.substr(0, x.find('=')) == name;
    if (!replaced) merged.push_back(entry);
  }
  merged.insert(merged.end(), env.begin(), env.end());
  std::vector<char*> envp;
  for (auto& e : merged) envp.push_back(e.data());
  envp.push_back(nullptr);

  // The child gets its own process group: a terminal's Ctrl-C reaches only
  // dcservo, which stops the child with SIGTERM below (one quiet stop, no
  // KeyboardInterrupt tracebacks from a Python child and its workers).
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  pid_t pid = 0;
  const int rc = ::posix_spawnp(&pid, args[0], nullptr, &attr, args.data(), envp.data());
  posix_spawnattr_destroy(&attr);
  if (rc != 0) throw std::runtime_error("cannot start " + safe_text(argv[0]) + ": " + std::strerror(rc));
  int status = 0;
  for (;;) {
    if (::waitpid(pid, &status, 0) == pid) break;
    if (errno != EINTR) throw std::runtime_error("waitpid failed: " + std::string(std::strerror(errno)));
    if (const int sig = pending_interrupt()) {
      ::kill(-pid, SIGTERM);  // the child's group: a Python child's pool workers too
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      throw Interrupted(sig);
    }
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 1;
}

int run_python_module(const std::string& python, const std::string& module, const std::vector<std::string>& args) {
  std::vector<std::string> argv{python, "-m", module};
  argv.insert(argv.end(), args.begin(), args.end());
  try {
    return run_process(argv, {"PYTHONPATH=" + python_package_dir().string()});
  } catch (const std::runtime_error&) {
    return 127;  // could not start: the caller reports the figures as not drawn
  }
}

}  // namespace dcservo::io
