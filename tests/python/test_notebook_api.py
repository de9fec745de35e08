"""The Python API in a notebook: no backend switch on import, plots that take
ax/fig and return the figure, pandas and HTML views of results, readable
reprs, any controller from the step-level classes, the plant as a state-space
model, and provenance on every result."""
from __future__ import annotations

import inspect
import subprocess
import sys

import numpy as np
import pytest

import dcservo
import dcservo.plot as dplot
from conftest import PACKAGE_PARENT, SOURCE_DIR

SHORT = {
    "name": "notebook test", "duration_s": 0.2,
    "reference": {"type": "sine", "amplitude_rad": 1.0, "frequency_hz": 0.5},
    "controller": [{"type": "smc-adaptive"}, {"type": "pid"}],
}


@pytest.fixture(scope="module")
def result():
    return dcservo.run(SHORT)


def test_import_does_not_switch_the_backend():
    code = ("import matplotlib\nmatplotlib.use('svg')\nimport dcservo, dcservo.plot\n"
            "assert matplotlib.get_backend() == 'svg', matplotlib.get_backend()\n")
    env = {"PYTHONPATH": str(PACKAGE_PARENT), "PATH": "/usr/bin:/bin"}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 0, proc.stderr


@pytest.mark.parametrize("figure", sorted(dplot.REQUIRED_COLUMNS))
def test_every_plot_takes_ax_and_returns_the_figure(result, figure):
    import matplotlib.pyplot as plt
    fig = plt.figure()
    fn = getattr(dplot, f"plot_{figure}")
    params = inspect.signature(fn).parameters
    assert "ax" in params and "fig" in params
    if figure in ("estimates",):
        axes = fig.subplots(1, 2)
        got = fn(result, ax=axes)
    else:
        ax = fig.add_subplot(1, 1, 1)
        got = fn(result, ax=ax)
        assert ax.lines, f"{figure} drew nothing into the given axes"
    assert got is fig
    fig2 = plt.figure()
    assert dplot.plot(figure, result, fig=fig2) is fig2
    assert result.plot(figure) is not None
    plt.close("all")


def test_plot_works_on_a_users_own_log_and_names_missing_columns():
    t = np.linspace(0, 1, 101)
    log = {"t_s": t, "theta_ref_rad": np.sin(t), "theta_rad": 0.9 * np.sin(t)}
    fig = dplot.plot_error(log)  # no true_error_deg: derived from θ_d − θ
    y = fig.axes[0].lines[0].get_ydata()
    assert np.allclose(y, np.degrees(0.1 * np.sin(t)))
    with pytest.raises(dplot.MissingColumnsError) as e:
        dplot.plot_energy(log)
    assert "energy_paper_j" in str(e.value) and "'log'" in str(e.value)
    assert e.value.missing == {"log": ["energy_paper_j"]}
    import pandas as pd
    assert dplot.plot_angle(pd.DataFrame(log)).axes[0].lines


def test_plot_figures_skips_what_a_log_cannot_draw(tmp_path):
    t = np.linspace(0, 1, 11)
    with pytest.warns(UserWarning, match="fig_energy skipped"):
        written = dplot.plot_figures({"t_s": t, "theta_rad": t, "voltage_v": t}, tmp_path)
    assert {p.stem for p in written} == {"fig_angle", "fig_voltage"}


def test_to_pandas_and_html(result):
    df = result.to_pandas()
    assert list(df.index) == result.names
    assert df.loc["pid", "rms_error_deg"] == result["pid"].figures["rms_error_deg"]
    long = result.to_pandas(signals=True)
    assert set(long["controller"]) == set(result.names)
    assert len(long) == sum(len(c.signals["t_s"]) for c in result)
    sig = result["pid"].to_pandas()
    assert np.array_equal(sig["theta_rad"].to_numpy(), result["pid"].signals["theta_rad"])
    page = result._repr_html_()
    assert page.count("<tr>") == 1 + len(result)  # header + one row per controller
    fmt = dcservo.extension()._format_number
    assert f"<td>{fmt(result['pid'].figures['energy_paper_j'])}</td>" in page
    assert "0.000<" not in page and "nan" not in page.lower().replace("dcservo", "")
    assert "notebook test" in page and result.provenance["integrator"] in page
    assert result["pid"]._repr_html_().count("<tr>") == 2
    assert "rms_error_deg" in result.table("text")


def test_table_is_the_one_dcservo_run_prints(cli, tmp_path):
    case = SOURCE_DIR / "scenarios" / "paper" / "case-2-2.toml"
    printed = subprocess.run([str(cli), "run", str(case), "--out", str(tmp_path / "out")],
                             check=True, capture_output=True, text=True).stdout
    table = dcservo.run(str(case)).table("text")
    assert table.strip() and table.strip() in printed
    assert "saturation_%" in table.splitlines()[0]


def test_provenance_on_python_results(result):
    p = result.provenance
    assert p["dcservo_version"] == dcservo.__version__
    assert p["duration_run_s"] == pytest.approx(0.2)
    assert p["resolved_scenario"]["controller"][1]["kp"] == 5.5  # a default, resolved


def test_readable_repr_everywhere():
    ext = dcservo.extension()
    objects = [ext.DcMotor(), ext.DcMotor().energy, ext.IdealSensor(), ext.EncoderSensor(), ext.Reference.ramp(1.0),
               ext.RlsEstimator(), ext.PidController(), ext.LqrController(), ext.SlidingModeController(),
               dcservo.controller(type="pid"), ext.MotorState(), ext.Measurement(), ext.qube_servo_2()]
    for o in objects:
        r = repr(o)
        assert " object at 0x" not in r, r
        assert r.startswith(type(o).__name__), r


def test_every_controller_and_the_robust_estimator_step_level():
    ext = dcservo.extension()
    meas, ref = ext.Measurement(0.0, 0.0), ext.ReferenceSample(0.1, 0.0, 0.0)
    for spec in ({"type": "pid"}, {"type": "lqr"}, {"type": "smc-fixed"}, {"type": "smc-adaptive"},
                 {"type": "smc-adaptive", "estimator": {"method": "robust"}}):
        c = dcservo.controller(spec)
        v = c.update(meas, ref, 0.0, 1e-3)
        assert np.isfinite(v) and v > 0, (spec, v)  # a positive error asks for a positive voltage
        assert c.type == spec["type"]
    robust = dcservo.controller(type="smc-adaptive", estimator={"method": "robust"})
    assert robust.estimator_method == "robust"
    # the same counters, under the same keys, as summary.json's "robust_estimator"
    run = dcservo.run({"duration_s": 0.05, "controller": [{"type": "smc-adaptive", "estimator": {"method": "robust"}}]})
    assert set(robust.robust_counters) == set(run.summary()["controllers"][0]["robust_estimator"])
    for spec in ({"type": "pid"}, {"type": "lqr"}):  # no estimator, so none of its properties
        c = dcservo.controller(spec)
        assert type(c) is dcservo.Controller
        for name in ("estimate", "estimator_method", "d_hat_rad_per_s2", "robust_counters"):
            assert not hasattr(c, name), (spec, name)
    with pytest.raises(dcservo.ConfigError, match="kp"):
        dcservo.controller(type="pid", kp="fast")


def test_state_space_matches_the_plant():
    ext = dcservo.extension()
    p = ext.qube_servo_2()
    A, B, C, D = dcservo.state_space(p)
    assert A.shape == (3, 3) and B.shape == (3, 1) and C.shape == (3, 3) and D.shape == (3, 1)
    # The first-order model of Eq. 4 (L → 0): ω̇ = −A ω + B v, i.e. the slow eigenvalue is −A.
    eig = np.sort(np.linalg.eigvals(A).real)
    assert eig[-1] == pytest.approx(0.0, abs=1e-9)  # integrator θ
    assert eig[1] == pytest.approx(-p.first_order_a_per_s, rel=0.02)
    # DC gain of ω per volt: 1/k_m for b = 0.
    dc = -(np.linalg.inv(A[1:, 1:]) @ B[1:])[0, 0]
    assert dc == pytest.approx(1.0 / p.backemf_constant_v_s_per_rad, rel=1e-9)
    # the same motor stepped by DcMotor agrees with the exact discretisation over 1 ms
    from scipy.linalg import expm  # noqa: PLC0415 — scipy ships with Debian's numpy stack
    motor = ext.DcMotor(p, 100)
    motor.step(1.0, 1e-3)
    n = 4
    M = np.zeros((n, n)); M[:3, :3] = A * 1e-3; M[:3, 3:] = B * 1e-3
    x = (expm(M) @ np.array([0, 0, 0, 1.0]))[:3]
    assert [motor.angle_rad, motor.velocity_rad_per_s, motor.current_a] == pytest.approx(list(x), rel=1e-6, abs=1e-12)


def test_state_space_as_python_control():
    control = pytest.importorskip("control")
    sys_ = dcservo.state_space(dcservo.extension().qube_servo_2(), as_control=True)
    assert isinstance(sys_, control.StateSpace)


def test_public_functions_have_docstrings_with_units():
    missing = []
    for mod in (dcservo, dplot, dcservo.results, dcservo.linear, dcservo.steps):
        for name in getattr(mod, "__all__", []):
            obj = getattr(mod, name)
            if callable(obj) and not (inspect.getdoc(obj) or "").strip():
                missing.append(f"{mod.__name__}.{name}")
    assert not missing, missing
    for fn in (dplot.plot_angle, dplot.plot_voltage, dcservo.state_space, dcservo.controller):
        assert "[" in inspect.getdoc(fn), f"{fn.__name__}: units in brackets"


def test_state_space_of_a_compliant_drive_has_the_two_mass_resonance_and_matches_the_motor():
    ext = dcservo.extension()
    p = ext.qube_servo_2("disk")
    p.torque_constant_nm_per_a = 1e-9   # the motor nearly decoupled: the shaft mode alone
    p.backemf_constant_v_s_per_rad = 1e-9
    p.viscous_friction_nm_s_per_rad = 0.0
    jm = 0.4 * p.inertia_kgm2
    c = dcservo.Compliance(motor_side_inertia_kgm2=jm, stiffness_nm_per_rad=50.0)
    A, B, C, D = dcservo.state_space(p, compliance=c)
    assert A.shape == (5, 5) and B.shape == (5, 1) and C.shape == (5, 5) and D.shape == (5, 1)
    wn = np.sqrt(50.0 * (1.0 / jm + 1.0 / (p.inertia_kgm2 - jm)))
    eig = np.linalg.eigvals(A)
    assert np.max(np.abs(eig.imag)) == pytest.approx(wn, rel=0.005)
    assert c.resonance_rad_per_s(p.inertia_kgm2) == pytest.approx(wn, rel=1e-12)
    # A DcMotor with that compliance steps as the exact discretisation of (A, B).
    from scipy.linalg import expm  # noqa: PLC0415
    q = ext.qube_servo_2("disk")
    motor = ext.DcMotor(q, integrator="exact-zoh")
    motor.set_compliance(dcservo.Compliance(motor_side_inertia_kgm2=jm, stiffness_nm_per_rad=50.0,
                                            damping_nm_s_per_rad=1e-4))
    A, B, _, _ = dcservo.state_space(motor)
    motor.step(2.0, 1e-3)
    M = np.zeros((6, 6)); M[:5, :5] = A * 1e-3; M[:5, 5:] = B * 1e-3
    x = (expm(M) @ np.array([0, 0, 0, 0, 0, 2.0]))[:5]  # the input v = 2 V held
    assert [motor.angle_rad, motor.velocity_rad_per_s, motor.current_a, motor.motor_velocity_rad_per_s,
            motor.twist_rad] == pytest.approx(list(x), rel=1e-9, abs=1e-15)
    with pytest.raises(ValueError, match="stiffness_nm_per_rad"):
        dcservo.Compliance(motor_side_inertia_kgm2=jm, stiffness_nm_per_rad=0.0)
