#!/usr/bin/env python3
"""Runs the scenarios of scenarios/moves/ with `dcservo run` and prints the
tables of docs/moves.md from each summary.json's "moves".
Usage: measure.py DCSERVO_BINARY OUT_DIR"""
import json, pathlib, re, subprocess, sys

exe, out = sys.argv[1], pathlib.Path(sys.argv[2])
here = pathlib.Path(__file__).resolve().parent

def run(name):
    d = out / name
    subprocess.run([exe, "run", str(here / f"{name}.toml"), "--out", str(d), "--quiet"], check=True)
    return json.load(open(d / "summary.json"))

def cell(x, scale=1.0, digits=3):
    return "never" if x is None else f"{x * scale:.{digits}g}"

def settle(m):
    return m["settling_time_s"]

for load, prefix in [("0.0125 N·m (half the stall torque)", "step-load"), ("none", "step")]:
    print(f"## Reaching: 1-rad step, load {load}, encoder")
    print("| plant | Ts | estimator | settling paper [s] | settling aware [s] | paper/aware | E40 paper [J] | E40 aware [J] | E40 smc-fixed [J] | RMS paper ° | RMS aware ° |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for att in ["none", "disk"]:
        for ts in [1, 2]:
            s = run(f"{prefix}-{att}-ts{ts}")
            by = {c["name"]: c for c in s["controllers"]}
            for est, suffix in [("paper", ""), ("robust", "-robust")]:
                p, a, f = by[f"smc-adaptive{suffix}"], by[f"smc-adaptive{suffix}-aware"], by[f"smc-fixed{suffix}"]
                sp, sa = settle(p["moves"][0]), settle(a["moves"][0])
                ratio = "—" if sp is None or sa is None else f"{sp / sa:.2f}"
                print(f"| {att} | {ts} ms | {est} | {cell(sp)} | {cell(sa)} | {ratio} | {p['moves'][0]['energy_paper_j']:.3g} | "
                      f"{a['moves'][0]['energy_paper_j']:.3g} | {f['moves'][0]['energy_paper_j']:.3g} | {p['rms_error_deg']:.3g} | "
                      f"{a['rms_error_deg']:.3g} |")
    print()
    print(f"Every controller of the load-{load} cases, first plant and Ts:")
    print("| case | controller | settling [s] | rise [s] | overshoot % | ss error [mrad] | E40 [J] |")
    print("|---|---|---|---|---|---|---|")
    for att in ["none", "disk"]:
        s = run(f"{prefix}-{att}-ts1")
        for c in s["controllers"]:
            m = c["moves"][0]
            print(f"| {att}, 1 ms | {c['name']} | {cell(m['settling_time_s'])} | {cell(m['rise_time_s'])} | "
                  f"{cell(m['overshoot_pct'])} | {cell(m['steady_state_error_rad'], 1e3)} | {m['energy_paper_j']:.3g} |")
    print()

print("## The half-stall load with load feed-forward and a prior on B (step-load-prior-*)")
print("ss error: the mean |θ_target − θ| over the second half of the dwell (docs/model.md).")
print("| plant | Ts | configuration | controller | settling [s] | ss error [mrad] | E40 [J] | final B̂ | saturated % |")
print("|---|---|---|---|---|---|---|---|---|")
for att in ["disk", "none"]:
    for ts in [1, 2]:
        s = run(f"step-load-prior-{att}-ts{ts}")
        for c in s["controllers"]:
            m = c["moves"][0]
            law, config = re.fullmatch(r"(.+)-(feedforward|load-rejection)", c["name"]).groups()
            print(f"| {att} | {ts} ms | {config} | {law} | {cell(settle(m))} | "
                  f"{cell(m['steady_state_error_rad'], 1e3)} | {m['energy_paper_j']:.3g} | {c['final_b_hat']:.4g} | "
                  f"{100 * c['saturation_fraction']:.3g} |")
print()

print()
print("## Three waypoints with dwell (S-curves), disk")
print("| sensor | controller | segment | settling 2 % [s] | overshoot % | ss error [mrad] | energy Eq. 40 [J] | peak V | RMS err ° (run) |")
print("|---|---|---|---|---|---|---|---|---|")
for sensor in ["ideal", "encoder"]:
    s = run(f"waypoints-{sensor}")
    for c in s["controllers"]:
        for m in c["moves"]:
            print(f"| {sensor} | {c['name']} | {m['segment']} | {cell(m['settling_time_s'])} | {cell(m['overshoot_pct'])} | "
                  f"{cell(m['steady_state_error_rad'], 1e3)} | {m['energy_paper_j']:.3g} | {m['peak_voltage_v']:.3g} | "
                  f"{c['rms_error_deg']:.3g} |")

print()
print("## Recorded sine (table), disk, encoder")
print("| controller | RMS err ° | energy Eq. 40 [J] |")
print("|---|---|---|")
s = run("table-sine")
for c in s["controllers"]:
    print(f"| {c['name']} | {c['rms_error_deg']:.3g} | {c['energy_paper_j']:.3g} |")
