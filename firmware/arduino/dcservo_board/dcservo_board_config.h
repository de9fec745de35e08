// dcservo_board_config.h — the one place for this board's pins, PWM
// frequency, encoder and protocol settings (firmware/arduino/dcservo_board).
// Change these for your wiring; the sketch reads nothing else.
#pragma once

// --- encoder (quadrature, decoded ×4 in the INT0/INT1 interrupts) ---------
// Channel A on INT0 (Uno/Nano D2 = PD2), channel B on INT1 (D3 = PD3): fixed,
// the only two external-interrupt pins of the ATmega328P.
// Counts per revolution after ×4 decoding (a 512-line encoder gives 2048),
// reported to the host in the hello reply; it must equal the motor's.
#define DCSERVO_COUNTS_PER_REV 2048L
// 1 swaps the counting direction (instead of swapping the A and B wires).
#define DCSERVO_ENCODER_REVERSE 0

// --- H-bridge (L298N: ENA, IN1, IN2; TB6612: PWMA, AIN1, AIN2, STBY) -------
// PWM on OC1A (Uno/Nano D9), Timer1 in 8-bit phase-correct mode.
#define DCSERVO_PIN_IN1 7   // high (IN2 low): positive voltage
#define DCSERVO_PIN_IN2 8   // high (IN1 low): negative voltage
#define DCSERVO_PIN_STBY -1 // TB6612 STBY (driven high), -1: not wired (L298N)
// Timer1 prescaler: 1 → 16 MHz / 510 = 31.37 kHz (above hearing; TB6612, and
// the L298N with some switching loss), 8 → 3.92 kHz (the L298N's comfort zone).
#define DCSERVO_PWM_PRESCALER 1
// Bridge supply [mV]: 100 % duty is this voltage.
#define DCSERVO_SUPPLY_MV 12000L
// Largest |voltage| the board applies [mV], sent in the hello reply (the host
// uses the lower of this and the scenario's voltage_limit_v).
#define DCSERVO_VOLTAGE_LIMIT_MV 12000L

// --- serial protocol (docs/hardware.md "Serial protocol", version 2) -------
// 1 000 000 baud is exact at 16 MHz with U2X (UBRR = 1).
#define DCSERVO_BAUD 1000000L
// The only sample time this board accepts [µs]; a hello with another is refused.
// One period of protocol 2 is S (25 bytes), E (about 42) and V (about 30):
// 0.97 ms of line time at 1 Mbaud plus the board's parsing (about 0.2 ms), so
// 1 ms does not fit; 2 ms does (docs/hardware.md "Your board").
#define DCSERVO_SAMPLE_TIME_US 2000L
// No voltage command for this long [ms] → 0 V and fault bit 8 (kHardwareFaultCommand).
#define DCSERVO_WATCHDOG_MS 50L
