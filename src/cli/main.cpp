// dcservo — command-line tool: run scenarios, reproduce the paper, list keys.
// Exit status: 0 success, 2 bad configuration or usage (nothing written),
// 3 a run diverged, 1 any other failure. Each subcommand is one file
// (<name>_command.cpp); this file lists them and maps errors to statuses.
// process_main.cpp is the program's main(); the Python module calls run_cli
// for `python3 -m dcservo`.
#include <filesystem>
#include <iostream>
#include <vector>

#include <CLI/CLI.hpp>

#include "command.hpp"
#include "dcservo/os/config_error.hpp"
#include "dcservo/os/input_file.hpp"
#include "dcservo/os/safe_text.hpp"
#include "dcservo/os/provenance.hpp"

int dcservo::cli::run_cli(int argc, char** argv) {
  using namespace dcservo::cli;
  dcservo::io::set_command_line(argc, argv);  // recorded in every summary.json's provenance
  dcservo::io::clear_inputs_read();           // the inputs an --out may not hold are this command's
  CLI::App app{"dcservo: adaptive position control of DC motors (RLS + self-tuning sliding mode), simulated"};
  app.set_version_flag("--version", DCSERVO_VERSION);
  app.require_subcommand(1);

  const std::vector<Command> commands = {
      add_run_command(app),
      add_paper_command(app),
      add_keys_command(app),
      add_rt_command(app),
      add_virtual_motor_command(app),
      add_sweep_command(app),
      add_excite_command(app),
      add_identify_command(app),
      add_tune_command(app),
      add_keygen_command(app),
      add_plant_command(app),
      add_analyze_command(app),
  };

  if (const int refused = check_subcommand(app, argc, argv); refused != 0) return refused;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  try {
    for (const Command& c : commands)
      if (c.app->parsed()) return c.action();
  } catch (const dcservo::io::ConfigError& e) {
    std::cerr << "error: " << dcservo::io::safe_text(e.what()) << "\n";
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {
    std::cerr << "error: " << dcservo::io::display_path(e.path1()) << ": " << e.code().message() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "error: " << dcservo::io::safe_text(e.what()) << "\n";
    return 1;
  }
  return 0;
}
