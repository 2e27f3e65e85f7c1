"""``nonprehensile smooth PLAN --out smoothed.json``: 0 smoothed (and the result replays), 1 the
plan cannot be smoothed (one line why), 2 bad input (one line naming it)."""

from __future__ import annotations

import json

import pytest

from nonprehensile.cli import main


def test_smooth_writes_a_plan_that_replays(tmp_path, capsys):
    plan, out = tmp_path / "plan.json", tmp_path / "smooth.json"
    assert main(["plan", "grasp-8.2", "--seed", "0", "--out", str(plan)]) == 0
    capsys.readouterr()
    assert main(["smooth", str(plan), "--out", str(out), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["jerk_rms_ratio"] >= 10.0 and rep["effort_ratio"] > 1.0 and rep["replay"]["ok"]
    assert main(["replay", str(out)]) == 0


def test_a_plan_through_an_impact_exits_1_with_reason(tmp_path, capsys):
    plan = tmp_path / "plan.json"
    assert main(["plan", "roll-back", "--seed", "0", "--out", str(plan)]) == 0
    capsys.readouterr()
    assert main(["smooth", str(plan), "--out", str(tmp_path / "s.json")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "segment 0 (FN) ends in the simulator's bridge" in err[0]
    assert not (tmp_path / "s.json").exists()


@pytest.mark.parametrize("args, field", [(["missing.json", "--out", "s.json"], "missing.json"),
                                         (["p.json", "--out", "s.json", "--substeps", "0"], "--substeps")])
def test_bad_input_exits_2_naming_it(tmp_path, monkeypatch, capsys, args, field):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "p.json").write_text("{}")
    try:  # argparse's errors exit, the command's return
        code = main(["smooth", *args])
    except SystemExit as exc:
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and field in err[0]
