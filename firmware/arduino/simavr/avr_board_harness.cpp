// firmware/arduino/simavr/avr_board_harness.cpp — the ATmega328P board of
// firmware/arduino/dcservo_board, unmodified .elf, under simavr, against the
// plant of a dcservo scenario (src/rt/virtual_plant.hpp: the virtual motor's
// plant, DcMotor + schedule).
//
// Every 10 µs of simulated time (160 cycles at 16 MHz) the plant advances with
// the board's output voltage v = s·OCR1A/255·V_supply (s = +1 with IN1 high
// and IN2 low, −1 the other way, 0 otherwise; OCR1A only while COM1A1 drives
// OC1A), and the encoder pins PD2 (A, INT0) and PD3 (B, INT1) move one
// quadrature state toward n = floor(θ/Δ) (one count per 10 µs at most; the
// lag is reported). Pins and supply come from dcservo_board_config.h.
// The scenario's `[driver]` must be this board's bridge (supply_voltage_v =
// DCSERVO_SUPPLY_MV, pwm_bits = 8: OCR1A's 255 steps), so that `dcservo run`
// of the same file simulates the board's PWM; the plant takes the board's
// voltage through it (VirtualPlant::step: the steps are the board's own, a
// deadband or current limit it states acts as in the closed loop). Its
// encoder's counts per output turn must be DCSERVO_COUNTS_PER_REV. Both are
// refused before the board starts otherwise.
//
//   serve SCENARIO ELF --link PATH [--summary FILE]
//     The UART is a pseudo-terminal (PATH: a symlink to its slave) for
//     `dcservo rt SCENARIO --lockstep --hardware serial://PATH`. Lockstep in
//     simulated time: the harness blocks on the host's next line; a sample
//     line S is injected at the next period boundary k·Ts (the plant runs up
//     to it), every other line at once; after S or H the AVR runs until its
//     answer line (at most one Ts), after other lines until their bytes are
//     consumed plus 0.4 ms. When the host closes, 100 ms more simulated time
//     (the kill test). The summary: samples, encoder checks, and the time
//     from the last byte of the last V line to the bridge's 0 V.
//   check ELF
//     The harness is the host: the protocol conformance checks (every
//     message type, refusals, garbage, watchdog, B, rebind, counts at the
//     motor's top speed); one "ok"/"FAIL" line each; exit 1 on a failure.
#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <simavr/avr_ioport.h>
#include <simavr/avr_uart.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_cycle_timers.h>
#include <simavr/sim_elf.h>
#include <simavr/sim_irq.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dcservo/scenario/scenario.hpp"
#include "rt/virtual_plant.hpp"
#include "../dcservo_board/dcservo_board_config.h"

namespace {

constexpr std::uint32_t kClockHz = 16'000'000;
constexpr avr_cycle_count_t kPlantCycles = 160;  // 10 µs
constexpr double kPlantStepS = double(kPlantCycles) / kClockHz;
constexpr avr_cycle_count_t kCyclesPerByte = 176;  // simavr's UART: 11 bits per byte (it counts a parity bit), 1 Mbaud
constexpr avr_cycle_count_t kSettleCycles = 6400;  // 0.4 ms: the sketch parses the line, the PWM takes OCR1A at TOP

/// An Uno/Nano pin number as (port letter, bit).
struct Pin {
  char port;
  int bit;
};
constexpr Pin uno_pin(int n) { return n < 8 ? Pin{'D', n} : n < 14 ? Pin{'B', n - 8} : Pin{'C', n - 14}; }
constexpr std::uint16_t port_register(char port) { return port == 'B' ? 0x25 : port == 'C' ? 0x28 : 0x2B; }
constexpr std::uint16_t kTCCR1A = 0x80, kOCR1AL = 0x88;

double ms(avr_cycle_count_t cycles) { return double(cycles) * 1e3 / kClockHz; }

/// Refuses a scenario that is not this board: its [driver] not the board's bridge (header
/// comment), or its encoder's counts per output turn not the sketch's DCSERVO_COUNTS_PER_REV
/// (the pins follow the scenario's encoder, the board counts against its own constant).
void check_board_matches(const dcservo::io::Scenario& sc) {
  if (sc.counts_per_output_rev() != DCSERVO_COUNTS_PER_REV)
    throw std::runtime_error("the scenario's encoder gives " + std::to_string(sc.counts_per_output_rev()) +
                             " counts per output turn, this board counts " + std::to_string(DCSERVO_COUNTS_PER_REV) +
                             " (DCSERVO_COUNTS_PER_REV, dcservo_board_config.h)");
  if (!sc.has_driver) return;
  const double supply_v = DCSERVO_SUPPLY_MV * 1e-3;
  if (sc.driver.pwm_bits != 8 || std::abs(sc.driver.supply_voltage_v - supply_v) > 1e-9 * supply_v)
    throw std::runtime_error("the scenario's [driver] is not this board's bridge: it needs supply_voltage_v = " +
                             std::to_string(supply_v) + " and pwm_bits = 8 (dcservo_board_config.h), it has " +
                             std::to_string(sc.driver.supply_voltage_v) + " and " +
                             std::to_string(sc.driver.pwm_bits));
}

class Board {
 public:
  Board(const std::string& elf, const dcservo::io::Scenario& sc) : plant_(sc, kPlantStepS, dcservo::rt::ServedDelay::board) {
    check_board_matches(sc);
    elf_firmware_t f{};
    if (elf_read_firmware(elf.c_str(), &f) != 0) throw std::runtime_error("cannot read " + elf);
    std::strcpy(f.mmcu, "atmega328p");
    f.frequency = kClockHz;
    avr_ = avr_make_mcu_by_name("atmega328p");
    if (!avr_) throw std::runtime_error("simavr has no atmega328p");
    avr_init(avr_);
    avr_load_firmware(avr_, &f);
    avr_->frequency = kClockHz;
    avr_->sleep = [](avr_t*, avr_cycle_count_t) {};  // simulated time only: never sleep on the wall clock
    std::uint32_t flags = 0;
    avr_ioctl(avr_, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
    flags &= ~std::uint32_t(AVR_UART_FLAG_STDIO);
    avr_ioctl(avr_, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
    uart_in_ = avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
    avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT), on_byte, this);
    pin_a_ = avr_io_getirq(avr_, AVR_IOCTL_IOPORT_GETIRQ('D'), 2);
    pin_b_ = avr_io_getirq(avr_, AVR_IOCTL_IOPORT_GETIRQ('D'), 3);
    plant_.start();
    set_pins();
    avr_cycle_timer_register(avr_, kPlantCycles, on_plant, this);
  }
  Board(const Board&) = delete;
  Board& operator=(const Board&) = delete;

  /// The voltage the bridge applies now [V].
  [[nodiscard]] double voltage_v() const {
    const std::uint8_t* d = avr_->data;
    const Pin in1 = uno_pin(DCSERVO_PIN_IN1), in2 = uno_pin(DCSERVO_PIN_IN2);
    const bool a = d[port_register(in1.port)] & (1u << in1.bit), b = d[port_register(in2.port)] & (1u << in2.bit);
    const int sign = (a && !b) ? 1 : (b && !a) ? -1 : 0;
    const int duty = (d[kTCCR1A] & 0x80) ? d[kOCR1AL] : 0;
    return sign * duty / 255.0 * (DCSERVO_SUPPLY_MV * 1e-3);
  }
  [[nodiscard]] avr_cycle_count_t cycle() const { return avr_->cycle; }
  /// Runs until `done()` or `cycles` more; false when the AVR stopped or crashed.
  template <typename Done>
  bool run(avr_cycle_count_t cycles, Done done) {
    const avr_cycle_count_t end = avr_->cycle + cycles;
    while (avr_->cycle < end && !done()) {
      const int state = avr_run(avr_);
      if (state == cpu_Done || state == cpu_Crashed) return false;
    }
    return true;
  }
  bool run(avr_cycle_count_t cycles) {
    return run(cycles, [] { return false; });
  }
  /// The host's bytes into the UART (simavr paces them at the baud rate); in
  /// chunks of 32 so its 64-byte input FIFO never overflows.
  void inject(const std::string& line) {
    for (std::size_t at = 0; at < line.size(); at += 32) {
      if (at > 0) run(32 * kCyclesPerByte);
      for (std::size_t n = at; n < std::min(line.size(), at + 32); ++n) avr_raise_irq(uart_in_, std::uint8_t(line[n]));
    }
  }
  /// Runs until the board's next complete line (not a '#' line when skip_comments), at most `cycles`.
  std::optional<std::string> answer(avr_cycle_count_t cycles, bool skip_comments = true) {
    for (;;) {
      const std::size_t before = lines_.size();
      run(cycles, [&] { return lines_.size() > before; });
      if (lines_.size() == before) return std::nullopt;
      std::string l = lines_.back();
      if (skip_comments && !l.empty() && l[0] == '#') continue;
      return l;
    }
  }
  /// Host line injected, then the AVR runs until it has read it (+50 µs).
  void send_quiet(const std::string& line) {
    inject(line);
    run(kCyclesPerByte * (line.size() + 2) + kSettleCycles);
  }

  std::vector<std::string> lines_;      // every board line
  avr_cycle_count_t line_start_cycle_ = 0;  // when the current board line's first byte came out
  std::string partial_;
  void (*on_line)(void*, const std::string&) = nullptr;
  void* on_line_arg = nullptr;
  int out_fd = -1;                      // board bytes also go here (the pty), when ≥ 0

  dcservo::rt::VirtualPlant plant_;
  std::int64_t pins_ = 0;               // the count the pins show
  std::int64_t window_min_ = 0, window_max_ = 0;
  std::int64_t max_lag_counts_ = 0;
  double top_speed_rad_per_s_ = 0;
  std::uint64_t edges_ = 0;
  avr_cycle_count_t last_nonzero_cycle_ = 0;
  double watched_v_ = NAN;              // when finite: the bridge's voltage before a V, until it changes
  avr_cycle_count_t change_cycle_ = 0;  // the plant tick at which it changed (0: not yet)
  double hold_voltage_v_ = NAN;         // when finite, the plant sees this instead of the board (checks)

 private:
  static void on_byte(avr_irq_t*, std::uint32_t value, void* param) {
    auto* self = static_cast<Board*>(param);
    const char c = char(value);
    if (self->partial_.empty()) self->line_start_cycle_ = self->avr_->cycle;
    if (self->out_fd >= 0) {
      while (::write(self->out_fd, &c, 1) < 0 && errno == EAGAIN) ::usleep(100);
    }
    if (c == '\n') {
      if (!self->partial_.empty() && self->partial_.back() == '\r') self->partial_.pop_back();
      self->lines_.push_back(self->partial_);
      if (self->on_line) self->on_line(self->on_line_arg, self->partial_);
      self->partial_.clear();
    } else {
      self->partial_ += c;
    }
  }
  static avr_cycle_count_t on_plant(avr_t*, avr_cycle_count_t when, void* param) {
    auto* self = static_cast<Board*>(param);
    const double v = self->voltage_v();
    if (v != 0.0) self->last_nonzero_cycle_ = when;
    if (std::isfinite(self->watched_v_) && v != self->watched_v_) {
      self->change_cycle_ = when;
      self->watched_v_ = NAN;
    }
    self->plant_.step(std::isfinite(self->hold_voltage_v_) ? self->hold_voltage_v_ : v);
    self->top_speed_rad_per_s_ = std::max(self->top_speed_rad_per_s_, std::abs(self->plant_.state().velocity_rad_per_s));
    const std::int64_t target = self->plant_.true_counts();
    if (target != self->pins_) {
      self->pins_ += target > self->pins_ ? 1 : -1;
      ++self->edges_;
      self->window_min_ = std::min(self->window_min_, self->pins_);
      self->window_max_ = std::max(self->window_max_, self->pins_);
      self->set_pins();
    }
    self->max_lag_counts_ = std::max(self->max_lag_counts_, std::abs(target - self->pins_));
    return when + kPlantCycles;
  }
  void set_pins() {
    static constexpr int kA[4] = {0, 1, 1, 0}, kB[4] = {0, 0, 1, 1};  // states 0, 1, 3, 2 of the sketch
    const int phase = int(((pins_ % 4) + 4) % 4);
    // The encoder drives the pins: simavr's ioport then does not apply the sketch's pull-ups over them.
    avr_ioport_external_t drive{};
    drive.name = 'D';
    drive.mask = (1u << 2) | (1u << 3);
    drive.value = (unsigned(kA[phase]) << 2) | (unsigned(kB[phase]) << 3);
    avr_ioctl(avr_, AVR_IOCTL_IOPORT_SET_EXTERNAL('D'), &drive);
    avr_raise_irq(pin_a_, std::uint32_t(kA[phase]));
    avr_raise_irq(pin_b_, std::uint32_t(kB[phase]));
  }

  avr_t* avr_ = nullptr;
  avr_irq_t* uart_in_ = nullptr;
  avr_irq_t* pin_a_ = nullptr;
  avr_irq_t* pin_b_ = nullptr;
};

// --- serve: lockstep against `dcservo rt --lockstep` over a pty ---------------

struct Serve {
  Board& board;
  avr_cycle_count_t ts_cycles;
  int master = -1;
  std::string buffer;
  bool seen_host = false;
  std::uint64_t samples = 0, encoder_mismatches = 0, sample_lines = 0;
  avr_cycle_count_t last_boundary = 0, last_command_cycle = 0, answer_max_cycles = 0;
  long long last_command_mv = 0;  // the voltage of the last V (0 V commanded leaves the watchdog unobservable)
  bool window_open = false;
  // The command delay: from the last byte of a sample's S (the board latches its counts) to the
  // bridge's new voltage, in the samples whose V changed the voltage (docs/model.md §4, delay_s).
  avr_cycle_count_t latch_cycle = 0;
  double delay_sum_ms = 0, delay_min_ms = INFINITY, delay_max_ms = 0;
  std::uint64_t delay_samples = 0;

  void take_delay() {
    if (board.change_cycle_ > latch_cycle && latch_cycle > 0) {
      const double d = double(board.change_cycle_ - latch_cycle) / kClockHz * 1e3;
      delay_sum_ms += d;
      delay_min_ms = std::min(delay_min_ms, d);
      delay_max_ms = std::max(delay_max_ms, d);
      ++delay_samples;
    }
    board.change_cycle_ = 0;
    board.watched_v_ = NAN;
  }

  /// The host's next line; nullopt when the host has closed (or never came within 60 s).
  std::optional<std::string> host_line() {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    for (;;) {
      if (const auto nl = buffer.find('\n'); nl != std::string::npos) {
        std::string l = buffer.substr(0, nl + 1);
        buffer.erase(0, nl + 1);
        return l;
      }
      pollfd p{master, POLLIN, 0};
      const int r = ::poll(&p, 1, 100);
      if (r > 0 && (p.revents & POLLIN)) {
        char chunk[256];
        const ssize_t n = ::read(master, chunk, sizeof chunk);
        if (n > 0) {
          buffer.append(chunk, std::size_t(n));
          seen_host = true;
          continue;
        }
      }
      if (r > 0 && (p.revents & (POLLHUP | POLLERR)) && seen_host) return std::nullopt;
      if (r > 0 && (p.revents & POLLHUP)) ::usleep(20000);  // no slave open yet
      if (std::chrono::steady_clock::now() > give_up) return std::nullopt;
    }
  }
  static void on_line(void* arg, const std::string& l) {
    auto* self = static_cast<Serve*>(arg);
    if (l.size() < 2 || l[0] != 'E' || !self->window_open) return;
    char session[32];
    unsigned long seq = 0;
    long long counts = 0;
    if (std::sscanf(l.c_str(), "E %31s %lu %lld", session, &seq, &counts) != 3) return;
    ++self->samples;
    if (counts < self->board.window_min_ || counts > self->board.window_max_) ++self->encoder_mismatches;
    self->window_open = false;
  }
};

int serve(const std::string& scenario_path, const std::string& elf, const std::string& link,
          const std::string& summary_path) {
  const dcservo::io::Scenario sc = dcservo::io::load_scenario_file(scenario_path);
  Board board(elf, sc);
  const auto ts_cycles = avr_cycle_count_t(std::llround(sc.sample_time_s * kClockHz));
  Serve s{board, ts_cycles};
  s.master = posix_openpt(O_RDWR | O_NOCTTY);
  if (s.master < 0 || grantpt(s.master) != 0 || unlockpt(s.master) != 0) throw std::runtime_error("no pty");
  const std::string slave = ptsname(s.master);
  {
    const int fd = ::open(slave.c_str(), O_RDWR | O_NOCTTY);
    termios t{};
    tcgetattr(fd, &t);
    cfmakeraw(&t);
    tcsetattr(fd, TCSANOW, &t);
    ::close(fd);
  }
  ::unlink(link.c_str());
  if (::symlink(slave.c_str(), link.c_str()) != 0) throw std::runtime_error("cannot link " + link);
  board.out_fd = s.master;
  board.on_line = Serve::on_line;
  board.on_line_arg = &s;
  board.run(10 * kClockHz / 1000);  // boot: 10 ms
  std::cout << "avr-harness: " << slave << " (" << link << "), " << sc.name << ", Ts " << sc.sample_time_s * 1e3
            << " ms, lockstep" << std::endl;
  const auto wall0 = std::chrono::steady_clock::now();
  while (const auto line = s.host_line()) {
    const char type = (*line)[0];
    if (type == 'S') {
      s.take_delay();
      avr_cycle_count_t boundary = (board.cycle() + ts_cycles - 1) / ts_cycles * ts_cycles;
      if (boundary <= s.last_boundary) boundary = s.last_boundary + ts_cycles;
      board.run(boundary - board.cycle());
      s.last_boundary = boundary;
      board.window_min_ = board.window_max_ = board.pins_;
      s.window_open = true;
      ++s.sample_lines;
      const avr_cycle_count_t sent = board.cycle();
      s.latch_cycle = sent + line->size() * kCyclesPerByte;
      board.inject(*line);
      if (board.answer(3 * ts_cycles)) s.answer_max_cycles = std::max(s.answer_max_cycles, board.cycle() - sent);
    } else if (type == 'H') {
      board.inject(*line);
      (void)board.answer(3 * ts_cycles);
    } else {
      if (type == 'V') {
        if (s.last_command_cycle == 0)
          std::cout << "avr-harness: first voltage command at " << double(board.cycle()) / kClockHz << " s" << std::endl;
        s.last_command_cycle = board.cycle() + line->size() * kCyclesPerByte;  // its last byte received
        char session[32];
        unsigned long seq = 0;
        if (std::sscanf(line->c_str(), "V %31s %lu %lld", session, &seq, &s.last_command_mv) != 3) s.last_command_mv = 0;
        board.watched_v_ = board.voltage_v();
        board.change_cycle_ = 0;
      }
      board.send_quiet(*line);
    }
    // Never wait for the host in the middle of a board line: finish it first (at most 3 Ts).
    if (!board.partial_.empty()) board.run(3 * ts_cycles, [&] { return board.partial_.empty(); });
  }
  // The host is gone: 100 ms more, then when did the bridge go to 0 V?
  s.take_delay();
  board.out_fd = -1;
  const avr_cycle_count_t closed = board.cycle();
  board.run(100 * kClockHz / 1000);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const bool zero_at_end = board.voltage_v() == 0.0;
  const double zero_after_ms =
      board.last_nonzero_cycle_ > s.last_command_cycle ? ms(board.last_nonzero_cycle_ - s.last_command_cycle) : 0.0;
  nlohmann::json j = {{"scenario", sc.name},
                      {"samples", s.samples},
                      {"sample_lines", s.sample_lines},
                      {"encoder_mismatches", s.encoder_mismatches},
                      {"encoder_edges", board.edges_},
                      {"encoder_max_lag_counts", board.max_lag_counts_},
                      {"top_speed_rad_per_s", board.top_speed_rad_per_s_},
                      {"answer_max_ms", ms(s.answer_max_cycles)},
                      {"host_closed_at_s", double(closed) / kClockHz},
                      {"zero_volt_at_end", zero_at_end},
                      {"zero_volt_after_last_command_ms", zero_after_ms},
                      {"last_command_mv", s.last_command_mv},
                      {"command_delay_mean_ms", s.delay_samples ? s.delay_sum_ms / double(s.delay_samples) : 0.0},
                      {"command_delay_min_ms", s.delay_samples ? s.delay_min_ms : 0.0},
                      {"command_delay_max_ms", s.delay_max_ms},
                      {"command_delay_samples", s.delay_samples},
                      {"scenario_delay_ms", sc.driver.delay_s * 1e3},
                      {"simulated_s", double(board.cycle()) / kClockHz},
                      {"wall_s", wall_s}};
  std::cout << "avr-harness: " << j.dump() << std::endl;
  if (!summary_path.empty()) std::ofstream(summary_path) << j.dump(2) << "\n";
  ::unlink(link.c_str());
  return 0;
}

// --- check: the harness as the host ---------------------------------------------

int failures = 0, passes = 0;
void check(bool ok, const std::string& what) {
  std::cout << (ok ? "  ok   " : "  FAIL ") << what << std::endl;
  ++(ok ? passes : failures);
}

int check_protocol(const std::string& elf, const std::string& scenario_path) {
  const dcservo::io::Scenario sc = dcservo::io::load_scenario_file(scenario_path);
  Board b(elf, sc);
  const avr_cycle_count_t ms1 = kClockHz / 1000;
  b.run(10 * ms1);
  const std::string sa = "0123456789abcdef", sb = "fedcba9876543210";
  const std::string ts_text = std::to_string(DCSERVO_SAMPLE_TIME_US);
  const std::string own = " " + ts_text + " " + std::to_string(DCSERVO_COUNTS_PER_REV) + " " + std::to_string(DCSERVO_VOLTAGE_LIMIT_MV);
  const double lsb_v = DCSERVO_SUPPLY_MV * 1e-3 / 255.0;
  auto ask = [&](const std::string& line) {
    b.inject(line);
    return b.answer(2 * ms1);
  };

  auto r = ask("H 1 " + sa + " " + ts_text + "\n");
  check(r && *r == "H 2 " + sa + own, "wrong version: the board answers with its own H line (" + r.value_or("none") + ")");
  check(!ask("S " + sa + " 1\n"), "wrong version: no session bound (S unanswered)");
  r = ask("H 2 " + sa + " " + std::to_string(2 * DCSERVO_SAMPLE_TIME_US) + "\n");
  check(r && *r == "H 2 " + sa + own, "wrong sample time: the board answers with its own Ts (" + r.value_or("none") + ")");
  check(!ask("S " + sa + " 1\n"), "wrong sample time: no session bound");
  std::string answered;
  for (const std::string& g : std::vector<std::string>{"hello\n", "S\n", "\r\n", "X 1 2 3\n", "E 0123456789abcdef 1 2 3 0\n", "H 2 0123 1000\n",
                              "V 0123456789abcdef 1 x\n", std::string(120, 'S') + "\n"})
    if (const auto a = ask(g)) answered += "[" + g.substr(0, 20) + " → " + *a + "]";
  check(answered.empty(), "garbage lines (unknown, short, long, malformed) get no answer" + answered);
  r = ask("H 2 " + sa + " " + ts_text + "\r\n");
  check(r && *r == "H 2 " + sa + own, "hello binds the session (CRLF accepted): " + r.value_or("none"));
  r = ask("H 2 " + sa + " " + ts_text + "\n");
  check(r && *r == "H 2 " + sa + own, "a repeated hello of the bound session is answered again");
  const avr_cycle_count_t asked = b.cycle();
  r = ask("S " + sa + " 7\n");
  if (r)
    std::cout << "    the E line (" << r->size() + 1 << " bytes) began " << ms(b.line_start_cycle_ - asked) * 1e3
              << " us and ended " << ms(b.cycle() - asked) * 1e3 << " us after the S line was injected" << std::endl;
  long long counts = -1, time_us = 0;
  unsigned faults = 99;
  char sess[32] = "";
  unsigned long seq = 0;
  const bool parsed = r && std::sscanf(r->c_str(), "E %31s %lu %lld %lld %u", sess, &seq, &counts, &time_us, &faults) == 5;
  check(parsed && sa == sess && seq == 7 && counts == 0 && faults == 0, "S → E with session, seq, counts, time, faults: " + r.value_or("none"));
  check(!ask("S " + sb + " 8\n"), "a line of another session is ignored");
  b.inject("H 2 " + sb + " " + ts_text + "\n");
  r = b.answer(2 * ms1, false);
  check(r && r->rfind("H ", 0) != 0, "a hello with another session is refused while the bound one is active (" + r.value_or("none") + ")");

  b.hold_voltage_v_ = 0.0;  // the plant stays at rest while the bridge output is checked
  b.send_quiet("V " + sa + " 1 3000\n");
  check(std::abs(b.voltage_v() - 3.0) <= lsb_v / 2 + 1e-9, "V 3000 mV → " + std::to_string(b.voltage_v()) + " V");
  b.send_quiet("V " + sa + " 2 -2500\n");
  check(std::abs(b.voltage_v() + 2.5) <= lsb_v / 2 + 1e-9, "V -2500 mV → " + std::to_string(b.voltage_v()) + " V");
  b.send_quiet("V " + sb + " 3 4000\n");
  check(std::abs(b.voltage_v() + 2.5) <= lsb_v / 2 + 1e-9, "V of another session ignored");
  b.send_quiet("V " + sa + " 3 99000\n");
  check(std::abs(b.voltage_v() - DCSERVO_VOLTAGE_LIMIT_MV * 1e-3) <= lsb_v / 2 + 1e-9, "V beyond the limit is clamped");
  // Watchdog: 50 ms after the last V.
  const std::string last_line = "V " + sa + " 4 2000\n";
  const avr_cycle_count_t last_v = b.cycle() + last_line.size() * kCyclesPerByte;  // its last byte received
  b.send_quiet(last_line);
  b.run(60 * ms1, [&] { return b.voltage_v() == 0.0; });
  const double fired_ms = ms(b.cycle() - last_v);
  check(b.voltage_v() == 0.0 && fired_ms >= 50.0 && fired_ms <= 51.5,
        "watchdog: 0 V " + std::to_string(fired_ms) +
            " ms (simulated) after the last V's last byte (50 ms + ≤ 1.024 ms tick + parsing)");
  r = ask("S " + sa + " 9\n");
  check(r && std::sscanf(r->c_str(), "E %31s %lu %lld %lld %u", sess, &seq, &counts, &time_us, &faults) == 5 && (faults & 8u),
        "watchdog: fault bit 8 in E (" + r.value_or("none") + ")");
  b.send_quiet("V " + sa + " 10 1000\n");
  r = ask("S " + sa + " 11\n");
  check(r && std::sscanf(r->c_str(), "E %31s %lu %lld %lld %u", sess, &seq, &counts, &time_us, &faults) == 5 && faults == 0,
        "a new V clears the watchdog fault");
  b.send_quiet("B " + sa + "\n");
  check(b.voltage_v() == 0.0, "B → 0 V at once");
  check(!ask("S " + sa + " 12\n"), "after B the session is over (S unanswered)");
  r = ask("H 2 " + sb + " " + ts_text + "\n");
  check(r && *r == "H 2 " + sb + own, "after B another session binds at once");
  b.run(60 * ms1);
  r = ask("H 2 " + sa + " " + ts_text + "\n");
  check(r && *r == "H 2 " + sa + own, "after 60 ms idle (> max(50 ms, 25 Ts)) another session binds");

  // Encoder at the motor's top speed: full voltage for 400 ms, every E against the true angle.
  b.hold_voltage_v_ = NAN;
  const long top_mv = std::min(DCSERVO_VOLTAGE_LIMIT_MV, long(sc.motor.voltage_limit_v * 1000));
  b.send_quiet("V " + sa + " 1 " + std::to_string(top_mv) + "\n");
  int mismatches = 0, samples = 0;
  for (int k = 0; k < 400; ++k) {
    b.run(ms1 - (b.cycle() % ms1));
    b.window_min_ = b.window_max_ = b.pins_;
    r = ask("S " + sa + " " + std::to_string(100 + k) + "\n");
    if (!r || std::sscanf(r->c_str(), "E %31s %lu %lld", sess, &seq, &counts) != 3) { ++mismatches; continue; }
    ++samples;
    if (counts < b.window_min_ || counts > b.window_max_) {
      if (mismatches == 0)
        std::cout << "    first mismatch at sample " << k << ": " << counts << " not in [" << b.window_min_ << ", "
                  << b.window_max_ << "]: " << *r << std::endl;
      ++mismatches;
    }
    if (k % 40 == 0) b.send_quiet("V " + sa + " " + std::to_string(2 + k) + " " + std::to_string(top_mv) + "\n");
  }
  check(mismatches == 0 && b.max_lag_counts_ <= 1,
        "no lost count at " + std::to_string(b.top_speed_rad_per_s_) + " rad/s (" + std::to_string(b.edges_) + " edges, " +
            std::to_string(samples) + " samples, lag ≤ " + std::to_string(b.max_lag_counts_) + " count)");
  b.send_quiet("B " + sa + "\n");
  std::cout << "avr-harness check: " << passes << " passed, " << failures << " failed" << std::endl;
  return failures == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::vector<std::string> a(argv + 1, argv + argc);
    if (a.size() >= 3 && a[0] == "check") return check_protocol(a[2], a[1]);
    if (a.size() >= 5 && a[0] == "serve" && a[3] == "--link")
      return serve(a[1], a[2], a[4], a.size() >= 7 && a[5] == "--summary" ? a[6] : "");
    std::cerr << "usage: avr_board_harness serve SCENARIO ELF --link PATH [--summary FILE]\n"
                 "       avr_board_harness check SCENARIO ELF\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "avr-harness: " << e.what() << std::endl;
    return 2;
  }
}
