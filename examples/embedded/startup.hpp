// examples/embedded/startup.hpp — what every image of this example needs on
// QEMU's mps2-an386 (Cortex-M4F): ARM semihosting (SYS_WRITE0, SYS_EXIT,
// SYS_GET_CMDLINE), the reset handler (FPU on, .data/.bss, constructors,
// main, exit through semihosting), the fault handler and the vector table.
// Include it in exactly one translation unit that defines main().
#pragma once

#include <cstdint>

int main();

namespace {

// ARM semihosting: operation in r0, argument block in r1, BKPT 0xAB (Thumb).
constexpr int kSysWrite0 = 0x04;
constexpr int kSysExit = 0x18;
constexpr int kSysGetCmdline = 0x15;
constexpr unsigned kApplicationExit = 0x20026;  // ADP_Stopped_ApplicationExit
constexpr unsigned kRunTimeError = 0x20023;     // ADP_Stopped_RunTimeErrorUnknown

int semihost(int operation, const void* argument) {
  register int r0 asm("r0") = operation;
  register const void* r1 asm("r1") = argument;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}
void write(const char* text) { semihost(kSysWrite0, text); }
/// The semihosting command line (QEMU: -semihosting-config ...,arg=A,arg=B → "A B") into buffer.
[[maybe_unused]] bool command_line(char* buffer, int size) {
  struct Block {
    char* buffer;
    int size;
  } block{buffer, size};
  return semihost(kSysGetCmdline, &block) == 0;
}
[[noreturn]] void exit_qemu(unsigned reason) {
  for (;;) semihost(kSysExit, reinterpret_cast<const void*>(reason));
}

}  // namespace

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
