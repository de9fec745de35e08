// dcservo._dcservo sweep functions (docs/model.md §13): the same C++ as
// `dcservo sweep`, from the sweep and base scenario texts, so a worker on
// another host needs no files. Used by python/dcservo/sweep.py.
#include <sstream>
#include <string>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bind.hpp"
#include "bind_interrupt.hpp"
#include "dcservo/os/input_file.hpp"
#include "dcservo/sweep/sweep.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace dcservo::python {

namespace {

io::Sweep load(const std::string& sweep_text, const std::string& sweep_source, const std::string& scenario_text,
               const std::string& scenario_source) {
  return io::load_sweep_string(sweep_text, sweep_source, scenario_text, scenario_source);
}

}  // namespace

void bind_sweep(py::module_& m) {
  m.def(
      "_read_input",
      [](const py::bytes& path) {
        const std::string p = path;
        return py::bytes(io::read_input_file(p, io::kSweepInput));
      },
      "path"_a, "A sweep file or base scenario through the bounded, regular-file reader (input_file.hpp).");
  m.def(
      "_sweep_info",
      [](const std::string& st, const std::string& ss, const std::string& ct, const std::string& cs) {
        const io::Sweep sw = load(st, ss, ct, cs);
        py::list vary;
        for (const auto& k : sw.vary) vary.append(k.key);
        return py::dict("runs"_a = sw.runs, "hash"_a = sw.hash, "header"_a = io::sweep_csv_header(sw),
                        "controllers"_a = sw.base.controllers.size(), "vary"_a = vary,
                        "metadata"_a = io::sweep_metadata(sw, {}).dump());
      },
      "sweep_text"_a, "sweep_source"_a, "scenario_text"_a, "scenario_source"_a);
  m.def(
      "_sweep_shard_rows",
      [](const std::string& st, const std::string& ss, const std::string& ct, const std::string& cs,
         std::uint64_t index, std::uint64_t count, unsigned jobs) {
        const io::Sweep sw = load(st, ss, ct, cs);
        if (count == 0 || index >= count) throw py::value_error("shard index must be less than the shard count");
        std::ostringstream out;
        interruptible([&] { io::run_sweep(sw, {index, count}, jobs, out); });  // Ctrl-C: KeyboardInterrupt
        return py::bytes(out.str());
      },
      "sweep_text"_a, "sweep_source"_a, "scenario_text"_a, "scenario_source"_a, "index"_a, "count"_a, "jobs"_a = 1,
      "The runs.csv rows (no header) of shard index/count, in run order.");
  m.def(
      "_sweep_run_rows",
      [](const std::string& st, const std::string& ss, const std::string& ct, const std::string& cs, std::uint64_t run) {
        const io::Sweep sw = load(st, ss, ct, cs);
        if (run >= sw.runs) throw py::value_error("run out of range");
        return interruptible([&] { return io::sweep_run_rows(sw, run); });
      },
      "sweep_text"_a, "sweep_source"_a, "scenario_text"_a, "scenario_source"_a, "run"_a);
  m.def(
      "_sweep_summary",
      [](const std::string& metadata, const std::string& runs_csv_path) {
        return io::sweep_summary(nlohmann::json::parse(metadata), runs_csv_path).dump(2) + "\n";
      },
      "metadata"_a, "runs_csv_path"_a);
}

}  // namespace dcservo::python
