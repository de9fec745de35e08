"""The figure set and report.html written by `dcservo paper` (through dcservo.plot), and plot_figures."""
from __future__ import annotations

import os
import re
import subprocess
import sys
import time

import numpy as np
import pytest
import matplotlib.pyplot as plt
from matplotlib import image as mpimg

import dcservo
import dcservo.plot as dplot
from conftest import PAPER_CASES, SOURCE_DIR, load_json, paper_profiles

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _check_png(path, wide=False):
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC, path
    img = mpimg.imread(path)
    assert img.shape[:2] == ((360, 960) if wide else (360, 640)), (path, img.shape)
    assert float(np.std(img[..., :3])) > 0.02, f"{path} looks blank"
    return img


def test_paper_writes_every_figure(paper_dir):
    for profile in paper_profiles(paper_dir):
        for case in PAPER_CASES:
            d = paper_dir / profile / case
            for stem, _ in dplot.FIGURES:
                _check_png(d / f"{stem}.png", wide=stem in ("fig_estimates", "fig_voltage"))


def test_report_is_self_contained(paper_dir):
    text = (paper_dir / "report.html").read_text(encoding="utf-8")
    summary = load_json(paper_dir / "summary.json")
    assert text.count('src="data:image/png;base64,') == 2 * 4 * len(dplot.FIGURES)
    # nothing fetched: no external src/href, no stylesheet or script files
    assert not re.search(r'(src|href)="(?!data:|#)', text)
    assert "<link" not in text and "@import" not in text and "url(" not in text
    for c in summary["claims"]:
        assert c["statement"].replace("'", "&#x27;") in text or c["statement"] in text
    verdicts = sum(text.count(f'<tr class="{v}">') for v in ("holds", "holds-but", "fails"))
    assert verdicts == len(summary["claims"])
    # Tables 7-8 hold the summary's numbers, formatted by the one C++ rule (3 significant figures)
    fmt = dcservo.extension()._format_number
    first = next(c for c in summary["controllers"] if c["profile"] == "ideal" and c["name"] == "lqr")
    assert f"<td>{fmt(first['rms_error_deg'])}</td>" in text
    assert f"<td>{fmt(first['energy_paper_j'])}</td>" in text
    # provenance, the paper's stated numbers, the claims, and 6 figure tables per profile
    assert text.count("<table") == 3 + 2 * 6


def test_plot_module_imports_without_the_extension(tmp_path):
    """dcservo.plot must work from the source tree, where no compiled module exists."""
    code = ("import sys, dcservo, dcservo.plot\n"
            "assert 'dcservo._dcservo' not in sys.modules\n"
            "try:\n    dcservo.DcMotor\nexcept ImportError as e:\n    print('hint:', e)\n")
    env = dict(os.environ, PYTHONPATH=str(SOURCE_DIR / "python"), PYTHONDONTWRITEBYTECODE="1")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    if not any((SOURCE_DIR / "python" / "dcservo").glob("_dcservo*.so")):
        assert "hint: dcservo's compiled part" in proc.stdout, proc.stdout


def test_plot_figures_from_results(tmp_path):
    results = dcservo.run({"duration_s": 2.0, "reference": {"type": "sine"},
                           "controller": [{"type": "smc-adaptive"}, {"type": "pid"}]})
    start = time.perf_counter()
    written = dplot.plot_figures(results, tmp_path, "custom")
    elapsed = time.perf_counter() - start
    assert [p.name for p in written] == [f"{stem}.png" for stem, _ in dplot.FIGURES]
    for p in written:
        _check_png(p, wide=p.stem in ("fig_estimates", "fig_voltage"))
    print(f"7 figures in {elapsed:.2f} s")


def test_figures_without_estimator(tmp_path):
    """An LQR-only run: the estimate and ρ figures say there is nothing to draw and draw no
    line; the others draw exactly the run's series."""
    results = dcservo.run({"duration_s": 0.3, "controller": [{"type": "lqr"}]})
    sig = results[0].signals
    deg = 180.0 / np.pi
    texts = lambda ax: [t.get_text() for t in ax.texts]
    fig = dplot.plot("estimates", results)
    assert len(fig.axes) == 2
    for ax in fig.axes:
        assert ax.get_lines() == [] and texts(ax) == ["no estimator in this run"]
    fig = dplot.plot("rho", results)
    assert fig.axes[0].get_lines() == [] and texts(fig.axes[0]) == ["no sliding mode controller in this run"]
    expected = {"angle": {"desired": sig["theta_ref_rad"] * deg, "lqr": sig["theta_rad"] * deg},
                "error": {"lqr": (sig["theta_ref_rad"] - sig["theta_rad"]) * deg},
                "voltage": {"lqr": sig["voltage_v"]},
                "energy": {"lqr": sig["energy_paper_j"]}}
    for figure, lines in expected.items():
        ax = dplot.plot(figure, results).axes[0]
        drawn = {line.get_label(): line for line in ax.get_lines() if not line.get_label().startswith("_")}
        assert set(lines) <= set(drawn), (figure, list(drawn))
        for label, y in lines.items():
            np.testing.assert_allclose(drawn[label].get_xdata(), sig["t_s"], rtol=0, atol=0, err_msg=figure)
            np.testing.assert_allclose(drawn[label].get_ydata(), y, rtol=1e-12, atol=1e-12, err_msg=f"{figure} {label}")
    phase = {l.get_label(): l for l in dplot.plot("phase", results).axes[0].get_lines()}["lqr"]
    np.testing.assert_array_equal(phase.get_xdata(), sig["e1_rad"])
    np.testing.assert_array_equal(phase.get_ydata(), sig["e2_rad_per_s"])
    plt.close("all")
    assert [p.name for p in dplot.plot_figures(results, tmp_path)] == [f"{stem}.png" for stem, _ in dplot.FIGURES]


def test_run_dir_roundtrip(cli, tmp_path):
    """`python3 -m dcservo.plot run DIR` on a `dcservo run` folder."""
    from conftest import run_cli, run_module
    out = tmp_path / "run"
    run_cli(cli, "run", str(SOURCE_DIR / "scenarios" / "paper" / "case-1-2.toml"), "--out", str(out), "--quiet")
    loaded = dplot.load_run_dir(out)
    assert list(loaded) == ["smc-fixed", "smc-adaptive", "lqr", "pid"]
    assert loaded["pid"]["t_s"].shape == (10000,)
    assert np.isnan(loaded["pid"]["rho"]).all() and np.isfinite(loaded["smc-fixed"]["rho"]).all()
    proc = run_module("dcservo.plot", "run", str(out))
    assert proc.returncode == 0, proc.stderr
    for stem, _ in dplot.FIGURES:
        assert (out / f"{stem}.png").exists()


def test_plot_cli_rejects_missing_folder(tmp_path):
    from conftest import run_module
    proc = run_module("dcservo.plot", "paper", str(tmp_path / "nothing"))
    assert proc.returncode == 2 and "not a folder" in proc.stderr


def test_every_figure_draws_into_one_axes_or_says_what_it_needs():
    import matplotlib.pyplot as plt
    from dcservo.plot import _PLOTTERS
    import warnings
    with warnings.catch_warnings():  # 0.2 s is too short for the RLS: its estimate-off warning is not under test
        warnings.simplefilter("ignore", dcservo.DcservoWarning)
        r = dcservo.run({"name": "ax", "duration_s": 0.2,
                         "controller": [{"type": "smc-adaptive", "name": "smc"}, {"type": "pid", "name": "pid"}]})
    for kind in _PLOTTERS:
        fig, ax = plt.subplots()
        try:
            try:
                assert r.plot(kind, ax=ax) is fig, kind
            except ValueError as e:  # a two-panel figure: a clear message, not a TypeError from unpacking
                assert kind == "estimates" and "pair of axes" in str(e), (kind, e)
            pair = fig.subplots(1, 2) if kind in ("estimates", "voltage") else None
            if pair is not None:
                assert r.plot(kind, ax=pair) is fig
        finally:
            plt.close(fig)
    fig, ax = plt.subplots()
    with pytest.raises(ValueError, match="one matplotlib Axes"):
        r.plot("angle", ax=[ax, ax])
    plt.close(fig)


def _die_in_case_1_2(work):
    """A plotting worker that dies (SIGKILL) on case 1-2, as one killed by the OOM killer would."""
    if work[0].endswith("case-1-2"):
        os.kill(os.getpid(), 9)
    return _PLOT_CASE(work)


_PLOT_CASE = dplot._plot_case


def test_a_dead_plotting_worker_is_an_error_not_a_hang(paper_dir, tmp_path, monkeypatch):
    import shutil
    import signal
    from concurrent.futures.process import BrokenProcessPool

    folder = tmp_path / "paper"
    shutil.copytree(paper_dir, folder)
    monkeypatch.setattr(dplot, "_plot_case", _die_in_case_1_2)

    def hung(signum, frame):
        raise TimeoutError("plot_paper_dir still waits 60 s after its worker died")

    previous = signal.signal(signal.SIGALRM, hung)
    signal.alarm(60)
    try:
        with pytest.raises(BrokenProcessPool):
            dplot.plot_paper_dir(folder, jobs=2)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
