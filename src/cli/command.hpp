// dcservo/src/cli/command.hpp — one subcommand of the `dcservo` tool.
//
// Each subcommand lives in its own file (`<name>_command.cpp`) and provides
// one `add_<name>_command(CLI::App&)` that declares its options and returns
// the action to run once the command line is parsed. The action returns the
// exit status: 0 success, 2 refused (bad configuration or usage, nothing
// written), 3 a run diverged, 1 any other failure. main.cpp lists the
// commands and maps exceptions to statuses (ConfigError → 2).
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace dcservo::cli {

/// Runs the parsed command; returns the process exit status.
using CommandAction = std::function<int()>;

struct Command {
  CLI::App* app = nullptr;  // the subcommand, owned by the parent App
  CommandAction action;
};

Command add_run_command(CLI::App& app);
Command add_paper_command(CLI::App& app);
Command add_keys_command(CLI::App& app);
Command add_excite_command(CLI::App& app);
Command add_identify_command(CLI::App& app);
Command add_tune_command(CLI::App& app);

}  // namespace dcservo::cli
