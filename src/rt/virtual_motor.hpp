// src/rt/virtual_motor.hpp — `dcservo virtual-motor`: a scenario's plant and
// encoder in real time, answering the UDP protocol (docs/hardware.md).
//
// Every Ts (clock_nanosleep, absolute deadlines) the plant advances one
// period with the voltage last received (the scenario's integrator: exact
// ZOH when the plant is linear, docs/model.md §1; plant changes at their
// at_s from the hello), then the encoder latches θ_q = Δ·floor((θ + n)/Δ)
// (docs/model.md §2, the scenario's counts_per_rev and noise; an `ideal`
// scenario is read through the default encoder). A sample request is
// answered with the latest latched counts and their time. Only the session's
// datagrams are obeyed (board_session.hpp: bound to the first valid hello's
// id and sender; everything else is ignored and counted as rejected, and so
// is a datagram with a wrong tag when a key is given). Without a voltage
// command for 50 ms the motor holds 0 V (a board's safe state when the host
// is gone). Fault injection:
// drop a fraction of incoming datagrams, delay answers, stop answering or
// die (SIGKILL) after N requests, report a driver fault after N requests.
//
// With `lockstep` the plant does not follow the clock: request n of the
// session (sequence numbers counted from the first request) is answered with
// the latch of period n, the plant advanced period by period with the voltage
// held at each. A run then matches the simulation of the scenario whatever
// the two processes' timing, which is what a test of the loop's arithmetic,
// or a log for identification on a loaded machine, needs.
#pragma once

#include <cstdint>
#include <string>

namespace dcservo::rt {

struct VirtualMotorOptions {
  std::string scenario_path;
  std::string listen;
  std::string key_file;        // --key: authenticate every datagram (required off loopback)
  double drop = 0.0;           // --drop: fraction of incoming datagrams dropped
  double delay = 0.0;          // --delay [s] before each answer
  long long stop_after = -1;   // requests answered before going silent (−1: never)
  long long die_after = -1;    // requests answered before SIGKILL (−1: never)
  long long fault_after = -1;  // requests answered before reporting kHardwareFaultDriver
  double idle_timeout = 5.0;   // --idle-timeout [s]
  std::uint64_t seed = 1;
  int protocol_version = 0;    // 0: this build's version (tests set another)
  bool realtime = true;
  bool lockstep = false;       // advance one period per sample request, not per Ts of the clock
  bool quiet = false;
};

/// Runs until a bye or idle_timeout [s] without an admitted datagram. Returns
/// the exit status. Refuses (ConfigError) an idle timeout outside (0, 1 day],
/// a key file that is not one (auth_key.hpp), a non-loopback address without a key.
int run_virtual_motor(const VirtualMotorOptions& options);

}  // namespace dcservo::rt
