"""Issue 17: task inputs refused at once with one line naming the field: a ``dt`` shorter than
the controller's period, and a multi-mode task whose goal holds its start's combination with
nothing to pass through."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from nonprehensile.planning.tasks.multi_mode import hybrid_task_from_mapping, load_hybrid_task
from nonprehensile.planning.tasks.single_mode import MIN_DT, builtin_task_data, task_from_mapping


@pytest.mark.parametrize("dt", [1e-300, 1e-9, 1e-6, 9.99e-4])
def test_a_dt_below_the_controller_period_is_refused(dt):
    with pytest.raises(ValueError) as exc:
        task_from_mapping({**builtin_task_data("grasp-8.2"), "dt": dt})
    msg = str(exc.value)
    assert msg.startswith("dt: must be >= 0.001 s") and f"(got {dt:g})" in msg and "\n" not in msg


def test_dt_at_the_bounds_is_accepted():
    assert task_from_mapping({**builtin_task_data("grasp-8.2"), "dt": MIN_DT}).dt == MIN_DT
    assert task_from_mapping({**builtin_task_data("grasp-8.2"), "dt": 1.0}).dt == 1.0
    with pytest.raises(ValueError, match=r"^dt: must be <= 1"):
        task_from_mapping({**builtin_task_data("grasp-8.2"), "dt": 1.5})


def builtin_mapping(name):
    """A built-in multi-mode task's file, as read (not a validated task written back)."""
    from importlib import resources

    from nonprehensile.files import read_yaml

    return read_yaml(Path(str(resources.files("nonprehensile") / "data" / "multi-mode-tasks" / f"{name}.yaml")))


def test_a_multi_mode_task_s_dt_is_checked_per_mode():
    d = builtin_mapping("grasp-roll-8.3")
    d["modes"]["roll"]["dt"] = 1e-300
    with pytest.raises(ValueError) as exc:
        hybrid_task_from_mapping(d)
    assert str(exc.value).startswith("modes.roll.dt: must be >= 0.001 s")


def test_the_command_line_refuses_a_tiny_dt_with_exit_2(tmp_path, capsys):
    import yaml

    from nonprehensile.cli import main

    f = tmp_path / "task.yaml"
    out = tmp_path / "plan.json"
    f.write_text(yaml.safe_dump({**builtin_task_data("grasp-8.2"), "dt": 1e-300}))
    assert main(["plan", str(f), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "dt: must be >= 0.001 s" in err and not out.exists()


def _same_mode_task(**change):
    return {"kind": "multi-mode", "name": "same",
            "start": {"combination": "FF", "state": {"x": 0.0, "y": 0.0, "theta": 0.0}},
            "goal": {"modes": ["FF"], "state": {"x": -0.2, "y": 0.1, "theta": -0.26}}, **change}


@pytest.mark.parametrize("goal, through", [(["FF"], []), (["grasp"], []), (["FF", "grasp"], ["grasp"]),
                                           (["FF"], ["FF"])])
def test_a_goal_holding_the_start_combination_is_refused_at_once(goal, through):
    d = _same_mode_task(through=through)
    d["goal"]["modes"] = goal
    t0 = time.perf_counter()
    with pytest.raises(ValueError) as exc:
        hybrid_task_from_mapping(d)
    assert time.perf_counter() - t0 < 1.0
    msg = str(exc.value)
    assert msg.startswith("goal.modes: FF holds the start's combination FF") and "\n" not in msg
    assert "single-mode task" in msg and "through" in msg


def test_a_start_mode_goal_with_a_mode_to_pass_through_is_a_task():
    task = hybrid_task_from_mapping(_same_mode_task(through=["roll"]))
    assert task.goal.modes == ("FF",) and task.through == ("roll",)
    assert load_hybrid_task("toss-catch").goal.modes == ("FF",)  # through: [free-flight]


def test_the_other_corner_of_the_start_mode_is_a_task():
    # FN -> NF is in the same mode (roll) but needs a mode change: not the trivial sequence
    d = builtin_mapping("roll-back")
    assert d["start"]["combination"] == "FN"
    d["goal"]["modes"] = ["NF"]
    d["goal"]["state"] = {"x": 0.0255, "y": 0.044, "theta": -0.85, "vx": 0.0, "vy": 0.0, "omega": 0.0}
    d["modes"].setdefault("roll", {})["workspace"] = {"x": [-0.1, 0.1], "y": [0.0, 0.08], "theta": [-1.6, 1.6],
                                                     "v_max": 0.5, "omega_max": 8.0}
    assert hybrid_task_from_mapping(d).goal.modes == ("NF",)


def test_the_command_line_refuses_it_with_exit_2_at_once(tmp_path, capsys):
    import yaml

    from nonprehensile.cli import main

    f = tmp_path / "task.yaml"
    f.write_text(yaml.safe_dump(_same_mode_task()))
    t0 = time.perf_counter()
    assert main(["plan", str(f)]) == 2
    assert time.perf_counter() - t0 < 5.0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "goal.modes: FF holds the start's combination FF" in err
