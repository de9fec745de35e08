// Uses the installed lab library (dcservo::lab, libdcservo_lab.a): reads a log
// from text and fits the model of docs/model.md §11 to it.
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "dcservo/lab/identification.hpp"
#include "dcservo/lab/motor_log.hpp"

int main() {
  using namespace dcservo::io;
  // ω̇ = −A ω + B v with A = 10, B = 200 under a ±1 V square wave, integrated exactly per 1 ms step.
  const double a = 10.0, b = 200.0, ts = 0.001;
  std::string text = "t_s,voltage_v,angle_rad\n";
  double w = 0.0, theta = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const double v = (k / 100) % 2 == 0 ? 1.0 : -1.0;
    text += std::to_string(k * ts) + "," + std::to_string(v) + "," + std::to_string(theta) + "\n";
    const double e = std::exp(-a * ts), w_inf = b * v / a;
    theta += w_inf * ts + (w - w_inf) * (1.0 - e) / a;
    w = w_inf + (w - w_inf) * e;
  }
  std::istringstream in(text);
  const MotorLog log = parse_motor_log(in, "lab.csv");
  const Identification id = identify(log);
  std::printf("lab consumer: %zu rows, A %.3f 1/s, B %.2f rad/s²/V\n", log.size(), id.a_per_s.value,
              id.b_rad_per_s2_per_v.value);
  return std::abs(id.a_per_s.value - a) < 0.05 * a && std::abs(id.b_rad_per_s2_per_v.value - b) < 0.05 * b ? 0 : 1;
}
