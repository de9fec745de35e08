// Uses only <dcservo/dcservo.hpp> through dcservo::core (find_package
// COMPONENTS core, or pkg-config dcservo): builds without Eigen, toml++ or
// nlohmann-json on the include path, and runs a short PID loop.
#include <dcservo/dcservo.hpp>

#include <cmath>
#include <cstdio>

int main() {
  using namespace dcservo;
  LoopSettings<float> settings;
  settings.duration_s = 0.5F;
  ClosedLoop<float> loop(settings, IdealSensor<float>(), paper_ramp<float>(), PidController<float>());
  const Figures f = loop.run();
  std::printf("core only: PID rms %.3f deg\n", f.rms_error_deg);
  return (std::isfinite(f.rms_error_deg) && f.rms_error_deg < 5.0) ? 0 : 1;
}
