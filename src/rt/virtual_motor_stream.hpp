// src/rt/virtual_motor_stream.hpp — `dcservo virtual-motor --lockstep
// --listen serial://PATH | tcp://HOST:PORT`: the scenario's plant (the
// virtual motor's, src/rt/virtual_plant.hpp) as the board side of the serial
// line protocol, version 2 (docs/hardware.md "Serial protocol"), over a byte
// stream: a pseudo-terminal whose slave PATH links to (serial://), or one
// TCP connection accepted on HOST:PORT (tcp://, HOST a loopback address).
// The processor-in-the-loop firmware (examples/embedded, QEMU's UART) is
// its usual client.
//
// Lockstep only: sample line n of the session (sequence numbers counted from
// the first) is answered with the encoder latch of period n, the plant
// advanced period by period (exact ZOH, schedule from the hello) with the
// voltage held; time_us = n·Ts. Session rules as the board's: the first
// valid hello binds its id, lines of another id are ignored, a repeated
// hello is answered again, another version or sample time gets this side's
// own H line and does not bind. B (or the peer closing, or idle_timeout [s]
// without a byte) ends the run.
#pragma once

#include "rt/virtual_motor.hpp"

namespace dcservo::rt {

/// True when `listen` names a stream endpoint (serial:// or tcp://).
[[nodiscard]] bool is_stream_listen(const std::string& listen) noexcept;

/// Serves one session; returns the exit status. Throws ConfigError on a bad endpoint or without lockstep.
int run_virtual_motor_stream(const VirtualMotorOptions& options);

}  // namespace dcservo::rt
