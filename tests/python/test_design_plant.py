"""[design_plant] from Python (tests/drivetrain_test.cpp, NominalPlant): the refusals of the C++
loader reach dcservo.load / run / plant / tune as the same ConfigError (a ValueError), with the
CLI's message word for word, naming design_plant.KEY."""
from __future__ import annotations

import pytest

import dcservo
from conftest import run_cli

BASE = ('name = "design"\nduration_s = 0.1\n[plant]\npreset = "srv02-high-gear"\nattachment = "disk"\n'
        '[reference]\ntype = "sine"\n[[controller]]\ntype = "lqr"\n')

# (the [design_plant] body, the key the message names, the words that say why)
REFUSED = [
    ("resistance_ohm = -1.0\n", "design_plant.resistance_ohm", "value -1 out of range"),
    ("inertia_typo = 1.0\n", "design_plant.inertia_typo", "unknown key"),
    ("[[design_plant.schedule]]\nat_s = 1.0\n", "design_plant.schedule", "unknown key"),
    ("backlash_rad = 0.01\n", "design_plant.backlash_rad", "the design model is rigid"),
    ("gear_stiffness_nm_per_rad = 10.0\n", "design_plant.gear_stiffness_nm_per_rad", "the design model is rigid"),
    ("[design_plant.datasheet]\nstall_torque_nm = 0.08\n", "design_plant.datasheet.stall_current_a", "missing"),
]
ENTRY_POINTS = {
    "load": dcservo.load,
    "run": dcservo.run,
    "plant": dcservo.plant,
    "tune": lambda s: dcservo.tune(s, global_evaluations_per_gain=2, local_evaluations_per_gain=1),
}


def test_a_design_plant_is_accepted_and_changes_only_the_design_model():
    srv = {"duration_s": 0.1, "plant": {"preset": "srv02-high-gear"}, "controller": [{"type": "lqr"}]}
    qube = dcservo.plant(dict(srv, design_plant={"preset": "qube-servo-2"}))
    srv = dcservo.plant(srv)
    assert qube["a_per_s"] == srv["a_per_s"]  # the plant that runs
    assert qube["nominal_parameters"].inertia_kgm2 != srv["nominal_parameters"].inertia_kgm2
    assert qube["nominal_parameters"].inertia_kgm2 == dcservo.qube_servo_2("none").inertia_kgm2


@pytest.mark.parametrize("entry", sorted(ENTRY_POINTS))
@pytest.mark.parametrize("body,key,why", REFUSED, ids=[k for _, k, _ in REFUSED])
def test_a_bad_design_plant_is_refused_as_the_cli_refuses_it(cli, tmp_path, entry, body, key, why):
    path = tmp_path / "bad.toml"
    path.write_text(BASE + "[design_plant]\n" + body)
    proc = run_cli(cli, "run", str(path), "--out", str(tmp_path / "out"), check=False)
    assert proc.returncode == 2
    with pytest.raises(dcservo.ConfigError) as e:
        ENTRY_POINTS[entry](path)
    assert isinstance(e.value, ValueError)
    assert f"key '{key}': {why}" in str(e.value)
    assert str(e.value) == proc.stderr.strip().removeprefix("error: ")


@pytest.mark.parametrize("body,key,why", REFUSED[:2] + REFUSED[3:5], ids=[k for _, k, _ in REFUSED[:2] + REFUSED[3:5]])
def test_a_bad_design_plant_in_a_dict_names_its_key(body, key, why):
    name, _, value = body.strip().partition(" = ")
    scenario = {"duration_s": 0.1, "plant": {"preset": "srv02-high-gear"}, "controller": [{"type": "lqr"}],
                "design_plant": {name: float(value)}}
    with pytest.raises(dcservo.ConfigError, match=f"key '{key}': {why}"):
        dcservo.run(scenario)
