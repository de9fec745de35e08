// Cortex-M4F firmware (QEMU mps2-an386): runs paper case 1-1 with the
// adaptive SMC and its RLS estimator against the plant model, in float, and
// prints the figures through ARM semihosting (SYS_WRITE0, then SYS_EXIT).
// No heap, no printf, no exceptions; startup code, vector table and the
// fault handler in startup.hpp, memory layout in mps2_an386.ld.
#include <cstdint>

#include "servo_run.hpp"
#include "startup.hpp"

int main() {
  servo_example::Text t;
  write("dcservo firmware: case 1-1, smc-adaptive + RLS, float, Cortex-M4F\n");
  servo_example::format_figures(t, "exact_zoh", servo_example::run_case_1_1<float>(dcservo::Integrator::exact_zoh));
  write(t.buffer);
  servo_example::format_figures(t, "rk4", servo_example::run_case_1_1<float>(dcservo::Integrator::rk4));
  write(t.buffer);
  return 0;
}

