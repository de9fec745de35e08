// 04_geared_motor — a geared motor end to end: the Quanser SRV02 (70:1, disc
// load, motor-side encoder, 8-bit PWM driver with a deadband). What the plant
// is (`dcservo plant`), an excitation log identified back to its output-side
// A and B, and PID against the adaptive SMC on it. Then the SRV02 with
// backlash (scenarios/motors/srv02-backlash.toml, encoder on the output
// shaft): the peak-to-peak error over the hold shows the PID hunting through
// the play where the PD and the LQR settle.
//
//   04_geared_motor [FILE [BACKLASH_FILE]]
// FILE defaults to scenarios/motors/srv02-high-gear.toml, BACKLASH_FILE to
// scenarios/motors/srv02-backlash.toml.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <string>

#include "dcservo/os/config_error.hpp"
#include "dcservo/lab/excitation.hpp"
#include "dcservo/lab/identification.hpp"
#include "dcservo/lab/plant_summary.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"

int main(int argc, char** argv) {
  namespace io = dcservo::io;
  const std::string motors = std::string(DCSERVO_SOURCE_DIR) + "/scenarios/motors/";
  const std::string file = argc > 1 ? argv[1] : motors + "srv02-high-gear.toml";
  const std::string backlash_file = argc > 2 ? argv[2] : motors + "srv02-backlash.toml";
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

    // Backlash inside the loop: the error's peak-to-peak over the hold (t > 3 s) and the impacts.
    const io::ScenarioResult play = io::run_scenario(io::load_scenario_file(backlash_file), true);
    std::printf("\nwith 0.02 rad of backlash (encoder on the output shaft):\n%-14s %10s %15s %8s\n", "controller",
                "rms [deg]", "hold p-p [deg]", "impacts");
    for (const auto& c : play.controllers) {
      const auto& t = c.trace.column("t_s");
      const auto& e = c.trace.column("true_error_deg");
      double lo = 1e300, hi = -1e300;
      for (std::size_t n = 0; n < t.size(); ++n)
        if (t[n] > 3.0) lo = std::min(lo, e[n]), hi = std::max(hi, e[n]);
      std::printf("%-14s %10.4f %15.4f %8llu\n", c.spec.name.c_str(), c.figures.rms_error_deg, hi - lo,
                  static_cast<unsigned long long>(c.backlash ? c.backlash->impacts : 0));
    }
  } catch (const io::ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
