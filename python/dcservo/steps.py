"""Step-level objects: any controller of the scenario schema as an object you
step yourself, and readable ``repr()`` for every compiled step-level class.

:func:`controller` builds PID, LQR, fixed- or adaptive-ρ sliding mode control
with the paper's RLS or the robust estimator (docs/robust-estimation.md) from
the same keys as a scenario's ``[[controller]]`` table (validated by the same
schema: a bad key raises ConfigError with the allowed range). There is one
sliding mode class: ``dcservo.SlidingModeController(**keys)`` takes the same
keys, and ``controller(type="smc-…")`` returns one.
"""
from __future__ import annotations

import math
from typing import Any, Mapping

from .errors import ConfigError
from .scenario import to_toml

__all__ = ["controller", "install_reprs"]

_SMC_TYPES = ("smc-fixed", "smc-adaptive")
# SlidingModeController's keywords before it took the [[controller]] keys (CHANGELOG.md).
_ESTIMATOR_KEYWORDS = ("forgetting", "initial_estimate", "initial_covariance", "covariance_max", "b_min", "b_max")


def _controller_toml(table: Mapping[str, Any], source: str) -> str:
    return to_toml({"name": source, "duration_s": 0.001, "controller": [dict(table)]})


def _sliding_mode_toml(keys: Mapping[str, Any]) -> str:
    """The scenario text of ``SlidingModeController(**keys)``; an old keyword raises the
    ConfigError that names its new spelling."""
    table = dict(keys)
    if "mode" in table:
        mode = table["mode"]
        new = f"smc-{mode}" if mode in ("fixed", "adaptive") else "smc-adaptive' or 'smc-fixed"
        raise ConfigError(f"SlidingModeController(mode={mode!r}) is renamed: SlidingModeController(type='{new}'), "
                          "the [[controller]] key", key="mode", problem="renamed: type")
    flat = [k for k in _ESTIMATOR_KEYWORDS if k in table]
    if flat:
        raise ConfigError(f"SlidingModeController({flat[0]}=...) is renamed: "
                          f"SlidingModeController(estimator={{{flat[0]!r}: ...}}), the [controller.estimator] key",
                          key=flat[0], problem=f"renamed: estimator.{flat[0]}")
    table.setdefault("type", "smc-adaptive")
    if table["type"] not in _SMC_TYPES:
        raise ConfigError(f"SlidingModeController(type={table['type']!r}): a sliding mode type (allowed: "
                          f"{', '.join(_SMC_TYPES)}); dcservo.controller(type=...) builds any controller",
                          key="type", problem="not a sliding mode type")
    return _controller_toml(table, "dcservo.SlidingModeController")


def controller(spec: Mapping[str, Any] | None = None, /, **keys):
    """A step-level controller from ``[[controller]]`` keys: a ``dcservo.SlidingModeController``
    for the smc-* types (the same object ``SlidingModeController(**keys)`` builds), else a
    ``dcservo.Controller`` (PID, LQR).

    Examples::

        dcservo.controller(type="pid", kp=5.5)
        dcservo.controller(type="smc-adaptive", estimator={"method": "robust"})

    Units are those of the keys (docs/scenario-keys.md): c [1/s], rho [rad/s²],
    kp [V/rad], ki [V/(rad·s)], kd [V·s/rad], ... Either object has
    ``update(measurement, reference, previous_voltage_v [V], sample_time_s [s], voltage_limit_v [V])``
    → v_cmd [V] (alias ``step``), ``reset()``, ``signals()``, ``e1_rad``, ``e2_rad_per_s`` and ``type``; the
    estimator's ``estimate`` (Â [1/s], B̂ [rad/s² per V]), ``estimator_method``,
    ``d_hat_rad_per_s2`` and ``robust_counters`` are the SlidingModeController's (a PID or
    LQR has no estimator).
    """
    from . import extension
    table = dict(spec or {})
    table.update(keys)
    table.setdefault("type", "smc-adaptive")
    return extension()._controller_from_scenario(_controller_toml(table, "dcservo.controller"), "<dcservo.controller>")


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
    setrepr("RlsEstimator", lambda r: (f"RlsEstimator(a_hat_per_s={_num(r.a_hat_per_s)}, b_hat={_num(r.b_hat)}, "
                                       f"skipped_updates={r.skipped_updates})"))
    setrepr("PidController", lambda c: f"PidController(integral={_num(c.integral)}, e1_rad={_num(c.e1_rad)})")
    setrepr("LqrController", lambda c: f"LqrController(gain=({_num(c.gain[0])}, {_num(c.gain[1])}), e1_rad={_num(c.e1_rad)})")
    setrepr("SlidingModeController", lambda c: (f"SlidingModeController(type={c.type!r}, estimator={c.estimator_method!r}, "
                                                f"a_hat_per_s={_num(c.a_hat_per_s)}, b_hat={_num(c.b_hat)}, rho={_num(c.rho)})"))

    setrepr("Controller", lambda c: f"Controller(type={c.type!r}, name={c.name!r}, e1_rad={_num(c.e1_rad)})")
