// `dcservo rt SCENARIO --hardware udp://HOST:PORT --out D`: one of the scenario's
// controllers (--controller NAME, default the first) against hardware in real time (docs/model.md §14,
// docs/hardware.md); writes D/log.csv, D/summary.json, D/fig_jitter.png.
#include <memory>

#include "command.hpp"
#include "rt/runner.hpp"

namespace dcservo::cli {

Command add_rt_command(CLI::App& app) {
  auto o = std::make_shared<rt::RtOptions>();
  auto* cmd = app.add_subcommand("rt", "Run one of the scenario's controllers (default the first) against hardware in real time");
  cmd->add_option("SCENARIO", o->scenario_path, "Scenario TOML file")->required();
  cmd->add_option("--hardware", o->hardware, "udp://HOST:PORT or serial://DEVICE[?baud=N] (docs/hardware.md)")
      ->required();
  cmd->add_option("--controller", o->controller, "Name of the scenario's controller to run (default: the first)");
  cmd->add_option("--key", o->key_file, "Key file (dcservo keygen): authenticate every UDP datagram; required off loopback");
  cmd->add_option("--out", o->out_dir, "Output folder: log.csv, summary.json, fig_jitter.png")->capture_default_str();
  cmd->add_option("--silent-periods", o->silent_periods, "Watchdog: periods without an answer before 0 V and stop")
      ->capture_default_str();
  cmd->add_option("--fault-periods", o->fault_periods, "Watchdog: periods in a row with a fault before 0 V and stop")
      ->capture_default_str();
  cmd->add_option("--lag-periods", o->lag_periods_max, "Stop when the loop falls this many periods behind")
      ->capture_default_str();
  cmd->add_option("--answer-timeout", o->answer_timeout_periods, "Wait for the encoder at most this share of Ts")
      ->capture_default_str();
  cmd->add_option("--hello-timeout", o->hello_timeout_s, "Seconds to wait for the board's hello")->capture_default_str();
  cmd->add_flag("--lockstep", o->lockstep,
                "Period k starts once voltage k-1 is written, not at t0 + k*Ts (a simulated board; docs/hardware.md)");
  cmd->add_option("--priority", o->priority, "SCHED_FIFO priority when permitted")->capture_default_str();
  cmd->add_flag("!--no-realtime", o->realtime, "Do not ask for SCHED_FIFO and mlockall");
  cmd->add_flag("!--no-plots", o->plots, "Do not draw fig_jitter.png");
  cmd->add_option("--python", o->python, "Python interpreter with matplotlib")->capture_default_str();
  cmd->add_flag("--quiet", o->quiet, "Print only errors and notices");
  return {cmd, [o] { return rt::run_rt(*o); }};
}

}  // namespace dcservo::cli
