"""01_simulate_paper_case — run a scenario file and print the figures of merit.

    PYTHONPATH=build/python /usr/bin/python3 examples/01_simulate_paper_case.py [FILE] [--out DIR]

FILE defaults to scenarios/paper/case-2-2.toml; with --out the paper's figure
set is drawn into DIR.
"""
import argparse
from pathlib import Path

import dcservo

ROOT = Path(__file__).resolve().parents[1]

ap = argparse.ArgumentParser()
ap.add_argument("file", nargs="?", default=ROOT / "scenarios" / "paper" / "case-2-2.toml")
ap.add_argument("--out", default=None, help="folder for the figures")
args = ap.parse_args()

results = dcservo.run(args.file)  # a path, or a dict with the same keys
sc = results.scenario
print(f"{sc['name']} ({sc['duration_s']:g} s, Ts = {sc['sample_time_s'] * 1e3:g} ms)\n")
print(f"{'controller':14s} {'rms_error_deg':>14s} {'energy_paper_j':>16s} {'final A^, B^':>18s}")
for r in results:
    f = r.figures
    est = f"   {f['final_a_hat_per_s']:7.2f}, {f['final_b_hat']:7.1f}" if f["final_a_hat_per_s"] is not None else ""
    print(f"{r.name:14s} {f['rms_error_deg']:14.4f} {f['energy_paper_j']:16.5f}{est}")
print(f"\ntrue A = {sc['plant']['true_a_per_s']:.2f} 1/s, B = {sc['plant']['true_b']:.1f} rad/s^2/V")

# Every signal is a NumPy array named as the CSV columns:
adaptive = results["smc-adaptive"]
t, rho = adaptive.signals["t_s"], adaptive.signals["rho"]
print(f"smc-adaptive: mean rho {rho.mean():.1f} rad/s^2 over {t[-1]:.3f} s")

if args.out:
    import dcservo.plot
    for p in dcservo.plot.plot_figures(results, args.out, sc["name"]):
        print("wrote", p)
