#include "dcservo/io/tuning.hpp"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>

#include <nlopt.hpp>
#include <toml++/toml.h>

#include "dcservo/io/command_options.hpp"
#include "dcservo/io/config_error.hpp"
#include "dcservo/io/parallel_for.hpp"
#include "dcservo/io/simulation.hpp"

namespace dcservo::io {

std::vector<GainBound> gain_bounds(ControllerType type) {
  switch (type) {
    case ControllerType::pid: return {{"kp", 0.1, 100.0}, {"ki", 0.01, 1000.0}, {"kd", 0.001, 10.0}};
    case ControllerType::lqr: return {{"q[0]", 1.0, 1e7}, {"q[1]", 1e-3, 1e4}};
    case ControllerType::smc_fixed: return {{"c", 1.0, 300.0}, {"rho", 1.0, 5000.0}};
    case ControllerType::smc_adaptive:
      return {{"c", 1.0, 300.0}, {"r", 0.01, 10.0}, {"alpha", 0.01, 1000.0}, {"rho_min", 0.01, 1000.0}};
  }
  return {};
}

std::vector<double> get_gains(const ControllerSpec& s) {
  if (const auto* p = s.pid()) return {p->kp, p->ki, p->kd};
  if (const auto* p = s.lqr()) return {p->weights.q[0], p->weights.q[1]};
  const auto& p = *s.smc();
  if (p.mode == SwitchingGainMode::fixed) return {p.c, p.rho};
  return {p.c, p.self_tuning.increase_ratio, p.self_tuning.reduction, p.self_tuning.rho_min};
}

void set_gains(ControllerSpec& s, const std::vector<double>& g, const std::string& source) {
  assert(g.size() == gain_bounds(s.type()).size());
  if (auto* pid = s.pid()) {
    pid->kp = g[0];
    pid->ki = g[1];
    pid->kd = g[2];
  } else if (auto* lqr = s.lqr()) {
    lqr->weights.q = {g[0], g[1]};
    lqr->gains = nominal_lqr(lqr->weights, source);
  } else if (auto* smc = s.smc(); smc->mode == SwitchingGainMode::fixed) {
    smc->c = g[0];
    smc->rho = g[1];
  } else {
    smc->c = g[0];
    smc->self_tuning.increase_ratio = g[1];
    smc->self_tuning.reduction = g[2];
    smc->self_tuning.rho_min = g[3];
  }
}

bool TuningResult::any_infeasible() const {
  return std::any_of(controllers.begin(), controllers.end(), [](const ControllerTuning& c) { return !c.tuned.feasible; });
}

Evaluation evaluate(const ControllerSpec& spec, const std::vector<Scenario>& set, const TuningOptions& o) {
  Evaluation e;
  e.gains = get_gains(spec);
  e.feasible = true;
  double excess = 0.0;
  for (const Scenario& base : set) {
    Scenario s = base;
    s.controllers = {spec};
    const Figures f = run_controller<double>(s, 0, false).figures;
    const bool finite = std::isfinite(f.rms_error_deg) && std::isfinite(f.energy_paper_j);
    if (!finite || f.saturation_fraction > o.max_saturation) e.feasible = false;
    excess += finite ? std::max(0.0, f.saturation_fraction - o.max_saturation) : 1.0;
    e.rms_error_deg += f.rms_error_deg / double(set.size());
    e.energy_paper_j += f.energy_paper_j / double(set.size());
    e.saturation_fraction = std::max(e.saturation_fraction, f.saturation_fraction);
  }
  e.objective = e.feasible ? e.rms_error_deg + o.energy_weight * e.energy_paper_j : kInfeasible * (1.0 + excess);
  return e;
}

namespace {

struct Search {
  const std::vector<Scenario>* set;
  const TuningOptions* options;
  ControllerSpec spec;
  ControllerTuning* out;
  std::function<void()> tick;
  Evaluation best;

  double operator()(const std::vector<double>& x) {
    std::vector<double> g(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) g[i] = std::exp(x[i]);
    Evaluation e;
    try {
      ControllerSpec s = spec;
      set_gains(s, g, set->front().source);
      e = evaluate(s, *set, *options);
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
  const Scenario& main = set.front();
  result.controllers.resize(main.controllers.size());
  int planned = 0;
  for (const auto& c : main.controllers) {
    const int dim = int(gain_bounds(c.type()).size());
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
  result.threads = std::min<unsigned>(resolve_jobs(options.jobs), unsigned(main.controllers.size()));
  parallel_for(main.controllers.size(), options.jobs, [&](std::size_t index) {
    const ControllerSpec& spec = main.controllers[index];
    ControllerTuning& ct = result.controllers[index];
    ct.name = spec.name;
    ct.type = spec.type();
    ct.bounds = gain_bounds(ct.type);
    const std::vector<double> g0 = get_gains(spec);
    const std::size_t dim = g0.size();
    std::vector<double> lo(dim), hi(dim), x0(dim);
    for (std::size_t i = 0; i < dim; ++i) {
      ct.bounds[i].lower = std::min(ct.bounds[i].lower, g0[i]);
      ct.bounds[i].upper = std::max(ct.bounds[i].upper, g0[i]);
      lo[i] = std::log(ct.bounds[i].lower);
      hi[i] = std::log(ct.bounds[i].upper);
      x0[i] = std::log(std::max(g0[i], 1e-300));
    }
    Search search{&set, &options, spec, &ct, tick, {}};
    search.best.objective = std::numeric_limits<double>::infinity();
    search(x0);
    ct.initial = search.best;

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
    ct.global_evaluations = ct.evaluations - before_global;

    std::vector<double> xb(dim);
    for (std::size_t i = 0; i < dim; ++i) xb[i] = std::clamp(std::log(search.best.gains[i]), lo[i], hi[i]);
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
    ct.local_evaluations = ct.evaluations - before_local;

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

/// TOML keys of the gains, in gain_bounds order (q[0], q[1] share the array q).
void write_gains(toml::table& t, ControllerType type, const std::vector<double>& g) {
  switch (type) {
    case ControllerType::pid:
      t.insert_or_assign("kp", g[0]);
      t.insert_or_assign("ki", g[1]);
      t.insert_or_assign("kd", g[2]);
      break;
    case ControllerType::lqr: t.insert_or_assign("q", toml::array{g[0], g[1]}); break;
    case ControllerType::smc_fixed:
      t.insert_or_assign("c", g[0]);
      t.insert_or_assign("rho", g[1]);
      break;
    case ControllerType::smc_adaptive:
      t.insert_or_assign("c", g[0]);
      t.insert_or_assign("r", g[1]);
      t.insert_or_assign("alpha", g[2]);
      t.insert_or_assign("rho_min", g[3]);
      break;
  }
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
  s << "# Tuned by dcservo tune (docs/identify-and-tune.md): J = rms_error_deg + "
    << result.options.energy_weight << "·energy_paper_j, mean over " << result.scenarios.size() << " scenario(s)\n";
  s << doc << "\n";
  return s.str();
}

nlohmann::json tuning_json(const TuningResult& r) {
  nlohmann::json j;
  j["scenarios"] = r.scenarios;
  j["energy_weight"] = r.options.energy_weight;
  j["objective"] = "mean over scenarios of rms_error_deg + energy_weight * energy_paper_j";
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
  return j;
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
