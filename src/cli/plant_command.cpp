// `dcservo plant SCENARIO [--json]`: what the scenario's plant is — J_eq,
// b_eq, K = B/A, τ = 1/A, L/R, stall torque and no-load speed at V_max, the
// backlash and resonance (plant_summary.hpp; docs/model.md §1).
#include <iostream>
#include <memory>
#include <string>

#include "command.hpp"
#include "dcservo/lab/plant_summary.hpp"

namespace dcservo::cli {

Command add_plant_command(CLI::App& app) {
  struct Options {
    std::string scenario_path;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("plant", "Print what a scenario's plant is: J_eq, b_eq, K, tau, L/R, stall torque, no-load speed");
  cmd->add_option("SCENARIO", o->scenario_path, "Scenario TOML file")->required();
  cmd->add_flag("--json", o->json, "Print the figures as JSON");
  return {cmd, [o] {
            const io::PlantSummary p = io::plant_summary(io::load_scenario_file(o->scenario_path));
            if (o->json)
              std::cout << io::plant_summary_json(p).dump(2) << "\n";
            else
              std::cout << io::plant_summary_text(p);
            return 0;
          }};
}

}  // namespace dcservo::cli
