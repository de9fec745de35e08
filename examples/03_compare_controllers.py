"""03_compare_controllers — SMC fixed ρ, SMC adaptive ρ, LQR and PID on one scenario, plotted.

The scenario is a plain dict with the keys of a scenario file.

    PYTHONPATH=build/python /usr/bin/python3 examples/03_compare_controllers.py [--out DIR]
"""
import argparse
import math

import dcservo
import dcservo.plot

ap = argparse.ArgumentParser()
ap.add_argument("--out", default="results/compare-py")
ap.add_argument("--attachment", default="none", choices=["none", "disk"])
args = ap.parse_args()

scenario = {
    "name": f"sine, attachment {args.attachment}, encoder",
    "duration_s": 10.0,
    "sample_time_s": 0.001,
    "plant": {"attachment": args.attachment},
    "sensor": {"model": "encoder", "counts_per_rev": 2048},
    "reference": {"type": "sine", "amplitude_rad": math.pi / 2, "frequency_hz": 0.5},
    "controller": [
        {"type": "smc-fixed", "rho": 200.0},
        {"type": "smc-adaptive", "r": 0.5, "alpha": 20.0, "rho_min": 20.0,
         "estimator": {"forgetting": [0.995, 0.995]}},
        {"type": "lqr", "q": [1000.0, 1.0], "r_weight": 1.0},
        {"type": "pid", "kp": 5.5, "ki": 10.0, "kd": 0.25},
    ],
}
results = dcservo.run(scenario)

print(f"{results.scenario['name']}\n")
print(f"{'controller':14s} {'rms [deg]':>10s} {'max [deg]':>10s} {'E eq.40 [J]':>12s} {'E v*i [J]':>12s} {'chatter':>10s}")
for r in results:
    f = r.figures
    print(f"{r.name:14s} {f['rms_error_deg']:10.4f} {f['max_abs_error_deg']:10.4f} "
          f"{f['energy_paper_j']:12.5f} {f['energy_electrical_j']:12.5f} {f['chattering_v']:10.1f}")
fixed, adaptive = results["smc-fixed"].figures, results["smc-adaptive"].figures
saving = 100.0 * (fixed["energy_paper_j"] - adaptive["energy_paper_j"]) / fixed["energy_paper_j"]
print(f"\nadaptive rho saves {saving:.1f} % energy over fixed rho (paper, hardware average: 18.72 %)")

for path in dcservo.plot.plot_figures(results, args.out, results.scenario["name"]):
    print("wrote", path)
