// dcservo_board.ino — the board side of dcservo's serial protocol, version 2
// (docs/hardware.md "Serial protocol"), for an ATmega328P (Arduino Uno/Nano)
// with a quadrature encoder and an H-bridge (L298N or TB6612). Pins, PWM
// frequency, counts/rev and limits: dcservo_board_config.h.
//
// Lines end in '\n' (a trailing '\r' is accepted); <session> is 16 lowercase hex digits:
//   host  H 2 <session> <Ts_us>        board  H 2 <session> <Ts_us> <counts_per_rev> <limit_mV>
//   host  S <session> <seq>            board  E <session> <seq> <counts> <time_us> <faults>
//   host  V <session> <seq> <mV>       (nothing; the voltage is held until the next V)
//   host  B <session>                  (nothing; 0 V, end of session)
// - The first valid hello binds its session; lines of another session are
//   ignored (counted). A repeated hello of the bound session is answered
//   again; a hello with another session is refused (a '#' line, no binding)
//   until the bound session has been idle max(50 ms, 25·Ts).
// - A hello with another version or sample time gets this board's own
//   H line (its version and Ts) and does not bind.
// - S latches the counts and the time (micros()) when its '\n' is read.
// - V: |mV| clamped to the limit; duty = |mV|/supply on OC1A, sign on IN1/IN2.
// - Watchdog: DCSERVO_WATCHDOG_MS without a V of the bound session → 0 V and
//   fault bit 8 (kHardwareFaultCommand) until the next V.
// Encoder: both channels on external interrupts (any change), decoded ×4 by a
// transition table; an impossible transition (both channels changed, an edge
// was missed) sets fault bit 4 (kHardwareFaultEncoder) for the session.
// No dynamic memory, no printf; C++11 (avr-gcc 5.4).
#include <Arduino.h>
#include <avr/interrupt.h>
#include <avr/sleep.h>
#include <stdlib.h>
#include <string.h>

#include "dcservo_board_config.h"

namespace {

const uint8_t kVersion = 2;
const uint8_t kFaultEncoder = 4;
const uint8_t kFaultCommand = 8;
const unsigned long kRebindIdleUs =
    (25UL * DCSERVO_SAMPLE_TIME_US > 50000UL) ? 25UL * DCSERVO_SAMPLE_TIME_US : 50000UL;

// --- encoder -----------------------------------------------------------------
volatile long g_counts = 0;
volatile uint8_t g_encoder_faults = 0;
volatile uint8_t g_encoder_state = 0;  // bit 0: A (PD2), bit 1: B (PD3)
// Index (previous << 2) | current, forward order 0 → 1 → 3 → 2 → 0; 2: impossible.
const int8_t kStep[16] = {0, 1, -1, 2, -1, 0, 2, 1, 1, 2, 0, -1, 2, -1, 1, 0};

inline void encoder_edge() {
  const uint8_t now = (PIND >> 2) & 3u;
  const int8_t step = kStep[(g_encoder_state << 2) | now];
  g_encoder_state = now;
  if (step == 2) {
    g_encoder_faults = kFaultEncoder;
    return;
  }
  g_counts += DCSERVO_ENCODER_REVERSE ? -step : step;
}

}  // namespace

ISR(INT0_vect) { encoder_edge(); }
ISR(INT1_vect) { encoder_edge(); }

namespace {

// --- H-bridge ------------------------------------------------------------------
void set_millivolts(long mv) {
  if (mv > DCSERVO_VOLTAGE_LIMIT_MV) mv = DCSERVO_VOLTAGE_LIMIT_MV;
  if (mv < -DCSERVO_VOLTAGE_LIMIT_MV) mv = -DCSERVO_VOLTAGE_LIMIT_MV;
  const long magnitude = mv < 0 ? -mv : mv;
  long duty = (magnitude * 255L + DCSERVO_SUPPLY_MV / 2) / DCSERVO_SUPPLY_MV;
  if (duty > 255) duty = 255;
  OCR1A = uint8_t(duty);
  digitalWrite(DCSERVO_PIN_IN1, (duty > 0 && mv > 0) ? HIGH : LOW);
  digitalWrite(DCSERVO_PIN_IN2, (duty > 0 && mv < 0) ? HIGH : LOW);
}

void setup_bridge() {
  pinMode(DCSERVO_PIN_IN1, OUTPUT);
  pinMode(DCSERVO_PIN_IN2, OUTPUT);
  pinMode(9, OUTPUT);  // OC1A
  if (DCSERVO_PIN_STBY >= 0) {
    pinMode(DCSERVO_PIN_STBY, OUTPUT);
    digitalWrite(DCSERVO_PIN_STBY, HIGH);
  }
  // Timer1: 8-bit phase-correct PWM (WGM10), non-inverting on OC1A.
  TCCR1A = _BV(COM1A1) | _BV(WGM10);
  TCCR1B = DCSERVO_PWM_PRESCALER == 8 ? _BV(CS11) : _BV(CS10);
  set_millivolts(0);
}

// --- session -------------------------------------------------------------------
char g_session[17] = "";       // bound session ("" when none)
unsigned long g_last_line_us = 0;   // last valid line of the bound session
unsigned long g_last_volt_us = 0;   // last V of the bound session
bool g_watchdog_armed = false;  // a V came since the hello
bool g_watchdog_fired = false;
unsigned long g_ignored = 0;

char g_line[64];
uint8_t g_length = 0;
bool g_overflow = false;
long g_latched_counts = 0;
unsigned long g_latched_us = 0;

char g_out[72];
uint8_t g_out_length = 0;
void out(const char* s) {
  while (*s && g_out_length < sizeof g_out - 1) g_out[g_out_length++] = *s++;
}
void out_long(long v) {
  char digits[12];
  ltoa(v, digits, 10);
  out(digits);
}
void out_ulong(unsigned long v) {
  char digits[12];
  ultoa(v, digits, 10);
  out(digits);
}
void send() {
  g_out[g_out_length++] = '\n';
  Serial.write(reinterpret_cast<const uint8_t*>(g_out), g_out_length);
  g_out_length = 0;
}

/// Splits g_line at spaces into at most 6 fields; returns their number.
uint8_t split(char* fields[6]) {
  uint8_t n = 0;
  char* p = g_line;
  while (*p && n < 6) {
    while (*p == ' ') *p++ = '\0';
    if (!*p) break;
    fields[n++] = p;
    while (*p && *p != ' ') ++p;
  }
  return *p ? 7 : n;  // 7: more fields than any line has
}
bool is_session(const char* s) {
  uint8_t n = 0;
  for (; s[n]; ++n)
    if (!((s[n] >= '0' && s[n] <= '9') || (s[n] >= 'a' && s[n] <= 'f'))) return false;
  return n == 16;
}
bool parse_long(const char* s, long* v) {
  char* end = nullptr;
  *v = strtol(s, &end, 10);
  return end != s && *end == '\0';
}
bool is_digits(const char* s) {
  if (!*s) return false;
  for (; *s; ++s)
    if (*s < '0' || *s > '9') return false;
  return true;
}
bool bound_to(const char* s) { return g_session[0] && strcmp(s, g_session) == 0; }

void reply_hello(const char* session) {
  out("H ");
  out_ulong(kVersion);
  out(" ");
  out(session);
  out(" ");
  out_ulong(DCSERVO_SAMPLE_TIME_US);
  out(" ");
  out_long(DCSERVO_COUNTS_PER_REV);
  out(" ");
  out_long(DCSERVO_VOLTAGE_LIMIT_MV);
  send();
}

void end_session() {
  set_millivolts(0);
  g_session[0] = '\0';
  g_watchdog_armed = false;
  g_watchdog_fired = false;
}

void handle_line(unsigned long now_us) {
  char* f[6];
  const uint8_t n = split(f);
  if (n == 0 || f[0][1] != '\0') {
    ++g_ignored;
    return;
  }
  switch (f[0][0]) {
    case 'H': {
      long version = 0, ts_us = 0;
      if (n != 4 || !parse_long(f[1], &version) || !parse_long(f[3], &ts_us) || !is_session(f[2])) break;
      if (version != kVersion || ts_us != DCSERVO_SAMPLE_TIME_US) {
        reply_hello(f[2]);  // our own version and Ts; not bound
        return;
      }
      if (bound_to(f[2])) {  // the same session again: answer again
        g_last_line_us = now_us;
        reply_hello(f[2]);
        return;
      }
      if (g_session[0] && now_us - g_last_line_us < kRebindIdleUs) {
        out("# busy ");
        out(g_session);
        send();
        ++g_ignored;
        return;
      }
      end_session();
      strcpy(g_session, f[2]);
      g_encoder_faults = 0;
      g_last_line_us = now_us;
      reply_hello(f[2]);
      return;
    }
    case 'S':
      if (n != 3 || !bound_to(f[1]) || !is_digits(f[2])) break;
      g_last_line_us = now_us;
      out("E ");
      out(g_session);
      out(" ");
      out(f[2]);
      out(" ");
      out_long(g_latched_counts);
      out(" ");
      out_ulong(g_latched_us);
      out(" ");
      out_ulong((g_watchdog_fired ? kFaultCommand : 0) | g_encoder_faults);
      send();
      return;
    case 'V': {
      long mv = 0;
      if (n != 4 || !bound_to(f[1]) || !is_digits(f[2]) || !parse_long(f[3], &mv)) break;
      g_last_line_us = g_last_volt_us = now_us;
      g_watchdog_armed = true;
      g_watchdog_fired = false;
      set_millivolts(mv);
      return;
    }
    case 'B':
      if (n != 2 || !bound_to(f[1])) break;
      end_session();
      return;
    default: break;
  }
  ++g_ignored;
}

void read_serial() {
  while (Serial.available() > 0) {
    const char c = char(Serial.read());
    if (c == '\n') {
      uint8_t oldSREG = SREG;
      cli();
      g_latched_counts = g_counts;
      SREG = oldSREG;
      g_latched_us = micros();
      if (g_length > 0 && g_line[g_length - 1] == '\r') --g_length;
      g_line[g_length] = '\0';
      if (g_overflow) ++g_ignored;
      else handle_line(g_latched_us);
      g_length = 0;
      g_overflow = false;
    } else if (g_length < sizeof g_line - 1) {
      g_line[g_length++] = c;
    } else {
      g_overflow = true;  // a line longer than any of the protocol's: dropped whole
    }
  }
}

}  // namespace

void setup() {
  setup_bridge();
  pinMode(2, INPUT_PULLUP);
  pinMode(3, INPUT_PULLUP);
  g_encoder_state = (PIND >> 2) & 3u;
  EICRA = _BV(ISC00) | _BV(ISC10);  // INT0 and INT1 on any logical change
  EIFR = _BV(INTF0) | _BV(INTF1);
  EIMSK = _BV(INT0) | _BV(INT1);
  Serial.begin(DCSERVO_BAUD);  // U2X, UBRR = 1 at 16 MHz: exactly 1 Mbaud
  set_sleep_mode(SLEEP_MODE_IDLE);
}

void loop() {
  read_serial();
  if (g_watchdog_armed && !g_watchdog_fired && micros() - g_last_volt_us >= DCSERVO_WATCHDOG_MS * 1000UL) {
    set_millivolts(0);
    g_watchdog_fired = true;
  }
  // Sleep until the next interrupt (a byte, an encoder edge, the millisecond tick).
  cli();
  if (Serial.available() == 0) {
    sleep_enable();
    sei();
    sleep_cpu();
    sleep_disable();
  }
  sei();
}
