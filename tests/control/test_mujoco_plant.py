"""MuJoCo as a plant behind the control seam (issue 22 item 1): the protocol, a block at rest
stays put, a grasp plan executed closed loop on MuJoCo, ``execute --plant mujoco`` and the one
line without MuJoCo."""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest

from cli_runner import run_main

mujoco = pytest.importorskip("mujoco")

from nonprehensile.control.plant import Plant  # noqa: E402
from nonprehensile.control.plants import PLANTS, check_plant, make_plant  # noqa: E402
from nonprehensile.errors import PlantUnavailable  # noqa: E402
from nonprehensile.model.params import Params  # noqa: E402
from nonprehensile.model.state import flat_rest_state  # noqa: E402
from nonprehensile.validation.mujoco_plant import MujocoPlant  # noqa: E402


@pytest.fixture(scope="module")
def grasp():
    from nonprehensile.planning.plan import as_plan
    from nonprehensile.planning.registry import plan

    return as_plan(plan("grasp-8.2", seed=0))


@pytest.fixture(scope="module")
def grasp_file(grasp, tmp_path_factory):
    from nonprehensile.output import write_json
    from nonprehensile.planning.plan_file import plan_to_json_dict

    path = tmp_path_factory.mktemp("plan") / "grasp.json"
    write_json(path, plan_to_json_dict(grasp))
    return path


def test_the_mujoco_plant_is_a_plant_and_the_registry_builds_it():
    p = Params()
    plant = make_plant("mujoco", p)
    assert isinstance(plant, MujocoPlant) and isinstance(plant, Plant) and plant.name == "mujoco"
    assert make_plant("simulator", p).name == "simulator"
    with pytest.raises(RuntimeError, match="reset"):
        plant.palm()
    with pytest.raises(ValueError, match="^combination: "):
        plant.reset(flat_rest_state(p), combination="XX")
    plant.reset(flat_rest_state(p), combination="FF")
    with pytest.raises(ValueError, match="^u: "):
        plant.step([0.0, 0.0], 0.001)
    with pytest.raises(ValueError, match="^dt: "):
        plant.step([0.0, 0.0, 0.0], 0.0)


def test_a_block_flat_on_a_level_palm_at_rest_stays_put():
    p = Params()
    plant = MujocoPlant(p)
    z0 = flat_rest_state(p)
    plant.reset(z0, combination="FF")
    pose0 = plant.object_pose()
    combos = set()
    for _ in range(500):  # 0.5 s
        assert not plant.step(np.zeros(3), 0.001).stopped
        combos.add(plant.state().combination)
    s = plant.state()
    assert combos == {"FF"} and s.face == 0
    assert np.max(np.abs(plant.object_pose()[:2] - pose0[:2])) < 1e-4  # < 0.1 mm
    assert abs(plant.object_pose()[2] - pose0[2]) < 1e-4
    assert np.max(np.abs(s.z - z0)) < 1e-4 and np.array_equal(plant.palm(), z0[6:])


def test_a_grasp_plan_executed_closed_loop_on_mujoco(grasp):
    from nonprehensile.control.execute import execute

    r = execute(grasp, plant="mujoco", hold_s=0.5)
    assert r.plant == "mujoco" and r.summary()["plant"] == "mujoco"
    # measured (docs/control.md): FF held throughout, tracking within ~0.3 mm
    assert r.combinations[-1] == "FF" and r.mode_sequence == ("FF",)
    assert r.succeeded and r.max_tracking_error_m < 2e-3


def test_execute_plant_mujoco_on_the_command_line(grasp_file, tmp_path, capsys):
    out_dir = tmp_path / "run"
    code, out, err = run_main(["execute", grasp_file, "--plant", "mujoco", "--hold", "0.3", "--out", out_dir],
                              capsys)
    assert code == 0, err
    assert "plant mujoco" in out
    d = json.loads((out_dir / "execution.json").read_text())
    assert d["plant"] == "mujoco" and d["succeeded"]


def test_plant_choices_and_mujoco_missing(grasp_file, capsys, monkeypatch):
    import nonprehensile.cli.execute as cli_execute

    assert cli_execute.PLANTS == PLANTS
    code, _, err = run_main(["execute", grasp_file, "--plant", "bullet"], capsys)
    assert code == 2 and "invalid choice" in err
    monkeypatch.setitem(sys.modules, "mujoco", None)  # as if the extra were not installed
    with pytest.raises(PlantUnavailable, match="validation"):
        check_plant("mujoco")
    for cmd in (["execute", grasp_file], ["robustness", grasp_file, "--runs", "1"]):
        code, out, err = run_main([*cmd, "--plant", "mujoco"], capsys)
        assert code == 2 and out == ""
        assert len(err.strip().splitlines()) == 1 and "nonprehensile[validation]" in err, err


@pytest.fixture(scope="module")
def roll_balance():
    from nonprehensile.planning.plan import as_plan
    from nonprehensile.planning.registry import plan

    return as_plan(plan("roll-balance", seed=0))


def _pivot_travel(plan, run):
    """How far face 0's corner A moved along the palm over a run (m)."""
    from nonprehensile.model.geometry import corner_positions_palm

    xs = [corner_positions_palm(plan.params, z, 0)[0][0] for z in run.z]
    return max(xs) - min(xs)


def test_a_roll_holds_its_pivot_closed_loop_on_mujoco(roll_balance):
    """The roll-balance plan closed loop on MuJoCo (run 0 of robustness's draws, seed 0: μ ×1.18,
    m ×0.96, the default camera): FN in every period and corner A within 0.1 mm, with the
    plant's contact (PLANT_SETTINGS).  With the validation model's hard contact the same run
    reads LN within 0.11 s (its corner out of contact in about a tenth of MuJoCo's steps, the
    pivot creeping at 1-2.5 mm/s): the failure of issue 22, docs/control.md."""
    from nonprehensile.control.execute import execute
    from nonprehensile.control.robustness import run_world
    from nonprehensile.validation.mujoco_model import MujocoSettings
    from nonprehensile.validation.mujoco_plant import PLANT_SETTINGS

    world, camera_seed = run_world(roll_balance.params, 0, 0)
    r = execute(roll_balance, world=world, seed=camera_seed, plant=MujocoPlant(world), hold_s=0.0,
                stop_on_fall=False)
    assert set(r.combinations) == {"FN"} and r.mode_sequence_held
    assert _pivot_travel(roll_balance, r) < 1e-4
    assert PLANT_SETTINGS.solimp[0] < MujocoSettings().solimp[0]  # softer at first touch than the validation model
    hard = execute(roll_balance, world=world, seed=camera_seed, plant=MujocoPlant(world, settings=MujocoSettings()),
                   hold_s=0.0, stop_on_fall=False)
    assert "LN" in hard.combinations and hard.combinations.index("LN") < 150


def test_robustness_on_both_plants_on_the_command_line(grasp_file, tmp_path, capsys):
    """``robustness --plants simulator,mujoco``: the same draw and noise on each plant, paired."""
    out = tmp_path / "plants"
    code, text, err = run_main(["robustness", grasp_file, "--runs", "1", "--plants", "simulator,mujoco",
                                "--hold", "0.1", "--out", out], capsys)
    assert code == 0, err
    d = json.loads((out / "plants.json").read_text())
    sim, muj = d["results"]["simulator"], d["results"]["mujoco"]
    assert (sim["plant"], muj["plant"]) == ("simulator", "mujoco")
    assert sim["outcomes"][0]["draw"] == muj["outcomes"][0]["draw"]  # the same world and camera seed
    assert d["comparison"]["runs_paired"] == 1 and "mujoco     success 1/1" in text
