// `dcservo paper --out DIR`: reproduces the paper (Tables 7–8, the claims,
// Figs. 8–35) for both sensor profiles. The terminal gets the headline
// (Tables 7 and 8 per profile, one line per claim) and where the files are;
// the full tables are in DIR/tables.md and DIR/report.html. A diverged
// controller gets a warning line and exit status 3 (divergence_report.hpp).
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "command.hpp"
#include "dcservo/os/interrupt.hpp"
#include "dcservo/paper/paper.hpp"
#include "dcservo/os/progress.hpp"
#include "dcservo/run/text_table.hpp"

namespace dcservo::cli {
namespace {

struct PaperCommandOptions {
  io::PaperOptions paper;
  double duration_s = 0.0;
  bool no_plots = false;
  bool no_html = false;
  bool quiet = false;
  bool allow_divergence = false;
};

/// One compact table per profile and figure: controllers down, cases across.
std::string headline(const io::PaperReport& r) {
  std::string out;
  std::vector<std::string> profiles, cases, controllers;
  const auto add_unique = [](std::vector<std::string>& v, const std::string& s) {
    for (const auto& x : v)
      if (x == s) return;
    v.push_back(s);
  };
  for (const auto& c : r.cases) {
    add_unique(profiles, c.profile);
    add_unique(cases, c.case_id);
    for (const auto& k : c.result.controllers) add_unique(controllers, k.spec.name);
  }
  const auto table = [&](const std::string& profile, const char* title, double (*value)(const Figures&)) {
    io::TextTable t;
    t.header = {title};
    for (const auto& id : cases) t.header.push_back(id.substr(0, 5) == "case-" ? id.substr(5) : id);
    for (const auto& name : controllers) {
      std::vector<std::string> row{name};
      for (const auto& id : cases) {
        std::string cell = "-";
        for (const auto& c : r.cases)
          if (c.profile == profile && c.case_id == id)
            for (const auto& k : c.result.controllers)
              if (k.spec.name == name) cell = io::significant(value(k.figures));
        row.push_back(cell);
      }
      t.rows.push_back(row);
    }
    return t.plain();
  };
  const std::string mark = io::shortened_mark(r);
  for (const auto& p : profiles) {
    out += "sensor " + p + mark + "\n";
    out += table(p, "Table 7: RMS error [deg]", [](const Figures& f) { return f.rms_error_deg; });
    out += table(p, "Table 8: energy, Eq. 40 [J]", [](const Figures& f) { return f.energy_paper_j; });
    out += "\n";
  }
  out += "claims (docs/model.md §9)" + mark + "\n";
  for (const auto& c : r.claims) {
    std::string verdict(io::to_string(c.verdict));
    verdict.resize(std::max<std::size_t>(verdict.size(), 13), ' ');
    out += "  " + verdict + "  " + c.profile + "  " + c.statement + "\n";
  }
  return out;
}

}  // namespace

Command add_paper_command(CLI::App& app) {
  auto o = std::make_shared<PaperCommandOptions>();
  auto* paper = app.add_subcommand("paper", "Reproduce the paper: Tables 7-8, the claims and Figs. 8-35 for both sensor profiles");
  paper->add_option("--out", o->paper.out, "Output folder")->capture_default_str();
  paper->add_option("--duration", o->duration_s, "Shorten every case to this many seconds (default: the scenario's 10 s)")
      ->check(CLI::PositiveNumber);
  paper->add_flag("--no-plots", o->no_plots, "Skip the figures (no Python needed)");
  paper->add_flag("--no-html", o->no_html, "Skip report.html");
  paper->add_option("--python", o->paper.python, "Python interpreter with matplotlib (started without a shell)")
      ->capture_default_str();
  paper->add_flag("--wait", o->paper.wait, "Wait while another run writes the same --out (default: refuse, status 2)");
  add_force_flag(paper, o->paper.force);
  paper->add_flag("--quiet", o->quiet, "Print nothing on success, no progress line");
  paper->add_flag("--allow-divergence", o->allow_divergence, "Exit 0 even when a run diverges (default: status 3)");
  return {paper, [o] {
            if (o->duration_s > 0) o->paper.duration_s = o->duration_s;
            o->paper.plots = !o->no_plots;
            o->paper.html = !o->no_html;
            o->paper.quiet = o->quiet;
            return io::run_interruptible([&] {
              io::ProgressLine progress("paper", 0, io::progress_wanted(o->quiet));
              o->paper.progress = &progress;
              const io::PaperReport report = io::run_paper(o->paper);
              progress.finish();
              const int status = io::report_divergence(io::diverged_runs(report), o->allow_divergence, std::cerr);
              if (!report.plot_error.empty()) {
                std::cerr << "error: plotting failed: " << report.plot_error << "\n  the tables, summary.json and CSVs are in "
                          << o->paper.out.string() << "/\n";
                return 1;
              }
              if (o->quiet) return status;
              const std::filesystem::path& dir = o->paper.out;
              std::cout << headline(report) << "\nfull tables: " << (dir / "tables.md").string()
                        << "\nsummary:     " << (dir / "summary.json").string() << "\n";
              if (std::filesystem::exists(dir / "report.html"))
                std::cout << "report:      " << (dir / "report.html").string() << "\n";
              std::cout << "per case:    " << dir.string() << "/<profile>/<case>/ (CSVs"
                        << (o->paper.plots ? ", figures" : "") << ")\n";
              return status;
            });
          }};
}

}  // namespace dcservo::cli
