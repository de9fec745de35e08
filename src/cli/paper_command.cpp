// `dcservo paper --out DIR`: reproduces the paper (Tables 7–8, the claims,
// Figs. 8–35) for both sensor profiles.
#include <iostream>
#include <memory>

#include "command.hpp"
#include "dcservo/io/paper.hpp"

namespace dcservo::cli {
namespace {

struct PaperCommandOptions {
  io::PaperOptions paper;
  double duration_s = 0.0;
  bool no_plots = false;
  bool no_html = false;
};

}  // namespace

Command add_paper_command(CLI::App& app) {
  auto o = std::make_shared<PaperCommandOptions>();
  auto* paper = app.add_subcommand("paper", "Reproduce the paper: Tables 7-8, the claims and Figs. 8-35 for both sensor profiles");
  paper->add_option("--out", o->paper.out, "Output folder")->capture_default_str();
  paper->add_option("--duration", o->duration_s, "Shorten every case to this many seconds (default: the scenario's 10 s)")
      ->check(CLI::PositiveNumber);
  paper->add_flag("--no-plots", o->no_plots, "Skip the figures (no Python needed)");
  paper->add_flag("--no-html", o->no_html, "Skip report.html");
  paper->add_option("--python", o->paper.python, "Python interpreter with matplotlib")->capture_default_str();
  return {paper, [o] {
            if (o->duration_s > 0) o->paper.duration_s = o->duration_s;
            o->paper.plots = !o->no_plots;
            o->paper.html = !o->no_html;
            const io::PaperReport report = io::run_paper(o->paper);
            std::cout << report.tables_markdown << "\nwrote " << o->paper.out.string() << "/ (tables.md, summary.json, "
                      << (o->paper.plots ? "figures, " : "") << "CSVs)\n";
            if (!report.plot_error.empty()) {
              std::cerr << "error: plotting failed: " << report.plot_error << "\n  the tables, summary.json and CSVs are in "
                        << o->paper.out.string() << "/\n";
              return 1;
            }
            return 0;
          }};
}

}  // namespace dcservo::cli
