// Uses the installed headers and library: solves the paper's LQR gain, runs a
// short PID loop in the header-only core, and loads a scenario with the library.
#include <cmath>
#include <cstdio>

#include "dcservo/closed_loop.hpp"
#include "dcservo/continuous_riccati.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"

int main() {
  using namespace dcservo;
  const auto plant = qube_servo_2<double>();
  const auto lqr = paper_error_model_lqr(plant.first_order_a_per_s(), plant.first_order_b_rad_per_s2_per_v(), 1000.0,
                                         1.0, 1.0);
  if (!lqr.ok || std::abs(lqr.k(0, 0) + 31.62) > 0.01) {
    std::fprintf(stderr, "unexpected LQR gain\n");
    return 1;
  }
  LoopSettings<float> settings;
  settings.duration_s = 0.5;
  ClosedLoop<float> loop(settings, IdealSensor<float>(), paper_ramp<float>(), PidController<float>());
  const Figures f = loop.run();
  const io::Scenario sc = io::load_scenario_string("duration_s = 0.2\n[[controller]]\ntype = \"lqr\"\n", "consumer.toml");
  const io::ScenarioResult r = io::run_scenario(sc, false);
  std::printf("consumer: K = [%.3f, %.3f], PID rms %.3f deg, LQR rms %.4f deg\n", lqr.k(0, 0), lqr.k(0, 1),
              f.rms_error_deg, r.controllers.at(0).figures.rms_error_deg);
  return (std::isfinite(f.rms_error_deg) && f.rms_error_deg < 5.0 && r.controllers.size() == 1) ? 0 : 1;
}
