"""Python side of docs/scenario.md's reliability rules: Ctrl-C stops dcservo.run
(KeyboardInterrupt from inside the run), any OS path works (str, bytes,
os.PathLike, undecodable bytes), and a diverged run's summary() equals the
CLI's summary.json (a figure that is not a number is None there and null here)."""
from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

import dcservo

SCENARIO = 'duration_s = 0.2\n[[controller]]\ntype = "pid"\nname = "p"\n'
DIVERGING = ('duration_s = 0.5\n[reference]\ntype = "ramp"\nslope_rad_per_s = 1000.0\n'
             '[[controller]]\ntype = "pid"\n[[controller]]\ntype = "smc-adaptive"\n')


def test_ctrl_c_stops_a_run(tmp_path):
    # 250 000 samples at 2000 RK4 substeps each: over a minute of work; a poll every
    # 4096 samples makes the interrupt take effect long before the end.
    slow = tmp_path / "slow.toml"
    slow.write_text('duration_s = 250.0\nintegrator = "rk4"\nsubsteps = 2000\n[[controller]]\ntype = "pid"\n')
    code = ("import sys, dcservo\nprint('running', flush=True)\n"
            "try:\n    dcservo.run(sys.argv[1])\nexcept KeyboardInterrupt:\n    print('interrupted', flush=True)\n"
            "    sys.exit(7)\n")
    proc = subprocess.Popen([sys.executable, "-c", code, str(slow)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=os.environ.copy())
    assert proc.stdout.readline().strip() == "running"
    import time
    time.sleep(0.5)  # inside dcservo.run by now (loading takes milliseconds)
    proc.send_signal(signal.SIGINT)
    try:
        out, err = proc.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        pytest.fail("SIGINT did not stop dcservo.run")
    assert proc.returncode == 7, err
    assert "interrupted" in out


def _interrupted_within(code: str, args: list[str]) -> None:
    """Runs `code` (which prints 'running', then works) in a child; SIGINT after 0.5 s must end it by
    KeyboardInterrupt (exit 7), long before the work would end."""
    proc = subprocess.Popen([sys.executable, "-c", code, *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=os.environ.copy())
    assert proc.stdout.readline().strip() == "running"
    import time
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    try:
        out, err = proc.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        pytest.fail("SIGINT did not stop the call")
    assert proc.returncode == 7, err
    assert "interrupted" in out


@pytest.mark.parametrize("jobs", [1, 2])
def test_ctrl_c_stops_tune(tmp_path, jobs):
    # Two controllers on two threads: each evaluation is minutes of RK4 work.
    slow = tmp_path / "slow.toml"
    slow.write_text('duration_s = 250.0\nintegrator = "rk4"\nsubsteps = 2000\n[[controller]]\ntype = "pid"\n'
                    '[[controller]]\ntype = "smc-fixed"\n')
    code = ("import sys, dcservo\nprint('running', flush=True)\n"
            f"try:\n    dcservo.tune(sys.argv[1], jobs={jobs})\nexcept KeyboardInterrupt:\n"
            "    print('interrupted', flush=True)\n    sys.exit(7)\n")
    _interrupted_within(code, [str(slow)])


@pytest.mark.parametrize("jobs", [1, 2])
def test_ctrl_c_stops_sweep(tmp_path, jobs):
    (tmp_path / "base.toml").write_text('duration_s = 0.5\n[[controller]]\ntype = "pid"\n')
    (tmp_path / "sweep.toml").write_text('scenario = "base.toml"\nruns = 100000000\n')
    code = ("import sys, dcservo\nprint('running', flush=True)\n"
            f"try:\n    dcservo.sweep(sys.argv[1], jobs={jobs}, csv_text=True)\nexcept KeyboardInterrupt:\n"
            "    print('interrupted', flush=True)\n    sys.exit(7)\n")
    _interrupted_within(code, [str(tmp_path / "sweep.toml")])


def test_sweep_and_tune_refuse_dev_zero_and_a_fifo(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    (tmp_path / "sweep.toml").write_text('scenario = "fifo"\nruns = 2\n')
    for bad in ("/dev/zero", str(fifo)):
        with pytest.raises(dcservo.ConfigError, match="not a regular file"):
            dcservo.sweep(bad)
        with pytest.raises(dcservo.ConfigError, match="not a regular file"):
            dcservo.tune(bad)
    with pytest.raises(dcservo.ConfigError, match="not a regular file"):
        dcservo.sweep(tmp_path / "sweep.toml")  # the base scenario


@pytest.mark.parametrize("kind", ["str", "bytes", "pathlike", "undecodable-bytes", "surrogate-str"])
def test_any_os_path(tmp_path, kind):
    raw = os.fsencode(tmp_path) + (b"/sc\xff\xfe.toml" if kind in ("undecodable-bytes", "surrogate-str") else b"/sc.toml")
    with open(raw, "w") as f:
        f.write(SCENARIO)
    arg = {"str": os.fsdecode(raw), "bytes": raw, "pathlike": Path(os.fsdecode(raw)),
           "undecodable-bytes": raw, "surrogate-str": os.fsdecode(raw)}[kind]
    r = dcservo.run(arg)
    assert r.names == ["p"] and r["p"].figures["samples"] == 200
    json.dumps(r.summary())  # the source name is valid text


def test_errors_show_an_undecodable_path_safely(tmp_path):
    raw = os.fsencode(tmp_path) + b"/bad\xff.toml"
    with open(raw, "w") as f:
        f.write('[[controller]]\ntype = "pid"\nrho = 1.0\n')
    with pytest.raises(dcservo.ConfigError) as e:
        dcservo.run(raw)
    assert "bad\\xFF.toml:3:" in str(e.value)


def test_diverged_summary_equals_the_json(tmp_path, cli):
    sc = tmp_path / "div.toml"
    sc.write_text(DIVERGING)
    out = tmp_path / "out"
    done = subprocess.run([str(cli), "run", str(sc), "--out", str(out), "--quiet"], capture_output=True, text=True)
    assert done.returncode == 3, done.stderr
    assert "diverged" in done.stderr
    on_disk = json.loads((out / "summary.json").read_text())
    assert on_disk["diverged"] is True
    r = dcservo.run(str(sc))
    mine = r.summary()
    for s in (mine, on_disk):  # the command line is the CLI's alone
        s["provenance"].pop("command_line")
    assert mine == on_disk
    for c in r:
        assert c.figures["diverged"] is True and c.figures["diverged_at_s"] > 0
        for v in c.figures.values():
            assert not (isinstance(v, float) and math.isnan(v)), "NaN is None, as null in the JSON"
    allowed = subprocess.run([str(cli), "run", str(sc), "--out", str(out), "--quiet", "--allow-divergence"])
    assert allowed.returncode == 0


def test_rt_and_virtual_motor_refuse_from_python_as_from_the_cli(tmp_path):
    """`python3 -m dcservo rt|virtual-motor` is the same CLI: a serial path that is
    not a device is refused and left untouched, a bad timeout is refused, exit 2."""
    from conftest import run_module
    sc = tmp_path / "sc.toml"
    sc.write_text(SCENARIO)
    scratch = tmp_path / "scratch.txt"
    scratch.write_text("keep me\n")
    before = scratch.stat().st_mtime_ns
    out = tmp_path / "out"
    p = run_module("dcservo", "rt", str(sc), "--hardware", f"serial://{scratch}", "--out", str(out),
                   "--hello-timeout", "0.3", timeout=60)
    assert p.returncode == 2 and "not a serial device" in p.stderr, p.stderr
    assert scratch.read_text() == "keep me\n" and scratch.stat().st_mtime_ns == before
    assert not out.exists()
    for t in ("inf", "nan", "-1"):
        p = run_module("dcservo", "virtual-motor", str(sc), "--listen", "udp://127.0.0.1:45871", "--idle-timeout", t, timeout=60)
        assert p.returncode == 2 and "--idle-timeout" in p.stderr, (t, p.stderr)
