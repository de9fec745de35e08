"""report.html renders in headless Chromium: tables present, every embedded figure decoded."""
from __future__ import annotations

import re
import subprocess

import numpy as np
import pytest
from matplotlib import image as mpimg

from conftest import CHROMIUM

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run", "--hide-scrollbars"]


@pytest.fixture(scope="module")
def chromium():
    if not CHROMIUM.exists():
        pytest.skip(f"headless Chromium not found at {CHROMIUM} (Debian package `chromium`); report not rendered")
    return CHROMIUM


def _run(chromium, tmp_path, *args):
    cmd = [str(chromium), *FLAGS, f"--user-data-dir={tmp_path / 'profile'}", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=180)


def test_report_dom_tables_and_images(chromium, paper_dir, tmp_path):
    proc = _run(chromium, tmp_path, "--virtual-time-budget=15000", "--dump-dom",
                (paper_dir / "report.html").as_uri())
    dom = proc.stdout
    assert proc.returncode == 0 and dom, proc.stderr[-2000:]
    m = re.search(r'id="render-check"[^>]*data-images-total="(\d+)"[^>]*data-images-decoded="(\d+)"', dom)
    assert m, "the page's load check did not run"
    total, decoded = int(m.group(1)), int(m.group(2))
    assert total == 56 and decoded == 56, f"{decoded} of {total} images decoded"
    assert dom.count("<table") == 3 + 2 * 6  # provenance, paper vs ours, claims; 6 figure tables per profile
    assert "Provenance" in dom and "The paper's stated numbers beside ours" in dom and "estimator health" in dom
    assert "Table 7: RMS error [deg]" in dom and "Table 8: energy by Eq. 40 [J]" in dom
    for name in ("smc-fixed", "smc-adaptive", "lqr", "pid"):
        assert f"<td>{name}</td>" in dom


def test_report_screenshot_is_not_blank(chromium, paper_dir, tmp_path):
    shot = tmp_path / "report.png"
    proc = _run(chromium, tmp_path, "--window-size=1366,900", f"--screenshot={shot}",
                (paper_dir / "report.html").as_uri())
    assert shot.exists(), proc.stderr[-2000:]
    img = mpimg.imread(shot)
    assert img.shape[:2] == (900, 1366)
    rgb = img[..., :3]
    assert float(np.std(rgb)) > 0.05, "screenshot is uniform"
    dark = float(np.mean(rgb.mean(axis=2) < 0.5))
    assert 0.005 < dark < 0.5, f"dark pixel share {dark:.3f}: text and tables should show on a light page"
