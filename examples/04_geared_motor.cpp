// 04_geared_motor — a geared motor end to end: the Quanser SRV02 (70:1, disc
// load, motor-side encoder, 8-bit PWM driver with a deadband). What the plant
// is (`dcservo plant`), an excitation log identified back to its output-side
// A and B, and PID against the adaptive SMC on it.
//
//   04_geared_motor [FILE]
// FILE defaults to scenarios/motors/srv02-high-gear.toml.
#include <cstdio>
#include <iostream>
#include <string>

#include "dcservo/io/config_error.hpp"
#include "dcservo/io/excitation.hpp"
#include "dcservo/io/identification.hpp"
#include "dcservo/io/plant_summary.hpp"
#include "dcservo/io/scenario.hpp"
#include "dcservo/io/simulation.hpp"

int main(int argc, char** argv) {
  namespace io = dcservo::io;
  const std::string file =
      argc > 1 ? argv[1] : std::string(DCSERVO_SOURCE_DIR) + "/scenarios/motors/srv02-high-gear.toml";
  try {
    const io::Scenario sc = io::load_scenario_file(file);
    std::cout << io::plant_summary_text(io::plant_summary(sc)) << "\n";

    // identify(excite(plant)) with the motor's own constants (what log.json records).
    const io::MotorLog log = io::excite(sc, io::ExcitationOptions{});
    const io::PlantConstants k = io::plant_constants(sc);
    io::IdentificationOptions o;
    o.electrical_time_constant_s = k.inductance_h / k.resistance_ohm;
    o.backemf_constant_v_s_per_rad = k.output_backemf_constant();
    const io::Identification id = io::identify(log, o);
    const io::FirstOrderTruth truth = io::first_order_truth(sc.motor);
    std::printf("identified A = %.4g 1/s (true %.4g), B = %.4g rad/s^2/V (true %.4g), fit %.2f %%\n\n",
                id.a_per_s.value, truth.a_per_s, id.b_rad_per_s2_per_v.value, truth.b_rad_per_s2_per_v,
                id.fit_percent);

    const io::ScenarioResult result = io::run_scenario(sc, false);
    std::printf("%-14s %10s %10s %12s\n", "controller", "rms [deg]", "max [deg]", "E eq.40 [J]");
    for (const auto& c : result.controllers)
      std::printf("%-14s %10.4f %10.4f %12.5f\n", c.spec.name.c_str(), c.figures.rms_error_deg,
                  c.figures.max_abs_error_deg, c.figures.energy_paper_j);
  } catch (const io::ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
