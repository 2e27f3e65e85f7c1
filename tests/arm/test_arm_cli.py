"""``nonprehensile joints PLAN.json``: exit 0 followed, 1 not (where and why), 2 bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from nonprehensile.arm import COLUMNS, ArmParams, forward_kinematics
from nonprehensile.cli import main
from nonprehensile.output import write_json
from nonprehensile.planning.hybrid.planner import plan_hybrid
from nonprehensile.planning.registry import plan


@pytest.fixture(autouse=True)
def _debug(monkeypatch):
    monkeypatch.setenv("NONPREHENSILE_DEBUG", "1")   # a bug shows its traceback


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("plans")
    write_json(d / "grasp.json", plan("grasp-8.2", seed=0).to_json_dict())
    write_json(d / "hybrid.json", plan_hybrid("grasp-roll-8.3", seed=0).to_json_dict())
    return d


def test_followed_plan_exits_0_and_writes_csv_and_json(files, tmp_path, capsys):
    csv, out = tmp_path / "j.csv", tmp_path / "j.json"
    assert main(["joints", str(files / "hybrid.json"), "--csv", str(csv), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "the arm can follow the plan (elbow " in text and "peak joint speeds" in text
    table = np.loadtxt(csv, delimiter=",", skiprows=1)
    data = json.loads(out.read_text())
    assert data["ok"] is True and data["trajectory"]["columns"] == list(COLUMNS)
    assert np.array_equal(np.array(data["trajectory"]["rows"]), table)
    arm = ArmParams(**data["arm"])
    assert arm == ArmParams()
    # the joint angles put the palm where the plan has it at the first and last node
    h = json.loads((files / "hybrid.json").read_text())
    first, last = h["segments"][0]["path"]["palm"][0], h["segments"][-1]["path"]["palm"][-1]
    p = np.asarray(forward_kinematics(arm, table[[0, -1], 1:4]))
    assert np.allclose(p[:, :2], [first[:2], last[:2]], atol=1e-12)


def test_json_on_stdout(files, capsys):
    assert main(["joints", str(files / "grasp.json"), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["ok"] and data["violations_total"] == 0 and len(data["trajectory"]["rows"]) == data["samples"]


def test_csv_to_stdout_sends_the_summary_to_stderr(files, capsys):
    assert main(["joints", str(files / "grasp.json"), "--csv", "-"]) == 0
    cap = capsys.readouterr()
    assert cap.out.splitlines()[0] == ",".join(COLUMNS)
    assert "can follow" in cap.err


def test_an_arm_too_slow_exits_1_saying_where_and_why(files, tmp_path, capsys):
    slow = tmp_path / "slow.yaml"
    slow.write_text("qd_max: [1.0, 1.0, 1.0]\n")
    out = tmp_path / "j.json"
    assert main(["joints", str(files / "grasp.json"), "--arm", str(slow), "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert err[0].startswith("nonprehensile: the arm cannot follow the plan")
    assert "(sample " in err[0] and "speed" in err[0] and "over its limit 1 rad/s" in err[0]
    data = json.loads(out.read_text())   # the outputs are still written
    assert data["ok"] is False and data["counts"]["joint_speed"] > 0
    v = data["violations"][0]
    assert v["kind"] == "joint_speed" and v["limit"] == 1.0 and abs(v["value"]) > 1.0


def test_branch_is_kept_when_given(files, capsys):
    # the branch that follows a plan is found (auto); the other one, when asked for, is kept
    # and fails where it fails, naming the branch that can
    assert main(["joints", str(files / "hybrid.json"), "--json"]) == 0
    auto = json.loads(capsys.readouterr().out)["branch"]
    other = -auto
    code = main(["joints", str(files / "hybrid.json"), "--branch", f"{other:+d}", "--json"])
    cap = capsys.readouterr()
    data = json.loads(cap.out)
    assert data["branch"] == other
    if code == 1:  # the other branch cannot follow this plan: where and why, and who can
        assert data["violations_total"] > 0 and sum(data["counts"].values()) == data["violations_total"]
        assert f"the other branch (elbow {auto:+d}) can follow it" in cap.err
    else:
        assert code == 0 and data["violations_total"] == 0


@pytest.mark.parametrize("args, message", [
    (["missing.json"], "missing.json"),
    (["@plan", "--arm", "nope.yaml"], "--arm: nope.yaml"),
    (["@plan", "--branch", "0"], "argument --branch: expected auto, +1 or -1"),
    (["@plan", "--csv", "-", "--json"], "--csv: standard output ('-') is already taken by --json"),
    (["@plan", "--csv", "/no/such/dir/j.csv"], "--csv: /no/such/dir/j.csv: directory /no/such/dir does not exist"),
    (["@csvplan"], "not valid JSON"),
])
def test_bad_input_exits_2(files, tmp_path, capsys, args, message):
    bad = tmp_path / "plan.csv"
    bad.write_text("t,q1\n0,1\n")
    args = [str(files / "grasp.json") if a == "@plan" else str(bad) if a == "@csvplan" else a for a in args]
    try:
        code = main(["joints", *args])
    except SystemExit as exc:   # argparse's own errors
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]
