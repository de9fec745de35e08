// dcservo_paper_runs — the sixteen paper runs once (or best of --repeat),
// printing their figures and the wall time as JSON on stdout.
//
//   dcservo_paper_runs [--duration S] [--integrator rk4|exact_zoh] [--loop closed|lean] [--repeat N]
// --loop closed (default) runs dcservo::ClosedLoop (the reference tabulated
// once per case and shared by its four controllers, as io::run_scenario does); `lean` the minimal loop of
// bench/paper_cases.hpp. The cases are those of scenarios/paper/*.toml.
// Used by bench/reference/compare.py for the side-by-side with NumPy.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "paper_cases.hpp"

using namespace dcservo;
using namespace dcservo::bench;

int main(int argc, char** argv) {
  double duration = 10.0;
  int repeat = 1;
  Integrator integrator = Integrator::rk4;
  bool lean = false;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    const char* value = a + 1 < argc ? argv[a + 1] : nullptr;
    if (arg == "--duration" && value) { duration = std::atof(value); ++a; }
    else if (arg == "--repeat" && value) { repeat = std::atoi(value); ++a; }
    else if (arg == "--integrator" && value) {
      if (std::strcmp(value, "rk4") == 0) integrator = Integrator::rk4;
      else if (std::strcmp(value, "exact_zoh") == 0) integrator = Integrator::exact_zoh;
      else { std::fprintf(stderr, "--integrator: rk4 or exact_zoh, not %s\n", value); return 2; }
      ++a;
    } else if (arg == "--loop" && value) { lean = std::strcmp(value, "lean") == 0; ++a; }
    else { std::fprintf(stderr, "usage: %s [--duration S] [--integrator rk4|exact_zoh] [--loop closed|lean] [--repeat N]\n", argv[0]); return 2; }
  }
  if (!(duration > 0.0) || repeat < 1) { std::fprintf(stderr, "duration > 0 and repeat >= 1 required\n"); return 2; }
  const auto& cases = paper_cases();
  std::vector<std::vector<LeanFigures>> figures(cases.size());
  double best = 1e300;
  for (int r = 0; r < repeat; ++r) {
    const auto start = std::chrono::steady_clock::now();
    for (std::size_t c = 0; c < cases.size(); ++c) {
      figures[c].resize(cases[c].scenario.controllers.size());
      if (lean) {
        for (std::size_t k = 0; k < figures[c].size(); ++k)
          figures[c][k] = run_lean_paper<double>(cases[c], k, integrator, duration);
      } else {
        const std::vector<Figures> all = run_case_closed_loop<double>(cases[c], integrator, duration);
        for (std::size_t k = 0; k < figures[c].size(); ++k)
          figures[c][k] = {all[k].rms_error_deg, all[k].max_abs_error_deg, all[k].energy_paper_j,
                           all[k].energy_electrical_j};
      }
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    best = wall < best ? wall : best;
  }
  std::printf("{\"duration_s\": %.17g, \"integrator\": \"%s\", \"loop\": \"%s\", \"repeat\": %d, \"wall_s_best\": %.9g,\n \"runs\": [\n",
              duration, integrator == Integrator::rk4 ? "rk4" : "exact_zoh", lean ? "lean" : "closed", repeat, best);
  for (std::size_t c = 0; c < cases.size(); ++c)
    for (std::size_t k = 0; k < figures[c].size(); ++k) {
      const auto& f = figures[c][k];
      const bool last = c + 1 == cases.size() && k + 1 == figures[c].size();
      std::printf("  {\"case\": \"%s\", \"controller\": \"%s\", \"rms_error_deg\": %.17g, \"max_abs_error_deg\": %.17g, "
                  "\"energy_paper_j\": %.17g, \"energy_electrical_j\": %.17g}%s\n",
                  cases[c].id.c_str(), cases[c].scenario.controllers[k].name.c_str(), f.rms_error_deg,
                  f.max_abs_error_deg, f.energy_paper_j, f.energy_electrical_j, last ? "" : ",");
    }
  std::printf(" ]}\n");
  return 0;
}
