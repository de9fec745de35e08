"""Moves from Python (docs/moves.md): RunResult.moves equals summary.json's
"moves", the profile keeps its limits and reaches each waypoint, and each
segment's figures are what its samples say (docs/model.md §9)."""
from __future__ import annotations

import math
import tomllib

import numpy as np

import dcservo

from conftest import load_json, run_cli

WAYPOINTS = "scenarios/moves/waypoints-ideal.toml"


def _limits(source_dir):
    with open(source_dir / WAYPOINTS, "rb") as f:
        ref = tomllib.load(f)["reference"]
    return ref, [w["angle_rad"] for w in ref["waypoint"]]


def _same(a, b):
    if a is None or b is None:
        return a is None and b is None
    return a == b or (math.isnan(a) and math.isnan(b))


def test_moves_equal_the_clis_summary(cli, source_dir, tmp_path):
    out = tmp_path / "r"
    run_cli(cli, "run", str(source_dir / WAYPOINTS), "--series", "none", "--out", str(out), "--quiet")
    summary = load_json(out / "summary.json")
    results = dcservo.run(source_dir / WAYPOINTS)
    assert len(results) == len(summary["controllers"]) >= 2
    for r, c in zip(results, summary["controllers"]):
        assert r.name == c["name"]
        assert len(r.moves) == len(c["moves"]) == 3
        for mine, theirs in zip(r.moves, c["moves"]):
            assert mine.keys() == theirs.keys()
            for key in mine:
                assert _same(mine[key], theirs[key]), (r.name, key, mine[key], theirs[key])


def test_the_profile_keeps_its_limits_and_reaches_every_waypoint(source_dir):
    ref, targets = _limits(source_dir)
    v_max, a_max = ref["max_velocity_rad_per_s"], ref["max_acceleration_rad_per_s2"]
    r = dcservo.run(source_dir / WAYPOINTS)[0]
    t = np.asarray(r.signals["t_s"])
    theta_d = np.asarray(r.signals["theta_ref_rad"])
    assert np.max(np.abs(r.signals["omega_ref_rad_per_s"])) <= v_max * (1 + 1e-12)
    assert np.max(np.abs(r.signals["alpha_ref_rad_per_s2"])) <= a_max * (1 + 1e-12)
    start = 0.0
    for m, target in zip(r.moves, targets):
        assert m["target_rad"] == target and m["from_rad"] == start
        distance = abs(target - start)
        # no profile within these limits is faster than the triangle at a_max or the cruise at v_max
        assert m["arrive_s"] - m["start_s"] >= max(distance / v_max, 2 * math.sqrt(distance / a_max)) - 1e-12
        resting = (t >= m["arrive_s"]) & (t < m["end_s"])
        assert resting.any()
        assert np.max(np.abs(theta_d[resting] - target)) <= 1e-12 * max(1.0, abs(target))
        start = target


def test_each_segments_figures_are_what_its_samples_say(source_dir):
    band_fraction = 0.02  # the default settling_band_fraction
    for r in dcservo.run(source_dir / WAYPOINTS):
        t = np.asarray(r.signals["t_s"])
        theta = np.asarray(r.signals["theta_rad"])
        voltage = np.asarray(r.signals["voltage_v"])
        for m in r.moves:
            inside = (t >= m["start_s"] - 1e-12) & (t < m["end_s"] - 1e-12)
            assert m["samples"] == int(inside.sum())
            d = m["target_rad"] - m["from_rad"]
            seg_t, seg_theta = t[inside] - m["start_s"], theta[inside]
            assert m["peak_voltage_v"] == np.max(np.abs(voltage[inside]))
            overshoot = 100 * max(0.0, np.max(np.sign(d) * (seg_theta - m["target_rad"]))) / abs(d)
            assert math.isclose(m["overshoot_pct"], overshoot, rel_tol=1e-12, abs_tol=1e-12)
            outside = np.abs(seg_theta - m["target_rad"]) > band_fraction * abs(d)
            if m["settling_time_s"] is None:
                assert outside[-1], (r.name, m["segment"])
            else:
                last_out = np.nonzero(outside)[0]
                expected = seg_t[last_out[-1] + 1] if last_out.size else seg_t[0]
                assert math.isclose(m["settling_time_s"], expected, abs_tol=1e-9), (r.name, m["segment"])
