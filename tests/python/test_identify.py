"""dcservo.excite / identify / tune return the same data as the CLI's files,
recover the plant's truth on a round trip, and refuse a bad log with the row."""
from __future__ import annotations

import json

import numpy as np
import pytest

import dcservo
from conftest import load_json, run_cli

LAB = {
    "name": "lab motor",
    "duration_s": 10.0,
    "plant": {"attachment": "disk", "coulomb_friction_nm": 4e-4, "load_torque_nm": 2e-4},
    "sensor": {"model": "encoder", "noise_std_rad": 2 * np.pi / 2048},
    "reference": {"type": "sine"},
    "controller": [{"type": "pid", "name": "pid"}, {"type": "smc-adaptive", "name": "smc-adaptive"}],
}


def test_round_trip_recovers_the_truth():
    ex = dcservo.excite(LAB, duration_s=8.0, seed=4, current_noise_a=0.01)
    assert set(ex["log"]) == {"t_s", "voltage_v", "encoder_counts", "current_a"}
    ident = dcservo.identify(ex["log"])
    truth = ex["truth"]
    assert ident["a_per_s"] == pytest.approx(truth["a_per_s"], rel=5e-3)
    assert ident["b_rad_per_s2_per_v"] == pytest.approx(truth["b_rad_per_s2_per_v"], rel=5e-3)
    assert ident["coulomb_rad_per_s2"] == pytest.approx(truth["coulomb_rad_per_s2"], rel=0.05)
    assert ident["fit_percent"] >= 98.0
    assert "[plant]" in ident["plant_toml"]
    assert len(ident["fit"]["simulated_angle_rad"]) == ident["samples"]


def test_identify_matches_the_cli(cli, tmp_path):
    scenario = tmp_path / "lab.toml"
    scenario.write_text(dcservo.to_toml(LAB))
    run_cli(cli, "excite", str(scenario), "--duration-s", "3", "--seed", "9", "--out", str(tmp_path / "ex"))
    run_cli(cli, "identify", str(tmp_path / "ex" / "log.csv"), "--no-plots", "--out", str(tmp_path / "id"))
    from_cli = load_json(tmp_path / "id" / "identification.json")
    from_py = dcservo.identify(tmp_path / "ex" / "log.csv")
    for key in ("a_per_s", "a_per_s_ci95", "b_rad_per_s2_per_v", "coulomb_rad_per_s2", "load_rad_per_s2",
                "fit_percent", "samples", "warnings"):
        assert from_py[key] == from_cli[key], key
    assert from_py["plant_toml"] == (tmp_path / "id" / "plant.toml").read_text()
    # The Python excitation is the CLI's, sample for sample.
    ex = dcservo.excite(scenario, duration_s=3, seed=9)
    assert ex["csv"] == (tmp_path / "ex" / "log.csv").read_text()


def test_a_bad_log_raises_value_error_naming_the_row(tmp_path):
    bad = tmp_path / "bad.csv"
    rows = ["t_s,voltage_v,encoder_counts"] + [f"{k * 0.001},{'1.0' if k != 7 else 'oops'},{k}" for k in range(150)]
    bad.write_text("\n".join(rows) + "\n")
    with pytest.raises(ValueError, match="row 9.*voltage_v"):
        dcservo.identify(bad)


def test_tune_matches_the_cli_and_its_toml_loads(cli, tmp_path):
    short = dict(LAB, duration_s=0.5, sensor={"model": "ideal"})
    scenario = tmp_path / "short.toml"
    scenario.write_text(dcservo.to_toml(short))
    args = ("--global-evaluations-per-gain", "6", "--local-evaluations-per-gain", "3")
    run_cli(cli, "tune", str(scenario), *args, "--no-plots", "--out", str(tmp_path / "tune"))
    from_cli = load_json(tmp_path / "tune" / "tuning.json")
    from_py = dcservo.tune(scenario, global_evaluations_per_gain=6, local_evaluations_per_gain=3)
    for a, b in zip(from_py["controllers"], from_cli["controllers"]):
        assert a["tuned_gains"] == b["tuned_gains"]
        assert a["objective_after"] <= a["objective_before"]
    assert from_py["tuned_toml"] == (tmp_path / "tune" / "tuned.toml").read_text()
    result = dcservo.run(tmp_path / "tune" / "tuned.toml")  # the normal loader accepts it
    assert result.names == ["pid", "smc-adaptive"]


@pytest.mark.parametrize("gain", ["kp", "ki", "kd"])
def test_tune_refuses_a_negative_gain_as_the_cli_does(cli, tmp_path, gain):
    """tune searches log(gain): a negative gain in the scenario is refused with a ConfigError naming
    controller.NAME.KEY (tests/lab/tuning_test.cpp), the CLI's message word for word, and nothing is tuned."""
    pd = {"name": "pd", "duration_s": 0.3, "reference": {"type": "sine"},
          "controller": [{"type": "pid", "kp": 5.0, "ki": 0.0, "kd": 0.2}]}
    pd["controller"][0][gain] = -1.0
    path = tmp_path / "neg.toml"
    path.write_text(dcservo.to_toml(pd))
    dcservo.load(path)  # a negative gain is a valid scenario: only tune refuses it
    proc = run_cli(cli, "tune", str(path), "--no-plots", "--out", str(tmp_path / "out"), check=False)
    assert proc.returncode == 2 and not (tmp_path / "out").exists()
    with pytest.raises(dcservo.ConfigError) as e:
        dcservo.tune(path, global_evaluations_per_gain=2, local_evaluations_per_gain=1)
    assert f"key 'controller.pid.{gain}': tune searches log(gain)" in str(e.value)
    assert str(e.value) == proc.stderr.strip().removeprefix("error: ")
    with pytest.raises(ValueError, match=rf"key 'controller\.pid\.{gain}'.*cannot be tuned"):  # a dict, too
        dcservo.tune(pd, global_evaluations_per_gain=2, local_evaluations_per_gain=1)


def _docs_log_table() -> list[list[str]]:
    """docs/model.md §11's column table (a C++ test checks it is motor_log.hpp's kLogColumns): its rows' cells."""
    from conftest import SOURCE_DIR

    text = (SOURCE_DIR / "docs" / "model.md").read_text()
    start = text.index("| column | unit | need | meaning |")
    rows = []
    for line in text[start:].splitlines()[2:]:
        if not line.startswith("|"):
            break
        rows.append([cell.strip() for cell in line.strip("|").split("|")])
    return rows


def test_log_columns_are_the_cpp_list_and_each_is_read():
    table = _docs_log_table()
    assert dcservo.LOG_COLUMNS == tuple(row[0].strip("`") for row in table)
    assert [c["name"] for c in dcservo.extension()._log_columns] == list(dcservo.LOG_COLUMNS)
    # Each angle source alone gives the fit of the counts it was made from (the middle of each count).
    ex = dcservo.excite(LAB, duration_s=3.0, seed=5)
    counts = ex["log"]["encoder_counts"]
    base = {"t_s": ex["log"]["t_s"], "voltage_v": ex["log"]["voltage_v"]}
    sources = [row[0].strip("`") for row in table if row[2].startswith("the angle")]
    assert len(sources) == 3 and sources[0] == "encoder_counts"
    from_counts = dcservo.identify({**base, "encoder_counts": counts})
    for name in sources[1:]:
        angle = (counts + 0.5) * (2 * np.pi / 2048)
        ident = dcservo.identify({**base, name: angle})
        assert ident["a_per_s"] == pytest.approx(from_counts["a_per_s"], rel=1e-9), name
        assert ident["b_rad_per_s2_per_v"] == pytest.approx(from_counts["b_rad_per_s2_per_v"], rel=1e-9), name
    # A column the list does not name is not an angle: without a listed one the log is refused.
    with pytest.raises(ValueError, match="none of encoder_counts, angle_rad, theta_meas_rad"):
        dcservo.identify({**base, "theta_rad": counts * 1.0})
