// Host build of the firmware's loop (servo_run.hpp) in float: the figures the
// QEMU run is compared with (scripts/test.d/embedded.sh).
#include <cstdio>

#include "servo_run.hpp"

int main() {
  servo_example::Text t;
  servo_example::format_figures(t, "exact_zoh", servo_example::run_case_1_1<float>(dcservo::Integrator::exact_zoh));
  std::fputs(t.buffer, stdout);
  servo_example::format_figures(t, "rk4", servo_example::run_case_1_1<float>(dcservo::Integrator::rk4));
  std::fputs(t.buffer, stdout);
  return 0;
}
