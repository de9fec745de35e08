"""dcservo — adaptive position control of DC motors (RLS + self-tuning sliding mode), simulated.

Quick start::

    import dcservo
    results = dcservo.run("scenarios/paper/case-2-2.toml")   # or a dict with the same keys
    for r in results:
        print(r.name, r.figures["rms_error_deg"], r.figures["energy_paper_j"])
    t, theta = results["smc-adaptive"].signals["t_s"], results["smc-adaptive"].signals["theta_rad"]

    results                     # in Jupyter: a table of figures (3 significant figures)
    results.to_pandas()         # figures as a DataFrame; to_pandas(signals=True): every time series
    results.plot("angle")       # one figure, returns the matplotlib Figure (ax= to draw into yours)
    results.provenance          # version, git revision, integrator, duration run, resolved scenario

    import dcservo.plot
    dcservo.plot.plot_figures(results, "out/")                 # the paper's figure set as PNG files

    ctrl = dcservo.controller(type="smc-adaptive", estimator={"method": "robust"})  # any controller, step-level
    A, B, C, D = dcservo.state_space(dcservo.qube_servo_2())     # the linear plant (θ, ω, i), input v

Step-level pieces for your own loop (``DcMotor``, ``IdealSensor``,
``EncoderSensor``, ``RlsEstimator``, ``PidController``, ``LqrController``,
``SlidingModeController``, ``Reference``, ``limit_voltage``) come from the
compiled extension ``dcservo._dcservo``, loaded on first use: ``dcservo.plot``
and ``dcservo.scenario`` work without it.
"""
from __future__ import annotations

import importlib as _importlib
import os as _os
from typing import Any as _Any, Mapping as _Mapping

import warnings as _warnings

from ._data import data_path
from .errors import ConfigError, DcservoWarning
from .linear import state_space
from .results import ControllerResult, RunResult
from .scenario import is_scenario_path as _is_scenario_path, to_toml
from .steps import controller
from .identify import excite, identify, plant, tune

del annotations  # the __future__ feature object: not part of the module's namespace

# Names served by the compiled extension (loaded lazily, PEP 562).
_EXTENSION_NAMES = frozenset({
    "SIGNAL_NAMES", "LOG_COLUMNS", "MotorParameters", "MotorState", "MotorEnergy", "DcMotor", "Compliance", "Measurement",
    "IdealSensor", "EncoderSensor", "ReferenceSample", "Reference", "RlsEstimator",
    "PidController", "LqrController", "SlidingModeController", "LimitedVoltage", "limit_voltage", "Controller",
    "qube_servo_2", "nominal_lqr_gain", "version",
})

__all__ = sorted({"run", "load", "sweep", "excite", "identify", "plant", "tune", "ConfigError", "DcservoWarning", "ControllerResult", "RunResult",
                  "to_toml", "extension", "controller", "state_space", "data_path"}
                 | _EXTENSION_NAMES)

_ext = None


def extension():
    """The compiled module dcservo._dcservo (ImportError with a hint if it was not built)."""
    global _ext
    if _ext is None:
        try:
            _ext = _importlib.import_module("._dcservo", __name__)
            from .steps import install_reprs
            install_reprs(_ext)
        except ImportError as e:  # pragma: no cover - message only
            raise ImportError(
                "dcservo's compiled part (dcservo._dcservo) is not importable: build it with CMake "
                "(cmake -S . -B build && cmake --build build) and put build/python on PYTHONPATH "
                f"[{e}]") from e
    return _ext


def __getattr__(name: str) -> _Any:
    if name == "__version__":  # one version source: the project's VERSION, compiled into the extension
        return extension().version
    if name in _EXTENSION_NAMES:
        return getattr(extension(), name)
    raise AttributeError(f"module 'dcservo' has no attribute {name!r}")


def __dir__():
    """The public names (``__all__``), the submodules and ``__version__``: not the helpers behind them."""
    import sys as _sys
    submodules = {name.rpartition(".")[2] for name in _sys.modules if name.startswith(__name__ + ".")
                  and name.count(".") == 1 and not name.rpartition(".")[2].startswith("_")}
    return sorted(set(__all__) | submodules | {"__version__"})


def _source(scenario: _Any, source: str | None) -> tuple[str, str]:
    """(TOML text or path, kind) for a path or a dict."""
    if _is_scenario_path(scenario):
        return _os.fsencode(scenario), "file"  # any OS path: bytes reach C++ unchanged
    if isinstance(scenario, _Mapping):
        return to_toml(scenario), "text"
    raise TypeError(f"scenario must be a path or a dict, got {type(scenario).__name__}")


def load(scenario: _Any, *, source: str | None = None) -> dict:
    """Loads and validates a scenario (path or dict) without running it; returns
    summary.json's "scenario" object. Raises ConfigError like ``dcservo run``."""
    arg, kind = _source(scenario, source)
    ext = extension()
    if kind == "file":
        return _from_file(ext._check_file, arg)
    return ext._check_string(arg, source or "<scenario dict>")


def _from_file(fn, path):
    """fn(path); a scenario file that does not exist raises FileNotFoundError (also a ConfigError)."""
    from .errors import not_found_as_file_error
    try:
        return fn(path)
    except ConfigError as e:
        raised = not_found_as_file_error(e, path)
        if raised is e:
            raise
        raise raised from None


def run(scenario: _Any, *, source: str | None = None) -> RunResult:
    """Runs every [[controller]] of a scenario: a path to a TOML file or a dict
    with the same keys (see dcservo.scenario.to_toml).

    Same C++ code as ``dcservo run``: the figures equal summary.json's to the
    last digit. ``source`` names a dict scenario in error messages (default
    "<scenario dict>"; line numbers then refer to ``to_toml(scenario)``).
    Raises ConfigError (a ValueError) with the CLI's message; a scenario file
    that does not exist raises FileNotFoundError (a ConfigError too).
    """
    arg, kind = _source(scenario, source)
    ext = extension()
    raw = _from_file(ext._run_file, arg) if kind == "file" else ext._run_string(arg, source or "<scenario dict>")
    controllers = []
    for c in raw["controllers"]:
        summary = dict(c["summary"])
        name, typ = summary.pop("name"), summary.pop("type")
        moves = summary.pop("moves", [])
        controllers.append(ControllerResult(name, typ, summary, c["signals"], moves))
    result = RunResult(raw["scenario"], controllers, raw.get("provenance"), raw.get("warnings"))
    for w in result.warnings:  # the lines `dcservo run` prints on stderr
        _warnings.warn(DcservoWarning(f"{w['controller']}: {w['message']}", w["code"], w["controller"]), stacklevel=2)
    return result

def sweep(spec: _Any, client: _Any = None, **options):
    """Monte Carlo sweep (docs/sweeps.md): a pandas DataFrame with the rows of
    ``dcservo sweep``'s runs.csv; with a dask.distributed ``client``, run on
    the cluster in shards. See dcservo.sweeps.sweep for the options."""
    from .sweeps import sweep as _sweep
    return _sweep(spec, client, **options)
