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

This module needs numpy and matplotlib only, never the compiled extension.
"""
from __future__ import annotations

import argparse
import base64
import html
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Iterable, Mapping

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

__all__ = [
    "FIGURES", "PROFILES", "CASES", "CONTROLLER_ORDER",
    "load_run_dir", "plot_figures", "plot_run_dir", "plot_paper_dir", "write_report",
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
PROFILES = ("ideal", "encoder")
CASES = ("case-1-1", "case-1-2", "case-2-1", "case-2-2")
CONTROLLER_ORDER = ("smc-fixed", "smc-adaptive", "lqr", "pid")
CASE_TITLES = {
    "case-1-1": "case 1-1: ramp, no attachment",
    "case-1-2": "case 1-2: ramp, disk",
    "case-2-1": "case 2-1: sine, no attachment",
    "case-2-2": "case 2-2: sine, disk",
}
_COLORS = {"smc-fixed": "tab:red", "smc-adaptive": "tab:blue", "lqr": "tab:green", "pid": "tab:orange"}
_FALLBACK = ("tab:purple", "tab:brown", "tab:pink", "tab:gray", "tab:olive", "tab:cyan")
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


def _as_signals(results) -> dict[str, Signals]:
    """Accepts {name: signals}, or a sequence of results of dcservo.run."""
    if isinstance(results, Mapping):
        return dict(results)
    out: dict[str, Signals] = {}
    for r in results:
        out[r.name] = r.signals
    return out


# --------------------------------------------------------------------------- figures
def _color(name: str, n: int) -> str:
    return _COLORS.get(name, _FALLBACK[n % len(_FALLBACK)])


def _has(sig: Signals, key: str) -> bool:
    v = sig.get(key)
    return v is not None and len(v) > 0 and bool(np.isfinite(v).any())


def _new(title: str, ylabel: str, xlabel: str = "time [s]"):
    fig, ax = plt.subplots(figsize=_SIZE, dpi=_DPI)
    fig.subplots_adjust(left=0.12, right=0.97, bottom=0.14, top=0.9)
    ax.set_title(title, fontsize=10)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    return fig, ax


def _save(fig, path: Path, legend_axes=(), legend_loc="upper right") -> None:
    # Fixed legend place and margins: "best" and tight_layout each cost a full
    # extra pass over 10⁴-point lines.
    for ax in legend_axes:
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8, loc=legend_loc, framealpha=0.85)
    fig.savefig(path, dpi=_DPI)
    plt.close(fig)


def plot_figures(results, out_dir: str | os.PathLike, title: str = "") -> list[Path]:
    """Writes the seven figures of the paper's set into out_dir; returns their paths.

    results: {controller name: {signal name: array}} or the list returned by
    dcservo.run. Controllers without a signal (e.g. ρ for PID) are left out
    of that figure; a figure with no data at all says so on its axes.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    data = _as_signals(results)
    names = _ordered(data)
    prefix = f"{title}: " if title else ""
    written: list[Path] = []

    def done(fig, stem, axes):
        path = out / f"{stem}.png"
        _save(fig, path, axes)
        written.append(path)

    # angle
    fig, ax = _new(prefix + "angle", "angle [deg]")
    for n, name in enumerate(names):
        s = data[name]
        if n == 0:
            ax.plot(s["t_s"], s["theta_ref_rad"] * _RAD2DEG, color="black", lw=1.6, ls="--", label="desired")
        ax.plot(s["t_s"], s["theta_rad"] * _RAD2DEG, color=_color(name, n), lw=1.0, label=name)
    done(fig, "fig_angle", [ax])

    # error
    fig, ax = _new(prefix + "angle error", "θ_d − θ [deg]")
    for n, name in enumerate(names):
        s = data[name]
        ax.plot(s["t_s"], s["true_error_deg"], color=_color(name, n), lw=0.9, label=name)
    ax.axhline(0.0, color="black", lw=0.6)
    done(fig, "fig_error", [ax])

    # estimates: two subplots
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(_SIZE[0] * 1.5, _SIZE[1]), dpi=_DPI)
    fig.subplots_adjust(left=0.08, right=0.98, bottom=0.14, top=0.88, wspace=0.25)
    fig.suptitle(prefix + "RLS estimates", fontsize=10)
    truth_drawn = False
    any_est = False
    for n, name in enumerate(names):
        s = data[name]
        if not _has(s, "a_hat_per_s"):
            continue
        any_est = True
        if not truth_drawn:
            ax_a.plot(s["t_s"], s["a_true_per_s"], color="black", lw=1.6, ls="--", label="true A")
            ax_b.plot(s["t_s"], s["b_true"], color="black", lw=1.6, ls="--", label="true B")
            truth_drawn = True
        ax_a.plot(s["t_s"], s["a_hat_per_s"], color=_color(name, n), lw=1.0, label=f"Â {name}")
        ax_b.plot(s["t_s"], s["b_hat"], color=_color(name, n), lw=1.0, label=f"B̂ {name}")
    for ax, lab in ((ax_a, "Â [1/s]"), (ax_b, "B̂ [rad/s² per V]")):
        ax.set_xlabel("time [s]")
        ax.set_ylabel(lab)
        ax.grid(True, alpha=0.3)
        if not any_est:
            ax.text(0.5, 0.5, "no estimator in this run", ha="center", va="center", transform=ax.transAxes)
    if truth_drawn:
        # Zoom on the truth: the first samples of an RLS start far away.
        for ax, key in ((ax_a, "a_true_per_s"), (ax_b, "b_true")):
            ref = np.nanmax(np.abs(next(data[n][key] for n in names if _has(data[n], "a_hat_per_s"))))
            if np.isfinite(ref) and ref > 0:
                ax.set_ylim(-0.5 * ref, 2.5 * ref)
    done(fig, "fig_estimates", [ax_a, ax_b])

    # rho
    fig, ax = _new(prefix + "switching gain ρ", "ρ [rad/s²]")
    drawn = False
    for n, name in enumerate(names):
        s = data[name]
        if _has(s, "rho"):
            ax.plot(s["t_s"], s["rho"], color=_color(name, n), lw=1.0, label=name)
            drawn = True
    if not drawn:
        ax.text(0.5, 0.5, "no sliding mode controller in this run", ha="center", va="center", transform=ax.transAxes)
    done(fig, "fig_rho", [ax])

    # voltage
    # voltage: the whole run, and a zoom on 5 % of it where chattering shows
    fig, (ax, ax_z) = plt.subplots(1, 2, figsize=(_SIZE[0] * 1.5, _SIZE[1]), dpi=_DPI,
                                   gridspec_kw={"width_ratios": [3, 2]})
    fig.subplots_adjust(left=0.08, right=0.98, bottom=0.14, top=0.88, wspace=0.2)
    fig.suptitle(prefix + "input voltage", fontsize=10)
    t_end = max((float(data[nm]["t_s"][-1]) for nm in names if len(data[nm]["t_s"])), default=1.0)
    z0, z1 = 0.5 * t_end, 0.55 * t_end
    for n, name in enumerate(names):
        s = data[name]
        ax.plot(s["t_s"], s["voltage_v"], color=_color(name, n), lw=0.6, alpha=0.85, label=name)
        sel = (s["t_s"] >= z0) & (s["t_s"] <= z1)
        ax_z.plot(s["t_s"][sel], s["voltage_v"][sel], color=_color(name, n), lw=0.8, alpha=0.9)
    ax.set_ylabel("v [V]")
    ax_z.set_title(f"zoom {z0:.2f}–{z1:.2f} s", fontsize=9)
    for a in (ax, ax_z):
        a.set_xlabel("time [s]")
        a.grid(True, alpha=0.3)
    done(fig, "fig_voltage", [ax])

    # phase portrait
    fig, ax = _new(prefix + "phase portrait", "e₂ [rad/s]", xlabel="e₁ [rad]")
    for n, name in enumerate(names):
        s = data[name]
        ax.plot(s["e1_rad"], s["e2_rad_per_s"], color=_color(name, n), lw=0.7, label=name)
        if len(s["e1_rad"]):
            ax.plot(s["e1_rad"][:1], s["e2_rad_per_s"][:1], "o", color=_color(name, n), ms=3)
    done(fig, "fig_phase", [ax])

    # energy
    fig, ax = _new(prefix + "cumulative energy (Eq. 40)", "energy [J]")
    for n, name in enumerate(names):
        s = data[name]
        ax.plot(s["t_s"], s["energy_paper_j"], color=_color(name, n), lw=1.0, label=name)
    done(fig, "fig_energy", [ax])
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


def plot_paper_dir(folder: str | os.PathLike, jobs: int | None = None) -> list[Path]:
    """Figures for every <profile>/<case> of a `dcservo paper` folder."""
    folder = Path(folder)
    work = []
    for profile in PROFILES:
        for case in CASES:
            d = folder / profile / case
            if d.is_dir():
                work.append((str(d), f"{CASE_TITLES.get(case, case)} ({profile} sensor)"))
    jobs = jobs if jobs is not None else min(len(work), os.cpu_count() or 1, 4)
    if jobs > 1 and len(work) > 1:
        import multiprocessing as mp

        with mp.get_context("fork").Pool(jobs) as pool:
            lists = pool.map(_plot_case, work)
    else:
        lists = [_plot_case(w) for w in work]
    return [Path(p) for lst in lists for p in lst]


# --------------------------------------------------------------------------- report
_CSS = """
:root { --fg:#1d2330; --muted:#5b6475; --line:#d8dde6; --ok:#1a7f37; --bad:#b42318; }
* { box-sizing: border-box; }
body { font: 15px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif;
       color: var(--fg); margin: 0 auto; padding: 1.2rem 1.5rem 3rem; max-width: 1400px; }
h1 { font-size: 1.6rem; margin: .2rem 0 .4rem; }
h2 { font-size: 1.25rem; margin: 2rem 0 .6rem; border-bottom: 2px solid var(--line); padding-bottom: .2rem; }
h3 { font-size: 1.05rem; margin: 1.4rem 0 .5rem; }
p.note, .muted { color: var(--muted); }
nav { position: sticky; top: 0; background: #fff; padding: .4rem 0; border-bottom: 1px solid var(--line); z-index: 2; }
nav a { margin-right: .9rem; color: #1f5fbf; text-decoration: none; white-space: nowrap; }
.tables { display: grid; grid-template-columns: repeat(auto-fit, minmax(420px, 1fr)); gap: 0 2rem; }
table { border-collapse: collapse; margin: .3rem 0 1rem; font-variant-numeric: tabular-nums; }
th, td { border: 1px solid var(--line); padding: .25rem .6rem; text-align: right; }
th:first-child, td:first-child { text-align: left; }
thead th { background: #f3f5f9; }
table.claims td, table.claims th { text-align: left; vertical-align: top; }
table.claims td.evidence { font-size: .85rem; color: var(--muted); }
.verdict { font-weight: 600; white-space: nowrap; }
.holds { color: var(--ok); } .fails { color: var(--bad); }
.figs { display: grid; grid-template-columns: repeat(auto-fill, minmax(440px, 1fr)); gap: .8rem; }
figure { margin: 0; border: 1px solid var(--line); border-radius: 6px; padding: .3rem; background: #fff; }
figure.wide { grid-column: span 2; }
figure img { width: 100%; height: auto; display: block; }
figcaption { font-size: .85rem; color: var(--muted); padding: .2rem .3rem 0; }
@media (max-width: 940px) { figure.wide { grid-column: auto; } }
"""

# Marks the page once every embedded image has decoded (headless checks read it).
_CHECK_JS = """
window.addEventListener('load', function () {
  var imgs = document.images, ok = 0;
  for (var n = 0; n < imgs.length; n++) if (imgs[n].complete && imgs[n].naturalWidth > 0) ok++;
  var el = document.getElementById('render-check');
  el.setAttribute('data-images-total', imgs.length);
  el.setAttribute('data-images-decoded', ok);
  el.textContent = ok + ' of ' + imgs.length + ' figures decoded';
});
"""


def _fmt(x, decimals=3) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    return f"{x:.{decimals}f}"


def _table(summary: dict, profile: str, key: str, decimals: int = 3) -> str:
    rows = {}
    for c in summary.get("controllers", []):
        if c.get("profile") == profile:
            rows.setdefault(c["name"], {})[c["case"]] = c.get(key)
    cases = [c for c in summary.get("scenario", {}).get("cases", CASES)]
    head = "".join(f"<th>case {html.escape(c[5:] if c.startswith('case-') else c)}</th>" for c in cases)
    body = []
    for name in _ordered(rows):
        cells = "".join(f"<td>{_fmt(rows[name].get(c), decimals)}</td>" for c in cases)
        body.append(f"<tr><td>{html.escape(name)}</td>{cells}</tr>")
    return f"<table><thead><tr><th>controller</th>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def _img(path: Path, caption: str, wide: bool = False) -> str:
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    cls = ' class="wide"' if wide else ""
    return (f'<figure{cls}><img alt="{html.escape(caption)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>")


def write_report(folder: str | os.PathLike, out: str | os.PathLike | None = None) -> Path:
    """DIR/report.html for a `dcservo paper` folder: Tables 7–8, the claims, every figure.

    One self-contained page: the figures are embedded as data URIs, the style
    is inline, nothing is fetched from the network.
    """
    folder = Path(folder)
    with open(folder / "summary.json", encoding="utf-8") as f:
        summary = json.load(f)
    profiles = [p for p in summary.get("scenario", {}).get("profiles", PROFILES)]
    cases = [c for c in summary.get("scenario", {}).get("cases", CASES)]
    parts = ['<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">',
             '<meta name="viewport" content="width=device-width, initial-scale=1">',
             "<title>dcservo — paper reproduction report</title>",
             f"<style>{_CSS}</style></head><body>",
             "<h1>dcservo — paper reproduction report</h1>",
             '<p class="note">RLS-based sliding mode position control of a DC motor with a self-tuning rule '
             "(J. Mech. Sci. Technol. 2020), simulated on the QUBE-Servo 2 model with the defaults of docs/model.md. "
             "The paper's numbers come from hardware; these come from simulation.</p>",
             '<p class="muted" id="render-check">figures not checked (JavaScript off)</p>',
             '<nav><a href="#tables">Tables 7–8</a><a href="#claims">Claims</a>']
    for p in profiles:
        for c in cases:
            parts.append(f'<a href="#{p}-{c}">{html.escape(p)} {html.escape(c[5:])}</a>')
    parts.append("</nav>")

    parts.append('<h2 id="tables">Tables 7 and 8</h2>')
    for p in profiles:
        parts.append(f"<h3>Sensor profile <code>{html.escape(p)}</code></h3><div class=\"tables\">")
        for title, key, decimals in (("Table 7: RMS error [deg]", "rms_error_deg", 3),
                                     ("Table 8: energy by Eq. 40 [J]", "energy_paper_j", 4),
                                     ("Table 8b: electrical energy ∫v·i dt [J]", "energy_electrical_j", 4),
                                     ("Max |error| [deg]", "max_abs_error_deg", 3)):
            parts.append(f'<div><p><b>{html.escape(title)}</b></p>{_table(summary, p, key, decimals)}</div>')
        parts.append("</div>")

    parts.append('<h2 id="claims">The paper\'s claims</h2>')
    if "paper_average_saving_pct" in summary:
        parts.append(f'<p class="muted">Paper: adaptive ρ saves {summary["paper_average_saving_pct"]:.2f} % '
                     "energy on average over fixed ρ.</p>")
    parts.append('<table class="claims"><thead><tr><th>claim</th><th>profile</th><th>verdict</th>'
                 "<th>numbers</th></tr></thead><tbody>")
    for c in summary.get("claims", []):
        verdict = ('<span class="verdict holds">holds</span>' if c.get("holds")
                   else '<span class="verdict fails">does not hold</span>')
        parts.append(f"<tr><td>{html.escape(c.get('statement', c.get('id', '')))}</td>"
                     f"<td>{html.escape(c.get('profile', ''))}</td><td>{verdict}</td>"
                     f"<td class=\"evidence\">{html.escape(c.get('evidence', ''))}</td></tr>")
    parts.append("</tbody></table>")

    for p in profiles:
        for c in cases:
            d = folder / p / c
            parts.append(f'<h2 id="{p}-{c}">{html.escape(CASE_TITLES.get(c, c))} — '
                         f"<code>{html.escape(p)}</code> sensor</h2><div class=\"figs\">")
            for stem, caption in FIGURES:
                png = d / f"{stem}.png"
                if png.exists():
                    parts.append(_img(png, caption, wide=(stem in ("fig_estimates", "fig_voltage"))))
                else:
                    parts.append(f'<p class="muted">{html.escape(stem)}.png missing</p>')
            parts.append("</div>")
    parts.append(f"<script>{_CHECK_JS}</script></body></html>\n")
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
    pr = sub.add_parser("run", help="figures for a `dcservo run` folder")
    pr.add_argument("dir")
    pr.add_argument("--title", default="")
    args = ap.parse_args(argv)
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
    else:
        written = plot_run_dir(args.dir, args.title)
    print(f"dcservo.plot: {len(written)} figures in {time.perf_counter() - start:.1f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
