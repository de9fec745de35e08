"""A compiled-Python peer of dcservo's loop (docs/model.md §4), written the way
a speed-minded user would: one Numba-compiled per-sample loop, the plant
advanced by its exact zero-order-hold matrices from scipy.linalg.expm, the
four controllers of the paper (PID, LQR, SMC with fixed ρ, SMC with adaptive
ρ and the two-factor RLS of docs/model.md §5) as branches of that loop.

Plant state x = [θ, ω, i, q] with q = ∫ i dt, so that with v held over a
sample the electrical energy grows by v·(q_{k+1} − q_k), exactly; one sample
is x ← Φ x + Γ v with [Φ Γ; 0 1] = expm([A b; 0 0]·Ts).

Sixteen paper runs: the cases of scenarios/paper/*.toml × their four
controllers (gains read from the files by numpy_loop.load_cases), ideal
sensor, Ts = 1 ms. Figures: rms_error_deg, max_abs_error_deg,
energy_paper_j (Eq. 40), energy_electrical_j. Timed after the JIT compile
(one warm-up run of every controller type), best of --repeat.

    /usr/bin/python3 bench/reference/numba_loop.py [--duration S] [--repeat N] [--json]
"""
import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
import scipy.linalg
from numba import njit

sys.path.insert(0, str(Path(__file__).resolve().parent))
import numpy_loop  # noqa: E402  (plant constants, case files, LQR gain)

PID, LQR, SMC_FIXED, SMC_ADAPTIVE = 0, 1, 2, 3
KINDS = {"pid": PID, "lqr": LQR, "smc-fixed": SMC_FIXED, "smc-adaptive": SMC_ADAPTIVE}


def zoh_matrices(J, ts):
    """Φ (4×4) and Γ (4) of one sample with v held."""
    m = numpy_loop
    A = np.array([[0.0, 1.0, 0.0, 0.0],
                  [0.0, 0.0, m.KT / J, 0.0],
                  [0.0, -m.KM / m.L, -m.R / m.L, 0.0],
                  [0.0, 0.0, 1.0, 0.0]])
    b = np.array([0.0, 0.0, 1.0 / m.L, 0.0])
    M = np.zeros((5, 5))
    M[:4, :4], M[:4, 4] = A, b
    E = scipy.linalg.expm(M * ts)
    return np.ascontiguousarray(E[:4, :4]), np.ascontiguousarray(E[:4, 4])


@njit(cache=False, fastmath=False)
def run_loop(kind, gains, rls0, phi_m, gamma, ref_kind, ref_a, ref_w, n, ts, v_max, km, r_ohm, an, bn):
    """One run; returns (rms_error_deg, max_abs_error_deg, energy_paper_j, energy_electrical_j)."""
    x0 = x1 = x2 = x3 = 0.0
    v_prev = 0.0
    integral = 0.0
    # RLS state (docs/model.md §5): θ̂ = [Â, B̂], diagonal P, per-parameter forgetting
    lam0, lam1 = rls0[0], rls0[1]
    th0, th1 = rls0[2], rls0[3]
    p0, p1 = rls0[4], rls0[5]
    pmax0, pmax1 = p0, p1
    b_min = rls0[6]
    prev_w = 0.0
    have_prev = False
    sum_sq = 0.0
    max_abs = 0.0
    e_paper = 0.0
    e_el = 0.0
    for k in range(n):
        t = k * ts
        theta_m, w_m = x0, x1
        if ref_kind == 0:
            rd, wd, ad = ref_a * t, ref_a, 0.0
        else:
            s, c = math.sin(ref_w * t), math.cos(ref_w * t)
            rd, wd, ad = ref_a * s, ref_a * ref_w * c, -ref_a * ref_w * ref_w * s
        e1 = rd - theta_m
        e2 = wd - w_m
        if kind == PID:
            integral += e1 * ts
            v_cmd = gains[0] * e1 + gains[2] * e2 + gains[1] * integral
        elif kind == LQR:
            v_cmd = -(gains[0] * e1 + gains[1] * e2) + (an * wd + ad) / bn
        else:
            if have_prev:
                f0 = -prev_w * ts
                f1 = v_prev * ts
                y = w_m - prev_w
                g0 = p0 * f0 / (lam0 + f0 * f0 * p0)
                g1 = p1 * f1 / (lam1 + f1 * f1 * p1)
                q0 = min((1.0 - g0 * f0) * p0 / lam0, pmax0)
                q1 = min((1.0 - g1 * f1) * p1 / lam1, pmax1)
                m12 = g0 * f1
                m21 = g1 * f0
                det = 1.0 - m12 * m21
                if det >= 1e-6:
                    r0 = th0 + g0 * (y - f0 * th0)
                    r1 = th1 + g1 * (y - f1 * th1)
                    th0 = (r0 - m12 * r1) / det
                    th1 = (r1 - m21 * r0) / det
                    p0, p1 = q0, q1
            prev_w = w_m
            have_prev = True
            b = max(th1, b_min)
            sigma = e2 + gains[0] * e1
            if kind == SMC_ADAPTIVE:
                rho = max((1.0 + gains[1]) * abs(ad + th0 * w_m) + gains[2] / 2.0, gains[3])
            else:
                rho = gains[1]
            sgn = 1.0 if sigma > 0.0 else (-1.0 if sigma < 0.0 else 0.0)
            v_cmd = (gains[0] * e2 + rho * sgn) / b
        if math.isfinite(v_cmd):
            v = min(max(v_cmd, -v_max), v_max)
        else:
            v = 0.0
        err = rd - x0
        sum_sq += err * err
        max_abs = max(max_abs, abs(err))
        e_paper += v * (v - km * w_m) / r_ohm * ts
        y0 = phi_m[0, 0] * x0 + phi_m[0, 1] * x1 + phi_m[0, 2] * x2 + gamma[0] * v
        y1 = phi_m[1, 0] * x0 + phi_m[1, 1] * x1 + phi_m[1, 2] * x2 + gamma[1] * v
        y2 = phi_m[2, 0] * x0 + phi_m[2, 1] * x1 + phi_m[2, 2] * x2 + gamma[2] * v
        y3 = phi_m[3, 0] * x0 + phi_m[3, 1] * x1 + phi_m[3, 2] * x2 + x3 + gamma[3] * v
        e_el += v * (y3 - x3)
        x0, x1, x2, x3 = y0, y1, y2, y3
        v_prev = v
    deg = 180.0 / math.pi
    return math.sqrt(sum_sq / n) * deg, max_abs * deg, e_paper, e_el


def prepare(scenario, controller, duration_s):
    """The arguments of run_loop for one run of a case file's controller."""
    m = numpy_loop
    disk = scenario["plant"]["attachment"] == "disk"
    J = m.J_ROTOR + m.J_HUB + (m.J_DISK if disk else 0.0)
    phi_m, gamma = zoh_matrices(J, m.TS)
    kind = KINDS[controller["type"]]
    rls0 = np.zeros(7)
    if kind == PID:
        gains = np.array([controller["kp"], controller["ki"], controller["kd"], 0.0])
    elif kind == LQR:
        gains = np.append(m.lqr_gain(controller["q"], controller["r_weight"]), [0.0, 0.0])
    else:
        est = controller["estimator"]
        rls0 = np.array([*est["forgetting"], *est["initial_estimate"], *est["initial_covariance"], est["b_min"]],
                        dtype=float)
        if kind == SMC_ADAPTIVE:
            gains = np.array([controller["c"], controller["r"], controller["alpha"], controller["rho_min"]])
        else:
            gains = np.array([controller["c"], controller["rho"], 0.0, 0.0])
    ref = scenario["reference"]
    if ref["type"] == "ramp":
        ref_kind, ref_a, ref_w = 0, ref["slope_rad_per_s"], 0.0
    else:
        ref_kind, ref_a, ref_w = 1, ref["amplitude_rad"], 2 * math.pi * ref["frequency_hz"]
    an, bn = m.nominal_model()
    n = int(duration_s / m.TS + 0.5)
    return (kind, gains, rls0, phi_m, gamma, ref_kind, ref_a, ref_w, n, m.TS, m.V_MAX, m.KM, m.R, an, bn)


def run_all(duration_s, repeat=5):
    """(runs, best wall time of the sixteen in seconds), after one compile run."""
    prepared = []
    for case, scenario in numpy_loop.load_cases():
        for controller in scenario["controller"]:
            prepared.append((case, controller["name"], prepare(scenario, controller, duration_s)))
    for _, _, args in prepared:  # JIT compile (one signature), outside the timing
        run_loop(*args[:8], 10, *args[9:])
    best = math.inf
    for _ in range(repeat):
        start = time.perf_counter()
        figures = [run_loop(*args) for _, _, args in prepared]
        best = min(best, time.perf_counter() - start)
    names = ["rms_error_deg", "max_abs_error_deg", "energy_paper_j", "energy_electrical_j"]
    runs = [{"case": case, "controller": ctl, **dict(zip(names, f))} for (case, ctl, _), f in zip(prepared, figures)]
    return runs, best


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--duration", type=float, default=10.0, help="seconds per run (default 10)")
    ap.add_argument("--repeat", type=int, default=20, help="best of this many timed repetitions (default 20)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    runs, wall = run_all(args.duration, args.repeat)
    if args.json:
        print(json.dumps({"duration_s": args.duration, "wall_s_best": wall, "runs": runs}, indent=1))
    else:
        for r in runs:
            print(f"{r['case']} {r['controller']:<13} rms {r['rms_error_deg']:.6g} deg  E_el {r['energy_electrical_j']:.6g} J")
        print(f"sixteen runs, best of {args.repeat}: {wall * 1e3:.3f} ms")


if __name__ == "__main__":
    main()
