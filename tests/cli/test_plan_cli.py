import json

import pytest

from nonprehensile.cli import main


def test_plan_json_out_and_replay(tmp_path, capsys):
    out = tmp_path / "plan.json"
    assert main(["plan", "grasp-8.2", "--seed", "0", "--json", "--out", str(out), "--plot", str(tmp_path / "t.png")]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["solved"] is True
    for key in ("solved", "planner", "samples", "time_s", "goal_distance", "combinations", "path_length"):
        assert key in s
    assert s["combinations"] == ["FF"] and (tmp_path / "t.png").stat().st_size > 0
    assert main(["replay", str(out), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["combinations_match"] and rep["max_object_deviation_m"] <= 1e-3


def test_experiment_small(tmp_path, capsys):
    assert main(["experiment", "rrt-vs-rgrrt", "--runs", "2", "--samples", "300", "--json",
                 "--plot", str(tmp_path / "h.png")]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["planners"]["rrt"]["runs"] == 2 and "relative_improvement_mean" in s


@pytest.mark.parametrize("content, fragment", [
    ("mode: grasp\n  goal: [1,\n", "malformed YAML"),
    ("goal: {x: 0.7}\n", "goal.x: outside the workspace (0.7 > 0.25)"),
    ("- 1\n- 2\n", "mapping"),
])
def test_bad_task_files(tmp_path, capsys, content, fragment):
    f = tmp_path / "task.yaml"
    f.write_text(content)
    assert main(["plan", str(f)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and fragment in err


def test_unknown_task(capsys):
    assert main(["plan", "no-such-task"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "grasp-8.1" in err


def test_replay_bad_file(tmp_path, capsys):
    f = tmp_path / "p.json"
    f.write_text("{not json")
    assert main(["replay", str(f)]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
