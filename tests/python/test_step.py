"""Step-level classes: physics and invariants, and a hand-written loop that reproduces dcservo.run."""
from __future__ import annotations

import math

import numpy as np
import pytest

import dcservo


def hand_loop(controller, sensor, reference, seconds, ts=1e-3, attachment="none"):
    """docs/model.md §4, one sample at a time, as a user would write it around hardware."""
    motor = dcservo.DcMotor(dcservo.qube_servo_2(attachment), substeps=10)
    v_prev, out = 0.0, {"voltage_v": [], "theta_rad": [], "rho": [], "a_hat_per_s": [], "sigma": []}
    for k in range(int(round(seconds / ts))):
        t = k * ts
        m = sensor.sample(motor.state, ts)                       # 1. read the sensor
        ref = reference.evaluate(t)                              # 3. reference at t_k
        command = controller.update(m, ref, v_prev, ts)          # 2.+4. estimator and law
        v = dcservo.limit_voltage(command, 5.0).voltage_v        # 4. clamp
        out["theta_rad"].append(motor.angle_rad)
        out["voltage_v"].append(v)
        sig = controller.signals()
        out["rho"].append(sig["rho"])
        out["a_hat_per_s"].append(sig["a_hat_per_s"])
        out["sigma"].append(sig["sigma"])
        motor.step(v, ts)                                        # 5. hold v over the period
        v_prev = v
    return {k: np.array(x) for k, x in out.items()}


@pytest.mark.parametrize("sensor_model", ["ideal", "encoder"])
def test_hand_written_loop_reproduces_run_exactly(sensor_model):
    scenario = {"duration_s": 1.0, "integrator": "rk4",  # DcMotor(substeps=10) below is RK4
                "plant": {"attachment": "disk"}, "sensor": {"model": sensor_model},
                "reference": {"type": "sine"},
                "controller": [{"type": "smc-adaptive"}, {"type": "smc-fixed"}, {"type": "pid"}, {"type": "lqr"}]}
    results = dcservo.run(scenario)
    make_sensor = dcservo.IdealSensor if sensor_model == "ideal" else dcservo.EncoderSensor
    controllers = [dcservo.SlidingModeController(type="smc-adaptive"), dcservo.SlidingModeController(type="smc-fixed"),
                   dcservo.PidController(), dcservo.LqrController()]
    for controller, r in zip(controllers, results):
        mine = hand_loop(controller, make_sensor(), dcservo.Reference.sine(), 1.0, attachment="disk")
        for key in ("voltage_v", "theta_rad", "rho", "a_hat_per_s", "sigma"):
            np.testing.assert_array_equal(mine[key], r.signals[key], err_msg=f"{r.name} {key}")


# Keys of a sliding mode [[controller]] table away from the defaults: every one reaches the law.
SMC_TABLES = [
    {"type": "smc-adaptive", "c": 14.0, "r": 0.8, "alpha": 35.0, "rho_min": 12.0,
     "estimator": {"forgetting": [0.99, 0.998], "initial_estimate": [3.0, 150.0], "b_min": 20.0}},
    {"type": "smc-adaptive", "reaching": "aware", "reaching_time_s": 0.05, "estimator": {"method": "robust"}},
    {"type": "smc-fixed", "c": 25.0, "rho": 120.0, "estimator": {"initial_covariance": [1e3, 1e6], "b_max": 400.0}},
]


@pytest.mark.filterwarnings("ignore::dcservo.errors.DcservoWarning")  # the estimate-off and saturation notes of run
@pytest.mark.parametrize("table", SMC_TABLES, ids=["adaptive-paper", "adaptive-robust-aware", "fixed"])
def test_one_sliding_mode_api_stepped_by_hand_reproduces_run(table):
    """SlidingModeController(**keys) from a [[controller]] table's keys, stepped by hand, gives
    dcservo.run's voltage column for that table bit for bit; dcservo.controller(**keys) is the same class."""
    scenario = {"duration_s": 0.4, "integrator": "rk4", "plant": {"attachment": "disk"},
                "sensor": {"model": "encoder"}, "reference": {"type": "sine"}, "controller": [table]}
    run = dcservo.run(scenario)[0].signals
    by_class = dcservo.SlidingModeController(**table)
    by_keys = dcservo.controller(table)
    assert type(by_keys) is type(by_class) is dcservo.SlidingModeController
    assert by_class.type == table["type"]
    assert by_class.estimator_method == table["estimator"].get("method", "paper")
    for c in (by_class, by_keys):
        mine = hand_loop(c, dcservo.EncoderSensor(), dcservo.Reference.sine(), 0.4, attachment="disk")
        assert len(mine["voltage_v"]) == 400
        for key in ("voltage_v", "theta_rad", "rho", "a_hat_per_s", "sigma"):
            np.testing.assert_array_equal(mine[key], run[key], err_msg=f"{table} {key}")
    assert np.ptp(run["voltage_v"]) > 1.0  # a loop that moves, not a constant column


def test_the_old_sliding_mode_keywords_name_their_new_spelling():
    with pytest.raises(dcservo.ConfigError, match=r"mode='adaptive'\) is renamed: SlidingModeController\(type='smc-adaptive'\)"):
        dcservo.SlidingModeController(mode="adaptive")
    with pytest.raises(dcservo.ConfigError, match=r"estimator=\{'forgetting': \.\.\.\}"):
        dcservo.SlidingModeController(forgetting=(0.99, 0.99))
    with pytest.raises(dcservo.ConfigError, match="b_min"):
        dcservo.SlidingModeController(type="smc-fixed", b_min=2.0)
    with pytest.raises(dcservo.ConfigError, match=r"dcservo.controller\(type=\.\.\.\) builds any controller"):
        dcservo.SlidingModeController(type="pid")
    with pytest.raises(ValueError, match="keywords only"):
        dcservo.SlidingModeController("adaptive")
    with pytest.raises(AttributeError, match=r"\.type"):
        dcservo.SlidingModeController().mode
    assert dcservo.SlidingModeController(type="smc-fixed", estimator={"b_min": 2.0}).type == "smc-fixed"


def test_reset_repeats_the_run():
    smc = dcservo.SlidingModeController()
    a = hand_loop(smc, dcservo.EncoderSensor(), dcservo.Reference.ramp(), 0.3)
    smc.reset()
    b = hand_loop(smc, dcservo.EncoderSensor(), dcservo.Reference.ramp(), 0.3)
    np.testing.assert_array_equal(a["voltage_v"], b["voltage_v"])
    assert math.isnan(dcservo.PidController().signals()["e1_rad"])


def test_motor_reaches_the_first_order_steady_state():
    p = dcservo.qube_servo_2("disk")
    assert p.first_order_a_per_s == pytest.approx(10.02, abs=0.01)
    assert p.first_order_b_rad_per_s2_per_v == pytest.approx(238.6, abs=0.1)
    motor = dcservo.DcMotor(p)
    for _ in range(3000):
        motor.step(1.0, 1e-3)
    # ω̇ + Aω = Bv → ω_ss = B/A · v = v / k_m
    assert motor.velocity_rad_per_s == pytest.approx(1.0 / p.backemf_constant_v_s_per_rad, rel=1e-3)
    e = motor.energy
    assert e.electrical_j == pytest.approx(e.resistive_j + motor.stored_energy_j(), rel=1e-4)  # RK4 on the integrals
    motor.reset()
    assert motor.state.velocity_rad_per_s == 0.0 and motor.energy.electrical_j == 0.0


def test_rls_converges_on_the_discrete_model():
    a_true, b_true, ts = 45.0, 1075.0, 1e-3
    rng = np.random.default_rng(7)
    rls = dcservo.RlsEstimator()
    w, v_prev = 0.0, 0.0
    for _ in range(5000):
        w = w + ts * (-a_true * w + b_true * v_prev)
        rls.update(w, v_prev, ts)
        v_prev = float(rng.uniform(-2, 2))
    a, b = rls.estimate
    assert a == pytest.approx(a_true, rel=0.01) and b == pytest.approx(b_true, rel=0.01)
    assert all(0 < p <= cap for p, cap in zip(rls.covariance, (1e4, 1e8)))
    rls.reset()
    assert rls.estimate == (1.0, 100.0)


def test_sliding_mode_signals_follow_the_law():
    smc = dcservo.SlidingModeController(type="smc-adaptive", c=20.0, r=0.5, alpha=20.0, rho_min=20.0)
    m = dcservo.Measurement(angle_rad=0.1, velocity_rad_per_s=2.0)
    ref = dcservo.ReferenceSample(0.3, 1.0, 50.0)
    v = smc.update(m, ref, 0.0, 1e-3)
    e1, e2 = 0.3 - 0.1, 1.0 - 2.0
    assert smc.e1_rad == pytest.approx(e1) and smc.e2_rad_per_s == pytest.approx(e2)
    assert smc.sigma == pytest.approx(e2 + 20.0 * e1)
    d = 50.0 + smc.a_hat_per_s * 2.0
    assert smc.rho == pytest.approx(max(1.5 * abs(d) + 10.0, 20.0))
    assert v == pytest.approx((20.0 * e2 + smc.rho * math.copysign(1.0, smc.sigma)) / smc.b_for_control)
    fixed = dcservo.SlidingModeController(type="smc-fixed", rho=200.0)
    fixed.update(m, ref)
    assert fixed.rho == 200.0 and fixed.type == "smc-fixed"


def test_pid_lqr_and_limiter():
    pid = dcservo.PidController(kp=2.0, ki=10.0, kd=0.5)
    v = pid.update(dcservo.Measurement(0.0, 0.0), dcservo.ReferenceSample(1.0, 2.0, 0.0), 0.0, 1e-3)
    assert v == pytest.approx(2.0 * 1.0 + 0.5 * 2.0 + 10.0 * 1e-3)
    assert pid.integral == pytest.approx(1e-3)
    k = dcservo.LqrController().gain
    assert k[0] == pytest.approx(-31.62, abs=0.01) and k[1] == pytest.approx(-0.988, abs=0.001)
    assert dcservo.nominal_lqr_gain() == k
    lim = dcservo.limit_voltage(7.0, 5.0)
    assert lim.voltage_v == 5.0 and lim.saturated
    nan = dcservo.limit_voltage(float("nan"), 5.0)
    assert nan.voltage_v == 0.0 and nan.non_finite_command


def test_reference_derivatives_and_encoder_quantisation():
    ref = dcservo.Reference.sine(1.0, 0.5) + dcservo.Reference.ramp(0.2, start_s=1.0)
    h = 1e-6
    for t in (0.3, 1.7):
        r0, rp, rm = ref(t), ref(t + h), ref(t - h)
        assert r0.velocity_rad_per_s == pytest.approx((rp.angle_rad - rm.angle_rad) / (2 * h), rel=1e-6)
        assert r0.acceleration_rad_per_s2 == pytest.approx(
            (rp.velocity_rad_per_s - rm.velocity_rad_per_s) / (2 * h), rel=1e-5)
    enc = dcservo.EncoderSensor(counts_per_rev=2048)
    q = enc.count_size_rad
    assert q == pytest.approx(2 * math.pi / 2048)
    m = enc.sample(dcservo.MotorState(angle_rad=10.3 * q), 1e-3)
    assert m.angle_rad == pytest.approx(10 * q) and m.velocity_rad_per_s == 0.0


def test_stick_slip_friction_from_python_is_the_exact_plant():
    """The Python DcMotor is the C++ plant: stick-slip by default, exact with integrator="exact-zoh"."""
    p = dcservo.qube_servo_2("disk")
    p.coulomb_friction_nm = 3e-3
    p.static_friction_nm = 4e-3
    assert p.friction_model == "stick-slip"
    motor = dcservo.DcMotor(p, integrator="exact-zoh")
    v_hold = 0.9 * p.static_friction_nm * p.resistance_ohm / p.torque_constant_nm_per_a
    for _ in range(5000):
        motor.step(v_hold, 1e-3)  # driving torque below τ_s: stuck, exactly
    assert motor.uses_exact_zoh  # the coefficients are prepared at the first step's period
    assert motor.angle_rad == 0.0 and motor.velocity_rad_per_s == 0.0
    for _ in range(500):
        motor.step(3.0, 1e-3)
    assert motor.velocity_rad_per_s > 0.0
    e = motor.energy
    balance = e.electrical_j - e.resistive_j - e.friction_j - e.load_j - motor.stored_energy_j()
    assert abs(balance) <= 1e-9 * e.electrical_j
    with pytest.raises(Exception):
        p.friction_model = "sticky"


def test_pid_anti_windup_takes_the_limit_per_update():
    """V_max is an input of each update (the limit in force), not a PID parameter."""
    m, r = dcservo.Measurement(0.0, 0.0), dcservo.ReferenceSample(2.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="update\\(..., voltage_limit_v=V\\)"):
        dcservo.PidController(anti_windup=True, voltage_limit_v=5.0)
    for bad in (float("nan"), 0.0, -1.0):
        with pytest.raises(ValueError, match="voltage_limit_v"):
            dcservo.PidController(anti_windup=True).update(m, r, voltage_limit_v=bad)
    held, free = dcservo.PidController(anti_windup=True), dcservo.PidController(anti_windup=True)
    for _ in range(10):  # k_p e₁ = 11 V: beyond a 5 V limit, within an infinite one
        held.update(m, r, voltage_limit_v=5.0)
        free.update(m, r)
    assert held.integral == 0.0 and free.integral > 0.0
    # dcservo.controller's PID takes the limit the same way
    held, free = dcservo.controller(type="pid", anti_windup=True), dcservo.controller(type="pid", anti_windup=True)
    for _ in range(10):
        held.update(m, r, voltage_limit_v=5.0)
        free.update(m, r)
    assert held.signals()["e1_rad"] == 2.0
    assert held.update(m, r, voltage_limit_v=5.0) < free.update(m, r)  # the held integral stayed at 0
    with pytest.raises(ValueError, match="voltage_limit_v"):
        held.update(m, r, voltage_limit_v=float("nan"))
    # Every controller has step (update's alias), e1_rad and e2_rad_per_s (docs/python.md)
    for make in (lambda: dcservo.controller(type="pid", ki=3.0), lambda: dcservo.controller(type="lqr")):
        a, b = make(), make()
        for _ in range(5):
            assert a.step(m, r, voltage_limit_v=5.0) == b.update(m, r, voltage_limit_v=5.0)
        assert (a.e1_rad, a.e2_rad_per_s) == (a.signals()["e1_rad"], a.signals()["e2_rad_per_s"]) and a.e1_rad == 2.0


def test_dc_motor_current_limit_holds_the_current_and_refuses_a_bad_limit():
    # A stalled rotor (static friction far above the torque): i rises as the RL closed form
    # (V/R)(1 − e^{−Rt/L}) until it meets I_max, and stays there.
    p = dcservo.qube_servo_2("disk")
    p.static_friction_nm = 10.0
    motor = dcservo.DcMotor(p, integrator="exact-zoh")
    motor.set_current_limit(0.5)
    assert motor.current_limit_a == 0.5
    for _ in range(5):
        motor.step(10.0, 1e-3)
        assert abs(motor.current_a) <= 0.5
    assert motor.current_a == 0.5
    assert motor.last_step_current_limited
    assert motor.last_terminal_voltage_v == pytest.approx(p.resistance_ohm * 0.5, rel=1e-12)
    motor.set_current_limit(math.inf)
    motor.step(10.0, 1e-3)
    assert not motor.last_step_current_limited
    assert motor.current_a > 0.5
    for bad in (0.0, -1.0, math.nan):
        with pytest.raises(ValueError, match="current_limit_a"):
            motor.set_current_limit(bad)


def test_dc_motor_with_backlash_leaves_the_load_still_until_the_play_closes_and_books_the_impact():
    p = dcservo.qube_servo_2("disk")
    motor = dcservo.DcMotor(p, integrator="exact-zoh")
    motor.set_compliance(dcservo.Compliance(motor_side_inertia_kgm2=0.3 * p.inertia_kgm2, backlash_rad=0.2))
    steps = 0
    while motor.impacts == 0:
        assert motor.angle_rad == 0.0 and motor.velocity_rad_per_s == 0.0
        motor.step(2.0, 1e-3)
        steps += 1
        assert steps < 1000
    assert motor.contact_side == 1
    assert motor.impact_loss_j > 0.0
    assert motor.twist_rad == pytest.approx(0.1, abs=1e-15)
    with pytest.raises(ValueError, match="backlash_rad"):
        dcservo.Compliance(motor_side_inertia_kgm2=1e-6, stiffness_nm_per_rad=10.0, backlash_rad=0.1)


def test_a_run_with_backlash_reports_its_impacts_and_their_loss_beside_the_figures():
    scenario = {"duration_s": 2.0, "plant": {"preset": "srv02-high-gear", "attachment": "disk", "backlash_rad": 0.02},
                "reference": {"type": "sine", "amplitude_rad": 1.0, "frequency_hz": 1.0},
                "controller": [{"type": "pid"}]}
    play = dcservo.run(scenario)[0].figures["backlash"]
    assert play["impacts"] > 0 and play["impact_loss_j"] > 0.0
    del scenario["plant"]["backlash_rad"]
    assert "backlash" not in dcservo.run(scenario)[0].figures
