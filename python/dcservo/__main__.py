"""python3 -m dcservo — the CLI's `run` and `paper`, through the Python module.

    python3 -m dcservo run FILE [--out DIR] [--plots] [--quiet]
    python3 -m dcservo paper [--out DIR] [--duration S] [--no-plots] [--no-html]

Exit status as the CLI: 0 success, 2 bad configuration or usage, 1 any other failure.
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from . import ConfigError, extension


def _table(summary: dict) -> str:
    header = ["controller", "type", "rms_error_deg", "max_abs_error_deg", "energy_paper_j",
              "energy_electrical_j", "saturation_%", "faults"]
    rows = [header]
    for c in summary["controllers"]:
        rows.append([c["name"], c["type"], f"{c['rms_error_deg']:.3f}", f"{c['max_abs_error_deg']:.3f}",
                     f"{c['energy_paper_j']:.3f}", f"{c['energy_electrical_j']:.3f}",
                     f"{100.0 * c['saturation_fraction']:.1f}", str(c["fault_count"])])
    widths = [max(len(r[n]) for r in rows) for n in range(len(header))]
    return "\n".join("  ".join(cell.ljust(w) for cell, w in zip(r, widths)).rstrip() for r in rows) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python3 -m dcservo",
                                 description="dcservo: adaptive position control of DC motors, simulated")
    sub = ap.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a scenario file; write summary.json and one CSV per controller")
    run.add_argument("file")
    run.add_argument("--out", default="results/run")
    run.add_argument("--plots", action="store_true", help="also draw the figure set into the folder")
    run.add_argument("--quiet", action="store_true")
    paper = sub.add_parser("paper", help="reproduce the paper: Tables 7-8, the claims and the figures")
    paper.add_argument("--out", default="results/paper")
    paper.add_argument("--duration", type=float, default=None, help="shorten every case to this many seconds")
    paper.add_argument("--no-plots", action="store_true")
    paper.add_argument("--no-html", action="store_true")
    try:
        args = ap.parse_args(argv)
    except SystemExit as e:
        return 0 if e.code == 0 else 2
    ext = extension()
    try:
        if args.command == "run":
            raw = ext._run_to_dir(os.fsencode(args.file), os.fsencode(args.out))
            if args.plots:
                from . import plot
                plot.plot_run_dir(args.out)
            if not args.quiet:
                sc = raw["scenario"]
                summary = {"controllers": [c["summary"] for c in raw["controllers"]]}
                print(f"{sc['name']}  ({sc['duration_s']:g} s, Ts = {sc['sample_time_s'] * 1e3:g} ms, "
                      f"sensor {sc['sensor']['model']})\n")
                print(_table(summary))
                print(f"wrote {Path(args.out) / 'summary.json'} and {len(raw['controllers'])} CSV file(s)")
        else:
            if args.duration is not None and not args.duration > 0:
                print("error: --duration must be positive", file=sys.stderr)
                return 2
            # The C++ side plots by running this package's plot module with this interpreter.
            os.environ["DCSERVO_PYTHON_PATH"] = str(Path(__file__).resolve().parent.parent)
            r = ext._paper(args.out, args.duration, not args.no_plots, not args.no_html, sys.executable)
            print(r["tables_markdown"])
            print(f"wrote {args.out}/ (tables.md, summary.json, {'' if args.no_plots else 'figures, '}CSVs)")
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except Exception as e:  # noqa: BLE001 - the CLI's catch-all
        print(f"error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
