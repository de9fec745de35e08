// dcservo/io/process.hpp — starting a helper program without a shell.
//
// run_process(argv, env) starts argv[0] (searched on PATH when it has no
// '/') with posix_spawnp and the argument vector as given: no shell ever
// parses it, so quotes, ';' or '$' in an argument are plain characters.
// `env` entries ("NAME=value") replace or extend the current environment.
// Waits for the child; an interrupt (interrupt.hpp) while waiting terminates
// the child and throws Interrupted. Returns the exit status, 128 + signal
// when the child was killed, or throws std::runtime_error if it cannot start.
#pragma once

#include <string>
#include <vector>

namespace dcservo::io {

int run_process(const std::vector<std::string>& argv, const std::vector<std::string>& env = {});

}  // namespace dcservo::io
