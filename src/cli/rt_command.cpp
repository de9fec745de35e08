// `dcservo rt SCENARIO --hardware udp://HOST:PORT --out D`: one of the scenario's
// controllers (--controller NAME, default the first) against hardware in real time (docs/model.md §14,
// docs/hardware.md); writes D/log.csv, D/summary.json, D/fig_jitter.png.
#include <memory>

#include "command.hpp"
#include "options.hpp"
#include "options/rt_option_fields.hpp"
#include "rt/runner.hpp"

namespace dcservo::cli {

Command add_rt_command(CLI::App& app) {
  struct Options {
    rt::RtOptions rt;
    FieldOptions<rt::RtOptions> fields;
  };
  auto holder = std::make_shared<Options>();
  rt::RtOptions* o = &holder->rt;
  auto* cmd = app.add_subcommand("rt", "Run one of the scenario's controllers (default the first) against hardware in real time");
  cmd->add_option("SCENARIO", o->scenario_path, "Scenario TOML file")->required();
  cmd->add_option("--hardware", o->hardware, "udp://HOST:PORT or serial://DEVICE[?baud=N] (docs/hardware.md)")
      ->required();
  cmd->add_option("--controller", o->controller, "Name of the scenario's controller to run (default: the first)");
  cmd->add_option("--key", o->key_file, "Key file (dcservo keygen): authenticate every UDP datagram; required off loopback");
  cmd->add_option("--out", o->out_dir, "Output folder: log.csv, summary.json, fig_jitter.png")->capture_default_str();
  holder->fields.bind(cmd, holder->rt, "rt");
  cmd->add_flag("--lockstep", o->lockstep,
                "Period k starts once voltage k-1 is written, not at t0 + k*Ts (a simulated board; docs/hardware.md)");
  cmd->add_flag("!--no-realtime", o->realtime, "Do not ask for SCHED_FIFO and mlockall");
  cmd->add_flag("!--no-plots", o->plots, "Do not draw fig_jitter.png");
  cmd->add_option("--python", o->python, "Python interpreter with matplotlib")->capture_default_str();
  cmd->add_flag("--quiet", o->quiet, "Print only errors and notices");
  return {cmd, [holder] {
            holder->fields.finish();
            return rt::run_rt(holder->rt);
          }};
}

}  // namespace dcservo::cli
