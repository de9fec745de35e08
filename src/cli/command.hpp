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

/// `--force` of every command that writes a result folder (docs/scenario.md, "Output folders").
inline CLI::Option* add_force_flag(CLI::App* cmd, bool& force) {
  return cmd->add_flag("--force", force, "Replace --out even if it holds files its manifest does not list (docs/scenario.md)");
}

Command add_run_command(CLI::App& app);
Command add_paper_command(CLI::App& app);
Command add_keys_command(CLI::App& app);
Command add_rt_command(CLI::App& app);
Command add_virtual_motor_command(CLI::App& app);

/// The whole `dcservo` command line (src/cli/main.cpp): parses argv, runs the
/// subcommand, returns the exit status.
int run_cli(int argc, char** argv);

/// 0 if the first word of the command line is a subcommand of `app` (or only
/// flags are given); else prints "unknown subcommand 'x' (did you mean 'y'?)"
/// or the list of subcommands on stderr and returns 2.
int check_subcommand(CLI::App& app, int argc, char** argv);
Command add_sweep_command(CLI::App& app);
Command add_excite_command(CLI::App& app);
Command add_identify_command(CLI::App& app);
Command add_tune_command(CLI::App& app);
Command add_keygen_command(CLI::App& app);
Command add_plant_command(CLI::App& app);
Command add_analyze_command(CLI::App& app);

}  // namespace dcservo::cli
