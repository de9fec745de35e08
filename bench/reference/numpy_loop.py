"""Plain NumPy implementation of dcservo's loop (docs/model.md §4), written the
way a user would: one Python iteration per sample, the plant integrated by
RK4 with 10 substeps on a NumPy state vector [θ, ω, i, ∫v·i dt].

Sixteen paper runs: the cases of scenarios/paper/*.toml (Table 5: attachment,
reference, each controller's gains, read from the files) × their four
controllers, ideal sensor, Ts = 1 ms. Figures: rms_error_deg,
max_abs_error_deg, energy_paper_j (Eq. 40), energy_electrical_j.

    /usr/bin/python3 bench/reference/numpy_loop.py [--duration S] [--json]
"""
import argparse
import json
import math
import time
import tomllib
from pathlib import Path

import numpy as np

# Plant (docs/model.md §1, qube-servo-2)
R, L, KT, KM = 8.4, 1.16e-3, 0.042, 0.042
J_ROTOR = 4.0e-6
J_HUB = 0.5 * 0.0106 * 0.0111 ** 2
J_DISK = 0.5 * 0.053 * 0.0248 ** 2
V_MAX = 5.0
TS = 1e-3
SUBSTEPS = 10

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios" / "paper"


def load_cases():
    """(id, scenario as a dict) for every paper case file."""
    out = []
    for path in sorted(SCENARIOS.glob("*.toml")):
        with open(path, "rb") as f:
            out.append((path.stem, tomllib.load(f)))
    return out


def plant_derivative(x, v, J):
    theta, omega, i, _ = x
    return np.array([omega, KT * i / J, (v - R * i - KM * omega) / L, v * i])


def rk4_step(x, v, J, h):
    k1 = plant_derivative(x, v, J)
    k2 = plant_derivative(x + 0.5 * h * k1, v, J)
    k3 = plant_derivative(x + 0.5 * h * k2, v, J)
    k4 = plant_derivative(x + h * k3, v, J)
    return x + h / 6.0 * (k1 + 2.0 * (k2 + k3) + k4)


def reference(ref, t):
    if ref["type"] == "ramp":
        s = ref["slope_rad_per_s"]
        return s * t, s, 0.0
    a, w = ref["amplitude_rad"], 2 * math.pi * ref["frequency_hz"]
    return a * math.sin(w * t), a * w * math.cos(w * t), -a * w * w * math.sin(w * t)


def nominal_model():
    jn = J_ROTOR + J_HUB
    return KT * KM / (jn * R), KT / (jn * R)


def lqr_gain(q, r):
    """K for A_e = [0 1; 0 −A_n], B_e = [0; −B_n] from the stable invariant subspace of the Hamiltonian."""
    an, bn = nominal_model()
    A = np.array([[0.0, 1.0], [0.0, -an]])
    B = np.array([[0.0], [-bn]])
    Q = np.diag(q)
    H = np.block([[A, -B @ B.T / r], [-Q, -A.T]])
    w, V = np.linalg.eig(H)
    stable = V[:, w.real < 0]
    X = np.real(stable[2:, :] @ np.linalg.inv(stable[:2, :]))
    return (B.T @ X / r).ravel()


class Rls:
    """Multiple forgetting factors, Eqs. 5–15 (docs/model.md §5) with its guards."""

    def __init__(self, est):
        self.lam = np.array(est["forgetting"], dtype=float)
        self.theta = np.array(est["initial_estimate"], dtype=float)
        self.P = np.array(est["initial_covariance"], dtype=float)
        self.P_max = self.P.copy()
        self.prev_w = None

    def update(self, w, v_prev, ts):
        if self.prev_w is None:
            self.prev_w = w
            return
        phi = np.array([-self.prev_w * ts, v_prev * ts])
        y = w - self.prev_w
        self.prev_w = w
        gain = self.P * phi / (self.lam + phi * phi * self.P)
        P_next = np.minimum((1.0 - gain * phi) * self.P / self.lam, self.P_max)
        m12, m21 = gain[0] * phi[1], gain[1] * phi[0]
        det = 1.0 - m12 * m21
        if not (det >= 1e-6):
            return
        rhs = self.theta + gain * (y - phi * self.theta)
        self.theta = np.array([(rhs[0] - m12 * rhs[1]) / det, (rhs[1] - m21 * rhs[0]) / det])
        self.P = P_next


def make_controller(spec):
    """The control law of one [[controller]] table (its keys as written in the case file)."""
    if spec["type"] == "pid":
        state = {"I": 0.0}
        kp, ki, kd = spec["kp"], spec["ki"], spec["kd"]

        def pid(theta_m, w_m, ref, v_prev):
            e1, e2 = ref[0] - theta_m, ref[1] - w_m
            state["I"] += e1 * TS
            return kp * e1 + kd * e2 + ki * state["I"]
        return pid
    if spec["type"] == "lqr":
        K = lqr_gain(spec["q"], spec["r_weight"])
        an, bn = nominal_model()

        def lqr(theta_m, w_m, ref, v_prev):
            e = np.array([ref[0] - theta_m, ref[1] - w_m])
            return -(K[0] * e[0] + K[1] * e[1]) + (an * ref[1] + ref[2]) / bn
        return lqr
    rls = Rls(spec["estimator"])
    adaptive = spec["type"] == "smc-adaptive"
    c, b_min = spec["c"], spec["estimator"]["b_min"]

    def smc(theta_m, w_m, ref, v_prev):
        rls.update(w_m, v_prev, TS)
        a_hat, b_hat = rls.theta
        b = max(b_hat, b_min)
        e1, e2 = ref[0] - theta_m, ref[1] - w_m
        sigma = e2 + c * e1
        if adaptive:
            rho = max((1.0 + spec["r"]) * abs(ref[2] + a_hat * w_m) + spec["alpha"] / 2.0, spec["rho_min"])
        else:
            rho = spec["rho"]
        return (c * e2 + rho * np.sign(sigma)) / b
    return smc


def run(scenario, controller, duration_s):
    disk = scenario["plant"]["attachment"] == "disk"
    ref_spec = scenario["reference"]
    J = J_ROTOR + J_HUB + (J_DISK if disk else 0.0)
    law = make_controller(controller)
    n = int(duration_s / TS + 0.5)
    x = np.zeros(4)
    v_prev = 0.0
    sum_sq, max_abs, energy_paper = 0.0, 0.0, 0.0
    h = TS / SUBSTEPS
    for k in range(n):
        t = k * TS
        theta_m, w_m = x[0], x[1]                      # 1. ideal sensor
        ref = reference(ref_spec, t)                   # 3. reference
        v_cmd = law(theta_m, w_m, ref, v_prev)         # 2.+4. estimator inside, law
        v = float(np.clip(v_cmd, -V_MAX, V_MAX)) if np.isfinite(v_cmd) else 0.0
        err = ref[0] - x[0]
        sum_sq += err * err
        max_abs = max(max_abs, abs(err))
        energy_paper += v * (v - KM * w_m) / R * TS
        for _ in range(SUBSTEPS):                      # 5. hold v, integrate
            x = rk4_step(x, v, J, h)
        v_prev = v
    deg = 180.0 / math.pi
    return {"rms_error_deg": math.sqrt(sum_sq / n) * deg, "max_abs_error_deg": max_abs * deg,
            "energy_paper_j": energy_paper, "energy_electrical_j": float(x[3])}


def run_all(duration_s):
    out = []
    for case, scenario in load_cases():
        for controller in scenario["controller"]:
            figures = run(scenario, controller, duration_s)
            out.append({"case": case, "controller": controller["name"], **figures})
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--duration", type=float, default=10.0, help="seconds per run (default 10)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    start = time.perf_counter()
    runs = run_all(args.duration)
    wall = time.perf_counter() - start
    if args.json:
        print(json.dumps({"duration_s": args.duration, "wall_s": wall, "runs": runs}, indent=1))
    else:
        for r in runs:
            print(f"{r['case']} {r['controller']:<13} rms {r['rms_error_deg']:.6g} deg  E_el {r['energy_electrical_j']:.6g} J")
        print(f"wall {wall:.2f} s")


if __name__ == "__main__":
    main()
