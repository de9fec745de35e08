"""Run warnings in Python (src/run/run_warnings.cpp): RunResult.warnings and DcservoWarning."""
from __future__ import annotations

import warnings

import pytest

import dcservo

from conftest import SOURCE_DIR

NEGATIVE_KP = {"name": "negative kp", "duration_s": 0.5,
               "controller": [{"type": "pid", "name": "pid", "kp": -50.0}]}


def test_a_saturating_pid_warns():
    with pytest.warns(dcservo.DcservoWarning, match="pid: the voltage is saturated") as record:
        r = dcservo.run(NEGATIVE_KP)
    assert [w["code"] for w in r.warnings] == ["voltage-saturation"]
    assert r.warnings[0]["controller"] == "pid"
    assert record[0].message.code == "voltage-saturation"
    assert r.summary()["warnings"] == r.warnings


def test_the_paper_case_does_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error", dcservo.DcservoWarning)
        r = dcservo.run(SOURCE_DIR / "scenarios" / "paper" / "case-1-1.toml")
    assert r.warnings == []
    assert "warnings" not in r.summary()
