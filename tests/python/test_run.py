"""dcservo.run gives the CLI's numbers to the last digit (same C++), for files and dicts."""
from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest

import dcservo
import tomllib

from conftest import PAPER_CASES, load_json, paper_profiles, run_cli, run_module


def _paper_dict(source_dir, case, profile):
    with open(source_dir / "scenarios" / "paper" / f"{case}.toml", "rb") as f:
        d = tomllib.load(f)
    d.setdefault("sensor", {})["model"] = profile
    return d


def test_paper_cases_equal_cli_exactly(cli, source_dir, tmp_path):
    """All 4 cases × 2 profiles × 4 controllers of `dcservo paper`: every figure identical."""
    out = tmp_path / "paper"
    run_cli(cli, "paper", "--no-plots", "--out", str(out))
    summary = load_json(out / "summary.json")
    cli_entries = {(c["profile"], c["case"], c["name"]): c for c in summary["controllers"]}
    profiles = paper_profiles(out)
    assert profiles == ["ideal", "encoder"]
    compared = 0
    for profile in profiles:
        for case in PAPER_CASES:
            results = dcservo.run(_paper_dict(source_dir, case, profile), source=f"{case}.toml")
            with open(source_dir / "scenarios" / "paper" / f"{case}.toml", "rb") as f:
                assert results.names == [c["name"] for c in tomllib.load(f)["controller"]]
            for r in results:
                expected = {k: v for k, v in cli_entries[(profile, case, r.name)].items()
                            if k not in ("case", "profile")}
                got = r.summary()
                assert got.keys() == expected.keys()
                for key, value in expected.items():
                    # == on floats: exact, bit for bit (JSON keeps 17 significant digits)
                    assert got[key] == value, f"{profile}/{case}/{r.name}: {key} {got[key]!r} != {value!r}"
                compared += 1
    assert compared == len(cli_entries) == 32  # 4 cases × 2 profiles × 4 controllers


@pytest.mark.parametrize("case", PAPER_CASES)
def test_run_file_equals_cli_summary_and_csv(cli, source_dir, tmp_path, case):
    path = source_dir / "scenarios" / "paper" / f"{case}.toml"
    out = tmp_path / "cli"
    run_cli(cli, "run", str(path), "--out", str(out), "--quiet")
    expected = load_json(out / "summary.json")
    results = dcservo.run(str(path))
    got = results.summary()
    # provenance: the same but for the command line, which only the CLI has
    assert got["provenance"].pop("command_line") is None
    assert expected["provenance"].pop("command_line").endswith(f"{case}.toml --out {out} --quiet")
    assert got == expected  # scenario block, provenance and every figure, exactly
    for r in results:
        with open(out / f"{r.name}.csv", encoding="utf-8") as f:
            header = f.readline().strip().split(",")
        # every signal but voltage_terminal_v, which a scenario without a driver or a gear has not
        assert tuple(header) == tuple(n for n in dcservo.SIGNAL_NAMES if n != "voltage_terminal_v") == tuple(r.signals)
        table = np.loadtxt(out / f"{r.name}.csv", delimiter=",", skiprows=1)
        assert table.shape == (r.figures["samples"], len(header))
        for n, name in enumerate(header):
            # the CSV keeps 10 significant digits
            np.testing.assert_allclose(r.signals[name], table[:, n], rtol=1e-9, atol=1e-300, equal_nan=True,
                                       err_msg=f"{case} {r.name} {name}")


def test_python_main_run_writes_the_cli_files(cli, source_dir, tmp_path):
    path = source_dir / "scenarios" / "paper" / "case-2-1.toml"
    run_cli(cli, "run", str(path), "--out", str(tmp_path / "cli"), "--quiet")
    proc = run_module("dcservo", "run", str(path), "--out", str(tmp_path / "py"))
    assert proc.returncode == 0, proc.stderr
    assert "smc-adaptive" in proc.stdout and "rms_error_deg" in proc.stdout
    for name in ("smc-fixed.csv", "smc-adaptive.csv", "lqr.csv", "pid.csv"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    py, cli_summary = load_json(tmp_path / "py" / "summary.json"), load_json(tmp_path / "cli" / "summary.json")
    py["provenance"].pop("command_line"), cli_summary["provenance"].pop("command_line")
    assert py == cli_summary


def test_signals_agree_with_figures(source_dir):
    results = dcservo.run(source_dir / "scenarios" / "paper" / "case-2-2.toml")
    for r in results:
        s, f = r.signals, r.figures
        assert len(s["t_s"]) == f["samples"] == 10000
        assert np.all(np.diff(s["t_s"]) > 0)
        # the cumulative energies end at the figures
        assert s["energy_paper_j"][-1] == pytest.approx(f["energy_paper_j"], rel=1e-12)
        assert s["energy_electrical_j"][-1] == pytest.approx(f["energy_electrical_j"], rel=1e-12)
        rms = math.sqrt(float(np.mean(s["true_error_deg"] ** 2)))
        assert rms == pytest.approx(f["rms_error_deg"], rel=1e-9)
        assert np.max(np.abs(s["voltage_v"])) <= 5.0
        if r.type.startswith("smc"):
            assert f["final_a_hat_per_s"] == s["a_hat_per_s"][-1]
            assert np.all(np.isfinite(s["rho"]))
            np.testing.assert_allclose(s["sigma"], s["e2_rad_per_s"] + 20.0 * s["e1_rad"], rtol=1e-12, atol=1e-12)
        else:
            assert f["final_a_hat_per_s"] is None
            assert np.all(np.isnan(s["rho"]))


def test_dict_keys_change_the_run():
    """A dict is a real scenario: its keys reach the simulation."""
    base = {"duration_s": 0.5, "reference": {"type": "step", "amplitude_rad": 1.0},
            "controller": [{"type": "pid"}]}
    slow = dict(base, controller=[{"type": "pid", "kp": 1.0}])
    a, b = dcservo.run(base)[0], dcservo.run(slow)[0]
    assert a.figures["samples"] == 500
    assert a.figures["rms_error_deg"] != b.figures["rms_error_deg"]
    disk = dict(base, plant={"attachment": "disk"})
    # B = k_t/(J R), J = J_m + ½ m_h r_h² + ½ m_d r_d² with the QUBE-Servo 2 values (docs/model.md §1)
    inertia = 4.0e-6 + 0.5 * 0.0106 * 0.0111 ** 2 + 0.5 * 0.053 * 0.0248 ** 2
    assert dcservo.run(disk).scenario["plant"]["true_b"] == pytest.approx(0.042 / (inertia * 8.4), rel=1e-12)
    assert dcservo.load(base)["duration_s"] == 0.5


def test_result_access(source_dir):
    results = dcservo.run(source_dir / "scenarios" / "paper" / "case-1-1.toml")
    assert len(results) == 4 and results[0].name == "smc-fixed"
    assert results["pid"]["theta_rad"] is results["pid"].signals["theta_rad"]
    assert results["pid"]["rms_error_deg"] == results["pid"].figures["rms_error_deg"]
    with pytest.raises(KeyError, match="no controller named 'nope'"):
        results["nope"]
    with pytest.raises(TypeError):
        dcservo.run(42)


def test_python_main_paper_equals_cli(cli, tmp_path):
    run_cli(cli, "paper", "--duration", "0.2", "--no-plots", "--out", str(tmp_path / "cli"))
    proc = run_module("dcservo", "paper", "--duration", "0.2", "--no-plots", "--out", str(tmp_path / "py"))
    assert proc.returncode == 0, proc.stderr
    assert "Table 7" in proc.stdout
    py, cli_summary = load_json(tmp_path / "py" / "summary.json"), load_json(tmp_path / "cli" / "summary.json")
    py["provenance"].pop("command_line"), cli_summary["provenance"].pop("command_line")  # only the CLI has one
    assert py == cli_summary

    def tables(folder):
        return [line for line in (folder / "tables.md").read_text().splitlines() if "command_line" not in line]
    assert tables(tmp_path / "py") == tables(tmp_path / "cli")
    bad = run_module("dcservo", "paper", "--duration", "-1", "--out", str(tmp_path / "bad"))
    assert bad.returncode == 2
