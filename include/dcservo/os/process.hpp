// dcservo/os/process.hpp — starting another program without a shell.
//
// run_process(argv, env) starts argv[0] (searched on PATH when it has no
// '/') with posix_spawnp and the argument vector as given: no shell ever
// parses it, so quotes, ';' or '$' in an argument are plain characters.
// `env` entries ("NAME=value") replace or extend the current environment.
// Waits for the child; an interrupt (interrupt.hpp) while waiting terminates
// the child and throws Interrupted. Returns the exit status, 128 + signal
// when the child was killed, or throws std::runtime_error if it cannot start.
//
// run_python_module(python, module, args) runs `python -m module args...`
// that way, with PYTHONPATH set to the folder of the dcservo package
// (python_package_dir(), src/os/install_paths.cpp): how every command draws its
// figures. A failure to start counts as a non-zero status, never a throw.
#pragma once

#include <string>
#include <vector>

namespace dcservo::io {

int run_process(const std::vector<std::string>& argv, const std::vector<std::string>& env = {});

/// The interpreter the commands start for figures unless --python names another.
inline constexpr const char* kDefaultPython = "/usr/bin/python3";

int run_python_module(const std::string& python, const std::string& module, const std::vector<std::string>& args);

}  // namespace dcservo::io
