"""dcservo.plot — the paper's figure set (Figs. 8–35) and the HTML report.

Works from either source of data:

* results of :func:`dcservo.run` (a list of controller results), or
* a folder written by ``dcservo run`` / ``dcservo paper`` (CSV files whose
  columns are the signal names of ``include/dcservo/sample_record.hpp``).

Figures (one PNG each, every controller on the same axes where it applies):
``fig_angle`` desired and actual angle, ``fig_error`` angle error [deg],
``fig_estimates`` Â and B̂ of the sliding mode controllers beside the true A
and B, ``fig_rho`` switching gain ρ, ``fig_voltage`` applied voltage,
``fig_phase`` e₁ against e₂, ``fig_energy`` cumulative energy by Eq. 40.

Command line (used by the C++ ``dcservo paper``)::

    python3 -m dcservo.plot paper DIR [--html]   # DIR/<profile>/<case>/fig_*.png, DIR/report.html
    python3 -m dcservo.plot run DIR              # DIR/fig_*.png for a `dcservo run` folder
    python3 -m dcservo.plot sweep DIR [--html]   # DIR/fig_sweep_*.png, DIR/report.html of a sweep

A sweep's figures (histograms per figure and controller, each figure against
each varied key, the worst runs marked) are :mod:`dcservo.plot_sweep`'s,
re-exported here: ``plot_sweep_histograms``, ``plot_sweep_scatter``,
``plot_sweep_dir``, ``write_sweep_report``.

Every ``plot_<figure>`` function takes any log with the columns it needs
(REQUIRED_COLUMNS: a dict of arrays, a pandas DataFrame, {name: log}, or a
RunResult), draws into ``ax``/``fig`` when given, returns the matplotlib
Figure, and raises MissingColumnsError naming the columns a log lacks.

This module needs numpy and matplotlib only, never the compiled extension.
"""
from __future__ import annotations

import argparse
import html
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Iterable, Mapping

import warnings

import numpy as np
import matplotlib.pyplot as plt

# The backend policy is _plotting's: none chosen on import, Agg from the command line.
from ._plotting import CHECK_JS, CONTROLLER_ORDER, CSS, controller_color, img, use_file_backend
# A sweep's figures, re-exported (plot_sweep imports _plotting, never this module).
from .plot_sweep import plot_sweep_dir, plot_sweep_histograms, plot_sweep_scatter, write_sweep_report

__all__ = [
    "FIGURES", "CONTROLLER_ORDER", "REQUIRED_COLUMNS", "MissingColumnsError",
    "load_run_dir", "plot", "plot_angle", "plot_error", "plot_estimates", "plot_rho", "plot_voltage",
    "plot_phase", "plot_energy", "plot_moves", "plot_figures", "plot_run_dir", "plot_paper_dir", "write_report",
    "plot_sweep_histograms", "plot_sweep_scatter", "plot_sweep_dir", "write_sweep_report",
]

#: File stem and caption of every figure, in report order.
FIGURES = (
    ("fig_angle", "Desired and actual angle"),
    ("fig_error", "Angle error θ_d − θ"),
    ("fig_estimates", "Estimated Â and B̂ (sliding mode controllers) and the true A, B"),
    ("fig_rho", "Switching gain ρ"),
    ("fig_voltage", "Input voltage"),
    ("fig_phase", "Phase portrait e₁ against e₂"),
    ("fig_energy", "Cumulative energy (Eq. 40)"),
)
_RAD2DEG = 180.0 / math.pi
_DPI = 100
_SIZE = (6.4, 3.6)

Signals = Mapping[str, np.ndarray]


# --------------------------------------------------------------------------- data
def load_csv(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """One `dcservo run` CSV as {signal name: array} ("nan" cells become NaN)."""
    with open(path, "r", encoding="utf-8") as f:
        header = f.readline().strip().split(",")
        data = np.loadtxt(f, delimiter=",", dtype=np.float64, ndmin=2)
    if data.size == 0:
        data = np.empty((0, len(header)))
    return {name: data[:, n] for n, name in enumerate(header)}


def _ordered(names: Iterable[str]) -> list[str]:
    names = list(names)
    known = [n for n in CONTROLLER_ORDER if n in names]
    return known + [n for n in names if n not in known]


def load_run_dir(folder: str | os.PathLike) -> dict[str, dict[str, np.ndarray]]:
    """{controller name: signals} of a folder written by `dcservo run`.

    The controller names come from the folder's summary.json when present
    (in its order), otherwise from the CSV file names.
    """
    folder = Path(folder)
    names: list[str] = []
    summary = folder / "summary.json"
    if summary.exists():
        with open(summary, encoding="utf-8") as f:
            names = [c["name"] for c in json.load(f).get("controllers", [])]
    files = {p.stem: p for p in folder.glob("*.csv")}
    if not names:
        names = _ordered(files)
    out: dict[str, dict[str, np.ndarray]] = {}
    for name in names:
        path = files.get(name) or files.get(_slug(name))
        if path is not None:
            out[name] = load_csv(path)
    return out


def _slug(name: str) -> str:
    """The C++ file_slug: characters outside [A-Za-z0-9._-] become '_'."""
    s = "".join(c if (c.isascii() and (c.isalnum() or c in "-_.")) else "_" for c in name)
    return "_" + s if (not s or s[0] == ".") else s


def _columns(log) -> dict:
    """{column: array} of one log (a mapping of arrays or a pandas DataFrame)."""
    if hasattr(log, "columns") and hasattr(log, "to_numpy"):  # pandas DataFrame
        return {str(c): log[c].to_numpy(dtype=float) for c in log.columns}
    return {k: np.asarray(v, dtype=float) for k, v in dict(log).items()}


def _is_log(obj) -> bool:
    """True for one log (columns → arrays), False for {name: log}."""
    if hasattr(obj, "columns") and hasattr(obj, "to_numpy"):
        return True
    if isinstance(obj, Mapping):
        return bool(obj) and all(not isinstance(v, Mapping) and not hasattr(v, "columns") and np.ndim(v) == 1
                                 for v in obj.values())
    return False


def _as_signals(results) -> dict[str, Signals]:
    """Accepts one log, {name: log}, or a sequence of results of dcservo.run."""
    if _is_log(results):
        return {"log": _columns(results)}
    if isinstance(results, Mapping):
        return {name: _columns(log) for name, log in results.items()}
    out: dict[str, Signals] = {}
    for r in results:
        out[r.name] = r.signals
    return out


# --------------------------------------------------------------------------- figures
#: The columns each figure needs (the CSV names of sample_record.hpp).
REQUIRED_COLUMNS = {
    "angle": ("t_s", "theta_rad"),
    "error": ("t_s", "true_error_deg"),
    "estimates": ("t_s", "a_hat_per_s", "b_hat"),
    "rho": ("t_s", "rho"),
    "voltage": ("t_s", "voltage_v"),
    "phase": ("e1_rad", "e2_rad_per_s"),
    "energy": ("t_s", "energy_paper_j"),
}


class MissingColumnsError(ValueError):
    """A log lacks columns a figure needs; ``missing`` maps log name → missing columns."""

    def __init__(self, figure: str, missing: dict[str, list[str]], have: dict[str, list[str]]):
        self.figure, self.missing = figure, missing
        parts = [f"{name!r} lacks {', '.join(cols)} (has: {', '.join(have[name]) or 'nothing'})"
                 for name, cols in missing.items()]
        super().__init__(f"figure {figure!r} needs columns {', '.join(REQUIRED_COLUMNS[figure])}: " + "; ".join(parts))


def _derive(sig: Signals) -> Signals:
    """Columns that follow from others (a user's log may have θ_d and θ but no error)."""
    sig = dict(sig)
    if "true_error_deg" not in sig and "theta_ref_rad" in sig and "theta_rad" in sig:
        sig["true_error_deg"] = (np.asarray(sig["theta_ref_rad"]) - np.asarray(sig["theta_rad"])) * _RAD2DEG
    if "e1_rad" not in sig and "theta_ref_rad" in sig and "theta_rad" in sig:
        sig["e1_rad"] = np.asarray(sig["theta_ref_rad"]) - np.asarray(sig["theta_rad"])
    return sig


def _prepare(figure: str, results, optional: bool = False) -> tuple[dict[str, Signals], list[str]]:
    """(data, names) for a figure; MissingColumnsError when no log (or, unless optional, any log) has the columns."""
    data = {k: _derive(v) for k, v in _as_signals(results).items()}
    need = REQUIRED_COLUMNS[figure]
    missing = {name: [c for c in need if c not in sig] for name, sig in data.items()}
    missing = {k: v for k, v in missing.items() if v}
    if missing and (not optional or len(missing) == len(data)):
        raise MissingColumnsError(figure, missing, {k: sorted(v) for k, v in data.items()})
    names = [n for n in _ordered(data) if n not in missing]
    return data, names


def _has(sig: Signals, key: str) -> bool:
    v = sig.get(key)
    return v is not None and len(v) > 0 and bool(np.isfinite(v).any())


def _is_axes(ax) -> bool:
    return hasattr(ax, "plot") and hasattr(ax, "figure")


def _axes_pair(ax, figure: str, panels: str):
    """(first, second) of ``ax`` for a two-panel figure, or a ValueError that says what to pass."""
    try:
        first, second = ax
    except (TypeError, ValueError):
        first = second = None
    if not (_is_axes(first) and _is_axes(second)):
        raise ValueError(f"plot({figure!r}, ax=...) draws two panels ({panels}): pass a pair of axes, "
                         f"e.g. ax=fig.subplots(1, 2), or fig=... for a new pair on that figure") from None
    return first, second


def _axes(ax, fig, title: str, ylabel: str, xlabel: str = "time [s]"):
    """(fig, ax): the given axes, a new axes on the given figure, or a new figure."""
    if ax is not None and not _is_axes(ax):
        raise ValueError(f"ax= takes one matplotlib Axes for the {title!r} figure, got {type(ax).__name__}")
    if ax is None:
        if fig is None:
            fig, ax = plt.subplots(figsize=_SIZE, dpi=_DPI)
            fig.subplots_adjust(left=0.12, right=0.97, bottom=0.14, top=0.9)
        else:
            ax = fig.add_subplot(1, 1, 1)
    fig = ax.figure
    ax.set_title(title, fontsize=10)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    return fig, ax


def _legend(*axes) -> None:
    # Fixed legend place: "best" costs a full extra pass over 10⁴-point lines.
    for ax in axes:
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8, loc="upper right", framealpha=0.85)


def plot_angle(results, ax=None, fig=None, title: str = "angle"):
    """Desired θ_d and actual θ [deg] against time [s]; returns the Figure."""
    data, names = _prepare("angle", results)
    fig, ax = _axes(ax, fig, title, "angle [deg]")
    for n, name in enumerate(names):
        s = data[name]
        if n == 0 and "theta_ref_rad" in s:
            ax.plot(s["t_s"], s["theta_ref_rad"] * _RAD2DEG, color="black", lw=1.6, ls="--", label="desired")
        ax.plot(s["t_s"], s["theta_rad"] * _RAD2DEG, color=controller_color(name, n), lw=1.0, label=name)
    _legend(ax)
    return fig


def plot_error(results, ax=None, fig=None, title: str = "angle error"):
    """Angle error θ_d − θ [deg] against time [s] (true_error_deg, or derived from θ_d and θ); returns the Figure."""
    data, names = _prepare("error", results)
    fig, ax = _axes(ax, fig, title, "θ_d − θ [deg]")
    for n, name in enumerate(names):
        s = data[name]
        ax.plot(s["t_s"], s["true_error_deg"], color=controller_color(name, n), lw=0.9, label=name)
    ax.axhline(0.0, color="black", lw=0.6)
    _legend(ax)
    return fig


def plot_estimates(results, ax=None, fig=None, title: str = "RLS estimates"):
    """Â [1/s] and B̂ [rad/s² per V] of the estimating controllers beside the true A and B
    (a_true_per_s, b_true when present), two axes; ``ax`` may be a pair of axes. Returns the Figure."""
    data, names = _prepare("estimates", results, optional=True)
    if ax is not None:
        ax_a, ax_b = _axes_pair(ax, "estimates", "Â and B̂")
        fig = ax_a.figure
    else:
        if fig is None:
            fig = plt.figure(figsize=(_SIZE[0] * 1.5, _SIZE[1]), dpi=_DPI)
            fig.subplots_adjust(left=0.08, right=0.98, bottom=0.14, top=0.88, wspace=0.25)
        ax_a, ax_b = fig.subplots(1, 2)
    fig.suptitle(title, fontsize=10)
    truth_drawn = False
    any_est = False
    for n, name in enumerate(names):
        s = data[name]
        if not _has(s, "a_hat_per_s"):
            continue
        any_est = True
        if not truth_drawn and "a_true_per_s" in s and "b_true" in s:
            ax_a.plot(s["t_s"], s["a_true_per_s"], color="black", lw=1.6, ls="--", label="true A")
            ax_b.plot(s["t_s"], s["b_true"], color="black", lw=1.6, ls="--", label="true B")
            truth_drawn = True
        ax_a.plot(s["t_s"], s["a_hat_per_s"], color=controller_color(name, n), lw=1.0, label=f"Â {name}")
        ax_b.plot(s["t_s"], s["b_hat"], color=controller_color(name, n), lw=1.0, label=f"B̂ {name}")
    for a, lab in ((ax_a, "Â [1/s]"), (ax_b, "B̂ [rad/s² per V]")):
        a.set_xlabel("time [s]")
        a.set_ylabel(lab)
        a.grid(True, alpha=0.3)
        if not any_est:
            a.text(0.5, 0.5, "no estimator in this run", ha="center", va="center", transform=a.transAxes)
    if truth_drawn:
        # Zoom on the truth: the first samples of an RLS start far away.
        for a, key in ((ax_a, "a_true_per_s"), (ax_b, "b_true")):
            ref = np.nanmax(np.abs(next(data[n][key] for n in names if _has(data[n], "a_hat_per_s") and key in data[n])))
            if np.isfinite(ref) and ref > 0:
                a.set_ylim(-0.5 * ref, 2.5 * ref)
    _legend(ax_a, ax_b)
    return fig


def plot_rho(results, ax=None, fig=None, title: str = "switching gain ρ"):
    """Switching gain ρ [rad/s²] of the sliding mode controllers against time [s]; returns the Figure."""
    data, names = _prepare("rho", results, optional=True)
    fig, ax = _axes(ax, fig, title, "ρ [rad/s²]")
    drawn = False
    for n, name in enumerate(names):
        s = data[name]
        if _has(s, "rho"):
            ax.plot(s["t_s"], s["rho"], color=controller_color(name, n), lw=1.0, label=name)
            drawn = True
    if not drawn:
        ax.text(0.5, 0.5, "no sliding mode controller in this run", ha="center", va="center", transform=ax.transAxes)
    _legend(ax)
    return fig


def plot_voltage(results, ax=None, fig=None, title: str = "input voltage"):
    """Applied voltage v [V] against time [s]: the whole run and a zoom on 5 % of it where
    chattering shows (``ax`` may be one axes: no zoom, or a pair). Returns the Figure."""
    data, names = _prepare("voltage", results)
    if ax is not None and not isinstance(ax, (tuple, list, np.ndarray)):
        fig, ax = _axes(ax, None, title, "v [V]")
        ax_z = None
    else:
        if ax is not None:
            ax, ax_z = _axes_pair(ax, "voltage", "the run and a zoom")
            fig = ax.figure
        else:
            if fig is None:
                fig = plt.figure(figsize=(_SIZE[0] * 1.5, _SIZE[1]), dpi=_DPI)
                fig.subplots_adjust(left=0.08, right=0.98, bottom=0.14, top=0.88, wspace=0.2)
            ax, ax_z = fig.subplots(1, 2, gridspec_kw={"width_ratios": [3, 2]})
        fig.suptitle(title, fontsize=10)
    t_end = max((float(data[nm]["t_s"][-1]) for nm in names if len(data[nm]["t_s"])), default=1.0)
    z0, z1 = 0.5 * t_end, 0.55 * t_end
    for n, name in enumerate(names):
        s = data[name]
        ax.plot(s["t_s"], s["voltage_v"], color=controller_color(name, n), lw=0.6, alpha=0.85, label=name)
        if ax_z is not None:
            sel = (s["t_s"] >= z0) & (s["t_s"] <= z1)
            ax_z.plot(s["t_s"][sel], s["voltage_v"][sel], color=controller_color(name, n), lw=0.8, alpha=0.9)
    ax.set_ylabel("v [V]")
    for a in (ax, ax_z):
        if a is not None:
            a.set_xlabel("time [s]")
            a.grid(True, alpha=0.3)
    if ax_z is not None:
        ax_z.set_title(f"zoom {z0:.2f}–{z1:.2f} s", fontsize=9)
    _legend(ax)
    return fig


def plot_phase(results, ax=None, fig=None, title: str = "phase portrait"):
    """Phase portrait e₂ [rad/s] against e₁ [rad] (start marked); returns the Figure."""
    data, names = _prepare("phase", results)
    fig, ax = _axes(ax, fig, title, "e₂ [rad/s]", xlabel="e₁ [rad]")
    for n, name in enumerate(names):
        s = data[name]
        ax.plot(s["e1_rad"], s["e2_rad_per_s"], color=controller_color(name, n), lw=0.7, label=name)
        if len(s["e1_rad"]):
            ax.plot(s["e1_rad"][:1], s["e2_rad_per_s"][:1], "o", color=controller_color(name, n), ms=3)
    _legend(ax)
    return fig


def plot_energy(results, ax=None, fig=None, title: str = "cumulative energy (Eq. 40)"):
    """Cumulative energy by Eq. 40 [J] against time [s]; returns the Figure."""
    data, names = _prepare("energy", results)
    fig, ax = _axes(ax, fig, title, "energy [J]")
    for n, name in enumerate(names):
        s = data[name]
        ax.plot(s["t_s"], s["energy_paper_j"], color=controller_color(name, n), lw=1.0, label=name)
    _legend(ax)
    return fig


def plot_moves(results, ax=None, fig=None, title: str = "moves", band_fraction: float | None = None):
    """The move figure: desired θ_d and actual θ [deg] of each controller, the
    settling band around each segment's target (shaded, from the segment's start
    to its end) and a mark at each controller's settling time (docs/model.md §9,
    "Figures per move"). results: a RunResult or ControllerResult of a move or
    step scenario (it needs their ``moves``); returns the Figure."""
    controllers = list(results) if hasattr(results, "controllers") else [results]
    if not controllers or not any(getattr(c, "moves", None) for c in controllers):
        raise ValueError("plot 'moves' needs the results of a move or step reference (no segments in these results)")
    if band_fraction is None:
        prov = getattr(results, "provenance", {}) or {}
        band_fraction = (prov.get("resolved_scenario", {}).get("reference", {}) or {}).get("settling_band_fraction")
        band_fraction = 0.02 if band_fraction is None else float(band_fraction)
    fig, ax = _axes(ax, fig, title, "angle [deg]")
    first = controllers[0]
    s0 = first.signals
    t_end = float(s0["t_s"][-1]) if len(s0["t_s"]) else 0.0
    if "theta_ref_rad" in s0:
        ax.plot(s0["t_s"], np.asarray(s0["theta_ref_rad"]) * _RAD2DEG, color="black", lw=1.4, ls="--", label="desired")
    for m in first.moves:
        d = abs(m["target_rad"] - m["from_rad"])
        if d <= 0:
            continue
        end = min(m["end_s"], t_end) if m["end_s"] is not None else t_end
        half = band_fraction * d * _RAD2DEG
        tgt = m["target_rad"] * _RAD2DEG
        ax.fill_between([m["start_s"], end], tgt - half, tgt + half, color="0.6", alpha=0.25, lw=0,
                        label=f"±{100 * band_fraction:g} % band" if m is first.moves[0] else None)
    for n, c in enumerate(controllers):
        color = controller_color(c.name, n)
        ax.plot(c.signals["t_s"], np.asarray(c.signals["theta_rad"]) * _RAD2DEG, color=color, lw=1.0, label=c.name)
        for m in c.moves:
            if m.get("settling_time_s") is None:
                continue
            ts = m["start_s"] + m["settling_time_s"]
            ax.axvline(ts, color=color, lw=0.7, ls=":")
            ax.plot([ts], [m["target_rad"] * _RAD2DEG], marker="o", ms=4, color=color)
    _legend(ax)
    return fig


_PLOTTERS = {"angle": plot_angle, "error": plot_error, "estimates": plot_estimates, "rho": plot_rho,
             "voltage": plot_voltage, "phase": plot_phase, "energy": plot_energy}


def plot(figure: str, results, ax=None, fig=None, title: str | None = None):
    """One figure of the set by name ('angle', 'error', 'estimates', 'rho', 'voltage',
    'phase', 'energy'; a ``fig_`` prefix is accepted); returns the matplotlib Figure."""
    key = figure[4:] if figure.startswith("fig_") else figure
    if key not in _PLOTTERS:
        raise ValueError(f"unknown figure {figure!r} (allowed: {', '.join(_PLOTTERS)})")
    kw = {} if title is None else {"title": title}
    return _PLOTTERS[key](results, ax=ax, fig=fig, **kw)


def plot_figures(results, out_dir: str | os.PathLike, title: str = "") -> list[Path]:
    """Writes the seven figures of the paper's set into out_dir as PNG; returns their paths.

    results: any log(s) accepted by the plot_* functions. A figure whose
    columns no log has is skipped with a warning naming the missing columns.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    data = _as_signals(results)
    prefix = f"{title}: " if title else ""
    written: list[Path] = []
    for stem, _caption in FIGURES:
        key = stem[4:]
        try:
            fig = plot(key, data, title=prefix + _PLOTTERS[key].__defaults__[-1])
        except MissingColumnsError as e:
            warnings.warn(f"{stem} skipped: {e}", stacklevel=2)
            continue
        path = out / f"{stem}.png"
        fig.savefig(path, dpi=_DPI)
        plt.close(fig)
        written.append(path)
    return written


def plot_run_dir(folder: str | os.PathLike, title: str = "") -> list[Path]:
    """Figures of a `dcservo run` folder, written into the folder."""
    folder = Path(folder)
    if not title and (folder / "summary.json").exists():
        with open(folder / "summary.json", encoding="utf-8") as f:
            title = json.load(f).get("scenario", {}).get("name", "")
    return plot_figures(load_run_dir(folder), folder, title)


def _plot_case(args) -> list[str]:
    folder, title = args
    return [str(p) for p in plot_run_dir(folder, title)]


def _paper_layout(folder: Path) -> tuple[list[str], list[str]]:
    """The profiles and case ids of a `dcservo paper` folder, as its summary.json lists them."""
    with open(folder / "summary.json", encoding="utf-8") as f:
        scenario = json.load(f).get("scenario", {})
    return list(scenario.get("profiles", [])), list(scenario.get("cases", []))


def _case_title(case_dir: Path, case: str) -> str:
    """The case's scenario name ("case 1-1: ramp, no attachment"), from its summary.json."""
    try:
        with open(case_dir / "summary.json", encoding="utf-8") as f:
            return str(json.load(f)["scenario"]["name"])
    except (OSError, KeyError, TypeError, ValueError):
        return case


def _ignore_interrupts() -> None:
    """In a pool worker: Ctrl-C is for the parent, which stops the pool (no traceback per worker)."""
    import signal
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def plot_paper_dir(folder: str | os.PathLike, jobs: int | None = None) -> list[Path]:
    """Figures for every <profile>/<case> of a `dcservo paper` folder."""
    folder = Path(folder)
    work = []
    profiles, cases = _paper_layout(folder)
    for profile in profiles:
        for case in cases:
            d = folder / profile / case
            if d.is_dir():
                work.append((str(d), f"{_case_title(d, case)} ({profile} sensor)"))
    jobs = jobs if jobs is not None else min(len(work), os.cpu_count() or 1, 4)
    if jobs > 1 and len(work) > 1:
        # A process pool that fails when a worker dies (BrokenProcessPool), where
        # multiprocessing.Pool would wait for its result forever.
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(jobs, mp_context=mp.get_context("fork"), initializer=_ignore_interrupts) as pool:
            lists = list(pool.map(_plot_case, work))
    else:
        lists = [_plot_case(w) for w in work]
    return [Path(p) for lst in lists for p in lst]


# --------------------------------------------------------------------------- report
def write_report(folder: str | os.PathLike, out: str | os.PathLike | None = None) -> Path:
    """DIR/report.html for a `dcservo paper` folder: Tables 7–8, the claims, every figure.

    One self-contained page: the figures are embedded as data URIs, the style
    is inline, nothing is fetched from the network.
    """
    folder = Path(folder)
    with open(folder / "summary.json", encoding="utf-8") as f:
        summary = json.load(f)
    profiles, cases = _paper_layout(folder)
    prov = summary.get("provenance", {})
    mark = (f" — shortened run: {prov.get('duration_run_s'):g} s of {prov.get('duration_scenario_s'):g} s"
            if prov.get("shortened") else "")
    tables = folder / "tables.html"
    parts = ['<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">',
             '<meta name="viewport" content="width=device-width, initial-scale=1">',
             f"<title>dcservo — paper reproduction report{html.escape(mark)}</title>",
             f"<style>{CSS}</style></head><body>",
             "" if tables.exists() else f"<h1>dcservo — paper reproduction report{html.escape(mark)}</h1>",
             '<p class="note">RLS-based sliding mode position control of a DC motor with a self-tuning rule '
             "(J. Mech. Sci. Technol. 2020), simulated on the QUBE-Servo 2 model with the defaults of docs/model.md. "
             "The paper's numbers come from hardware; these come from simulation.</p>",
             '<p class="muted" id="render-check">figures not checked (JavaScript off)</p>',
             '<nav><a href="#provenance">Provenance</a><a href="#stated">Paper vs ours</a>'
             '<a href="#tables">Tables 7–8</a><a href="#claims">Claims</a>']
    for p in profiles:
        for c in cases:
            parts.append(f'<a href="#{p}-{c}">{html.escape(p)} {html.escape(c[5:])}</a>')
    parts.append("</nav>")

    # Every table (provenance, the paper's stated numbers, Tables 7-8, the claims with
    # the estimator's health) comes formatted from the C++ side: one formatter.
    if tables.exists():
        parts.append('<div class="tables-fragment">' + tables.read_text(encoding="utf-8") + "</div>")
    else:
        parts.append('<p class="fails">tables.html missing: this folder was not written by `dcservo paper`.</p>')

    for p in profiles:
        for c in cases:
            d = folder / p / c
            parts.append(f'<h2 id="{p}-{c}">{html.escape(_case_title(d, c))} — '
                         f"<code>{html.escape(p)}</code> sensor{html.escape(mark)}</h2><div class=\"figs\">")
            for stem, caption in FIGURES:
                png = d / f"{stem}.png"
                if png.exists():
                    parts.append(img(png, caption, wide=(stem in ("fig_estimates", "fig_voltage"))))
                else:
                    parts.append(f'<p class="muted">{html.escape(stem)}.png missing</p>')
            parts.append("</div>")
    parts.append(f"<script>{CHECK_JS}</script></body></html>\n")
    target = Path(out) if out is not None else folder / "report.html"
    target.write_text("".join(parts), encoding="utf-8")
    return target


# --------------------------------------------------------------------------- CLI
def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python3 -m dcservo.plot", description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    pp = sub.add_parser("paper", help="figures for every profile/case of a `dcservo paper` folder")
    pp.add_argument("dir")
    pp.add_argument("--html", action="store_true", help="also write DIR/report.html")
    pp.add_argument("--jobs", type=int, default=None, help="parallel worker processes (default: CPUs, at most 4)")
    ps = sub.add_parser("sweep", help="figures for a `dcservo sweep` folder")
    ps.add_argument("dir")
    ps.add_argument("--html", action="store_true", help="also write DIR/report.html")
    pr = sub.add_parser("run", help="figures for a `dcservo run` folder")
    pr.add_argument("dir")
    pr.add_argument("--title", default="")
    for p in (pp, ps, pr):
        p.add_argument("--quiet", action="store_true", help="print nothing on success")
    args = ap.parse_args(argv)
    use_file_backend()  # files only, from the command line
    start = time.perf_counter()
    if not Path(args.dir).is_dir():
        print(f"error: {args.dir} is not a folder", file=sys.stderr)
        return 2
    if args.command == "paper":
        written = plot_paper_dir(args.dir, args.jobs)
        if not written:
            print(f"error: no <profile>/<case> folders under {args.dir}", file=sys.stderr)
            return 1
        if args.html:
            write_report(args.dir)
    elif args.command == "sweep":
        written = plot_sweep_dir(args.dir)
        if args.html:
            write_sweep_report(args.dir)
    else:
        written = plot_run_dir(args.dir, args.title)
    if not args.quiet:
        print(f"dcservo.plot: {len(written)} figures in {time.perf_counter() - start:.1f} s", file=sys.stderr)
    return 0


def _quiet_main() -> int:
    """main() as a program: Ctrl-C or SIGTERM (dcservo stopping its plotting child) ends it with
    status 130/143 and no traceback; the pool's workers are stopped with it."""
    import signal

    def stop(signum, _frame):
        raise SystemExit(128 + signum)
    signal.signal(signal.SIGTERM, stop)
    try:
        return main()
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(_quiet_main())
