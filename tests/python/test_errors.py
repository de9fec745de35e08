"""Configuration errors are dcservo.ConfigError (a ValueError) with the CLI's message, file, line, key."""
from __future__ import annotations

import pytest

import dcservo
from conftest import run_cli, run_module

BAD_KEY = """name = "bad"
duration_s = 1.0

[plant]
attachment = "none"

[[controller]]
type = "pid"
kpp = 5.5
"""

BAD_RANGE = """duration_s = 1.0

[[controller]]
type = "smc-adaptive"
[controller.estimator]
forgetting = [0.995, 1.5]
"""


def _cli_message(cli, path):
    proc = run_cli(cli, "run", str(path), "--out", str(path.parent / "out"), check=False)
    assert proc.returncode == 2
    assert proc.stderr.startswith("error: ")
    return proc.stderr[len("error: "):].strip()


def test_unknown_key_carries_file_line_key(cli, tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(BAD_KEY)
    with pytest.raises(dcservo.ConfigError) as info:
        dcservo.run(path)
    e = info.value
    assert isinstance(e, ValueError)
    assert e.file == str(path)
    assert e.line == 9
    assert e.key == "controller.kpp"
    assert "unknown key" in e.problem
    assert str(e).startswith(f"{path}:9:")
    assert str(e) == _cli_message(cli, path)


def test_out_of_range_value(cli, tmp_path):
    path = tmp_path / "range.toml"
    path.write_text(BAD_RANGE)
    with pytest.raises(dcservo.ConfigError) as info:
        dcservo.load(path)
    e = info.value
    assert (e.line, e.key) == (6, "controller.estimator.forgetting")
    assert "1.5" in e.problem and "allowed" in e.problem
    assert str(e) == _cli_message(cli, path)


def test_syntax_error_and_missing_file(tmp_path):
    path = tmp_path / "syntax.toml"
    path.write_text("duration_s = = 1\n")
    with pytest.raises(dcservo.ConfigError, match="TOML syntax error") as info:
        dcservo.run(path)
    assert info.value.line == 1
    with pytest.raises(dcservo.ConfigError, match="cannot open the scenario file") as info:
        dcservo.run(tmp_path / "missing.toml")
    assert info.value.file == str(tmp_path / "missing.toml")
    for call in (dcservo.run, dcservo.load):
        with pytest.raises(FileNotFoundError) as info:
            call(tmp_path / "missing.toml")
        assert info.value.filename == str(tmp_path / "missing.toml")
        assert isinstance(info.value, dcservo.ConfigError)
    with pytest.raises(dcservo.ConfigError) as info:  # a file that exists and cannot be read is no FileNotFoundError
        dcservo.run(path)
    assert not isinstance(info.value, FileNotFoundError)


def test_dict_errors_point_into_the_generated_toml():
    scenario = {"name": "d", "sensor": {"model": "laser"}, "controller": [{"type": "pid"}]}
    with pytest.raises(dcservo.ConfigError) as info:
        dcservo.run(scenario, source="my-dict")
    e = info.value
    assert e.file == "my-dict" and e.key == "sensor.model"
    assert "ideal, encoder" in e.problem
    line = dcservo.to_toml(scenario).splitlines()[e.line - 1]
    assert line.startswith("model = ")
    with pytest.raises(dcservo.ConfigError, match="does not apply to controller type 'pid'"):
        dcservo.run({"controller": [{"type": "pid", "rho": 3.0}]})


def test_python_main_exit_code_and_message(cli, tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(BAD_KEY)
    proc = run_module("dcservo", "run", str(path), "--out", str(tmp_path / "o"))
    assert proc.returncode == 2
    assert proc.stderr.strip() == "error: " + _cli_message(cli, path)


def test_step_level_parameters_are_validated():
    with pytest.raises(ValueError, match=r"key 'controller.c': value -1 out of range"):
        dcservo.SlidingModeController(c=-1.0)
    with pytest.raises(ValueError, match=r"forgetting\[1\] = 1.5"):
        dcservo.RlsEstimator(forgetting=(0.99, 1.5))
    with pytest.raises(ValueError, match="type.*slow"):
        dcservo.SlidingModeController(type="slow")
    with pytest.raises(ValueError, match="counts_per_rev"):
        dcservo.EncoderSensor(counts_per_rev=0)
    with pytest.raises(ValueError, match=r"gain\[1\] = nan.*K must be finite"):
        dcservo.LqrController(gain=(-30.0, float("nan")))
    assert dcservo.LqrController(gain=(-30.0, -2.0)).gain == [-30.0, -2.0]
    with pytest.raises(TypeError, match="no field 'resistance'"):
        dcservo.MotorParameters(resistance=1.0)
