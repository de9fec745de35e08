#include "dcservo/lab/tuning.hpp"

#include <algorithm>
#include <charconv>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>

#include <nlopt.hpp>
#include <toml++/toml.h>

#include "dcservo/options/command_options.hpp"
#include "dcservo/os/config_error.hpp"
#include "dcservo/os/interrupt.hpp"
#include "dcservo/os/parallel_for.hpp"
#include "dcservo/os/safe_text.hpp"
#include "dcservo/run/simulation.hpp"
#include "dcservo/run/text_table.hpp"

namespace dcservo::io {

namespace {
using ControllerType::pid, ControllerType::lqr, ControllerType::smc_fixed, ControllerType::smc_adaptive;
// The tunable gains of every controller type, once: name in reports, TOML key
// (and element of an array key), search bounds, and the member it sets.
// gain_bounds, get_gains, set_gains and tuned.toml all read this list.
constexpr TunableGain kTunableGains[] = {
    {pid, "kp", "kp", -1, 0.1, 100.0, [](ControllerSpec& s) -> double& { return s.pid()->kp; }},
    {pid, "ki", "ki", -1, 0.01, 1000.0, [](ControllerSpec& s) -> double& { return s.pid()->ki; }},
    {pid, "kd", "kd", -1, 0.001, 10.0, [](ControllerSpec& s) -> double& { return s.pid()->kd; }},
    {lqr, "q[0]", "q", 0, 1.0, 1e7, [](ControllerSpec& s) -> double& { return s.lqr()->weights.q[0]; }},
    {lqr, "q[1]", "q", 1, 1e-3, 1e4, [](ControllerSpec& s) -> double& { return s.lqr()->weights.q[1]; }},
    {smc_fixed, "c", "c", -1, 1.0, 300.0, [](ControllerSpec& s) -> double& { return s.smc()->c; }},
    {smc_fixed, "rho", "rho", -1, 1.0, 5000.0, [](ControllerSpec& s) -> double& { return s.smc()->rho; }},
    {smc_adaptive, "c", "c", -1, 1.0, 300.0, [](ControllerSpec& s) -> double& { return s.smc()->c; }},
    {smc_adaptive, "r", "r", -1, 0.01, 10.0,
     [](ControllerSpec& s) -> double& { return s.smc()->self_tuning.r; }},
    {smc_adaptive, "alpha", "alpha", -1, 0.01, 1000.0,
     [](ControllerSpec& s) -> double& { return s.smc()->self_tuning.alpha; }},
    {smc_adaptive, "rho_min", "rho_min", -1, 0.01, 1000.0,
     [](ControllerSpec& s) -> double& { return s.smc()->self_tuning.rho_min; }},
};
}  // namespace

std::span<const TunableGain> tunable_gains(ControllerType type) noexcept {
  const TunableGain* first = std::begin(kTunableGains);
  while (first != std::end(kTunableGains) && first->type != type) ++first;
  const TunableGain* last = first;
  while (last != std::end(kTunableGains) && last->type == type) ++last;
  return {first, last};
}

std::vector<GainBound> gain_bounds(ControllerType type) {
  std::vector<GainBound> out;
  for (const auto& g : tunable_gains(type)) out.push_back({std::string(g.name), g.lower, g.upper});
  return out;
}

std::vector<double> get_gains(const ControllerSpec& s) {
  std::vector<double> out;
  // The accessors only read here; one accessor per gain serves reading and writing.
  for (const auto& g : tunable_gains(s.type())) out.push_back(g.member(const_cast<ControllerSpec&>(s)));
  return out;
}

void set_gains(ControllerSpec& s, const std::vector<double>& g, const Scenario& design) {
  const auto gains = tunable_gains(s.type());
  assert(g.size() == gains.size());
  for (std::size_t i = 0; i < gains.size(); ++i) gains[i].member(s) = g[i];
  // K follows Q (resolved, not tuned), on the scenario's own nominal plant (docs/model.md §8).
  if (auto* l = s.lqr()) l->gains = nominal_lqr(l->weights, design.nominal, design.source);
}

bool TuningResult::any_infeasible() const {
  return std::any_of(controllers.begin(), controllers.end(), [](const ControllerTuning& c) { return !c.tuned.feasible; });
}

Evaluation evaluate(const ControllerSpec& spec, const std::vector<Scenario>& set, const TuningOptions& o,
                    std::span<const std::vector<ReferenceSample<double>>> tables) {
  assert(tables.empty() || tables.size() == set.size());
  Evaluation e;
  e.gains = get_gains(spec);
  e.feasible = true;
  double excess = 0.0;
  for (std::size_t n = 0; n < set.size(); ++n) {
    Scenario s = set[n];
    s.controllers = {spec};
    const ControllerResult run = run_controller<double>(s, 0, false, [] { throw_if_interrupted(); },
                                                        tables.empty() ? ReferenceTable<double>{} : tables[n]);
    const Figures& f = run.figures;
    double settling = 0.0;
    int moving = 0;
    for (const MoveFigures& m : run.moves) {
      if (m.timing.target_rad == m.timing.from_rad) continue;
      settling += std::isfinite(m.settling_time_s) ? m.settling_time_s : m.timing.end_s - m.timing.start_s;
      ++moving;
    }
    e.settling_time_s += (moving > 0 ? settling / moving : 0.0) / double(set.size());
    // A diverged run (stopped by the rule of divergence.hpp) has finite figures over its samples: still infeasible.
    const bool finite = std::isfinite(f.rms_error_deg) && std::isfinite(f.energy_paper_j) && !run.diverged_at_s;
    if (!finite || f.saturation_fraction > o.max_saturation) e.feasible = false;
    excess += finite ? std::max(0.0, f.saturation_fraction - o.max_saturation) : 1.0;
    e.rms_error_deg += f.rms_error_deg / double(set.size());
    e.energy_paper_j += f.energy_paper_j / double(set.size());
    e.saturation_fraction = std::max(e.saturation_fraction, f.saturation_fraction);
  }
  const double error_term = o.objective == TuningObjective::settling ? e.settling_time_s : e.rms_error_deg;
  e.objective = e.feasible ? error_term + o.energy_weight * e.energy_paper_j : kInfeasible * (1.0 + excess);
  return e;
}

namespace {

struct Search {
  const std::vector<Scenario>* set;
  std::span<const std::vector<ReferenceSample<double>>> tables;  // tabulated_reference of each scenario of *set
  const TuningOptions* options;
  ControllerSpec spec;
  ControllerTuning* out;
  std::function<void()> tick;
  Evaluation best;

  std::vector<double> held;         // the input gains; those not in `free` stay at their value (0)
  std::vector<std::size_t> free;    // the gains searched: x[n] = log(gain free[n])

  double operator()(const std::vector<double>& x) {
    throw_if_interrupted();  // NLopt turns the exception into a forced stop; tune() rethrows it after optimize
    std::vector<double> g = held;
    for (std::size_t n = 0; n < x.size(); ++n) g[free[n]] = std::exp(x[n]);
    Evaluation e;
    try {
      ControllerSpec s = spec;
      set_gains(s, g, set->front());
      e = evaluate(s, *set, *options, tables);
    } catch (const ConfigError&) {
      e.gains = g;
      e.objective = 2.0 * kInfeasible;  // e.g. weights the Riccati solver refuses
    }
    out->tried.push_back(e);
    ++out->evaluations;
    if (e.objective < best.objective) best = e;
    if (tick) tick();
    return e.objective;
  }
};

double trampoline(const std::vector<double>& x, std::vector<double>& /*grad*/, void* data) {
  return (*static_cast<Search*>(data))(x);
}

}  // namespace

TuningResult tune(const std::vector<Scenario>& set, const TuningOptions& options) {
  require_options(options, "tune", Spelling::python);  // the edges check first, in their own spelling
  const auto start = std::chrono::steady_clock::now();
  TuningResult result;
  result.options = options;
  for (const auto& s : set) result.scenarios.push_back(s.source);
  check_jobs(options.jobs, "--jobs");
  const Scenario& main = set.front();
  if (options.objective == TuningObjective::settling)
    for (const Scenario& s : set)
      if (s.move_segments().empty())
        throw ConfigError(s.source, 0, 0, "reference.type",
                          "the settling-time objective needs moves (allowed: type = \"move\" or \"step\")");
  // The search runs in log(gain): a gain written as 0 is held there (a PD stays a PD), a negative one is refused.
  for (const ControllerSpec& c : main.controllers) {
    const auto gains = tunable_gains(c.type());
    const std::vector<double> g = get_gains(c);
    for (std::size_t i = 0; i < g.size(); ++i)
      if (!(g[i] >= 0.0))
        throw ConfigError(main.source, 0, 0, "controller." + c.name + "." + std::string(gains[i].name),
                          "tune searches log(gain): " + std::string(gains[i].name) + " = " + significant(g[i], 6) +
                              " cannot be tuned (allowed: a gain > 0, or 0 to hold it at 0)");
  }
  result.controllers.resize(main.controllers.size());
  int planned = 0;
  for (const auto& c : main.controllers) {
    const std::vector<double> g = get_gains(c);
    const int dim = int(std::count_if(g.begin(), g.end(), [](double x) { return x > 0.0; }));
    planned += 1 + dim * (options.global_evaluations_per_gain + options.local_evaluations_per_gain);
  }
  std::mutex progress_mutex;
  int done = 0;
  auto tick = [&] {
    if (!options.progress) return;
    const std::lock_guard<std::mutex> lock(progress_mutex);
    options.progress(++done, planned);
  };
  nlopt::srand(options.seed);
  // Every evaluation runs the same scenarios: their references are tabulated
  // once for all evaluations (the values each run would compute).
  std::vector<std::vector<ReferenceSample<double>>> tables;
  for (const Scenario& s : set) tables.push_back(tabulated_reference<double>(s));
  result.threads = std::min<unsigned>(resolve_jobs(options.jobs), unsigned(main.controllers.size()));
  parallel_for(main.controllers.size(), options.jobs, [&](std::size_t index) {
    const ControllerSpec& spec = main.controllers[index];
    ControllerTuning& ct = result.controllers[index];
    ct.name = spec.name;
    ct.type = spec.type();
    ct.bounds = gain_bounds(ct.type);
    const std::vector<double> g0 = get_gains(spec);
    Search search{&set, tables, &options, spec, &ct, tick, {}, g0, {}};
    std::vector<double> lo, hi, x0;
    for (std::size_t i = 0; i < g0.size(); ++i) {
      if (g0[i] == 0.0) {  // held at 0 (checked above: no gain is negative)
        ct.bounds[i].lower = ct.bounds[i].upper = 0.0;
        continue;
      }
      ct.bounds[i].lower = std::min(ct.bounds[i].lower, g0[i]);
      ct.bounds[i].upper = std::max(ct.bounds[i].upper, g0[i]);
      search.free.push_back(i);
      lo.push_back(std::log(ct.bounds[i].lower));
      hi.push_back(std::log(ct.bounds[i].upper));
      x0.push_back(std::log(g0[i]));
    }
    const std::size_t dim = search.free.size();
    search.best.objective = std::numeric_limits<double>::infinity();
    search(x0);
    ct.initial = search.best;
    if (dim > 0) {  // (none free: every gain is held at 0, nothing to search)
      nlopt::opt global(nlopt::GN_DIRECT_L, unsigned(dim));
      global.set_lower_bounds(lo);
      global.set_upper_bounds(hi);
      global.set_min_objective(trampoline, &search);
      global.set_maxeval(options.global_evaluations_per_gain * int(dim));
      std::vector<double> x = x0;
      double fx = 0.0;
      const int before_global = ct.evaluations;
      try {
        global.optimize(x, fx);
      } catch (const std::exception&) {  // nlopt::roundoff_limited and the like: keep what was found
      }
      throw_if_interrupted();
      ct.global_evaluations = ct.evaluations - before_global;

      std::vector<double> xb(dim);
      for (std::size_t n = 0; n < dim; ++n) xb[n] = std::clamp(std::log(search.best.gains[search.free[n]]), lo[n], hi[n]);
      nlopt::opt local(nlopt::LN_BOBYQA, unsigned(dim));
      local.set_lower_bounds(lo);
      local.set_upper_bounds(hi);
      local.set_min_objective(trampoline, &search);
      local.set_maxeval(options.local_evaluations_per_gain * int(dim));
      local.set_xtol_rel(1e-4);
      std::vector<double> step(dim);
      for (std::size_t i = 0; i < dim; ++i) step[i] = 0.05 * (hi[i] - lo[i]);
      local.set_initial_step(step);
      const int before_local = ct.evaluations;
      if (search.best.feasible && options.local_evaluations_per_gain > 0) {  // NLopt reads maxeval 0 as "no limit"
        try {
          local.optimize(xb, fx);
        } catch (const std::exception&) {
        }
      }
      throw_if_interrupted();
      ct.local_evaluations = ct.evaluations - before_local;
    }

    ct.tuned = search.best;
    ct.kept_input = !(ct.tuned.objective < ct.initial.objective);
    if (ct.kept_input) ct.tuned = ct.initial;
    for (double w : options.pareto_weights) {
      const Evaluation* pick = nullptr;
      for (const auto& e : ct.tried)
        if (e.feasible && (!pick || e.rms_error_deg + w * e.energy_paper_j < pick->rms_error_deg + w * pick->energy_paper_j))
          pick = &e;
      if (pick) ct.pareto.push_back({w, pick->rms_error_deg, pick->energy_paper_j, pick->gains});
    }
  });
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

namespace {

/// The gains as the tunable_gains list names them in TOML (elements of one key form its array).
void write_gains(toml::table& t, ControllerType type, const std::vector<double>& g) {
  const auto gains = tunable_gains(type);
  for (std::size_t i = 0; i < gains.size(); ++i) {
    if (gains[i].element < 0) {
      t.insert_or_assign(gains[i].toml_key, g[i]);
      continue;
    }
    toml::array a;
    const std::string_view key = gains[i].toml_key;
    for (; i < gains.size() && gains[i].element >= 0 && gains[i].toml_key == key; ++i) a.push_back(g[i]);
    --i;
    t.insert_or_assign(gains[i].toml_key, std::move(a));
  }
}

}  // namespace

namespace {

/// The shortest text that reads back as exactly x (std::to_chars), a TOML float.
std::string toml_number(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  std::string s(buf, r.ptr);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

/// (key, TOML value text) of the gains, in the order write_gains sets them.
std::vector<std::pair<std::string, std::string>> gain_texts(ControllerType type, const std::vector<double>& g) {
  switch (type) {
    case ControllerType::pid: return {{"kp", toml_number(g[0])}, {"ki", toml_number(g[1])}, {"kd", toml_number(g[2])}};
    case ControllerType::lqr: return {{"q", "[" + toml_number(g[0]) + ", " + toml_number(g[1]) + "]"}};
    case ControllerType::smc_fixed: return {{"c", toml_number(g[0])}, {"rho", toml_number(g[1])}};
    case ControllerType::smc_adaptive:
      return {{"c", toml_number(g[0])}, {"r", toml_number(g[1])}, {"alpha", toml_number(g[2])},
              {"rho_min", toml_number(g[3])}};
  }
  return {};
}

/// Byte offset of a toml++ source position (1-based line, column in code points) in `text`.
std::optional<std::size_t> offset_of(const std::string& text, const toml::source_position& p) {
  std::size_t at = 0;
  for (toml::source_index line = 1; line < p.line; ++line) {
    at = text.find('\n', at);
    if (at == std::string::npos) return std::nullopt;
    ++at;
  }
  for (toml::source_index col = 1; col < p.column; ++col) {  // skip one UTF-8 code point
    if (at >= text.size() || text[at] == '\n') return std::nullopt;
    ++at;
    while (at < text.size() && (static_cast<unsigned char>(text[at]) & 0xC0) == 0x80) ++at;
  }
  return at;
}

/// The scenario text with the gains' values replaced in place (comments, order
/// and every other byte kept; a gain the table does not write goes on the line
/// after the table's last key), or nullopt when the text is laid out in a
/// way this edit does not handle (the caller then writes toml++'s form).
std::optional<std::string> edit_gains_in_place(const std::string& text, const TuningResult& result) {
  const toml::table doc = toml::parse(text);
  const toml::array* controllers = doc["controller"].as_array();
  if (!controllers || controllers->size() != result.controllers.size()) return std::nullopt;
  struct Edit {
    std::size_t begin, end;
    std::string text;
  };
  std::vector<Edit> edits;
  for (std::size_t i = 0; i < controllers->size(); ++i) {
    const toml::table* t = (*controllers)[i].as_table();
    if (!t || t->is_inline()) return std::nullopt;
    const auto header = offset_of(text, t->source().begin);
    if (!header || text.compare(*header, 2, "[[") != 0) return std::nullopt;
    // A gain the table does not write goes after its last key (before any sub-table).
    toml::source_position last = t->source().begin;
    for (auto&& [k, v] : *t)
      if (!v.is_table() && !v.is_array_of_tables() && v.source().end.line > last.line) last = v.source().end;
    const auto last_at = offset_of(text, {last.line, 1});
    if (!last_at) return std::nullopt;
    std::size_t after_last = text.find('\n', *last_at);
    if (after_last == std::string::npos) return std::nullopt;
    std::string inserted;
    for (const auto& [key, value] : gain_texts(result.controllers[i].type, result.controllers[i].tuned.gains)) {
      const toml::node* n = t->get(key);
      if (!n) {
        inserted += key + " = " + value + "\n";
        continue;
      }
      const auto begin = offset_of(text, n->source().begin);
      if (!begin) return std::nullopt;
      std::size_t end = *begin;
      if (n->is_array()) {
        end = text.find(']', *begin);  // an array of numbers: its first ']' closes it
        if (end == std::string::npos) return std::nullopt;
        ++end;
      } else if (n->is_number()) {
        while (end < text.size() && std::string_view(" \t#,\r\n]}").find(text[end]) == std::string_view::npos) ++end;
      } else {
        return std::nullopt;
      }
      edits.push_back({*begin, end, value});
    }
    if (!inserted.empty()) edits.push_back({after_last + 1, after_last + 1, inserted});
  }
  std::sort(edits.begin(), edits.end(), [](const Edit& a, const Edit& b) { return a.begin > b.begin; });
  std::string out = text;
  for (const auto& e : edits) out.replace(e.begin, e.end - e.begin, e.text);
  return out;
}

}  // namespace

std::string tuned_toml(const std::string& scenario_toml, const TuningResult& result) {
  toml::table doc = toml::parse(scenario_toml);
  toml::array* controllers = doc["controller"].as_array();
  if (!controllers || controllers->size() != result.controllers.size())
    throw std::runtime_error("the scenario's [[controller]] tables do not match the tuning result");
  for (std::size_t i = 0; i < controllers->size(); ++i) {
    toml::table* t = (*controllers)[i].as_table();
    if (!t) throw std::runtime_error("[[controller]] entry is not a table");
    write_gains(*t, result.controllers[i].type, result.controllers[i].tuned.gains);
  }
  std::ostringstream s;
  s << "# Tuned by dcservo tune (docs/identify-and-tune.md): J = "
    << (result.options.objective == TuningObjective::settling ? "settling_time_s" : "rms_error_deg") << " + "
    << result.options.energy_weight << "·energy_paper_j, mean over " << result.scenarios.size() << " scenario(s)\n";
  // The original text with the gains edited in place, when it reads back as the same document.
  std::optional<std::string> edited;
  try {
    edited = edit_gains_in_place(scenario_toml, result);
    if (edited && toml::parse(*edited) != doc) edited.reset();
  } catch (const toml::parse_error&) {
    edited.reset();
  }
  if (edited) {
    s << *edited;
    if (!edited->empty() && edited->back() != '\n') s << "\n";
  } else {
    s << doc << "\n";
  }
  return s.str();
}

namespace {
std::string result_objective_text(TuningObjective o) {
  return o == TuningObjective::settling
             ? "mean over scenarios of settling_time_s (mean over the moving segments) + energy_weight * energy_paper_j"
             : "mean over scenarios of rms_error_deg + energy_weight * energy_paper_j";
}
}  // namespace

nlohmann::json tuning_json(const TuningResult& r) {
  nlohmann::json j;
  j["scenarios"] = nlohmann::json::array();
  for (const auto& s : r.scenarios) j["scenarios"].push_back(utf8_text(s));  // paths that are not UTF-8: \xNN
  j["energy_weight"] = r.options.energy_weight;
  j["objective"] = result_objective_text(r.options.objective);
  j["max_saturation"] = r.options.max_saturation;
  j["seed"] = r.options.seed;
  j["wall_time_s"] = r.wall_time_s;
  j["threads"] = r.threads;
  auto gains = [](const std::vector<GainBound>& b, const std::vector<double>& g) {
    nlohmann::json o = nlohmann::json::object();
    for (std::size_t i = 0; i < b.size() && i < g.size(); ++i) o[b[i].name] = g[i];
    return o;
  };
  auto figures = [](const Evaluation& e) {
    return nlohmann::json{{"objective", e.objective},
                          {"rms_error_deg", e.rms_error_deg},
                          {"settling_time_s", e.settling_time_s},
                          {"energy_paper_j", e.energy_paper_j},
                          {"max_saturation_fraction", e.saturation_fraction},
                          {"feasible", e.feasible}};
  };
  for (const auto& c : r.controllers) {
    nlohmann::json o;
    o["name"] = c.name;
    o["type"] = std::string(to_string(c.type));
    o["initial_gains"] = gains(c.bounds, c.initial.gains);
    o["tuned_gains"] = gains(c.bounds, c.tuned.gains);
    o["objective_before"] = c.initial.objective;
    o["objective_after"] = c.tuned.objective;
    o["objective_reduction_pct"] = c.objective_reduction_pct();  // NaN is written as null
    o["before"] = figures(c.initial);
    o["after"] = figures(c.tuned);
    o["kept_input"] = c.kept_input;
    o["evaluations"] = c.evaluations;
    o["optimiser"] = {{"global", "NLopt GN_DIRECT_L in log(gain)"},
                      {"global_evaluations", c.global_evaluations},
                      {"local", "NLopt LN_BOBYQA in log(gain)"},
                      {"local_evaluations", c.local_evaluations}};
    nlohmann::json bounds = nlohmann::json::object();
    for (const auto& b : c.bounds) bounds[b.name] = {b.lower, b.upper};
    o["bounds"] = bounds;
    nlohmann::json pareto = nlohmann::json::array();
    for (const auto& p : c.pareto)
      pareto.push_back({{"energy_weight", p.energy_weight},
                        {"rms_error_deg", p.rms_error_deg},
                        {"energy_paper_j", p.energy_paper_j},
                        {"gains", gains(c.bounds, p.gains)}});
    o["pareto"] = pareto;
    j["controllers"].push_back(o);
  }
  if (auto w = gain_bound_warnings(r); !w.empty()) j["warnings"] = warnings_json(w);  // only when there are
  return j;
}

std::vector<RunWarning> gain_bound_warnings(const TuningResult& r) {
  std::vector<RunWarning> out;
  for (const auto& c : r.controllers) {
    if (c.kept_input || !c.tuned.feasible) continue;  // the input gains widened the bounds to themselves
    for (std::size_t i = 0; i < c.bounds.size() && i < c.tuned.gains.size(); ++i) {
      const double g = c.tuned.gains[i];
      const GainBound& b = c.bounds[i];
      if (b.upper == 0.0) continue;  // held at 0, not searched
      const bool low = std::fabs(std::log(g / b.lower)) <= kGainOnBoundLogTolerance;
      const bool high = std::fabs(std::log(g / b.upper)) <= kGainOnBoundLogTolerance;
      if (!low && !high) continue;
      out.push_back({"gain-on-bound", c.name,
                     "tuned " + b.name + " = " + significant(g, 4) + " sits on its " + (low ? "lower" : "upper") +
                         " search bound " + significant(low ? b.lower : b.upper, 4) + " [" + significant(b.lower, 4) +
                         ", " + significant(b.upper, 4) + "]: the optimum may lie beyond it"});
    }
  }
  return out;
}

std::string pareto_csv(const TuningResult& r) {
  std::ostringstream s;
  s.precision(10);
  s << "controller,type,energy_weight,rms_error_deg,energy_paper_j,gains\n";
  for (const auto& c : r.controllers)
    for (const auto& p : c.pareto) {
      s << c.name << ',' << to_string(c.type) << ',' << p.energy_weight << ',' << p.rms_error_deg << ','
        << p.energy_paper_j << ',';
      for (std::size_t i = 0; i < p.gains.size(); ++i) s << (i ? ";" : "") << c.bounds[i].name << '=' << p.gains[i];
      s << '\n';
    }
  return s.str();
}

}  // namespace dcservo::io
