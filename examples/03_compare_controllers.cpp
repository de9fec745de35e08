// 03_compare_controllers — the four controllers of the paper (SMC fixed rho,
// SMC adaptive rho, LQR, PID) on one scenario, a comparison table, the
// results folder, and the figure set drawn by dcservo's matplotlib module.
//
//   03_compare_controllers [FILE] [--out DIR] [--no-plots]
// FILE defaults to scenarios/paper/case-2-1.toml, DIR to results/compare.
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

#include "dcservo/os/config_error.hpp"
#include "dcservo/paper/paper.hpp"
#include "dcservo/os/process.hpp"
#include "dcservo/run/results_writer.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"

int main(int argc, char** argv) {
  std::string file = std::string(DCSERVO_SOURCE_DIR) + "/scenarios/paper/case-2-1.toml";
  std::string out = "results/compare";
  bool plots = true;
  for (int n = 1; n < argc; ++n) {
    const std::string arg = argv[n];
    if (arg == "--out" && n + 1 < argc) out = argv[++n];
    else if (arg == "--no-plots") plots = false;
    else file = arg;
  }
  try {
    const dcservo::io::Scenario scenario = dcservo::io::load_scenario_file(file);
    const dcservo::io::ScenarioResult result = dcservo::io::run_scenario(scenario);
    std::printf("%s\n\n%-14s %10s %10s %12s %12s %10s\n", scenario.name.c_str(), "controller", "rms [deg]",
                "max [deg]", "E eq.40 [J]", "E v*i [J]", "chatter");
    const dcservo::io::ControllerResult* best = nullptr;
    for (const auto& c : result.controllers) {
      const auto& f = c.figures;
      std::printf("%-14s %10.4f %10.4f %12.5f %12.5f %10.1f\n", c.spec.name.c_str(), f.rms_error_deg,
                  f.max_abs_error_deg, f.energy_paper_j, f.energy_electrical_j, f.chattering_v);
      if (!best || f.rms_error_deg < best->figures.rms_error_deg) best = &c;
    }
    if (best) std::printf("\nmost accurate: %s\n", best->spec.name.c_str());

    // The figures are drawn into the staged folder before the commit, so that
    // they are part of the result (and of its manifest: the next run replaces
    // them without --force).
    dcservo::io::OutputDirectory dir(out);
    dcservo::io::write_scenario_result(dir, result);
    if (plots) {  // the same plotting module `dcservo paper` uses
      // An argument vector, no shell: the folder's path may hold any character.
      if (dcservo::io::run_process({"/usr/bin/python3", "-m", "dcservo.plot", "run", dir.staging().string()},
                                   {"PYTHONPATH=" + dcservo::io::python_package_dir().string()}) != 0) {
        std::cerr << "error: plotting failed (/usr/bin/python3 -m dcservo.plot); install python3-matplotlib or pass --no-plots\n";
        return 1;
      }
    }
    dir.commit();
    std::printf("wrote %s/ (summary.json, CSVs%s)\n", out.c_str(), plots ? ", fig_*.png" : "");
  } catch (const dcservo::io::ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
