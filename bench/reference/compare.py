"""Side by side: dcservo (C++), the plain NumPy loop (numpy_loop.py) and the
Numba-compiled loop (numba_loop.py, when python3-numba is installed) on the
sixteen paper runs. Prints each run's figures, whether they agree, and the
wall-time ratios peer / C++.

    /usr/bin/python3 bench/reference/compare.py --runner build-perf/bench/dcservo_paper_runs [--duration S]
        [--peers numpy,numba]

Same model on both sides (RK4, 10 substeps, Ts = 1 ms, docs/model.md defaults), so
agreement is expected to rounding. Tolerances (relative, per figure):
  pid, lqr (smooth laws):           1e-9
  smc-fixed, smc-adaptive (sign(σ)): 1e-3 for rms/max error and energies —
    a last-bit difference can flip one switching decision at σ ≈ 0, after which
    the two runs follow slightly different (equally valid) chattering paths.
The C++ side is timed twice: ClosedLoop with RK4 (the library default) and,
when available, exact ZOH (`--integrator exact_zoh`); the ZOH figures are
checked against NumPy's RK4 with 1e-5 (pid, lqr) and 5e-3 (SMC): a different
integrator, exact where RK4 has a ~1e-12 local error, which the switching laws amplify.
The Numba peer uses exact ZOH too (its matrices from scipy.linalg.expm, not
dcservo's own): checked against C++ exact ZOH with 1e-6 (pid, lqr) and 5e-3
(SMC). Its time is the best of --repeat runs of the sixteen after the JIT
compile; the C++ time is dcservo_paper_runs' best (loops built and references
tabulated inside the timing, as `dcservo paper` does).
"""
import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import numpy_loop  # noqa: E402

FIGURES = ["rms_error_deg", "max_abs_error_deg", "energy_paper_j", "energy_electrical_j"]
TOLERANCE = {"pid": 1e-9, "lqr": 1e-9, "smc-fixed": 1e-3, "smc-adaptive": 1e-3}


def cpp_runs(runner, duration, integrator, repeat):
    out = subprocess.run([runner, "--duration", str(duration), "--integrator", integrator, "--repeat", str(repeat)],
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def agree(a, b, tol):
    return abs(a - b) <= tol * max(abs(b), 1e-300)


ZOH_TOLERANCE = {"pid": 1e-5, "lqr": 1e-5, "smc-fixed": 5e-3, "smc-adaptive": 5e-3}
NUMBA_TOLERANCE = {"pid": 1e-6, "lqr": 1e-6, "smc-fixed": 5e-3, "smc-adaptive": 5e-3}


def compare(cpp, numpy_runs, tolerance):
    ok = True
    rows = []
    for c, n in zip(cpp["runs"], numpy_runs):
        assert (c["case"], c["controller"]) == (n["case"], n["controller"])
        tol = tolerance[c["controller"]]
        worst = max(abs(c[f] - n[f]) / max(abs(n[f]), 1e-300) for f in FIGURES)
        good = all(agree(c[f], n[f], tol) for f in FIGURES)
        ok &= good
        rows.append((c["case"], c["controller"], c["rms_error_deg"], n["rms_error_deg"],
                     c["energy_electrical_j"], n["energy_electrical_j"], worst, tol, good))
    return ok, rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runner", required=True, help="path of the dcservo_paper_runs executable")
    ap.add_argument("--duration", type=float, default=10.0, help="seconds per run (default 10; NumPy takes ~1 min per 10 s)")
    ap.add_argument("--repeat", type=int, default=20, help="C++ timing: best of this many repetitions")
    ap.add_argument("--peers", default="numpy,numba", help="comma-separated peers to run (default numpy,numba)")
    args = ap.parse_args()
    peers = set(args.peers.split(","))

    cpp_rk4 = cpp_runs(args.runner, args.duration, "rk4", args.repeat)
    cpp_zoh = cpp_runs(args.runner, args.duration, "exact_zoh", args.repeat)
    print(f"sixteen paper runs, {args.duration:g} s each, ideal sensor")
    ok = True
    if "numpy" in peers:
        start = time.perf_counter()
        numpy_runs = numpy_loop.run_all(args.duration)
        numpy_wall = time.perf_counter() - start
        ok_rk4, rows = compare(cpp_rk4, numpy_runs, TOLERANCE)
        ok_zoh, zoh_rows = compare(cpp_zoh, numpy_runs, ZOH_TOLERANCE)
        print(f"{'case':<9} {'controller':<13} {'rms C++':>12} {'rms NumPy':>12} {'E_el C++':>12} {'E_el NumPy':>12} {'max rel':>9}  tol     {'ZOH rel':>9}")
        for row, zrow in zip(rows, zoh_rows):
            case, ctl, rc, rn, ec, en, worst, tol, good = row
            print(f"{case:<9} {ctl:<13} {rc:12.7g} {rn:12.7g} {ec:12.7g} {en:12.7g} {worst:9.1e}  {tol:<5g} {'ok' if good else 'DIFFERS'}"
                  f"  {zrow[6]:9.1e} {'ok' if zrow[8] else 'DIFFERS'}")
        print(f"NumPy loop:            {numpy_wall:10.4f} s")
        print(f"C++ ClosedLoop, RK4:   {cpp_rk4['wall_s_best']:10.6f} s   ratio {numpy_wall / cpp_rk4['wall_s_best']:8.0f}x")
        print(f"C++ {cpp_zoh['loop']} loop, exact ZOH: {cpp_zoh['wall_s_best']:10.6f} s   ratio {numpy_wall / cpp_zoh['wall_s_best']:8.0f}x")
        print(f"figures agree (C++ RK4 vs NumPy RK4, tolerances above): {'yes' if ok_rk4 else 'NO'}")
        print(f"figures agree (C++ exact ZOH vs NumPy RK4, 1e-5 / 5e-3):  {'yes' if ok_zoh else 'NO'}")
        ok &= ok_rk4 and ok_zoh
    if "numba" in peers:
        try:
            import numba_loop  # noqa: PLC0415  (needs python3-numba)
        except ImportError as e:
            print(f"the Numba peer was asked for and cannot run: {e} (Debian: python3-numba)")
            return 1
        else:
            numba_runs, numba_wall = numba_loop.run_all(args.duration, args.repeat)
            ok_numba, rows = compare(cpp_zoh, numba_runs, NUMBA_TOLERANCE)
            worst = max(r[6] for r in rows)
            print(f"Numba loop, exact ZOH: {numba_wall:10.6f} s (best of {args.repeat}, after its JIT compile)")
            print(f"C++ {cpp_zoh['loop']} loop, exact ZOH: {cpp_zoh['wall_s_best']:10.6f} s   "
                  f"Numba / C++ = {numba_wall / cpp_zoh['wall_s_best']:.2f}")
            print(f"figures agree (C++ exact ZOH vs Numba exact ZOH, 1e-6 / 5e-3, worst {worst:.1e}): "
                  f"{'yes' if ok_numba else 'NO'}")
            ok &= ok_numba
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
