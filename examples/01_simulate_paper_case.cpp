// 01_simulate_paper_case — load a scenario file, run every controller in it,
// print the figures of merit (docs/model.md §9) and optionally write the
// results folder (summary.json + one CSV per controller), exactly as
// `dcservo run FILE --out DIR` does.
//
//   01_simulate_paper_case [FILE] [--out DIR]
// FILE defaults to scenarios/paper/case-2-2.toml (sine reference, disk).
#include <cstdio>
#include <iostream>
#include <string>

#include "dcservo/os/config_error.hpp"
#include "dcservo/run/results_writer.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"

int main(int argc, char** argv) {
  std::string file = std::string(DCSERVO_SOURCE_DIR) + "/scenarios/paper/case-2-2.toml";
  std::string out;
  for (int n = 1; n < argc; ++n) {
    const std::string arg = argv[n];
    if (arg == "--out" && n + 1 < argc) out = argv[++n];
    else file = arg;
  }
  try {
    const dcservo::io::Scenario scenario = dcservo::io::load_scenario_file(file);
    const dcservo::io::ScenarioResult result = dcservo::io::run_scenario(scenario);
    std::printf("%s (%g s, Ts = %g ms)\n\n", scenario.name.c_str(), scenario.duration_s, scenario.sample_time_s * 1e3);
    std::printf("%-14s %14s %16s %18s\n", "controller", "rms_error_deg", "energy_paper_j", "final A^, B^");
    for (const auto& c : result.controllers) {
      const auto& f = c.figures;
      std::printf("%-14s %14.4f %16.5f", c.spec.name.c_str(), f.rms_error_deg, f.energy_paper_j);
      if (f.has_estimates) std::printf("   %7.2f, %7.1f", f.final_a_hat_per_s, f.final_b_hat);
      std::printf("\n");
    }
    std::printf("\ntrue A = %.2f 1/s, B = %.1f rad/s^2/V\n", scenario.motor.first_order_a_per_s(),
                scenario.motor.first_order_b_rad_per_s2_per_v());
    if (!out.empty()) {
      dcservo::io::OutputDirectory dir(out);
      dcservo::io::write_scenario_result(dir, result);
      dir.commit();
      std::printf("wrote %s/summary.json\n", out.c_str());
    }
  } catch (const dcservo::io::ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";  // FILE:LINE:COLUMN: key '...': problem
    return 2;
  }
  return 0;
}
