// Cortex-M4F firmware (QEMU mps2-an386): runs paper case 1-1 with the
// adaptive SMC and its RLS estimator against the plant model, in float, and
// prints the figures through ARM semihosting (SYS_WRITE0, then SYS_EXIT).
// No heap, no printf, no exceptions; startup code, vector table and the
// fault handler are here, memory layout in mps2_an386.ld.
#include <cstdint>

#include "servo_run.hpp"

namespace {

// ARM semihosting: operation in r0, argument block in r1, BKPT 0xAB (Thumb).
constexpr int kSysWrite0 = 0x04;
constexpr int kSysExit = 0x18;
constexpr unsigned kApplicationExit = 0x20026;  // ADP_Stopped_ApplicationExit
constexpr unsigned kRunTimeError = 0x20023;     // ADP_Stopped_RunTimeErrorUnknown

int semihost(int operation, const void* argument) {
  register int r0 asm("r0") = operation;
  register const void* r1 asm("r1") = argument;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}
void write(const char* text) { semihost(kSysWrite0, text); }
[[noreturn]] void exit_qemu(unsigned reason) {
  for (;;) semihost(kSysExit, reinterpret_cast<const void*>(reason));
}

}  // namespace

int main() {
  servo_example::Text t;
  write("dcservo firmware: case 1-1, smc-adaptive + RLS, float, Cortex-M4F\n");
  servo_example::format_figures(t, "exact_zoh", servo_example::run_case_1_1<float>(dcservo::Integrator::exact_zoh));
  write(t.buffer);
  servo_example::format_figures(t, "rk4", servo_example::run_case_1_1<float>(dcservo::Integrator::rk4));
  write(t.buffer);
  return 0;
}

// --- startup -----------------------------------------------------------------
extern "C" {
extern std::uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();

[[noreturn]] void Reset_Handler() {
  // Enable the FPU (CP10, CP11 full access) before any floating-point instruction.
  volatile std::uint32_t* cpacr = reinterpret_cast<volatile std::uint32_t*>(0xE000ED88u);
  *cpacr = *cpacr | (0xFu << 20);
  asm volatile("dsb\n\tisb" ::: "memory");
  for (std::uint32_t *src = &_sidata, *dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (std::uint32_t* dst = &_sbss; dst < &_ebss;) *dst++ = 0;
  for (auto* f = __init_array_start; f < __init_array_end; ++f) (*f)();
  const int status = main();
  exit_qemu(status == 0 ? kApplicationExit : kRunTimeError);
}

[[noreturn]] void Fault_Handler() {
  write("dcservo firmware: fault\n");
  exit_qemu(kRunTimeError);
}

// Cortex-M vector table: initial SP, reset, NMI, HardFault, MemManage, BusFault, UsageFault.
__attribute__((section(".isr_vector"), used)) void (*const g_vectors[])() = {
    reinterpret_cast<void (*)()>(&_estack), Reset_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, Fault_Handler, Fault_Handler};
}
