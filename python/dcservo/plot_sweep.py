"""dcservo.plot_sweep — figures and the report page of a Monte Carlo sweep (docs/sweeps.md).

Works from the rows of a sweep: the DataFrame :func:`dcservo.sweep` returns,
or a folder written by ``dcservo sweep`` / ``dcservo sweep merge`` (its
runs.csv: ``run``, ``controller``, each varied key under its full name, then
the figures of docs/model.md §9 from ``rms_error_deg`` on, then ``diverged``).

* :func:`plot_sweep_histograms` — one panel per figure, a histogram per
  controller, the worst run of each marked by a vertical line.
* :func:`plot_sweep_scatter` — one panel per varied key: the figure against
  the key's value, a colour per controller, the worst run of each circled.
* :func:`plot_sweep_dir` writes both (fig_sweep_histograms.png and
  fig_sweep_<figure>.png) into the folder; :func:`write_sweep_report` writes
  its report.html (provenance, the statistics tables of tables.html, every
  figure), self-contained like the paper's.

"Worst" is the largest value of the figure (a larger error, energy or
saturation is worse): the run summary.json names as ``worst_run``. Diverged
rows are drawn like the others, their count is in the panel title.

Every plot function takes ``ax``/``fig`` like :mod:`dcservo.plot` and
returns the matplotlib Figure. Needs numpy, pandas and matplotlib.

Command line: ``python3 -m dcservo.plot sweep DIR [--html]``.
"""
from __future__ import annotations

import html
import json
import os
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np
import matplotlib.pyplot as plt

from ._plotting import CHECK_JS, CSS, controller_color, img

__all__ = ["SWEEP_FIGURES", "load_sweep_rows", "varied_keys", "figure_columns", "worst_runs",
           "plot_sweep_histograms", "plot_sweep_scatter", "plot_sweep_dir", "write_sweep_report"]

#: The figures drawn by default, with their axis labels.
SWEEP_FIGURES = (
    ("rms_error_deg", "RMS angle error [deg]"),
    ("max_abs_error_deg", "max |angle error| [deg]"),
    ("energy_paper_j", "energy, Eq. 40 [J]"),
    ("saturation_fraction", "fraction of samples saturated"),
)
_FIRST_FIGURE = "rms_error_deg"
_LABELS = dict(SWEEP_FIGURES)


def load_sweep_rows(source):
    """The rows of a sweep as a DataFrame: a DataFrame as given, or DIR/runs.csv of a folder."""
    import pandas as pd

    if isinstance(source, pd.DataFrame):
        return source
    path = Path(source)
    return pd.read_csv(path / "runs.csv" if path.is_dir() else path)


def varied_keys(rows) -> list[str]:
    """The varied keys: the columns between ``controller`` and the first figure."""
    cols = list(rows.columns)
    return cols[cols.index("controller") + 1:cols.index(_FIRST_FIGURE)]


def figure_columns(rows) -> list[str]:
    """The figure columns: from the first figure up to ``diverged``."""
    cols = list(rows.columns)
    end = cols.index("diverged") if "diverged" in cols else len(cols)
    return cols[cols.index(_FIRST_FIGURE):end]


def _controllers(rows) -> list[str]:
    return list(dict.fromkeys(rows["controller"]))  # first-seen order: the scenario's


def worst_runs(rows, figure: str) -> dict[str, int]:
    """{controller: run} with the largest finite value of `figure` (summary.json's worst_run)."""
    out = {}
    for name, group in rows.groupby("controller", sort=False):
        values = group[figure].astype(float)
        finite = values[np.isfinite(values)]
        if len(finite):
            out[name] = int(group.loc[finite.idxmax(), "run"])
    return out


def _colors(names: Sequence[str]) -> dict[str, str]:
    return {n: controller_color(n, i) for i, n in enumerate(names)}


def _grid(n: int, fig, size=(4.2, 3.2)):
    ncols = min(n, 2 if n <= 4 else 3)
    nrows = (n + ncols - 1) // ncols
    if fig is None:
        fig = plt.figure(figsize=(size[0] * ncols, size[1] * nrows))
    axes = [fig.add_subplot(nrows, ncols, k + 1) for k in range(n)]
    return fig, axes


def plot_sweep_histograms(rows, figures: Iterable[str] | None = None, fig=None, bins: int = 40):
    """One panel per figure: a step histogram per controller, its worst run's value marked."""
    rows = load_sweep_rows(rows)
    figures = [f for f in (figures or [f for f, _ in SWEEP_FIGURES]) if f in rows.columns]
    names = _controllers(rows)
    colors = _colors(names)
    fig, axes = _grid(len(figures), fig)
    diverged = int(rows["diverged"].sum()) if "diverged" in rows.columns else 0
    for ax, figure in zip(axes, figures):
        worst = worst_runs(rows, figure)
        every = rows[figure].to_numpy(dtype=float)
        every = every[np.isfinite(every)]
        if every.size == 0:
            ax.set_title(f"{figure}: no finite value", fontsize=9)
            continue
        lo, hi = float(every.min()), float(every.max())
        edges = np.linspace(lo, hi if hi > lo else lo + 1.0, bins + 1)  # one set of bins for every controller
        for name in names:
            group = rows[rows["controller"] == name]
            values = group[figure].to_numpy(dtype=float)
            values = values[np.isfinite(values)]
            if values.size == 0:
                continue
            ax.hist(values, bins=edges, histtype="step", color=colors[name], label=name)
            if name in worst:
                v = float(group.loc[group["run"] == worst[name], figure].iloc[0])
                ax.axvline(v, color=colors[name], linestyle=":", linewidth=1)
        ax.set_xlabel(_LABELS.get(figure, figure))
        ax.set_ylabel("rows")
        ax.set_title(f"{figure}" + (f" ({diverged} rows diverged)" if diverged else ""), fontsize=9)
        ax.grid(True, alpha=0.3)
    if axes:
        axes[0].legend(fontsize=8)
    fig.suptitle(f"{rows['run'].nunique()} runs; dotted: the worst run of each controller", fontsize=10)
    fig.tight_layout()
    return fig


def plot_sweep_scatter(rows, figure: str = "rms_error_deg", keys: Iterable[str] | None = None, fig=None):
    """One panel per varied key: `figure` against the key, the worst run of each controller circled."""
    rows = load_sweep_rows(rows)
    keys = list(keys) if keys is not None else varied_keys(rows)
    if not keys:
        raise ValueError("the rows have no varied key to draw against (columns between 'controller' and "
                         f"'{_FIRST_FIGURE}')")
    names = _controllers(rows)
    colors = _colors(names)
    worst = worst_runs(rows, figure)
    fig, axes = _grid(len(keys), fig)
    for ax, key in zip(axes, keys):
        for name in names:
            group = rows[rows["controller"] == name]
            ax.plot(group[key], group[figure], ".", markersize=3, alpha=0.5, color=colors[name], label=name)
            if name in worst:
                w = group[group["run"] == worst[name]]
                ax.plot(w[key], w[figure], "o", markersize=9, markerfacecolor="none", color=colors[name])
                ax.annotate(f"run {worst[name]}", (float(w[key].iloc[0]), float(w[figure].iloc[0])),
                            fontsize=7, xytext=(4, 4), textcoords="offset points")
        ax.set_xlabel(key)
        ax.set_ylabel(_LABELS.get(figure, figure))
        ax.grid(True, alpha=0.3)
    if axes:
        axes[0].legend(fontsize=8, markerscale=3)
    fig.suptitle(f"{figure} against each varied key; circled: the worst run of each controller", fontsize=10)
    fig.tight_layout()
    return fig


def plot_sweep_dir(folder: str | os.PathLike, figures: Iterable[str] | None = None) -> list[Path]:
    """fig_sweep_histograms.png and fig_sweep_<figure>.png (one per figure) in a sweep folder."""
    folder = Path(folder)
    rows = load_sweep_rows(folder)
    figures = [f for f in (figures or [f for f, _ in SWEEP_FIGURES]) if f in rows.columns]
    written = []
    f = plot_sweep_histograms(rows, figures)
    written.append(folder / "fig_sweep_histograms.png")
    f.savefig(written[-1], dpi=100)
    plt.close(f)
    if varied_keys(rows):
        for figure in figures:
            f = plot_sweep_scatter(rows, figure)
            written.append(folder / f"fig_sweep_{figure}.png")
            f.savefig(written[-1], dpi=100)
            plt.close(f)
    return written


def write_sweep_report(folder: str | os.PathLike, out: str | os.PathLike | None = None) -> Path:
    """DIR/report.html for a sweep folder: provenance, the statistics tables, every figure."""
    folder = Path(folder)
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    meta = summary.get("sweep", {})
    title = f"dcservo — sweep {meta.get('file', folder.name)}"
    prov = [("sweep file", meta.get("file")), ("its hash", meta.get("hash")), ("base scenario", meta.get("scenario")),
            ("runs", meta.get("runs")), ("rows", summary.get("rows")), ("seed", meta.get("seed")),
            ("integrator", meta.get("integrator")), ("varied keys", ", ".join(meta.get("vary", []))),
            ("dcservo", summary.get("dcservo_version"))]
    parts = ['<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">',
             '<meta name="viewport" content="width=device-width, initial-scale=1">',
             f"<title>{html.escape(title)}</title><style>{CSS}</style></head><body>",
             f"<h1>{html.escape(title)}</h1>",
             '<p class="note">Every run is a simulation of the base scenario with the varied keys drawn as the '
             "sweep file says (docs/sweeps.md); the statistics are over all rows of each controller.</p>",
             '<p class="muted" id="render-check">figures not checked (JavaScript off)</p>',
             '<h2 id="provenance">Provenance</h2><table class="provenance"><tbody>']
    for k, v in prov:
        parts.append(f"<tr><td>{html.escape(k)}</td><td>{html.escape('—' if v is None else str(v))}</td></tr>")
    parts.append("</tbody></table>")
    parts.append('<h2 id="figures">Figures</h2><div class="figs">')
    for stem in ["fig_sweep_histograms"] + [f"fig_sweep_{f}" for f, _ in SWEEP_FIGURES]:
        png = folder / f"{stem}.png"
        if png.exists():
            parts.append(img(png, stem.replace("fig_sweep_", "").replace("_", " "), wide=True))
    parts.append("</div>")
    tables = folder / "tables.html"
    parts.append('<h2 id="statistics">Statistics per controller and figure</h2>')
    if tables.exists():
        parts.append(tables.read_text(encoding="utf-8"))
    else:
        parts.append('<p class="muted">tables.html missing: `dcservo sweep` writes it; summary.json holds '
                     "the same statistics.</p>")
    parts.append(f"<script>{CHECK_JS}</script></body></html>\n")
    target = Path(out) if out is not None else folder / "report.html"
    target.write_text("".join(parts), encoding="utf-8")
    return target
