// `dcservo virtual-motor SCENARIO --listen udp://127.0.0.1:PORT`: the
// scenario's plant and encoder in real time behind the UDP protocol
// (docs/hardware.md), with fault injection for tests.
#include <memory>

#include "command.hpp"
#include "options.hpp"
#include "options/rt_option_fields.hpp"
#include "rt/virtual_motor.hpp"
#include "rt/virtual_motor_stream.hpp"

namespace dcservo::cli {

Command add_virtual_motor_command(CLI::App& app) {
  struct Options {
    rt::VirtualMotorOptions motor;
    FieldOptions<rt::VirtualMotorOptions> fields;
  };
  auto holder = std::make_shared<Options>();
  rt::VirtualMotorOptions* o = &holder->motor;
  auto* cmd = app.add_subcommand("virtual-motor", "Serve a scenario's plant and encoder in real time over UDP");
  cmd->add_option("SCENARIO", o->scenario_path, "Scenario TOML file")->required();
  cmd->add_option("--listen", o->listen,
                  "udp://HOST:PORT to listen on; with --lockstep also serial://PATH (a pty linked at PATH) or "
                  "tcp://HOST:PORT (the serial protocol over TCP)")
      ->required();
  cmd->add_option("--key", o->key_file, "Key file (dcservo keygen): authenticate every datagram; required off loopback");
  holder->fields.bind(cmd, holder->motor, "virtual-motor");
  cmd->add_option("--protocol-version", o->protocol_version, "Answer the hello with this version (tests)")
      ->group("");
  cmd->add_flag("--lockstep", o->lockstep, "Advance one period per sample request instead of per Ts of the clock");
  cmd->add_flag("!--no-realtime", o->realtime, "Do not ask for SCHED_FIFO");
  cmd->add_flag("--quiet", o->quiet, "Print nothing");
  return {cmd, [holder] {
            holder->fields.finish();
            const rt::VirtualMotorOptions& m = holder->motor;
            return rt::is_stream_listen(m.listen) ? rt::run_virtual_motor_stream(m) : rt::run_virtual_motor(m);
          }};
}

}  // namespace dcservo::cli
