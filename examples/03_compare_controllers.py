"""03_compare_controllers — SMC fixed ρ, SMC adaptive ρ, LQR and PID on one scenario, plotted.

The scenario is a plain dict with the keys of a scenario file: it extends the
paper's sine case (scenarios/paper/case-2-1.toml or case-2-2.toml, with the
paper's four controllers and gains) and puts the encoder in place of the
ideal sensor.

    PYTHONPATH=build/python /usr/bin/python3 examples/03_compare_controllers.py [--out DIR]
"""
import argparse
import pathlib

import dcservo
import dcservo.plot

ap = argparse.ArgumentParser()
ap.add_argument("--out", default="results/compare-py")
ap.add_argument("--attachment", default="none", choices=["none", "disk"])
args = ap.parse_args()

paper_case = {"none": "case-2-1.toml", "disk": "case-2-2.toml"}[args.attachment]
scenario = {
    "extends": str(pathlib.Path(__file__).resolve().parent.parent / "scenarios" / "paper" / paper_case),
    "name": f"sine, attachment {args.attachment}, encoder",
    "sensor": {"model": "encoder"},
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
