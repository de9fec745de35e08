"""dcservo — adaptive position control of DC motors (RLS + self-tuning sliding mode), simulated.

Quick start::

    import dcservo
    results = dcservo.run("scenarios/paper/case-2-2.toml")   # or a dict with the same keys
    for r in results:
        print(r.name, r.figures["rms_error_deg"], r.figures["energy_paper_j"])
    t, theta = results["smc-adaptive"].signals["t_s"], results["smc-adaptive"].signals["theta_rad"]

    import dcservo.plot
    dcservo.plot.plot_figures(results, "out/")                 # the paper's figure set

Step-level pieces for your own loop (``DcMotor``, ``IdealSensor``,
``EncoderSensor``, ``RlsEstimator``, ``PidController``, ``LqrController``,
``SlidingModeController``, ``Reference``, ``limit_voltage``) come from the
compiled extension ``dcservo._dcservo``, loaded on first use: ``dcservo.plot``
and ``dcservo.scenario`` work without it.
"""
from __future__ import annotations

import importlib
import os
from typing import Any, Iterator, Mapping

from .errors import ConfigError
from .scenario import is_scenario_path, to_toml
from .identify import excite, identify, tune

# Names served by the compiled extension (loaded lazily, PEP 562).
_EXTENSION_NAMES = frozenset({
    "SIGNAL_NAMES", "MotorParameters", "MotorState", "MotorEnergy", "DcMotor", "Measurement",
    "IdealSensor", "EncoderSensor", "ReferenceSample", "Reference", "RlsEstimator",
    "PidController", "LqrController", "SlidingModeController", "LimitedVoltage", "limit_voltage",
    "qube_servo_2", "nominal_lqr_gain", "version",
})

__all__ = sorted({"run", "load", "excite", "identify", "tune", "ConfigError", "ControllerResult", "RunResult", "to_toml", "extension"}
                 | _EXTENSION_NAMES)

_ext = None


def extension():
    """The compiled module dcservo._dcservo (ImportError with a hint if it was not built)."""
    global _ext
    if _ext is None:
        try:
            _ext = importlib.import_module("._dcservo", __name__)
        except ImportError as e:  # pragma: no cover - message only
            raise ImportError(
                "dcservo's compiled part (dcservo._dcservo) is not importable: build it with CMake "
                "(cmake -S . -B build && cmake --build build) and put build/python on PYTHONPATH "
                f"[{e}]") from e
    return _ext


def __getattr__(name: str) -> Any:
    if name == "__version__":  # one version source: the project's VERSION, compiled into the extension
        return extension().version
    if name in _EXTENSION_NAMES:
        return getattr(extension(), name)
    raise AttributeError(f"module 'dcservo' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | _EXTENSION_NAMES)


class ControllerResult:
    """One controller's run: ``name``, ``type``, ``figures`` (docs/model.md §9, the
    keys of summary.json) and ``signals`` ({name: NumPy array}, the CSV columns)."""

    __slots__ = ("name", "type", "figures", "signals")

    def __init__(self, name: str, type: str, figures: dict, signals: dict):
        self.name, self.type, self.figures, self.signals = name, type, figures, signals

    def summary(self) -> dict:
        """The object summary.json holds for this controller: {"type", "name", ...figures}."""
        return {"type": self.type, "name": self.name, **self.figures}

    def __getitem__(self, key: str):
        if key in self.signals:
            return self.signals[key]
        return self.figures[key]

    def __repr__(self) -> str:
        f = self.figures
        return (f"ControllerResult(name={self.name!r}, type={self.type!r}, "
                f"rms_error_deg={f.get('rms_error_deg')!r}, energy_paper_j={f.get('energy_paper_j')!r}, "
                f"samples={f.get('samples')!r})")


class RunResult:
    """The results of :func:`run`: a sequence of ControllerResult (scenario order),
    also indexable by controller name; ``scenario`` is summary.json's "scenario"."""

    def __init__(self, scenario: dict, controllers: list[ControllerResult]):
        self.scenario = scenario
        self.controllers = controllers

    def __iter__(self) -> Iterator[ControllerResult]:
        return iter(self.controllers)

    def __len__(self) -> int:
        return len(self.controllers)

    def __getitem__(self, key):
        if isinstance(key, str):
            for c in self.controllers:
                if c.name == key:
                    return c
            raise KeyError(f"no controller named {key!r} (have: {', '.join(self.names)})")
        return self.controllers[key]

    @property
    def names(self) -> list[str]:
        return [c.name for c in self.controllers]

    def summary(self) -> dict:
        """The same object as the CLI's summary.json."""
        return {"scenario": self.scenario, "controllers": [c.summary() for c in self.controllers]}

    def __repr__(self) -> str:
        return f"RunResult({self.scenario.get('name')!r}, controllers={self.names})"


def _source(scenario: Any, source: str | None) -> tuple[str, str]:
    """(TOML text or path, kind) for a path or a dict."""
    if is_scenario_path(scenario):
        return os.fsdecode(scenario), "file"
    if isinstance(scenario, Mapping):
        return to_toml(scenario), "text"
    raise TypeError(f"scenario must be a path or a dict, got {type(scenario).__name__}")


def load(scenario: Any, *, source: str | None = None) -> dict:
    """Loads and validates a scenario (path or dict) without running it; returns
    summary.json's "scenario" object. Raises ConfigError like ``dcservo run``."""
    arg, kind = _source(scenario, source)
    ext = extension()
    if kind == "file":
        return ext._check_file(arg)
    return ext._check_string(arg, source or "<scenario dict>")


def run(scenario: Any, *, source: str | None = None) -> RunResult:
    """Runs every [[controller]] of a scenario: a path to a TOML file or a dict
    with the same keys (see dcservo.scenario.to_toml).

    Same C++ code as ``dcservo run``: the figures equal summary.json's to the
    last digit. ``source`` names a dict scenario in error messages (default
    "<scenario dict>"; line numbers then refer to ``to_toml(scenario)``).
    Raises ConfigError (a ValueError) with the CLI's message.
    """
    arg, kind = _source(scenario, source)
    ext = extension()
    raw = ext._run_file(arg) if kind == "file" else ext._run_string(arg, source or "<scenario dict>")
    controllers = []
    for c in raw["controllers"]:
        summary = dict(c["summary"])
        name, typ = summary.pop("name"), summary.pop("type")
        controllers.append(ControllerResult(name, typ, summary, c["signals"]))
    return RunResult(raw["scenario"], controllers)
