"""python3 -m dcservo analyze SCENARIO [--json] — the margins of a scenario's linear controllers.

For each PID and LQR of the scenario: the loop broken at the plant input v
(docs/model.md §8a), its gain crossover ω_c and phase margin, phase crossover
ω_180 and gain margin, the hold's phase lag ω_c T_s/2 that the continuous
analysis leaves out, and whether the closed loop is stable; for the plant with
the inductance L, without it, and (LQR) the nominal model K was designed for.
Computed by dcservo.linear with SciPy. Exit status: 0, or 2 when the scenario
is refused (the message of ``dcservo run``) or the file does not exist.
"""
from __future__ import annotations

import argparse
import json
import sys


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="dcservo analyze",
                                     description="Gain and phase margins of a scenario's PID and LQR controllers.")
    parser.add_argument("scenario", help="scenario TOML file")
    parser.add_argument("--json", action="store_true", help="print JSON instead of tables")
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:
        return int(e.code or 0)
    import dcservo
    from .linear import analyze, format_analysis
    try:
        import scipy.signal  # noqa: F401
    except ImportError:
        print("error: dcservo analyze needs SciPy (Debian: python3-scipy)", file=sys.stderr)
        return 1
    try:
        name = dcservo.load(args.scenario)["name"]
        result = analyze(args.scenario)
    except (dcservo.ConfigError, FileNotFoundError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps({"scenario": name, "controllers": result}, indent=2, ensure_ascii=False))
    else:
        sys.stdout.write(format_analysis(result, name))
    return 0


if __name__ == "__main__":
    sys.exit(main())
