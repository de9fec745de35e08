// `dcservo excite SCENARIO --out D`: an open-loop PRBS or multisine excitation
// of the scenario's plant and sensor (docs/model.md §11), written as
// D/log.csv (the log format `dcservo identify` reads) and D/truth.json (the
// first-order model the plant implies: A, B, C, d).
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "options.hpp"
#include "dcservo/lab/excitation.hpp"
#include "dcservo/lab/identification.hpp"
#include "dcservo/os/interrupt.hpp"
#include "dcservo/run/results_writer.hpp"

namespace dcservo::cli {
namespace {

using namespace dcservo::io;

struct ExciteCliOptions {
  std::string scenario_path;
  std::filesystem::path out_dir = "results/excite";
  ExcitationOptions excitation;
  FieldOptions<ExcitationOptions> fields;
  bool quiet = false;
  bool force = false;
};

}  // namespace

Command add_excite_command(CLI::App& app) {
  auto o = std::make_shared<ExciteCliOptions>();
  auto* cmd = app.add_subcommand("excite", "Simulate an open-loop excitation on a scenario's plant; write a log for identify");
  cmd->add_option("SCENARIO", o->scenario_path, "Scenario TOML file (its plant and sensor; controllers are ignored)")->required();
  cmd->add_option("--out", o->out_dir, "Output folder: log.csv, log.json (the motor's constants), truth.json")->capture_default_str();
  o->fields.bind(cmd, o->excitation, "excite");
  cmd->add_flag("--quiet", o->quiet, "Print nothing on success");
  add_force_flag(cmd, o->force);
  return {cmd, [o] {
           return run_interruptible([&] {
            o->fields.finish();
            const Scenario sc = load_scenario_file(o->scenario_path);
            check_excitation(sc, o->excitation);  // the sample bound, before the work
            OutputDirectory out(o->out_dir, {false, o->force});  // refuses before the work
            const MotorLog log = excite(sc, o->excitation);
            const FirstOrderTruth truth = first_order_truth(sc.motor);
            std::ostringstream csv;
            write_motor_log(csv, log);
            out.write_text("log.csv", csv.str());
            out.write_text("log.json", log_constants_json(sc).dump(2) + "\n");
            const nlohmann::json j = {{"a_per_s", truth.a_per_s},
                                      {"b_rad_per_s2_per_v", truth.b_rad_per_s2_per_v},
                                      {"coulomb_rad_per_s2", truth.coulomb_rad_per_s2},
                                      {"load_rad_per_s2", truth.load_rad_per_s2},
                                      {"scenario", sc.name},
                                      {"signal", std::string(enum_text(o->excitation.signal))},
                                      {"seed", o->excitation.seed},
                                      {"samples", log.size()}};
            out.write_text("truth.json", j.dump(2) + "\n");
            out.commit();
            if (!o->quiet)
              std::cout << "wrote " << (o->out_dir / "log.csv").string() << " (" << log.size() << " samples, "
                        << enum_text(o->excitation.signal) << ") and truth.json: A = " << truth.a_per_s << " 1/s, B = "
                        << truth.b_rad_per_s2_per_v << " rad/s²/V, C = " << truth.coulomb_rad_per_s2
                        << " rad/s², d = " << truth.load_rad_per_s2 << " rad/s²\n";
            return 0;
           });
          }};
}

}  // namespace dcservo::cli
