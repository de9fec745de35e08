// dcservo/hardware_interface.hpp — all a loop sees of a motor board: an
// encoder reading (counts and the time they were taken) and a voltage
// command, with faults reported as values (docs/model.md §14; the link
// protocols are in docs/hardware.md).
//
//   read_encoder(deadline_ns) → EncoderReading: counts [integer], time_ns
//     [ns, the hardware's clock] at which the counts were latched, the
//     board's fault bits, and a status: ok, no_answer (nothing valid came
//     by deadline_ns, CLOCK_MONOTONIC of the caller), or disconnected.
//   write_voltage(v) → status: the board applies v [V] from now until the
//     next write (zero-order hold, docs/model.md §4 step 5).
// Implementations: src/rt/udp_hardware.hpp (UDP link), src/rt/serial_hardware.hpp
// (serial line), or a board's own registers on a microcontroller. Every
// member is noexcept and allocation-free; time is passed in, never read
// from a clock inside the loop logic.
#pragma once

#include <cstdint>

namespace dcservo {

enum class HardwareStatus : std::uint8_t { ok, no_answer, disconnected };

/// Fault bits a board reports with a reading (any nonzero value is a fault).
enum HardwareFault : std::uint32_t {
  kHardwareFaultNone = 0,
  kHardwareFaultOvercurrent = 1u << 0,
  kHardwareFaultDriver = 1u << 1,    // H-bridge disabled or undervoltage
  kHardwareFaultEncoder = 1u << 2,   // encoder signal lost
  kHardwareFaultCommand = 1u << 3,   // the board saw no valid voltage command for too long
};

struct EncoderReading {
  std::int64_t counts = 0;
  std::int64_t time_ns = 0;
  std::uint32_t faults = kHardwareFaultNone;
  HardwareStatus status = HardwareStatus::no_answer;
};

template <typename Scalar>
class HardwareInterface {
 public:
  /// The latest encoder reading, waiting at most until deadline_ns.
  virtual EncoderReading read_encoder(std::int64_t deadline_ns) noexcept = 0;
  /// Commands voltage_v [V] until the next write.
  virtual HardwareStatus write_voltage(Scalar voltage_v) noexcept = 0;

 protected:
  HardwareInterface() = default;
  HardwareInterface(const HardwareInterface&) = default;
  HardwareInterface& operator=(const HardwareInterface&) = default;
  ~HardwareInterface() = default;
};

}  // namespace dcservo
