// `dcservo virtual-motor SCENARIO --listen udp://127.0.0.1:PORT`: the
// scenario's plant and encoder in real time behind the UDP protocol
// (docs/hardware.md), with fault injection for tests.
#include <memory>

#include "command.hpp"
#include "rt/virtual_motor.hpp"
#include "rt/virtual_motor_stream.hpp"

namespace dcservo::cli {

Command add_virtual_motor_command(CLI::App& app) {
  auto o = std::make_shared<rt::VirtualMotorOptions>();
  auto* cmd = app.add_subcommand("virtual-motor", "Serve a scenario's plant and encoder in real time over UDP");
  cmd->add_option("SCENARIO", o->scenario_path, "Scenario TOML file")->required();
  cmd->add_option("--listen", o->listen,
                  "udp://HOST:PORT to listen on; with --lockstep also serial://PATH (a pty linked at PATH) or "
                  "tcp://HOST:PORT (the serial protocol over TCP)")
      ->required();
  cmd->add_option("--key", o->key_file, "Key file (dcservo keygen): authenticate every datagram; required off loopback");
  cmd->add_option("--drop", o->drop_fraction, "Drop this fraction of incoming datagrams (seeded)")->capture_default_str();
  cmd->add_option("--delay", o->delay_s, "Delay every answer by this many seconds")->capture_default_str();
  cmd->add_option("--stop-after", o->stop_after, "Stop answering after N sample requests (-1: never)")
      ->capture_default_str();
  cmd->add_option("--die-after", o->die_after, "Kill this process (SIGKILL) at sample request N+1 (-1: never)")
      ->capture_default_str();
  cmd->add_option("--fault-after", o->fault_after, "Report a driver fault after N sample requests (-1: never)")
      ->capture_default_str();
  cmd->add_option("--idle-timeout", o->idle_timeout_s, "Exit after this many seconds without a datagram")
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of the packet dropper")->capture_default_str();
  cmd->add_option("--protocol-version", o->protocol_version, "Answer the hello with this version (tests)")
      ->group("");
  cmd->add_flag("--lockstep", o->lockstep, "Advance one period per sample request instead of per Ts of the clock");
  cmd->add_flag("!--no-realtime", o->realtime, "Do not ask for SCHED_FIFO");
  cmd->add_flag("--quiet", o->quiet, "Print nothing");
  return {cmd, [o] { return rt::is_stream_listen(o->listen) ? rt::run_virtual_motor_stream(*o) : rt::run_virtual_motor(*o); }};
}

}  // namespace dcservo::cli
