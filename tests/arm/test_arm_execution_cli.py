"""``nonprehensile joints DIR/execution.json``: an execution file's executed palm path (the
closed loop's, not the plan's) mapped to the 3R arm's joints; a broken one: one line, exit 2."""

from __future__ import annotations

import json

import numpy as np
import pytest

from nonprehensile.arm import ArmParams, forward_kinematics
from nonprehensile.output import write_json
from nonprehensile.planning.hybrid.planner import plan_hybrid
from tests.cli_runner import run_main


@pytest.fixture(autouse=True)
def _debug(monkeypatch):
    monkeypatch.setenv("NONPREHENSILE_DEBUG", "1")   # a bug shows its traceback


@pytest.fixture(scope="module")
def execution(tmp_path_factory):
    d = tmp_path_factory.mktemp("exec")
    write_json(d / "plan.json", plan_hybrid("grasp-roll-8.3", seed=0).to_json_dict())
    from nonprehensile.cli import main

    assert main(["execute", str(d / "plan.json"), "--out", str(d / "run")]) == 0
    return d / "run" / "execution.json"


def test_joints_follows_the_executed_palm_path(execution, tmp_path, capsys):
    out = tmp_path / "joints.json"
    code, _, err = run_main(["joints", execution, "--out", out], capsys)
    assert code == 0, err
    d = json.loads(out.read_text())
    ex = json.loads(execution.read_text())
    z = np.array(ex["trajectory"]["z"])
    rows = np.array(d["trajectory"]["rows"], dtype=float)
    assert rows.shape[0] == z.shape[0] == len(ex["trajectory"]["t"])
    assert d["execution"] == "../" + execution.parent.name + "/execution.json" or d["execution"].endswith("execution.json")
    # the joints put the palm where the execution had it (forward kinematics of the rows)
    cols = d["trajectory"]["columns"]
    q = rows[:, [cols.index("q1"), cols.index("q2"), cols.index("q3")]]
    pose = forward_kinematics(ArmParams(), q[::200])
    assert np.allclose(pose, z[::200, 6:9], atol=1e-9)


def test_a_broken_execution_file_is_one_line_exit_2(execution, tmp_path, capsys):
    bad = json.loads(execution.read_text())
    bad["trajectory"]["u"] = bad["trajectory"]["u"][:-3]
    f = tmp_path / "execution.json"
    f.write_text(json.dumps(bad))
    code, _, err = run_main(["joints", f], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "trajectory.u" in err, err
