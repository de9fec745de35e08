// `dcservo analyze SCENARIO [--json]`: the gain and phase margins of the
// scenario's PID and LQR controllers (docs/model.md §8a). The analysis is
// Python (python/dcservo/analyze.py, SciPy): this command runs
// `PYTHON -m dcservo.analyze` with the same arguments and returns its status
// (0, or 2 for a refused scenario); 127 when the interpreter cannot start.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "dcservo/os/process.hpp"
#include "dcservo/os/safe_text.hpp"

namespace dcservo::cli {

Command add_analyze_command(CLI::App& app) {
  struct Options {
    std::string scenario;
    bool json = false;
    std::string python = io::kDefaultPython;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("analyze", "Gain and phase margins of a scenario's PID and LQR (runs Python with SciPy)");
  cmd->add_option("SCENARIO", o->scenario, "Scenario TOML file")->required();
  cmd->add_flag("--json", o->json, "Print JSON instead of tables");
  cmd->add_option("--python", o->python, "Python interpreter with SciPy (started without a shell)")->capture_default_str();
  return {cmd, [o] {
            std::vector<std::string> args{o->scenario};
            if (o->json) args.emplace_back("--json");
            const int rc = io::run_python_module(o->python, "dcservo.analyze", args);
            if (rc == 127)
              std::cerr << "error: cannot start " << io::safe_text(o->python)
                        << " -m dcservo.analyze; install python3-scipy or pass --python\n";
            return rc;
          }};
}

}  // namespace dcservo::cli
