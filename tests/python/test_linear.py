"""dcservo.linear: loops, margins and closed-loop poles against closed forms (docs/model.md §8a)."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

import dcservo
from dcservo import linear

from conftest import SOURCE_DIR, run_module

pytest.importorskip("scipy")


def first_order(plant):
    """A, B of θ̈ = −A θ̇ + B v (Eq. 4) from the parameters, written out here."""
    R, kt, km, J = plant.resistance_ohm, plant.torque_constant_nm_per_a, plant.backemf_constant_v_s_per_rad, plant.inertia_kgm2
    return kt * km / (R * J), kt / (J * R)


@pytest.mark.parametrize("kp, kd", [(5.5, 0.25), (20.0, 0.05), (1.0, 0.0)])
def test_pd_on_first_order_model_matches_the_closed_form(kp, kd):
    plant = dcservo.qube_servo_2()
    A, B = first_order(plant)
    L = linear.loop({"type": "pid", "kp": kp, "ki": 0.0, "kd": kd}, plant, inductance=False)
    m = linear.margins(L)
    # |L(jω)|² = 1 with L = B (k_p + k_d s)/(s (s + A)):  ω⁴ + (A² − B² k_d²) ω² − B² k_p² = 0
    p = A * A - B * B * kd * kd
    wc = math.sqrt((-p + math.sqrt(p * p + 4 * B * B * kp * kp)) / 2)
    pm = 90.0 + math.degrees(math.atan2(kd * wc, kp)) - math.degrees(math.atan(wc / A))
    assert m.gain_crossover_rad_per_s == pytest.approx(wc, rel=1e-9, abs=1e-6)
    assert m.phase_margin_deg == pytest.approx(pm, abs=1e-6)
    assert m.gain_crossovers_rad_per_s == pytest.approx([wc], rel=1e-9)
    # a second-order loop never reaches −180°: no phase crossover, infinite gain margin
    assert m.gain_margin == math.inf and m.phase_crossovers_rad_per_s == []
    # closed loop: s² + (A + B k_d) s + B k_p
    assert np.allclose(np.sort_complex(m.poles), np.sort_complex(np.roots([1.0, A + B * kd, B * kp])), rtol=1e-9)
    assert m.stable


def test_pid_closed_loop_poles_are_the_roots_of_the_characteristic_polynomial():
    plant = dcservo.qube_servo_2("disk")
    kp, ki, kd = 5.5, 10.0, 0.25
    A, B = first_order(plant)
    poles = linear.closed_loop_poles(linear.loop({"type": "pid", "kp": kp, "ki": ki, "kd": kd}, plant, inductance=False))
    assert np.allclose(poles, np.sort_complex(np.roots([1.0, A + B * kd, B * kp, B * ki])), rtol=1e-9)
    # with L: s² ((J s + b)(L s + R) + k_t k_m) + k_t (k_d s² + k_p s + k_i) = 0
    R, Lh, kt, km, J = (plant.resistance_ohm, plant.inductance_h, plant.torque_constant_nm_per_a,
                        plant.backemf_constant_v_s_per_rad, plant.inertia_kgm2)
    char = np.polyadd(np.polymul([1.0, 0.0, 0.0], np.polyadd(np.polymul([J, 0.0], [Lh, R]), [kt * km])),
                      kt * np.array([kd, kp, ki]))
    poles = linear.closed_loop_poles(linear.loop({"type": "pid", "kp": kp, "ki": ki, "kd": kd}, plant))
    assert np.allclose(poles, np.sort_complex(np.roots(char)), rtol=1e-8)


def test_third_order_loop_has_the_phase_crossover_of_the_closed_form():
    # P with L, proportional gain: L = k_p k_t / (s (J L s² + R J s + k_t k_m)) (b = 0) reaches −180°
    # where J L ω² = k_t k_m, and there |L| = k_p k_t L / (R J ... ) → gain margin k_t k_m R J/(k_p k_t L k_t k_m)·...
    plant = dcservo.qube_servo_2()
    R, Lh, kt, km, J = (plant.resistance_ohm, plant.inductance_h, plant.torque_constant_nm_per_a,
                        plant.backemf_constant_v_s_per_rad, plant.inertia_kgm2)
    kp = 5.0
    m = linear.margins(linear.loop({"type": "pid", "kp": kp, "ki": 0.0, "kd": 0.0}, plant))
    w180 = math.sqrt(kt * km / (J * Lh))
    # at ω_180 the denominator is s·(R J s) with s = jω: |L| = k_p k_t / (R J ω²)
    gm = R * J * w180 ** 2 / (kp * kt)
    assert m.phase_crossover_rad_per_s == pytest.approx(w180, rel=1e-9)
    assert m.gain_margin == pytest.approx(gm, rel=1e-9)
    # the closed loop is stable exactly while the gain is below the margin (Routh)
    assert m.stable == (gm > 1)
    unstable = linear.margins(linear.loop({"type": "pid", "kp": kp * gm * 1.01, "ki": 0.0, "kd": 0.0}, plant))
    assert not unstable.stable


def test_lqr_loop_has_the_guaranteed_margins_on_its_design_model():
    for q, r in [((1000.0, 1.0), 1.0), ((10.0, 0.1), 0.5), ((1e5, 10.0), 2.0)]:
        c = dcservo.LqrController(q=q, r_weight=r)
        L = linear.lqr_design_loop(c)
        m = linear.margins(L)
        assert m.phase_margin_deg >= 60.0 - 1e-9
        assert m.gain_margin == math.inf
        # Kalman's inequality behind both: |1 + L(jω)| ≥ 1 at every frequency
        _, h = __import__("scipy").signal.freqresp(L, w=linear.frequency_grid(L, 50))
        assert np.min(np.abs(1 + h)) >= 1 - 1e-9
        # the closed-loop poles are those of A_e − B_e K
        Ae = np.array([[0.0, 1.0], [0.0, -c.nominal_a_per_s]])
        Be = np.array([[0.0], [-c.nominal_b_rad_per_s2_per_v]])
        assert np.allclose(m.poles, np.sort_complex(np.linalg.eigvals(Ae - Be @ np.array([c.gain]))), rtol=1e-9)


def test_lqr_loop_on_the_nominal_plant_without_l_is_its_design_loop():
    c = dcservo.LqrController()
    a = linear.margins(linear.loop(c, dcservo.qube_servo_2(), inductance=False))
    b = linear.margins(linear.lqr_design_loop(c))
    assert a.phase_margin_deg == pytest.approx(b.phase_margin_deg, abs=1e-9)
    assert a.gain_crossover_rad_per_s == pytest.approx(b.gain_crossover_rad_per_s, rel=1e-9)


def test_bode_and_nyquist_return_figures():
    from matplotlib.figure import Figure
    L = linear.loop({"type": "pid", "kp": 5.5, "ki": 10.0, "kd": 0.25})
    assert isinstance(linear.bode(L), Figure)
    assert isinstance(linear.nyquist(L), Figure)
    fig = Figure()
    axes = fig.subplots(2, 1)
    assert linear.bode(L, ax=axes) is fig
    with pytest.raises(ValueError, match="pair of axes"):
        linear.bode(L, ax=axes[0])


def test_analyze_lists_the_linear_controllers_of_a_paper_case():
    result = linear.analyze(SOURCE_DIR / "scenarios" / "paper" / "case-2-2.toml")
    assert [c["name"] for c in result] == ["lqr", "pid"]
    assert [r["model"] for r in result[0]["models"]] == ["plant", "plant, L = 0", "LQR design model"]
    for c in result:
        for r in c["models"]:
            assert r["margins"]["stable"]
            assert r["margins"]["phase_margin_deg"] > 0


def test_analyze_command(tmp_path):
    path = SOURCE_DIR / "scenarios" / "paper" / "case-1-1.toml"
    proc = run_module("dcservo", "analyze", str(path), "--json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert [c["type"] for c in data["controllers"]] == ["lqr", "pid"]
    text = run_module("dcservo", "analyze", str(path))
    assert text.returncode == 0 and "PM [°]" in text.stdout and "lqr (lqr" in text.stdout
    missing = run_module("dcservo", "analyze", str(tmp_path / "nope.toml"))
    assert missing.returncode == 2 and "nope.toml" in missing.stderr


def test_the_cli_runs_the_python_analysis(cli):
    import sys
    from conftest import PACKAGE_PARENT, run_cli
    path = SOURCE_DIR / "scenarios" / "paper" / "case-2-1.toml"
    env = {"DCSERVO_PYTHON_PATH": str(PACKAGE_PARENT), "PYTHONDONTWRITEBYTECODE": "1"}
    proc = run_cli(cli, "analyze", str(path), "--json", "--python", sys.executable, env=env)
    assert json.loads(proc.stdout)["controllers"] == json.loads(
        run_module("dcservo", "analyze", str(path), "--json").stdout)["controllers"]
    bad = run_cli(cli, "analyze", str(path) + ".missing", "--python", sys.executable, env=env, check=False)
    assert bad.returncode == 2


def test_a_compliant_drive_tends_to_the_rigid_margins_and_its_poles_are_the_closed_loop_eigenvalues():
    plant = dcservo.qube_servo_2("disk")
    jm = 0.5 * plant.inertia_kgm2
    pid = {"type": "pid", "kp": 5.5, "ki": 10.0, "kd": 0.25}
    rigid = linear.margins(linear.loop(pid, plant))
    stiff = linear.margins(linear.loop(pid, plant, compliance=dcservo.Compliance(
        motor_side_inertia_kgm2=jm, stiffness_nm_per_rad=1e6, damping_nm_s_per_rad=1e-3)))
    assert stiff.gain_crossover_rad_per_s == pytest.approx(rigid.gain_crossover_rad_per_s, rel=1e-4)
    assert stiff.phase_margin_deg == pytest.approx(rigid.phase_margin_deg, abs=1e-2)
    # A soft shaft (resonance ≈ 300 rad/s): the LQR loop's closed-loop poles are the eigenvalues
    # of A − B K on (θ_l, ω_l), computed here without any transfer function.
    soft = dcservo.Compliance(motor_side_inertia_kgm2=jm, stiffness_nm_per_rad=0.5, damping_nm_s_per_rad=1e-5)
    k = (-31.62, -0.91)
    m = linear.margins(linear.loop({"type": "lqr", "gain": k}, plant, compliance=soft))
    A, B, _, _ = dcservo.state_space(plant, compliance=soft)
    F = np.zeros((1, 5)); F[0, :2] = [-k[0], -k[1]]
    expected = np.sort_complex(np.linalg.eigvals(A - B @ F))
    assert np.allclose(np.sort_complex(m.poles), expected, rtol=1e-6, atol=1e-6)
    # without L the current is eliminated: the loop still closes on four states
    m0 = linear.margins(linear.loop(pid, plant, inductance=False, compliance=soft))
    assert len(m0.poles) == 5  # four states and the PID's integrator


def test_analyze_takes_a_compliant_drive_on_its_two_mass_model():
    base = {"duration_s": 1.0, "plant": {"preset": "srv02-high-gear", "attachment": "disk"},
            "controller": [{"type": "pid", "kp": 40.0, "ki": 0.0, "kd": 1.0}]}
    rigid = linear.analyze(base)[0]["models"][0]["margins"]
    soft = dict(base, plant=dict(base["plant"], gear_stiffness_nm_per_rad=2.0))
    two_mass = linear.analyze(soft)[0]["models"][0]["margins"]
    assert len(two_mass["poles"]) == len(rigid["poles"]) + 2  # the shaft's two states
    assert two_mass["phase_margin_deg"] != pytest.approx(rigid["phase_margin_deg"], abs=1e-3)
