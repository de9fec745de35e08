"""Ctrl-C to the process group while `dcservo paper` plots: no Python tracebacks, at most one line."""
from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path

from conftest import PACKAGE_PARENT


def _plot_children(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_text()
            cmd = (d / "cmdline").read_bytes().replace(b"\0", b" ")
        except OSError:
            continue
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        if ppid == pid and b"dcservo.plot" in cmd:
            out.append(int(d.name))
    return out


def test_ctrl_c_during_plotting_is_quiet(cli, tmp_path):
    env = dict(os.environ, DCSERVO_PYTHON_PATH=str(PACKAGE_PARENT), PYTHONDONTWRITEBYTECODE="1")
    proc = subprocess.Popen([str(cli), "paper", "--duration", "0.5", "--out", str(tmp_path / "p")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 300  # a bound for a stuck run, not a timing under test
        while not _plot_children(proc.pid):
            assert proc.poll() is None, "paper ended before it started plotting:\n" + proc.stderr.read()
            assert time.monotonic() < deadline, "no plotting child appeared"
            time.sleep(0.02)
        time.sleep(0.3)  # let the plotting child import matplotlib and start its workers
        os.killpg(proc.pid, signal.SIGINT)  # what a terminal's Ctrl-C does
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode != 0
    assert "Traceback" not in err, err
    assert "KeyboardInterrupt" not in err, err
    lines = [ln for ln in err.replace("\r", "\n").splitlines() if ln.strip() and not ln.startswith("[paper]")]
    assert len(lines) <= 1, err
    assert not (tmp_path / "p").exists()
