"""dcservo.identify — excitation, identification and tuning (docs/identify-and-tune.md).

::

    import dcservo
    ex = dcservo.excite("my_motor.toml", duration_s=10, seed=3)   # log columns + the plant's truth
    ident = dcservo.identify(ex["log"])                            # or a path to a log CSV, or a DataFrame
    print(ident["a_per_s"], "±", ident["a_per_s_ci95"], ident["fit_percent"])
    tuned = dcservo.tune("my_motor.toml", energy_weight=1.0)
    print(tuned["controllers"][0]["tuned_gains"]); open("tuned.toml", "w").write(tuned["tuned_toml"])

Same C++ code as ``dcservo excite``, ``dcservo identify`` and ``dcservo tune``:
``identify`` returns identification.json's object plus ``plant_toml`` (the
text of plant.toml) and ``fit`` (fit.csv's columns as NumPy arrays);
``excite`` returns ``log`` (log.csv's columns) and ``truth`` (truth.json's
A, B, C, d); ``tune`` returns tuning.json's object plus ``tuned_toml``
(None when no feasible gains were found, where the CLI exits with 3).
"""
from __future__ import annotations

import functools
import io
import os
from typing import Any, Iterable, Mapping

import numpy as np

from .scenario import is_scenario_path, to_toml



def _ext():
    from . import extension

    return extension()


def _integer_columns() -> frozenset[str]:
    """The log columns that hold integers (encoder counts), from the C++ list (dcservo.LOG_COLUMNS)."""
    return frozenset(c["name"] for c in _ext()._log_columns if c["unit"] == "count")


def _scenario_arg(scenario: Any, source: str | None) -> tuple[str, bool, str]:
    if is_scenario_path(scenario):
        return os.fsdecode(scenario), True, os.fsdecode(scenario)
    if isinstance(scenario, Mapping):
        return to_toml(scenario), False, source or "<scenario dict>"
    raise TypeError(f"scenario must be a path or a dict, got {type(scenario).__name__}")


def _options(**kw) -> dict:
    return {k: v for k, v in kw.items() if v is not None}


def _refuses_renamed(command: str):
    """An old keyword of ``command`` raises the ConfigError that names its new name (the CLI's, too)."""
    def wrap(fn):
        @functools.wraps(fn)
        def inner(*args, **kw):
            old = {k: v for k, v in kw.items() if k in _ext()._renamed_options(command)}
            if old:
                _ext()._check_options(command, old)
            return fn(*args, **kw)
        return inner
    return wrap


def _log_csv(columns: Mapping[str, Any]) -> str:
    names = [c for c in _ext().LOG_COLUMNS if c in columns]
    integers = _integer_columns()
    data = [np.asarray(columns[c]) for c in names]
    out = io.StringIO()
    out.write(",".join(names) + "\n")
    for row in zip(*data):
        out.write(",".join(str(int(x)) if n in integers else repr(float(x)) for n, x in zip(names, row)) + "\n")
    return out.getvalue()


def _parse_log_csv(text: str) -> dict[str, np.ndarray]:
    lines = text.splitlines()
    names = lines[0].split(",")
    data = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    integers = _integer_columns()
    return {n: (data[:, i].astype(np.int64) if n in integers else data[:, i]) for i, n in enumerate(names)}


def plant(scenario: Any, *, source: str | None = None) -> dict:
    """What the scenario's plant is, like ``dcservo plant --json`` (docs/model.md §1): j_eq_kgm2,
    b_eq_nm_s_per_rad, a_per_s, b_rad_per_s2_per_v, k_rad_per_v_s, tau_s, electrical_time_constant_s,
    stall_torque_nm, no_load_speed_rad_per_s, gear_ratio, backlash_rad, resonance_hz (None: rigid), plus
    ``parameters`` (the MotorParameters that run, on the output shaft; for ``state_space``) and
    ``nominal_parameters`` (the design model of docs/model.md §8)."""
    arg, is_file, src = _scenario_arg(scenario, source)
    return dict(_ext()._plant(arg, is_file, src))


def excite(scenario: Any, *, signal: str | None = None, duration_s: float | None = None, amplitude_v: float | None = None,
           bit_period_s: float | None = None, angle_range_rad: float | None = None,
           multisine_min_hz: float | None = None, multisine_max_hz: float | None = None,
           current_noise_a: float | None = None, seed: int | None = None, source: str | None = None) -> dict:
    """An open-loop PRBS or multisine excitation of the scenario's plant and sensor (like ``dcservo excite``).

    Returns ``{"log": {column: array}, "truth": {a_per_s, b_rad_per_s2_per_v, coulomb_rad_per_s2, load_rad_per_s2},
    "csv": log.csv's text}``. Raises ConfigError for a bad scenario or option. The keywords, their
    ranges and defaults (None: the default) are those of docs/command-options.md."""
    arg, is_file, src = _scenario_arg(scenario, source)
    raw = _ext()._excite(arg, is_file, src, _options(
        signal=signal, duration_s=duration_s, amplitude_v=amplitude_v, bit_period_s=bit_period_s,
        angle_range_rad=angle_range_rad, multisine_min_hz=multisine_min_hz, multisine_max_hz=multisine_max_hz,
        current_noise_a=current_noise_a, seed=seed))
    return {"log": _parse_log_csv(raw["csv"]), "truth": dict(raw["truth"]), "csv": raw["csv"]}


def identify(log_or_path: Any, *, counts_per_rev: int | None = None, holdout_fraction: float | None = None,
             resistance_ohm: float | None = None, inductance_h: float | None = None,
             torque_constant_nm_per_a: float | None = None, backemf_constant_v_s_per_rad: float | None = None,
             voltage_limit_v: float | None = None, duty_full_scale: float | None = None,
             supply_voltage_v: float | None = None) -> dict:
    """Fits A, B, Coulomb C and load d to a log (like ``dcservo identify``).

    ``log_or_path``: a path to a log CSV, or columns (a dict or a pandas
    DataFrame) named as in ``dcservo.LOG_COLUMNS`` (docs/model.md §11: the time, the
    voltage, one of the angle sources, optionally the current; other columns are ignored).
    Returns identification.json's object plus ``plant_toml`` and ``fit``.
    Raises ValueError naming the row or column of a bad log, ConfigError for an option out of
    range (docs/command-options.md; None: the default)."""
    opts = _options(counts_per_rev=counts_per_rev, holdout_fraction=holdout_fraction, resistance_ohm=resistance_ohm,
                    inductance_h=inductance_h, torque_constant_nm_per_a=torque_constant_nm_per_a,
                    backemf_constant_v_s_per_rad=backemf_constant_v_s_per_rad, voltage_limit_v=voltage_limit_v,
                    duty_full_scale=duty_full_scale, supply_voltage_v=supply_voltage_v)
    if is_scenario_path(log_or_path) or (isinstance(log_or_path, (str, os.PathLike)) and os.path.exists(log_or_path)):
        raw = _ext()._identify_file(os.fsdecode(log_or_path), opts)
    elif hasattr(log_or_path, "columns") or isinstance(log_or_path, Mapping):
        columns = {c: log_or_path[c] for c in log_or_path.keys()} if isinstance(log_or_path, Mapping) else \
            {c: log_or_path[c].to_numpy() for c in log_or_path.columns}
        raw = _ext()._identify_csv(_log_csv(columns), "<log columns>", opts)
    else:
        raise TypeError(f"log_or_path must be a path, a dict of columns or a DataFrame, got {type(log_or_path).__name__}")
    out = dict(raw["identification"])
    out["plant_toml"] = raw["plant_toml"]
    out["fit"] = {k: np.asarray(v) for k, v in raw["fit"].items()}
    return out


@_refuses_renamed("tune")
def tune(scenario: Any, *, energy_weight: float | None = None, against: Iterable[Any] = (), seed: int | None = None,
         jobs: int | None = None, max_saturation: float | None = None, global_evaluations_per_gain: int | None = None,
         local_evaluations_per_gain: int | None = None, objective: str | None = None,
         source: str | None = None) -> dict:
    """Tunes every controller's gains (like ``dcservo tune``); ``against``: more scenario paths.

    Returns tuning.json's object plus ``tuned_toml`` (None if a controller
    found no feasible gains) and ``feasible``. ConfigError for an option out of
    range (docs/command-options.md; None: the default)."""
    arg, is_file, src = _scenario_arg(scenario, source)
    raw = _ext()._tune(arg, is_file, src, [os.fsdecode(a) for a in against], _options(
        energy_weight=energy_weight, seed=seed, jobs=jobs, max_saturation=max_saturation,
        global_evaluations_per_gain=global_evaluations_per_gain, local_evaluations_per_gain=local_evaluations_per_gain,
        objective=objective))
    out = dict(raw["tuning"])
    out["tuned_toml"] = raw["tuned_toml"]
    out["feasible"] = raw["feasible"]
    return out
