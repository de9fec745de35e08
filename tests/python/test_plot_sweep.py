"""dcservo.plot_sweep and the sweep's report page: `dcservo sweep` draws the
figures and report.html of a whole sweep; the worst runs the plots mark are
summary.json's; the histograms count every row; the scatter circles the worst
row at its own coordinates; the page embeds every figure and the tables; a
failing plotter leaves complete results."""
from __future__ import annotations

import json
import re
import subprocess
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from dcservo import plot  # noqa: E402
from dcservo import plot_sweep  # noqa: E402
from conftest import PACKAGE_PARENT  # noqa: E402
from test_sweep import BASE, SWEEP  # noqa: E402


@pytest.fixture(scope="module")
def swept(tmp_path_factory, cli) -> Path:
    d = tmp_path_factory.mktemp("plot_sweep")
    (d / "base.toml").write_text(BASE)
    (d / "sweep.toml").write_text(SWEEP)
    subprocess.run([str(cli), "sweep", str(d / "sweep.toml"), "--out", str(d / "whole"), "--quiet"], check=True,
                   env={"DCSERVO_PYTHON_PATH": str(PACKAGE_PARENT), "PATH": "/usr/bin:/bin"})
    return d / "whole"


def test_the_cli_draws_every_figure_and_the_page(swept):
    for stem in ["fig_sweep_histograms"] + [f"fig_sweep_{f}" for f, _ in plot_sweep.SWEEP_FIGURES]:
        assert (swept / f"{stem}.png").stat().st_size > 10_000, stem
    page = (swept / "report.html").read_text(encoding="utf-8")
    assert page.count("data:image/png;base64,") == 1 + len(plot_sweep.SWEEP_FIGURES)
    summary = json.loads((swept / "summary.json").read_text())
    # one statistics table per figure, a row per controller, with its worst run
    assert page.count("<caption>") == len(summary["controllers"][0]["figures"])
    for c in summary["controllers"]:
        assert f"<td>{c['name']}</td>" in page
    assert summary["sweep"]["hash"] in page


def test_varied_keys_and_worst_runs_are_the_summary_s(swept):
    rows = plot_sweep.load_sweep_rows(swept)
    summary = json.loads((swept / "summary.json").read_text())
    assert plot_sweep.varied_keys(rows) == summary["sweep"]["vary"]
    for figure in plot_sweep.figure_columns(rows):
        worst = plot_sweep.worst_runs(rows, figure)
        for c in summary["controllers"]:
            expected = c["figures"][figure]["worst_run"]
            assert worst.get(c["name"]) == expected, (figure, c["name"])


def test_histograms_count_every_row_of_every_controller(swept):
    rows = plot_sweep.load_sweep_rows(swept)
    fig = plot_sweep.plot_sweep_histograms(rows)
    names = list(dict.fromkeys(rows["controller"]))
    for ax, (figure, _) in zip(fig.axes, plot_sweep.SWEEP_FIGURES):
        for patch, name in zip(ax.patches, names):  # one step outline per controller, in row order
            assert patch.get_label() == name
        # a step outline's corners: (x0, 0), (x0, h0), (x1, h0), (x1, h1), ...: bin k's height at corner 2k+1
        counted = [int(round(p.get_xy()[1:-1:2, 1].sum())) for p in ax.patches]
        finite = [int(np.isfinite(rows[rows["controller"] == n][figure].astype(float)).sum()) for n in names]
        assert counted == finite, figure


def test_scatter_circles_the_worst_row_at_its_coordinates(swept):
    rows = plot_sweep.load_sweep_rows(swept)
    fig = plot_sweep.plot_sweep_scatter(rows, "rms_error_deg")
    keys = plot_sweep.varied_keys(rows)
    assert len(fig.axes) == len(keys)
    worst = plot_sweep.worst_runs(rows, "rms_error_deg")
    for ax, key in zip(fig.axes, keys):
        circles = [l for l in ax.lines if l.get_marker() == "o"]
        assert len(circles) == len(worst)
        for line, (name, run) in zip(circles, worst.items()):
            row = rows[(rows["controller"] == name) & (rows["run"] == run)].iloc[0]
            assert line.get_xdata()[0] == pytest.approx(row[key])
            assert line.get_ydata()[0] == pytest.approx(row["rms_error_deg"])
            assert row["rms_error_deg"] == rows[rows["controller"] == name]["rms_error_deg"].max()


def test_plot_reexports_the_sweep_figures():
    assert plot.plot_sweep_scatter is plot_sweep.plot_sweep_scatter
    assert "plot_sweep_dir" in plot.__all__


def test_a_failing_plotter_leaves_complete_results(tmp_path, cli):
    (tmp_path / "base.toml").write_text(BASE)
    (tmp_path / "sweep.toml").write_text(SWEEP)
    proc = subprocess.run([str(cli), "sweep", str(tmp_path / "sweep.toml"), "--out", str(tmp_path / "out"),
                           "--python", "/bin/false"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "notice: the sweep figures were not drawn" in proc.stderr
    assert (tmp_path / "out" / "summary.json").exists() and (tmp_path / "out" / "runs.csv").exists()
    assert not list((tmp_path / "out").glob("fig_*.png"))
    proc = subprocess.run([str(cli), "sweep", str(tmp_path / "sweep.toml"), "--out", str(tmp_path / "np"),
                           "--no-plots", "--quiet"], capture_output=True, text=True)
    assert proc.returncode == 0 and not (tmp_path / "np" / "report.html").exists()
