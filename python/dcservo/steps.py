"""Step-level objects: any controller of the scenario schema as an object you
step yourself, and readable ``repr()`` for every compiled step-level class.

:func:`controller` builds PID, LQR, fixed- or adaptive-ρ sliding mode control
with the paper's RLS or the robust estimator (docs/robust-estimation.md) from
the same keys as a scenario's ``[[controller]]`` table (validated by the same
schema: a bad key raises ConfigError with the allowed range).
"""
from __future__ import annotations

import math
from typing import Any, Mapping

from .scenario import to_toml

__all__ = ["controller", "install_reprs"]


def controller(spec: Mapping[str, Any] | None = None, /, **keys):
    """A step-level ``dcservo.Controller`` from ``[[controller]]`` keys.

    Examples::

        dcservo.controller(type="pid", kp=5.5)
        dcservo.controller(type="smc-adaptive", estimator={"method": "robust"})

    Units are those of the keys (docs/scenario-keys.md): c [1/s], rho [rad/s²],
    kp [V/rad], ki [V/(rad·s)], kd [V·s/rad], ... The returned object has
    ``update(measurement, reference, previous_voltage_v [V], sample_time_s [s])``
    → v_cmd [V], ``reset()``, ``signals()``, ``estimate`` (Â [1/s], B̂ [rad/s² per V]),
    ``load_estimate`` [rad/s²] and ``robust_counters``. Plant-dependent keys
    (the voltage limit of PID's anti-windup) take the QUBE-Servo 2 defaults.
    """
    from . import extension
    table = dict(spec or {})
    table.update(keys)
    table.setdefault("type", "smc-adaptive")
    text = to_toml({"name": "dcservo.controller", "duration_s": 0.001, "controller": [table]})
    return extension()._controller_from_scenario(text, "<dcservo.controller>")


def _num(x) -> str:
    return repr(x) if isinstance(x, float) and not math.isfinite(x) else f"{x:.6g}"


def _fields(obj, names) -> str:
    return ", ".join(f"{n}={_num(getattr(obj, n))}" for n in names)


def install_reprs(ext) -> None:
    """Gives every compiled step-level class a readable __repr__ (idempotent)."""
    def setrepr(cls_name, fn):
        cls = getattr(ext, cls_name, None)
        if cls is not None and "dcservo" not in getattr(cls.__repr__, "__module__", "") :
            fn.__module__ = __name__
            cls.__repr__ = fn

    setrepr("MotorEnergy", lambda e: f"MotorEnergy({_fields(e, ('electrical_j', 'resistive_j', 'friction_j', 'load_j'))})")
    setrepr("DcMotor", lambda d: (f"DcMotor(angle_rad={_num(d.angle_rad)}, velocity_rad_per_s={_num(d.velocity_rad_per_s)}, "
                                  f"current_a={_num(d.current_a)}, inertia_kgm2={_num(d.parameters.inertia_kgm2)}, "
                                  f"substeps={d.substeps})"))
    setrepr("IdealSensor", lambda s: "IdealSensor()")
    setrepr("EncoderSensor", lambda s: f"EncoderSensor(count_size_rad={_num(s.count_size_rad)})")
    setrepr("Reference", lambda r: f"Reference(components={r.size}, offset_rad={_num(r.offset_rad)})")
    setrepr("RlsEstimator", lambda r: (f"RlsEstimator(a_hat={_num(r.a_hat)}, b_hat={_num(r.b_hat)}, "
                                       f"skipped_updates={r.skipped_updates})"))
    setrepr("PidController", lambda c: f"PidController(integral={_num(c.integral)}, e1={_num(c.e1)})")
    setrepr("LqrController", lambda c: f"LqrController(gain=({_num(c.gain[0])}, {_num(c.gain[1])}), e1={_num(c.e1)})")
    setrepr("SlidingModeController", lambda c: (f"SlidingModeController(mode={c.mode!r}, a_hat={_num(c.a_hat)}, "
                                                f"b_hat={_num(c.b_hat)}, rho={_num(c.rho)})"))

    def controller_repr(c):
        est = c.estimate
        tail = "" if est is None else f", estimator={c.estimator_method!r}, a_hat={_num(est[0])}, b_hat={_num(est[1])}"
        return f"Controller(type={c.type!r}{tail})"
    setrepr("Controller", controller_repr)
