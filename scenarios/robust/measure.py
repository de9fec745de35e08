#!/usr/bin/env python3
"""Runs the scenarios of scenarios/robust/ with `dcservo run` and prints the
figures quoted in docs/robust-estimation.md (estimate errors, re-convergence
after an attachment change, RMS error under load, fault counts).
Usage: measure.py DCSERVO_BINARY OUT_DIR"""
import csv, json, math, pathlib, subprocess, sys

exe, out = sys.argv[1], pathlib.Path(sys.argv[2])
here = pathlib.Path(__file__).resolve().parent

def split_name(name):
    """'smc-adaptive-robust-ff' -> ('smc-adaptive', 'robust-ff'): controller type, estimator configuration."""
    kind = "-".join(name.split("-")[:2])
    return kind, name[len(kind) + 1:]

def run(name):
    d = out / name
    subprocess.run([exe, "run", str(here / f"{name}.toml"), "--out", str(d), "--quiet"], check=True)
    return d, json.load(open(d / "summary.json"))

def reentry(csv_path, change_s, band=15.0):
    """Seconds after change_s until Â and B̂ are within band % and stay there to the end."""
    rows = csv.DictReader(open(csv_path))
    last_out, first_in = None, None
    for r in rows:
        t = float(r["t_s"])
        if t < change_s: continue
        ea = abs(float(r["a_hat_per_s"]) - float(r["a_true_per_s"])) / float(r["a_true_per_s"]) * 100
        eb = abs(float(r["b_hat"]) - float(r["b_true"])) / float(r["b_true"]) * 100
        ok = ea <= band and eb <= band
        if ok and first_in is None: first_in = t - change_s
        if not ok: last_out = t
    stay = (0.0 if last_out is None else last_out + 0.001 - change_s)
    return first_in, stay

print("## estimate errors, encoder profile (second-half mean, %)")
print("| case | controller | method | Â err % | B̂ err % | RMS err ° | energy J |")
print("|---|---|---|---|---|---|---|")
for case in ["case-1-1", "case-1-2", "case-2-1", "case-2-2"]:
    _, s = run(f"{case}-encoder")
    for c in s["controllers"]:
        t, m = split_name(c["name"])
        print(f"| {case} | {t} | {m} | {c['estimate_error_a_pct']:.2f} | {c['estimate_error_b_pct']:.2f} | "
              f"{c['rms_error_deg']:.3f} | {c['energy_paper_j']:.3f} |")

print("\n## re-convergence after the attachment change at 5 s (15 % band)")
print("| scenario | controller | method | first inside [s] | inside for good from [s] | Â err % | B̂ err % |")
print("|---|---|---|---|---|---|---|")
for name in ["case-1-1-encoder-added", "case-2-1-encoder-added", "case-1-2-encoder-removed", "case-2-2-encoder-removed"]:
    d, s = run(name)
    for c in s["controllers"]:
        t, m = split_name(c["name"])
        first, stay = reentry(d / f"{c['name']}.csv", 5.0)
        f = "never" if first is None else f"{first:.3f}"
        print(f"| {name} | {t} | {m} | {f} | {stay:.3f} | {c['estimate_error_a_pct']:.2f} | {c['estimate_error_b_pct']:.2f} |")

def window_rms(csv_path, t0, t1):
    sq, n, d_hat = 0.0, 0, float("nan")
    for r in csv.DictReader(open(csv_path)):
        t = float(r["t_s"])
        d_hat = float(r["d_hat_rad_per_s2"])
        if t0 <= t < t1:
            sq += float(r["true_error_deg"]) ** 2; n += 1
    return math.sqrt(sq / max(n, 1)), d_hat

print("\n## load torque 0.004 N·m from 2 s (no attachment; d = τ/J = %.0f rad/s²)" % (0.004 / (4.0e-6 + 0.5 * 0.0106 * 0.0111**2)))
print("| reference | sensor | controller | method | RMS err ° (0–10 s) | RMS err ° (0–2 s, no load) | RMS err ° (2–10 s, load) | max err ° | final d̂ | Â err % | B̂ err % |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for ref in ["step", "ramp"]:
    for sensor in ["encoder", "ideal"]:
        d, s = run(f"load-{ref}-{sensor}")
        for c in s["controllers"]:
            t, m = split_name(c["name"])
            before, _ = window_rms(d / f"{c['name']}.csv", 0.0, 2.0)
            after, d_hat = window_rms(d / f"{c['name']}.csv", 2.0, 10.0)
            print(f"| {ref} | {sensor} | {t} | {m} | {c['rms_error_deg']:.3f} | {before:.3f} | {after:.3f} | {c['max_abs_error_deg']:.2f} | "
                  f"{'—' if math.isnan(d_hat) else round(d_hat, 1)} | {c['estimate_error_a_pct']:.2f} | {c['estimate_error_b_pct']:.2f} |")

print("\n## faults (scenarios/robust/faults-encoder.toml, faults-jitter-encoder.toml)")
print("| scenario | controller | RMS err ° | max err ° | fault_count | max abs v [V] |")
print("|---|---|---|---|---|---|")
for name in ["faults-encoder", "faults-jitter-encoder"]:
    d, s = run(name)
    for c in s["controllers"]:
        vmax = max(abs(float(r["voltage_v"])) for r in csv.DictReader(open(d / f"{c['name']}.csv")))
        print(f"| {name} | {c['name']} | {c['rms_error_deg']:.3f} | {c['max_abs_error_deg']:.2f} | {c['fault_count']} | {vmax:.3f} |")

print("\n## re-entry against the time of the change (sine cases; seconds inside the 15 % band for good; 'never' = not back by the end)")
names = None
for name in ["case-2-1-encoder-added", "case-2-2-encoder-removed"]:
    for sensor in ["encoder", "ideal"]:
        for at in [3.3, 4.0, 5.0, 6.2, 7.7]:
            attachment = "disk" if name.endswith("-added") else "none"
            text = (f'extends = "{here / name}.toml"\n[[plant.schedule]]\nat_s = {at}\nattachment = "{attachment}"\n'
                    f'[sensor]\nmodel = "{sensor}"\n')
            d = out / "change-time" / f"{name}-{sensor}-{at}"
            d.mkdir(parents=True, exist_ok=True)
            (d / "scenario.toml").write_text(text)
            subprocess.run([exe, "run", str(d / "scenario.toml"), "--out", str(d / "run"), "--quiet"], check=True)
            s = json.load(open(d / "run" / "summary.json"))
            cells, heads = [], []
            for c in s["controllers"]:
                if c["name"].endswith("-paper"): continue
                _, stay = reentry(d / "run" / f"{c['name']}.csv", at)
                never = stay >= s["scenario"]["duration_s"] - at - 0.0015
                heads.append(c["name"])
                cells.append("never" if never else f"{stay:.2f}")
            if names is None:
                names = heads
                print("| scenario | sensor | change at [s] | " + " | ".join(names) + " |")
                print("|---|---|---|" + "---|" * len(names))
            print(f"| {name} | {sensor} | {at} | " + " | ".join(cells) + " |")
