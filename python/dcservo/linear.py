"""The plant as a linear model, and the linear controllers' loops analysed with SciPy.

State x = (θ [rad], ω [rad/s], i [A]), input u = v [V] (docs/model.md §1)::

    θ̇ = ω
    J ω̇ = k_t i − b ω              (− τ_c tanh(ω/ω_ε) − τ_load: not in the linear model)
    L i̇ = v − R i − k_m ω

y = x (C = I, D = 0). Coulomb friction and the load torque are left out: they
are not linear in x and v (a warning says so when the parameters have τ_c > 0).

Frequency-domain analysis (docs/model.md §8a): :func:`loop` is the loop
transfer function L(s) of a PID or an LQR on this plant, broken at the plant
input v, with (``inductance=True``, the model above) or without L (the
first-order model B/(s(s+A)) of Eq. 4); :func:`margins` gives the gain and
phase margins with their crossover frequencies and the closed-loop poles;
:func:`bode` and :func:`nyquist` draw L(jω) and return a matplotlib Figure;
:func:`analyze` does all of it for the linear controllers of a scenario
(``python3 -m dcservo analyze SCENARIO``). The controllers run in discrete
time (sample time T_s, zero-order hold); this analysis is continuous and
leaves out the hold's delay of about T_s/2, a phase lag of ω T_s/2 (reported
as ``hold_phase_lag_deg`` at the gain crossover).
"""
from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass, field

import numpy as np

__all__ = ["state_space", "plant_tf", "loop", "margins", "closed_loop_poles", "Margins", "bode", "nyquist",
           "analyze", "format_analysis"]


def state_space(plant=None, *, compliance=None, as_control: bool | None = None):
    """(A, B, C, D) of the linear plant with state (θ [rad], ω [rad/s], i [A]) and input v [V].

    compliance: a ``dcservo.Compliance`` (or a ``DcMotor`` that has an active
    one): the two-mass drive of docs/model.md §1 instead, with state
    (θ_l [rad], ω_l [rad/s], i [A], ω_m [rad/s], δ [rad]) (the load's angle and
    speed first, as in the rigid model; ω_m the rotor side on the output scale,
    δ the twist), A from the C++ generator (``Compliance.generator``); A 5×5,
    B 5×1, C 5×5 identity, D 5×1 zeros.

    plant: a ``dcservo.MotorParameters`` (or anything with its fields:
    resistance_ohm [Ω], inductance_h [H], torque_constant_nm_per_a [N·m/A],
    backemf_constant_v_s_per_rad [V·s/rad], inertia_kgm2 [kg·m²],
    viscous_friction_nm_s_per_rad [N·m·s/rad]) or a ``DcMotor``; default: the
    QUBE-Servo 2 without attachment.

    Returns NumPy arrays A (3×3), B (3×1), C (3×3 identity), D (3×1 zeros).
    With ``as_control=True`` returns a ``control.StateSpace`` instead (needs the
    python-control package); with ``as_control=None`` (default) the tuple.
    """
    if plant is None:
        from . import extension
        plant = extension().qube_servo_2()
    if compliance is None and hasattr(plant, "compliance") and plant.compliance.active:
        compliance = plant.compliance  # a DcMotor with a compliant drive
    if compliance is not None:
        parameters = plant.parameters if hasattr(plant, "parameters") and not hasattr(plant, "resistance_ohm") else plant
        f = np.array(compliance.generator(parameters))  # on [ω_m, i, ω_l, δ, v, 1]
        order = [2, 1, 0, 3]    # (ω_l, i, ω_m, δ) from the generator's (ω_m, i, ω_l, δ)
        A = np.zeros((5, 5))
        A[0, 1] = 1.0           # θ_l' = ω_l
        A[1:, 1:] = f[np.ix_(order, order)]
        B = np.zeros((5, 1))
        B[1:, 0] = f[order, 4]
        C = np.eye(5)
        D = np.zeros((5, 1))
        return _as_control(A, B, C, D) if as_control else (A, B, C, D)
    R, L, kt, km, J, b = _plant_numbers(plant, stacklevel=3)
    A = np.array([[0.0, 1.0, 0.0],
                  [0.0, -b / J, kt / J],
                  [0.0, -km / L, -R / L]])
    B = np.array([[0.0], [0.0], [1.0 / L]])
    C = np.eye(3)
    D = np.zeros((3, 1))
    if as_control:
        return _as_control(A, B, C, D)
    return A, B, C, D


def _as_control(A, B, C, D):
    try:
        import control
    except ImportError as e:
        raise ImportError("as_control=True needs python-control (pip install control)") from e
    return control.StateSpace(A, B, C, D)


def _plant_numbers(plant, stacklevel: int = 2):
    """(R, L, k_t, k_m, J, b) of a MotorParameters, a DcMotor or None (the QUBE-Servo 2)."""
    if plant is None:
        from . import extension
        plant = extension().qube_servo_2()
    if hasattr(plant, "parameters") and not hasattr(plant, "resistance_ohm"):
        plant = plant.parameters  # a DcMotor
    R = float(plant.resistance_ohm)
    L = float(plant.inductance_h)
    kt = float(plant.torque_constant_nm_per_a)
    km = float(plant.backemf_constant_v_s_per_rad)
    J = float(plant.inertia_kgm2)
    b = float(getattr(plant, "viscous_friction_nm_s_per_rad", 0.0))
    if not (R > 0 and L > 0 and J > 0):
        raise ValueError(f"need R > 0, L > 0, J > 0 (got R = {R} Ω, L = {L} H, J = {J} kg·m²)")
    if float(getattr(plant, "coulomb_friction_nm", 0.0)) > 0:
        warnings.warn("coulomb_friction_nm > 0 is not in the linear model", stacklevel=stacklevel)
    return R, L, kt, km, J, b


# ----------------------------------------------------------------------------- loops

def _mechanical_model(plant, inductance: bool, compliance=None):
    """(A, B) of the state (θ, ω[, i]) with input v: the model above, or with L = 0
    the first-order one θ̈ = −A θ̇ + B v (A = (k_t k_m/R + b)/J, B = k_t/(J R)).
    With a compliance: the two-mass state (θ_l, ω_l[, i], ω_m, δ); with L = 0 the
    current is eliminated (i = (v − k_m ω_m)/R, the quasi-steady state of L di/dt)."""
    if compliance is not None or (hasattr(plant, "compliance") and plant.compliance.active):
        A, B, _, _ = state_space(plant, compliance=compliance)
        if inductance:
            return A, B
        keep = [0, 1, 3, 4]  # L → 0: 0 = A_ii i + A_io x + B_i v
        A_red = A[np.ix_(keep, keep)] - np.outer(A[keep, 2], A[2, keep]) / A[2, 2]
        B_red = B[keep] - A[keep, 2:3] * B[2, 0] / A[2, 2]
        return A_red, B_red
    if inductance:
        A, B, _, _ = state_space(plant)
        return A, B
    R, _, kt, km, J, b = _plant_numbers(plant, stacklevel=4)
    a = (kt * km / R + b) / J
    bb = kt / (J * R)
    return np.array([[0.0, 1.0], [0.0, -a]]), np.array([[0.0], [bb]])


def plant_tf(plant=None, *, inductance: bool = True, compliance=None):
    """P(s) = θ(s)/v(s) as a ``scipy.signal.TransferFunction``: with L,
    k_t / (s ((J s + b)(L s + R) + k_t k_m)); without (``inductance=False``), B/(s(s + A)).
    With a compliance (as for :func:`state_space`): θ_l(s)/v(s) of the two-mass drive."""
    from scipy import signal
    A, B = _mechanical_model(plant, inductance, compliance)
    C = np.zeros((1, A.shape[0]))
    C[0, 0] = 1.0
    num, den = signal.ss2tf(A, B, C, np.zeros((1, 1)))
    return signal.TransferFunction(_trim(num[0]), den)


def _trim(p):
    """A polynomial without leading (numerically) zero coefficients."""
    p = np.atleast_1d(np.asarray(p, dtype=float))
    scale = np.max(np.abs(p)) if p.size else 0.0
    nz = np.flatnonzero(np.abs(p) > 1e-14 * scale) if scale > 0 else []
    return p[nz[0]:] if len(nz) else np.zeros(1)


def _cancel_origin(num, den):
    """num/den without their common factors s (a PD's C(s) = k_d s + k_p, not (k_d s² + k_p s)/s)."""
    num, den = list(num), list(den)

    def zero(p):
        return abs(p[-1]) <= 1e-12 * max(abs(x) for x in p)
    while len(num) > 1 and len(den) > 1 and zero(num) and zero(den):
        num.pop()
        den.pop()
    return np.array(num), np.array(den)


def _controller_dict(controller) -> dict:
    """{"type": "pid", kp, ki, kd} or {"type": "lqr", gain} from a dict (dcservo.analyze's
    scenario entries, or the keys of a [[controller]] table) or a Pid/LqrController."""
    if isinstance(controller, dict):
        d = dict(controller)
        typ = d.get("type")
        if typ == "pid":
            return {"type": "pid", "kp": float(d.get("kp", 0.0)), "ki": float(d.get("ki", 0.0)),
                    "kd": float(d.get("kd", 0.0))}
        if typ == "lqr":
            if "gain" not in d:
                from . import extension
                kw = {k: d[k] for k in ("q", "r_weight") if k in d}
                d["gain"] = tuple(extension().nominal_lqr_gain(**kw))
            return {"type": "lqr", "gain": tuple(float(g) for g in d["gain"])}
        raise ValueError(f"a linear controller is of type 'pid' or 'lqr', got {typ!r}")
    if hasattr(controller, "gain") and hasattr(controller, "nominal_b_rad_per_s2_per_v"):
        return {"type": "lqr", "gain": tuple(float(g) for g in controller.gain)}
    params = getattr(controller, "parameters", None)
    for src in (controller, params):
        if src is not None and all(hasattr(src, k) for k in ("kp", "ki", "kd")):
            return {"type": "pid", "kp": float(src.kp), "ki": float(src.ki), "kd": float(src.kd)}
    raise TypeError(f"not a PID or LQR controller: {controller!r}")


def loop(controller, plant=None, *, inductance: bool = True, compliance=None):
    """The loop transfer function L(s), broken at the plant input v (so that the
    loop closes as 1 + L(s) = 0), as a ``scipy.signal.TransferFunction``.

    PID (v = k_p e₁ + k_i ∫e₁ + k_d e₂, e₁ = θ_d − θ, e₂ = ω_d − ω): L = C(s) P(s)
    with C(s) = (k_d s² + k_p s + k_i)/s. LQR (v = −K e + r_ff, that is v = K x +
    terms of the reference with x = (θ, ω)): L(s) = F (sI − A)⁻¹ B with F = −K
    (and 0 on the current i when ``inductance``). The reference terms do not
    enter the loop. ``controller``: a dict with "type" ("pid": kp, ki, kd;
    "lqr": gain, or q/r_weight to solve it), a ``PidController`` or an
    ``LqrController``. ``plant``, ``compliance``: as for :func:`state_space` (a
    compliant drive: the controller sees the load's θ_l and ω_l).
    """
    from scipy import signal
    c = _controller_dict(controller)
    if c["type"] == "pid":
        p = plant_tf(plant, inductance=inductance, compliance=compliance)
        num = np.polymul([c["kd"], c["kp"], c["ki"]], p.num)
        den = np.polymul([1.0, 0.0], p.den)
        return signal.TransferFunction(*_cancel_origin(_trim(num), den))
    A, B = _mechanical_model(plant, inductance, compliance)
    F = np.zeros((1, A.shape[0]))
    F[0, :2] = [-c["gain"][0], -c["gain"][1]]
    num, den = signal.ss2tf(A, B, F, np.zeros((1, 1)))
    return signal.TransferFunction(_trim(num[0]), den)


def lqr_design_loop(controller):
    """The LQR's loop on the model it was designed for (docs/model.md §8: the error model
    ė = A_e e + B_e v with the preset's nominal A_n, B_n), broken at v: L = K (sI − A_e)⁻¹ B_e.
    ``controller``: an ``LqrController`` or a dict with gain, nominal_a_per_s, nominal_b_rad_per_s2_per_v."""
    from scipy import signal
    if isinstance(controller, dict):
        if "nominal_b" in controller and "nominal_b_rad_per_s2_per_v" not in controller:
            raise KeyError("lqr_design_loop: the key nominal_b is renamed: nominal_b_rad_per_s2_per_v")
        k, a, b = controller["gain"], controller["nominal_a_per_s"], controller["nominal_b_rad_per_s2_per_v"]
    else:
        k, a, b = controller.gain, controller.nominal_a_per_s, controller.nominal_b_rad_per_s2_per_v
    Ae = np.array([[0.0, 1.0], [0.0, -float(a)]])
    Be = np.array([[0.0], [-float(b)]])
    num, den = signal.ss2tf(Ae, Be, np.array([[float(k[0]), float(k[1])]]), np.zeros((1, 1)))
    return signal.TransferFunction(_trim(num[0]), den)


# ----------------------------------------------------------------------------- margins

def _response(L, w):
    from scipy import signal
    _, h = signal.freqresp(L, w=np.atleast_1d(np.asarray(w, dtype=float)))
    return h


def frequency_grid(L, points_per_decade: int = 400) -> np.ndarray:
    """A log grid [rad/s] that spans three decades beyond every pole and zero of L."""
    mags = [abs(x) for x in np.concatenate([np.atleast_1d(L.poles), np.atleast_1d(L.zeros)]) if abs(x) > 1e-12]
    lo = min(mags) / 1e3 if mags else 1e-3
    hi = max(mags) * 1e3 if mags else 1e3
    # the gains matter too: a crossover lies where |L| = 1, up to |gain|^(1/relative degree) beyond the poles
    gain = abs(L.num[0] / L.den[0]) if len(L.num) else 0.0
    rel = max(len(L.den) - len(L.num), 1)
    if gain > 0:
        hi = max(hi, 1e3 * gain ** (1.0 / rel))
        lo = min(lo, 1e-3 * gain ** (1.0 / rel))
    decades = math.log10(hi / lo)
    return np.logspace(math.log10(lo), math.log10(hi), int(decades * points_per_decade) + 1)


def closed_loop_poles(L) -> np.ndarray:
    """Poles of the closed loop L/(1 + L) (unity negative feedback), as the eigenvalues
    of the closed-loop state matrix A − B C/(1 + D) of a realisation of L (scipy.signal.tf2ss)."""
    from scipy import signal
    A, B, C, D = signal.tf2ss(L.num, L.den)
    d = float(np.atleast_2d(D)[0, 0])
    if abs(1.0 + d) < 1e-300:
        raise ValueError("1 + L(∞) = 0: the closed loop is not proper")
    Acl = A - B @ C / (1.0 + d)
    return np.sort_complex(np.linalg.eigvals(Acl))


@dataclass
class Margins:
    """Gain and phase margins of a loop L(s) broken where the docs say (docs/model.md §8a).

    gain_margin: the factor by which the loop gain may grow before the closed loop
    reaches the stability limit (∞ when the phase never crosses −180° with ``|L|`` < 1);
    gain_margin_db = 20 log₁₀ of it. phase_margin_deg: 180° + ∠L(jω_c) (wrapped to
    (−180°, 180°]) at the gain crossover ω_c with the smallest margin (NaN without
    any ``|L|`` = 1). All crossovers are listed in the ``*_crossovers_rad_per_s`` fields.
    poles: the closed-loop poles; stable: all have a negative real part.
    """
    gain_margin: float
    gain_margin_db: float
    phase_crossover_rad_per_s: float
    phase_margin_deg: float
    gain_crossover_rad_per_s: float
    gain_crossovers_rad_per_s: list = field(default_factory=list)
    phase_crossovers_rad_per_s: list = field(default_factory=list)
    poles: list = field(default_factory=list)
    stable: bool = False

    def as_dict(self) -> dict:
        """JSON-ready: infinities and NaN as None, poles as [re, im] pairs."""
        def num(x):
            return float(x) if math.isfinite(x) else None
        d = asdict(self)
        for k in ("gain_margin", "gain_margin_db", "phase_crossover_rad_per_s", "phase_margin_deg",
                  "gain_crossover_rad_per_s"):
            d[k] = num(d[k])
        d["poles"] = [[float(np.real(p)), float(np.imag(p))] for p in self.poles]
        return d


def margins(L, *, xtol: float = 1e-13) -> Margins:
    """Gain and phase margins of L(s) (a ``scipy.signal`` LTI system or (num, den)).

    Crossovers are bracketed on a dense log grid (:func:`frequency_grid`) and
    refined with ``scipy.optimize.brentq`` to a relative tolerance of ``xtol``:
    the gain crossovers solve ``log|L(jω)|`` = 0, the phase crossovers Im L(jω) = 0
    with Re L(jω) < 0.
    """
    from scipy import optimize, signal
    if isinstance(L, tuple):
        L = signal.TransferFunction(*L)
    w = frequency_grid(L)
    h = _response(L, w)
    mag = np.abs(h)

    def logmag(x):
        return math.log(abs(_response(L, x)[0]))

    def imag(x):
        return float(np.imag(_response(L, x)[0]))

    def roots(f, values):
        out = []
        s = np.sign(values)
        for i in np.flatnonzero(s[:-1] * s[1:] < 0):
            out.append(optimize.brentq(f, w[i], w[i + 1], xtol=1e-300, rtol=max(xtol, 4 * np.finfo(float).eps),
                                       maxiter=200))
        out.extend(float(w[i]) for i in np.flatnonzero(values == 0))
        return sorted(out)

    with np.errstate(divide="ignore"):
        gc = roots(logmag, np.log(mag))
    pc_all = roots(imag, np.imag(h))
    pc = [x for x in pc_all if np.real(_response(L, x)[0]) < 0]

    pm, wc = math.nan, math.nan
    for x in gc:
        ang = math.degrees(float(np.angle(_response(L, x)[0])))
        m = (ang % 360.0) - 180.0
        m = 180.0 if m == -180.0 else m
        if math.isnan(pm) or m < pm:
            pm, wc = m, x
    gm, wp = math.inf, math.nan
    for x in pc:
        a = abs(_response(L, x)[0])
        if a < 1.0 and 1.0 / a < gm:
            gm, wp = 1.0 / a, x
    poles = closed_loop_poles(L)
    return Margins(gain_margin=gm, gain_margin_db=20 * math.log10(gm) if math.isfinite(gm) else math.inf,
                   phase_crossover_rad_per_s=wp, phase_margin_deg=pm, gain_crossover_rad_per_s=wc,
                   gain_crossovers_rad_per_s=gc, phase_crossovers_rad_per_s=pc, poles=list(poles),
                   stable=bool(np.all(np.real(poles) < 0)))


# ----------------------------------------------------------------------------- plots

def _figure(ax, nrows: int = 1):
    if ax is None:  # a bare Figure (no pyplot): no display needed, nothing left open
        from matplotlib.figure import Figure
        fig = Figure(figsize=(6.4, 4.8 if nrows == 2 else 4.8), layout="constrained")
        axes = fig.subplots(nrows, 1, sharex=True) if nrows > 1 else fig.subplots()
        return fig, axes
    return None, ax


def bode(L, *, ax=None, label: str | None = None, w=None):
    """Bode plot of L(jω): ``|L|`` in dB and ∠L in degrees over ω [rad/s], the margins
    marked. Returns the matplotlib Figure (a new one without a display, or the
    figure of ``ax``: a pair (magnitude axes, phase axes))."""
    from scipy import signal
    fig, axes = _figure(ax, 2)
    if ax is not None:
        try:
            ax_mag, ax_ph = axes
        except (TypeError, ValueError):
            raise ValueError("bode(ax=...) takes a pair of axes (magnitude, phase)") from None
        fig = ax_mag.figure
    else:
        ax_mag, ax_ph = axes
    w = frequency_grid(L, 100) if w is None else np.asarray(w, dtype=float)
    w, mag_db, phase = signal.bode(L, w=w)
    ax_mag.semilogx(w, mag_db, label=label)
    ax_ph.semilogx(w, phase, label=label)
    m = margins(L)
    ax_mag.axhline(0.0, color="0.6", lw=0.8)
    ax_ph.axhline(-180.0, color="0.6", lw=0.8)
    if math.isfinite(m.gain_crossover_rad_per_s):
        ax_mag.axvline(m.gain_crossover_rad_per_s, color="C1", lw=0.8, ls="--")
        ax_ph.axvline(m.gain_crossover_rad_per_s, color="C1", lw=0.8, ls="--",
                      label=f"PM {m.phase_margin_deg:.1f}° at {m.gain_crossover_rad_per_s:.3g} rad/s")
    if math.isfinite(m.phase_crossover_rad_per_s):
        ax_mag.axvline(m.phase_crossover_rad_per_s, color="C3", lw=0.8, ls=":",
                       label=f"GM {m.gain_margin_db:.1f} dB at {m.phase_crossover_rad_per_s:.3g} rad/s")
    ax_mag.set_ylabel("|L| [dB]")
    ax_ph.set_ylabel("∠L [°]")
    ax_ph.set_xlabel("ω [rad/s]")
    ax_mag.legend(loc="best", fontsize="small") if ax_mag.get_legend_handles_labels()[0] else None
    ax_ph.legend(loc="best", fontsize="small") if ax_ph.get_legend_handles_labels()[0] else None
    return fig


def nyquist(L, *, ax=None, label: str | None = None, w=None):
    """Nyquist plot of L(jω) for ω > 0 (solid) and its mirror ω < 0 (dashed), with
    the critical point −1 and the unit circle. Returns the matplotlib Figure."""
    fig, axis = _figure(ax, 1)
    if ax is not None:
        if not hasattr(ax, "plot"):
            raise ValueError("nyquist(ax=...) takes one matplotlib Axes")
        fig = ax.figure
    w = frequency_grid(L, 100) if w is None else np.asarray(w, dtype=float)
    h = _response(L, w)
    keep = np.abs(h) < 1e3  # the branches of poles on the imaginary axis run off to infinity
    line, = axis.plot(np.real(h[keep]), np.imag(h[keep]), label=label)
    axis.plot(np.real(h[keep]), -np.imag(h[keep]), ls="--", color=line.get_color())
    t = np.linspace(0, 2 * np.pi, 361)
    axis.plot(np.cos(t), np.sin(t), color="0.7", lw=0.8)
    axis.plot([-1.0], [0.0], "r+", ms=10)
    axis.set_xlim(-3, 1.5)
    axis.set_ylim(-3, 3)
    axis.set_aspect("equal", adjustable="datalim")
    axis.set_xlabel("Re L(jω)")
    axis.set_ylabel("Im L(jω)")
    return fig


# ----------------------------------------------------------------------------- a scenario

def _linear_spec(scenario) -> dict:
    from . import _source, extension
    arg, kind = _source(scenario, None)
    ext = extension()
    if kind == "file":
        from . import _from_file
        return _from_file(ext._linear_file, arg)
    return ext._linear_string(arg, "<scenario dict>")


def analyze(scenario) -> list[dict]:
    """The margins of every linear controller (PID, LQR) of a scenario (path or dict).

    One dict per controller, scenario order: name, type, and "models": a list of
    {"model", "margins" (Margins.as_dict()), "hold_phase_lag_deg"} for the plant with
    L ("plant"), with L = 0 ("plant, L = 0") and, for an LQR, the nominal error model
    it was designed for ("LQR design model"). A scenario with a compliant drive
    (a finite gear stiffness) is analysed on its two-mass model (state_space's
    five states). Sliding-mode controllers are not linear and are left out.
    """
    spec = _linear_spec(scenario)
    plant, ts = spec["plant"], float(spec["sample_time_s"])
    compliance = spec.get("compliance")
    out = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # Coulomb friction: said once per model below
        for c in spec["controllers"]:
            if c["type"] not in ("pid", "lqr"):
                continue
            models = [("plant", loop(c, plant, compliance=compliance)),
                      ("plant, L = 0", loop(c, plant, inductance=False, compliance=compliance))]
            if c["type"] == "lqr":
                models.append(("LQR design model", lqr_design_loop(c)))
            rows = []
            for name, L in models:
                m = margins(L)
                lag = math.degrees(m.gain_crossover_rad_per_s * ts / 2) if math.isfinite(m.gain_crossover_rad_per_s) else None
                rows.append({"model": name, "margins": m.as_dict(), "hold_phase_lag_deg": lag})
            gains = {k: c[k] for k in ("kp", "ki", "kd") if k in c}
            if "gain" in c:
                gains = {"gain": list(c["gain"])}
            out.append({"name": c["name"], "type": c["type"], "gains": gains, "models": rows})
    return out


def format_analysis(result: list[dict], scenario_name: str = "") -> str:
    """The text `python3 -m dcservo analyze` prints: one table per controller."""
    from . import extension
    fmt = extension()._format_number
    lines = []
    if scenario_name:
        lines.append(f"scenario: {scenario_name}")
    if not result:
        lines.append("no linear controller (pid, lqr) in this scenario")
    for c in result:
        gains = ", ".join(f"{k} = {fmt(v, 4) if not isinstance(v, list) else '[' + ', '.join(fmt(x, 4) for x in v) + ']'}"
                          for k, v in c["gains"].items())
        lines.append(f"{c['name']} ({c['type']}: {gains}), loop broken at the plant input v")
        header = ["model", "ω_c [rad/s]", "PM [°]", "ω_180 [rad/s]", "GM [dB]", "hold lag [°]", "closed loop"]
        rows = []
        for r in c["models"]:
            m = r["margins"]

            def cell(x, digits=4):
                return "—" if x is None else fmt(x, digits)
            gm = "∞" if m["gain_margin_db"] is None else fmt(m["gain_margin_db"], 4)
            rows.append([r["model"], cell(m["gain_crossover_rad_per_s"]), cell(m["phase_margin_deg"]),
                         cell(m["phase_crossover_rad_per_s"]), gm, cell(r["hold_phase_lag_deg"], 3),
                         "stable" if m["stable"] else "UNSTABLE"])
        widths = [max(len(str(x)) for x in col) for col in zip(header, *rows)]
        for row in [header, *rows]:
            lines.append("  " + "  ".join(str(x).ljust(wd) if i == 0 else str(x).rjust(wd)
                                          for i, (x, wd) in enumerate(zip(row, widths))).rstrip())
    return "\n".join(lines) + "\n"
