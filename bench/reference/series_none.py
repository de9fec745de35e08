"""End to end, side by side: `dcservo run --series none` on the four paper
scenarios (process start, TOML parsing, the sixteen runs, summary.json
written) against the plain NumPy per-sample loop of the same sixteen runs
(numpy_loop.py, 10 s each), in one script. dcservo runs two ways: one process
for the four files (`dcservo run FILE... --out D`) and one process per file.
Prints the wall times and the ratios.

    /usr/bin/python3 bench/reference/series_none.py --cli build/dcservo [--numpy-duration S] [--repeat N]

`--numpy-duration` shortens the NumPy runs (its time is scaled to 10 s, the
loop's cost being linear in the samples); dcservo always runs the scenarios
as they are (10 s). `--out-root` is where the result folders go (default:
the system's temporary folder): dcservo fsyncs every file and folder of a
result before it replaces the old one (docs/scenario.md), so on a disk the
end-to-end time includes the disk's flush; /dev/shm shows the cost without
it.
"""
import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import numpy_loop  # noqa: E402



def main():
    p = argparse.ArgumentParser()
    p.add_argument("--cli", required=True)
    p.add_argument("--numpy-duration", type=float, default=10.0)
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--out-root", default=None, help="folder for the result folders (default: tempfile's)")
    a = p.parse_args()
    scenarios = HERE.parent.parent / "scenarios" / "paper"
    files = [str(p) for p in sorted(scenarios.glob("*.toml"))]
    commands = {
        "one process, 4 files": lambda tmp, r: [[a.cli, "run", *files, "--series", "none", "--quiet",
                                                 "--out", f"{tmp}/all-{r}"]],
        "one process per file": lambda tmp, r: [[a.cli, "run", f, "--series", "none", "--quiet",
                                                 "--out", f"{tmp}/{Path(f).stem}-{r}"] for f in files],
    }
    best = {k: float("inf") for k in commands}
    with tempfile.TemporaryDirectory(dir=a.out_root) as tmp:
        for r in range(a.repeat):  # the two ways alternate, so that a drift of the machine hits both
            for name, argv in commands.items():
                start = time.perf_counter()
                for command in argv(tmp, r):
                    subprocess.run(command, check=True)
                best[name] = min(best[name], time.perf_counter() - start)
    start = time.perf_counter()
    numpy_loop.run_all(a.numpy_duration)
    numpy_wall = (time.perf_counter() - start) * 10.0 / a.numpy_duration
    print(f"NumPy loop, 16 runs x 10 s{' (scaled from %g s)' % a.numpy_duration if a.numpy_duration != 10 else ''}: "
          f"{numpy_wall:.1f} s")
    for name, wall in best.items():
        print(f"dcservo run --series none, 4 scenarios (16 runs x 10 s), {name}, best of {a.repeat}: "
              f"{wall * 1e3:.1f} ms, ratio {numpy_wall / wall:.0f}x")

if __name__ == "__main__":
    main()
