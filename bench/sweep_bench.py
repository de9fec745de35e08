"""Sweep throughput (docs/performance.md): `dcservo sweep` with --jobs 1 and
--jobs 2, and dcservo.sweep on a Dask LocalCluster of 2 single-threaded
workers, on the same sweep file; checks that all three give the same rows.

    PYTHONPATH=build/python /usr/bin/python3 bench/sweep_bench.py --cli build/dcservo \
        [--sweep scenarios/sweeps/paper-sine-r10.toml] [--processes]
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--cli", required=True)
    p.add_argument("--sweep", default=str(ROOT / "scenarios/sweeps/paper-sine-r10.toml"))
    p.add_argument("--processes", action="store_true", help="Dask workers as processes (default: threads)")
    a = p.parse_args()
    import dcservo
    import distributed
    from dcservo.sweeps import load_sweep
    runs = dcservo.extension()._sweep_info(*load_sweep(a.sweep).args())["runs"]
    walls = {}
    with tempfile.TemporaryDirectory() as tmp:
        for jobs in (1, 2):
            start = time.perf_counter()
            subprocess.run([a.cli, "sweep", a.sweep, "--jobs", str(jobs), "--out", f"{tmp}/j{jobs}", "--quiet", "--no-plots"], check=True)
            walls[f"cli --jobs {jobs}"] = time.perf_counter() - start
        cli_rows = Path(f"{tmp}/j1/runs.csv").read_text()
        assert cli_rows == Path(f"{tmp}/j2/runs.csv").read_text()
        kwargs = dict(n_workers=2, threads_per_worker=1, processes=a.processes, dashboard_address=None)
        if a.processes:
            kwargs["host"] = "127.0.0.1"
        with distributed.LocalCluster(**kwargs) as cluster, distributed.Client(cluster) as client:
            start = time.perf_counter()
            text = dcservo.sweep(a.sweep, client, csv_text=True)
            walls["dask LocalCluster 2 workers"] = time.perf_counter() - start
        assert text == cli_rows, "Dask rows differ from the CLI's"
    for k, w in walls.items():
        print(f"{k:30s} {w:8.2f} s  {runs / w:8.0f} runs/s")
    print(f"jobs 2 / jobs 1 speed-up: {walls['cli --jobs 1'] / walls['cli --jobs 2']:.2f}x; "
          f"Dask / jobs 2 time: {walls['dask LocalCluster 2 workers'] / walls['cli --jobs 2']:.2f}")


if __name__ == "__main__":
    sys.exit(main())
