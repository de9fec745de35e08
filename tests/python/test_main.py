"""`python3 -m dcservo` is the `dcservo` command line itself: same output, same
exit status, same files as the C++ program (no second CLI)."""
from __future__ import annotations

import json
import subprocess
import sys

from conftest import SOURCE_DIR


def _both(cli, args, cwd):
    """(program, module) CompletedProcess for the same arguments."""
    kw = dict(capture_output=True, text=True, cwd=cwd)
    return (subprocess.run([str(cli), *args], **kw),
            subprocess.run([sys.executable, "-m", "dcservo", *args], **kw))


def test_same_output_and_status(cli, tmp_path):
    for args in (["keys", "--no-markdown"], ["keys"], ["--version"], ["rnu"], ["run", str(tmp_path)]):
        prog, mod = _both(cli, args, tmp_path)
        assert mod.returncode == prog.returncode, args
        assert mod.stdout == prog.stdout, args
        assert mod.stderr == prog.stderr, args
    assert "did you mean 'run'" in _both(cli, ["rnu"], tmp_path)[1].stderr


def test_run_writes_the_same_summary(cli, tmp_path):
    scenario = tmp_path / "s.toml"
    scenario.write_text('duration_s = 0.3\n[[controller]]\ntype = "lqr"\n[[controller]]\ntype = "pid"\n')
    prog = subprocess.run([str(cli), "run", str(scenario), "--out", str(tmp_path / "a")], capture_output=True, text=True)
    mod = subprocess.run([sys.executable, "-m", "dcservo", "run", str(scenario), "--out", str(tmp_path / "b")],
                         capture_output=True, text=True)
    assert prog.returncode == mod.returncode == 0, mod.stderr
    a = json.loads((tmp_path / "a" / "summary.json").read_text())
    b = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert a["controllers"] == b["controllers"]
    assert prog.stdout.replace("/a/", "/b/") == mod.stdout
