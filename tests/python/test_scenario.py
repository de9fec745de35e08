"""dcservo.to_toml: a dict becomes TOML that reads back to the same dict (tomllib as the judge)."""
from __future__ import annotations

import math
import tomllib

import pytest

import dcservo
from conftest import PAPER_CASES, SOURCE_DIR


@pytest.mark.parametrize("case", PAPER_CASES)
def test_paper_cases_round_trip(case):
    with open(SOURCE_DIR / "scenarios" / "paper" / f"{case}.toml", "rb") as f:
        d = tomllib.load(f)
    assert tomllib.loads(dcservo.to_toml(d)) == d


def test_values_round_trip():
    d = {
        "name": 'quote " backslash \\ newline \n tab \t del \x7f bell \x07 ü ✓ 🚀',
        "weird key": 1, "x": 0.1, "tiny": 1e-300, "big": 1.7976931348623157e308, "third": 1 / 3,
        "neg": -2.5e-8, "whole": 3.0, "i": -7, "flag": True, "off": False,
        "pair": [1e4, 1e8], "mixed": (1, 2.5),
        "sub": {"a": {"b": 1}, "c": [{"d": 1}, {"d": 2, "e": {"f": "g"}}]},
    }
    back = tomllib.loads(dcservo.to_toml(d))
    expected = dict(d, mixed=[1, 2.5])
    assert back == expected
    assert isinstance(back["whole"], float)
    inf = tomllib.loads(dcservo.to_toml({"a": math.inf, "b": -math.inf, "c": math.nan}))
    assert inf["a"] == math.inf and inf["b"] == -math.inf and math.isnan(inf["c"])


def test_numpy_values():
    np = pytest.importorskip("numpy")
    back = tomllib.loads(dcservo.to_toml({"q": np.array([1000.0, 1.0]), "r": np.float64(0.5), "n": np.int64(3)}))
    assert back == {"q": [1000.0, 1.0], "r": 0.5, "n": 3}


def test_rejects_unsupported():
    with pytest.raises(TypeError, match="unsupported type"):
        dcservo.to_toml({"a": object()})
    with pytest.raises(TypeError):
        dcservo.to_toml([1, 2])
