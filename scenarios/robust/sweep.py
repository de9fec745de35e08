#!/usr/bin/env python3
"""Sweeps the two load-rejection keys that were chosen on the load scenarios,
λ_d (load_filter_bandwidth_rad_per_s) and κ_d (load_step_threshold), for
smc-adaptive with load_feedforward and restart_filters_on_change on, and
prints the table of docs/robust-estimation.md: RMS error during the load
(2–10 s) in the four load scenarios, and the larger of the second-half
estimate errors on the encoder paper case 1-1 (the case the guard costs most).
Usage: sweep.py DCSERVO_BINARY OUT_DIR"""
import csv, json, math, pathlib, subprocess, sys

exe, out = sys.argv[1], pathlib.Path(sys.argv[2])
here = pathlib.Path(__file__).resolve().parent

def run(base, tag, keys):
    """base scenario's plant/sensor/reference with one smc-adaptive controller of the given estimator keys."""
    text = f'extends = "{here / base}.toml"\n'  # its [[controller]] tables are replaced by this one
    text += '[[controller]]\ntype = "smc-adaptive"\nname = "c"\n[controller.estimator]\nmethod = "robust"\n'
    text += "".join(f"{k} = {v}\n" for k, v in keys.items())
    d = out / tag / base
    d.mkdir(parents=True, exist_ok=True)
    (d / "scenario.toml").write_text(text)
    subprocess.run([exe, "run", str(d / "scenario.toml"), "--out", str(d / "run"), "--quiet"], check=True)
    return d / "run"

def rms_during_load(d):
    errors = [float(r["true_error_deg"]) for r in csv.DictReader(open(d / "c.csv")) if 2.0 <= float(r["t_s"]) < 10.0]
    return math.sqrt(sum(e * e for e in errors) / len(errors))

print("| λ_d | κ_d | step enc | step ideal | ramp enc | ramp ideal | case 1-1 enc, max(Â, B̂) err % |")
print("|---|---|---|---|---|---|---|")
for ld in [0.0, 30.0, 50.0]:
    for kd in [0.0, 4.0, 6.0, 8.0]:
        keys = {"load_feedforward": "true", "restart_filters_on_change": "true",
                "load_filter_bandwidth_rad_per_s": ld, "load_step_threshold": kd}
        tag = f"ld{ld:g}-kd{kd:g}"
        cells = [f"{rms_during_load(run(f'load-{ref}-{sensor}', tag, keys)):.2f}"
                 for ref in ["step", "ramp"] for sensor in ["encoder", "ideal"]]
        s = json.load(open(run("case-1-1-encoder", tag, keys) / "summary.json"))["controllers"][0]
        cells.append(f"{max(s['estimate_error_a_pct'], s['estimate_error_b_pct']):.1f}")
        bold = "**" if (ld, kd) == (50.0, 4.0) else ""
        print(f"| {bold}{ld:g}{bold} | {bold}{kd:g}{bold} | " + " | ".join(cells) + " |")
