// Processor in the loop (QEMU mps2-an386, Cortex-M4F): the board runs the
// controller itself — HardwareLoop<float, …> with control_step, as `dcservo
// rt` does on the host — and reads the plant over its UART0 (CMSDK APB UART)
// from `dcservo virtual-motor SCENARIO --lockstep --listen tcp://…`, serial
// protocol version 2 (docs/hardware.md): H, then per period S → E, V; B at
// the end. The controller and reference are those of
// scenarios/boards/pid-sine-3s.toml and smc-robust-sine-3s.toml (chosen by
// the semihosting command line: "pid" or "smc"); 1500 samples at Ts = 2 ms.
//
// Prints (semihosting) one line
//   pil <controller> samples=N rms_error_deg=… max_abs_error_deg=… instructions_per_step=… instructions_per_step_max=… instructions_per_tick=…
// rms_error_deg from the measured angle (as `dcservo rt`). Instructions per
// control step: SysTick (processor clock) ticks from the parsed E line to the
// V line being written — the encoder filter, control_step (estimator, law,
// limiter) and the loop's bookkeeping, not the UART — times the
// instructions per tick measured at start on a loop of known length (under
// QEMU -icount shift=0 an instruction is one nanosecond of virtual time).
// No heap, no printf.
#include <cmath>
#include <cstdint>

#include "dcservo/hardware_loop.hpp"
#include "dcservo/pid.hpp"
#include "dcservo/reference.hpp"
#include "dcservo/sliding_mode.hpp"
#include "servo_run.hpp"
#include "startup.hpp"

namespace {

// --- CMSDK APB UART0 and SysTick ---------------------------------------------
struct Uart {
  volatile std::uint32_t data, state, ctrl, intstatus, bauddiv;
};
Uart& uart0() { return *reinterpret_cast<Uart*>(0x40004000u); }
volatile std::uint32_t& systick(unsigned offset) { return *reinterpret_cast<volatile std::uint32_t*>(0xE000E010u + offset); }
std::uint32_t ticks() { return systick(8); }  // counts down, 24 bits
std::uint32_t elapsed(std::uint32_t from, std::uint32_t to) { return (from - to) & 0xFFFFFFu; }

void put(char c) {
  while (uart0().state & 1u) {}
  uart0().data = std::uint8_t(c);
}
void put(const char* s) {
  while (*s) put(*s++);
}
void put_long(long v) {
  char d[12];
  int n = 0;
  unsigned long u = v < 0 ? 0ul - (unsigned long)v : (unsigned long)v;
  do { d[n++] = char('0' + u % 10); u /= 10; } while (u);
  if (v < 0) put('-');
  while (n) put(d[--n]);
}
volatile std::uint32_t& nvic(unsigned offset) { return *reinterpret_cast<volatile std::uint32_t*>(0xE000E000u + offset); }
/// The next received byte. Waits in WFI (UART0's RX interrupt, IRQ 0, pending
/// with PRIMASK set: it wakes the core without a handler), so QEMU's I/O
/// thread delivers bytes at once instead of after a busy-polling vCPU yields.
char get() {
  while (!(uart0().state & 2u)) {
    asm volatile("wfi" ::: "memory");
    uart0().intstatus = 2u;  // RX interrupt: write 1 to clear
    nvic(0x280) = 1u;        // NVIC ICPR0: IRQ 0 no longer pending
  }
  return char(uart0().data);
}
/// The next line (without '\n', '\r' dropped) into line[64].
void get_line(char* line) {
  int n = 0;
  for (;;) {
    const char c = get();
    if (c == '\n') break;
    if (c != '\r' && n < 63) line[n++] = c;
  }
  line[n] = '\0';
}

const char kSession[] = "5e551017c0de0001";  // fixed: the firmware has no entropy source under QEMU

// --- tiny parsing --------------------------------------------------------------
const char* skip_field(const char* p) {
  while (*p && *p != ' ') ++p;
  while (*p == ' ') ++p;
  return p;
}
long parse_long(const char*& p) {
  bool negative = *p == '-';
  if (negative) ++p;
  long v = 0;
  while (*p >= '0' && *p <= '9') v = v * 10 + (*p++ - '0');
  while (*p == ' ') ++p;
  return negative ? -v : v;
}
bool starts_with(const char* p, const char* prefix) {
  while (*prefix)
    if (*p++ != *prefix++) return false;
  return true;
}

// --- the board's side of HardwareInterface: the plant over the UART -----------
struct UartPlant final : dcservo::HardwareInterface<float> {
  std::uint32_t seq = 0;
  std::uint32_t answered_at = 0;  // SysTick when the E line was parsed
  std::uint64_t compute_ticks = 0;
  std::uint32_t compute_ticks_max = 0;
  char line[64];

  dcservo::EncoderReading read_encoder(std::int64_t) noexcept override {
    ++seq;
    put("S ");
    put(kSession);
    put(' ');
    put_long(long(seq));
    put('\n');
    for (;;) {
      get_line(line);
      if (line[0] != 'E') continue;
      const char* p = line + 2;
      if (!starts_with(p, kSession)) continue;
      p = skip_field(p);
      if (std::uint32_t(parse_long(p)) != seq) continue;
      dcservo::EncoderReading r;
      r.counts = parse_long(p);
      r.time_ns = std::int64_t(parse_long(p)) * 1000;
      r.faults = std::uint32_t(parse_long(p));
      r.status = dcservo::HardwareStatus::ok;
      answered_at = ticks();
      return r;
    }
  }
  dcservo::HardwareStatus write_voltage(float v) noexcept override {
    const std::uint32_t t = elapsed(answered_at, ticks());
    compute_ticks += t;
    compute_ticks_max = t > compute_ticks_max ? t : compute_ticks_max;
    put("V ");
    put(kSession);
    put(' ');
    put_long(long(seq));
    put(' ');
    put_long(std::lround(v * 1000.0f));
    put('\n');
    return dcservo::HardwareStatus::ok;
  }
};

/// Instructions per SysTick tick: a loop of 2 instructions × 100 000 (subs, bne).
float instructions_per_tick() {
  const std::uint32_t t0 = ticks();
  std::uint32_t n = 100000;
  asm volatile("1: subs %0, %0, #1\n\t bne 1b" : "+r"(n) : : "cc");
  const std::uint32_t t = elapsed(t0, ticks());
  return t > 0 ? 200000.0f / float(t) : 0.0f;
}

template <typename Controller>
int run(const char* name, const Controller& controller) {
  UartPlant plant;
  // Hello: H 2 <session> 2000 → H 2 <session> 2000 <counts_per_rev> <limit_mV>.
  long counts_per_rev = 0, limit_mv = 0;
  for (;;) {
    put("H 2 ");
    put(kSession);
    put(" 2000\n");
    get_line(plant.line);
    if (plant.line[0] != 'H') continue;
    const char* p = plant.line + 2;
    if (parse_long(p) != 2 || !starts_with(p, kSession)) {
      write("pil: the plant refused the hello\n");
      return 1;
    }
    p = skip_field(p);
    if (parse_long(p) != 2000) {
      write("pil: the plant runs another sample time\n");
      return 1;
    }
    counts_per_rev = parse_long(p);
    limit_mv = parse_long(p);
    break;
  }
  dcservo::HardwareLoopSettings<float> s;
  s.sample_time_s = 2e-3;
  s.counts_per_rev = int(counts_per_rev);
  s.velocity_cutoff_rad_per_s = 50.0f;  // the encoder's default velocity filter (docs/model.md §2)
  s.voltage_limit_v = float(limit_mv) * 1e-3f < 5.0f ? float(limit_mv) * 1e-3f : 5.0f;
  dcservo::HardwareLoop<float, Controller> loop(s, dcservo::paper_sine<float>(), controller);
  const int samples = 1500;  // 3 s
  float sum_sq = 0, max_abs = 0;
  int ran = 0;
  for (; ran < samples && loop.stop() == dcservo::LoopStop::running; ++ran) {
    const dcservo::HardwareSample<float> r = loop.step(plant, 0);
    const float e = r.reference.angle_rad - r.measured.angle_rad;
    sum_sq += e * e;
    max_abs = std::abs(e) > max_abs ? std::abs(e) : max_abs;
  }
  put("B ");
  put(kSession);
  put('\n');
  const float per_tick = instructions_per_tick();
  servo_example::Text t;
  t.put("pil ");
  t.put(name);
  t.put(" samples=");
  char d[12];
  int n = 0;
  for (int v = ran; v > 0 || n == 0; v /= 10) d[n++] = char('0' + v % 10);
  while (n) t.put(d[--n]);
  auto field = [&](const char* key, float value) {
    t.put(' ');
    t.put(key);
    t.put('=');
    t.put_scientific(value);
  };
  field("rms_error_deg", std::sqrt(sum_sq / float(ran)) * 57.29577951308232f);
  field("max_abs_error_deg", max_abs * 57.29577951308232f);
  field("instructions_per_step", float(double(plant.compute_ticks) / ran) * per_tick);
  field("instructions_per_step_max", float(plant.compute_ticks_max) * per_tick);
  field("instructions_per_tick", per_tick);
  t.put('\n');
  write(t.buffer);
  return ran == samples ? 0 : 1;
}

bool contains(const char* text, const char* word) {
  for (; *text; ++text)
    if (starts_with(text, word)) return true;
  return false;
}

}  // namespace

int main() {
  asm volatile("cpsid i" ::: "memory");  // no handlers: interrupts only wake WFI
  uart0().bauddiv = 16;
  uart0().ctrl = 3u | (1u << 3);  // TX, RX and the RX interrupt enabled
  nvic(0x100) = 1u;               // NVIC ISER0: IRQ 0 (UART0 RX)
  systick(4) = 0xFFFFFFu;  // reload
  systick(8) = 0;
  systick(0) = 5;  // enable, processor clock, no interrupt
  char cmdline[80] = "";
  (void)command_line(cmdline, int(sizeof cmdline));
  if (contains(cmdline, "smc")) {
    dcservo::SlidingModeParameters<float> p;  // c = 20, r = 0.5, α = 20, ρ_min = 20 (docs/model.md defaults)
    p.mode = dcservo::SwitchingGainMode::adaptive;
    p.estimator.method = dcservo::EstimatorMethod::robust;
    return run("smc-adaptive-robust", dcservo::SlidingModeController<float, dcservo::RobustMethodEstimator<float>>(p));
  }
  return run("pid", dcservo::PidController<float>());  // k_p = 5.5, k_i = 10, k_d = 0.25 (Table 3)
}
