"""dcservo.identify / tune / excite take the keywords their C++ field lists
describe (docs/command-options.md), and refuse what the CLI refuses with the
same ConfigError: NaN, ±inf, out of range, a misspelt signal, a renamed
keyword — each of which crashed, hung or was silently misread before."""
from __future__ import annotations

import inspect
import math

import numpy as np
import pytest

import dcservo
from dcservo import ConfigError
from conftest import run_cli

SCENARIO = {
    "name": "options",
    "duration_s": 0.5,
    "plant": {"attachment": "disk"},
    "reference": {"type": "sine"},
    "controller": [{"type": "pid", "name": "pid"}],
}
#: Keywords that are no option of the C++ command (where the input comes from).
NOT_OPTIONS = {"identify": set(), "tune": {"against", "source"}, "excite": {"source"}}


def _ext():
    from dcservo import extension

    return extension()


@pytest.mark.parametrize("command", ["identify", "tune", "excite"])
def test_signature_is_the_field_list(command):
    params = inspect.signature(getattr(dcservo, command)).parameters
    keywords = [n for n, p in params.items() if p.kind is inspect.Parameter.KEYWORD_ONLY]
    fields = [f["key"] for f in _ext()._option_fields(command)]
    assert sorted(set(keywords) - NOT_OPTIONS[command]) == sorted(fields)
    for name in fields:
        assert params[name].default is None  # None: the field list's default


@pytest.fixture(scope="module")
def log():
    return dcservo.excite(SCENARIO, duration_s=1.0)["log"]


@pytest.mark.parametrize("kw, allowed", [
    ({"holdout_fraction": 1.5}, "[0.05, 0.6]"),
    ({"holdout_fraction": math.nan}, "[0.05, 0.6]"),
    ({"resistance_ohm": 0.0}, "(0, inf)"),
    ({"resistance_ohm": math.nan}, "(0, inf)"),
    ({"counts_per_rev": 2048.5}, "integer in"),
])
def test_identify_refuses(log, kw, allowed):
    with pytest.raises(ConfigError) as e:
        dcservo.identify(log, **kw)
    assert e.value.key == next(iter(kw)) and allowed in e.value.problem


@pytest.mark.parametrize("kw, allowed", [
    ({"energy_weight": -1.0}, "[0, inf)"),
    ({"energy_weight": math.nan}, "[0, inf)"),
    ({"max_saturation": math.nan}, "[0, 1]"),
    ({"global_evaluations_per_gain": 0}, "integer in [1, 100000]"),  # 0 is "no limit" to NLopt: never returned
    ({"jobs": -1}, "integer in [0, 4096]"),
])
def test_tune_refuses(kw, allowed):
    with pytest.raises(ConfigError) as e:
        dcservo.tune(SCENARIO, **kw)
    assert e.value.key == next(iter(kw)) and allowed in e.value.problem


def test_renamed_keyword_names_the_new_one():
    with pytest.raises(ConfigError, match="now 'global_evaluations_per_gain'"):
        dcservo.tune(SCENARIO, global_evaluations=3)


def test_misspelt_signal_is_refused_with_the_closest_word():
    with pytest.raises(ConfigError, match="did you mean 'multisine'"):
        dcservo.excite(SCENARIO, signal="multisne")
    assert set(dcservo.excite(SCENARIO, signal="multisine", duration_s=1.0)["log"]) >= {"t_s", "voltage_v"}


@pytest.mark.parametrize("command, cli_args, kw", [
    ("tune", ("--energy-weight", "nan"), {"energy_weight": math.nan}),
    ("tune", ("--global-evaluations", "3"), {"global_evaluations": 3}),
    ("excite", ("--signal", "multisne"), {"signal": "multisne"}),
    ("excite", ("--multisine-min-hz", "30"), {"multisine_min_hz": 30.0}),
])
def test_cli_and_python_refuse_alike(cli, tmp_path, command, cli_args, kw):
    path = tmp_path / "s.toml"
    path.write_text(dcservo.to_toml(SCENARIO))
    proc = run_cli(cli, command, str(path), *cli_args, "--out", str(tmp_path / "out"), check=False)
    assert proc.returncode == 2 and not (tmp_path / "out").exists()
    with pytest.raises(ConfigError) as e:
        getattr(dcservo, command)(str(path), **kw)
    cli_message = proc.stderr.strip().removeprefix("error: ")
    py_message = str(e.value)
    # The same text but for the option's spelling (--energy-weight / energy_weight).
    def spelt(text):
        return text.replace("--", "").replace("-", "_")
    assert spelt(cli_message) == spelt(py_message)


def test_both_step_apis_give_one_signal_dict():
    """dcservo.controller(...) (the notebook API) and the core classes return the same signal names."""
    from_keys = dcservo.controller({"type": "smc-adaptive"}).signals()
    core = dcservo.PidController().signals()
    assert set(from_keys) == set(core)
    assert "d_hat_rad_per_s2" in from_keys
    # Each key is the name of the CSV column the signal fills (sample_record.hpp's one list), in column order.
    assert list(from_keys) == [n for n in dcservo.SIGNAL_NAMES if n in from_keys]
