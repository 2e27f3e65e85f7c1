import json

import pytest

from nonprehensile.cli import main
from cli_runner import run_main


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


@pytest.mark.slow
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


# --------------------------------------------------------------------- OMPL's planners, --tree

def _have_ompl() -> bool:
    from nonprehensile.planning.palm.ompl_planners import OMPLUnavailable, import_ompl

    try:
        import_ompl()
    except OMPLUnavailable:
        return False
    return True


needs_ompl = pytest.mark.skipif(not _have_ompl(), reason="OMPL's Python bindings cannot be imported "
                                                         "(pip install 'nonprehensile[compare]')")


_run = run_main


def test_the_parsers_read_the_planner_names_from_the_registry():
    from nonprehensile.cli import experiment as cli_experiment
    from nonprehensile.cli import plan as cli_plan
    from nonprehensile.planning import registry

    assert tuple(cli_plan.PLANNERS) == tuple(cli_experiment.PLANNERS) == registry.names()
    assert registry.names()[:3] == ("rg-rrt", "rrt", "sst") and len(registry.names()) == 6


@needs_ompl
def test_plan_with_ompl_rrt_writes_a_plan_file_replay_accepts(tmp_path, capsys):
    out, png = tmp_path / "plan.json", tmp_path / "t.png"
    code, text, err = _run(["plan", "roll-balance", "--planner", "ompl-rrt", "--seed", 1, "--json", "--out", out,
                            "--plot", png], capsys)
    assert code == 0, err
    s = json.loads(text)
    assert s["solved"] is True and s["planner"] == "ompl-rrt" and s["task"] == "roll-balance"
    assert s["margins"] is not None and png.read_bytes()[:4] == b"\x89PNG"
    plan = json.loads(out.read_text())
    assert plan["planner"] == "ompl-rrt" and "tree" not in plan["segments"][0]
    assert plan["diagnostics"]["samples"] == s["samples"]
    code, text, err = _run(["replay", out, "--json"], capsys)
    assert code == 0, err
    rep = json.loads(text)
    assert rep["combinations_match"] and rep["max_object_deviation_m"] <= 1e-3
    # the same seed, the same plan file (bit for bit, but for the timings)
    again = tmp_path / "again.json"
    assert _run(["plan", "roll-balance", "--planner", "ompl-rrt", "--seed", 1, "--out", again], capsys)[0] == 0
    a, b = json.loads(out.read_text()), json.loads(again.read_text())
    for d in (a, b):
        d["diagnostics"].pop("time_s"), d["diagnostics"].pop("compile_time_s")
    assert a == b


@pytest.mark.parametrize("planner, extra", [("rg-rrt", []), pytest.param("ompl-kpiece1", [], marks=needs_ompl)])
def test_plan_tree_out_then_plot_the_tree_from_the_file(tmp_path, capsys, planner, extra):
    out = tmp_path / "plan.json"
    code, _, err = _run(["plan", "roll-balance", "--planner", planner, "--tree", "--out", out, *extra], capsys)
    assert code == 0, err
    (seg,) = json.loads(out.read_text())["segments"]
    assert len(seg["tree"]["states"]) == len(seg["tree"]["parent"]) == seg["samples"] > 1
    assert seg["tree"]["parent"][0] == -1
    code, text, err = _run(["plot", out, "--what", "tree", "--out", tmp_path / "tree.png"], capsys)
    assert code == 0, err
    assert f"the tree ({seg['samples']:,} nodes)" in text and (tmp_path / "tree.png").read_bytes()[:4] == b"\x89PNG"


def test_a_plan_file_without_tree_has_none_to_draw(tmp_path, capsys):
    out = tmp_path / "plan.json"
    assert _run(["plan", "roll-balance", "--out", out], capsys)[0] == 0
    code, _, err = _run(["plot", out, "--what", "tree", "--out", tmp_path / "tree.png"], capsys)
    assert code == 2 and "holds no tree" in err


@pytest.mark.parametrize("argv, fragment", [
    (["plan", "roll-balance", "--planner", "ompl-est", "--nearest", "grid"], "--nearest: applies to our planners"),
    (["plan", "grasp-roll-8.3", "--planner", "ompl-rrt"], "plans single-mode tasks only"),
    (["plan", "roll-balance", "--tree"], "--tree: writes the tree into the plan file; give --out"),
    (["plan", "grasp-roll-8.3", "--tree", "--out", "x.json"], "--tree: a multi-mode plan file keeps no trees"),
    (["plan", "roll-balance", "--planner", "ompl-sst"], "--planner: invalid choice"),
    (["plan", "grasp-roll-8.3", "--time-limit", "3"], "--time-limit: applies to single-mode tasks only"),
    (["plan", "roll-balance", "--time-limit", "0"], "--time-limit: must be in (0, 86400]"),
])
def test_refused_combinations_are_one_line(argv, fragment, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = _run(argv, capsys)
    assert code == 2 and err.count("\n") == 1 and fragment in err, err
    assert not (tmp_path / "x.json").exists()


def test_ompl_missing_is_one_line_naming_the_extra(tmp_path, capsys, monkeypatch):
    import sys

    for name in ("ompl", "ompl.base", "ompl.control", "ompl.util"):
        monkeypatch.setitem(sys.modules, name, None)  # import then raises ImportError
    out = tmp_path / "plan.json"
    code, text, err = _run(["plan", "roll-balance", "--planner", "ompl-rrt", "--out", out], capsys)
    assert code == 2 and text == "" and err.count("\n") == 1
    assert "pip install 'nonprehensile[compare]'" in err and not out.exists()


def test_a_time_limit_that_does_not_bind_leaves_the_plan_as_it_is(tmp_path, capsys):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert _run(["plan", "grasp-8.2", "--seed", 1, "--out", a], capsys)[0] == 0
    assert _run(["plan", "grasp-8.2", "--seed", 1, "--time-limit", 600, "--out", b], capsys)[0] == 0
    da, db = json.loads(a.read_text()), json.loads(b.read_text())
    for d in (da, db):
        d["diagnostics"].pop("time_s"), d["diagnostics"].pop("compile_time_s")
    assert da == db


@needs_ompl
@pytest.mark.slow
def test_an_ompl_planner_stopped_by_its_time_limit_is_not_solved(capsys):
    code, out, err = _run(["plan", "grasp-8.2", "--planner", "ompl-rrt", "--time-limit", 0.3, "--json"], capsys)
    assert code == 1 and err.startswith("nonprehensile: not solved: approximate after ")
    s = json.loads(out)
    assert s["planner"] == "ompl-rrt" and not s["solved"] and s["status"] == "approximate"


def test_a_plan_from_a_users_task_file_carries_its_settings(tmp_path, capsys):
    # a task no built-in name leads back to: its margins, limits and boxes must be in the plan file
    from pathlib import Path

    from nonprehensile.planning.plan_file import load_plan
    from nonprehensile.planning.tasks.single_mode import load_task

    text = (Path(__file__).resolve().parents[2] / "src/nonprehensile/data/tasks/grasp-8.2.yaml").read_text()
    task_file = tmp_path / "mine.yaml"
    task_file.write_text(text.replace("name: grasp-8.2", "name: my-grasp")
                         + "\nmargins: {friction: 0.3, normal_floor: 0.07}\n")
    out = tmp_path / "plan.json"
    assert main(["plan", str(task_file), "--max-samples", "300", "--out", str(out)]) in (0, 1)
    capsys.readouterr()
    data = json.loads(out.read_text())
    assert data["format"] == "nonprehensile-plan" and data["version"] == 2 and data["level"] == "single-mode"
    plan, task = load_plan(out), load_task(str(task_file))
    assert plan.task == "my-grasp" and plan.settings.margins == task.margins
    assert plan.settings.margins.friction == 0.3 and plan.settings.palm_limits == task.palm_limits
    box = plan.settings.box("grasp")
    assert box.workspace == task.workspace and box.accel_bounds == tuple(task.accel_bounds)
