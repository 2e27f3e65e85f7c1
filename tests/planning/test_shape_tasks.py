"""The built-in tasks of the shapes beyond the rectangle (issue 20, item 4): each shape's task
files are the ones its geometry gives (tools/write_shape_tasks.py), listed with the others, with
their corner exactly on the palm and the balance with the centroid above the pivot; their plans
are seeded (same seed, same plan), solved, and replay through the planned jumps."""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest

from nonprehensile.cli import main
from nonprehensile.model.geometry import corner_positions_palm
from nonprehensile.model.scenarios import contact_claim_problem
from nonprehensile.planning.hybrid.planner import HybridStatus, plan_hybrid
from nonprehensile.planning.registry import plan
from nonprehensile.planning.replay import replay
from nonprehensile.planning.tasks.multi_mode import builtin_hybrid_task_names, load_hybrid_task
from nonprehensile.planning.tasks.single_mode import builtin_task_names, load_task

ROOT = Path(__file__).resolve().parents[2]
SHAPES = ("triangle", "hexagon", "bar")
#: every shape's multi-mode tasks
MULTI = {"triangle": ["roll-back-triangle"], "hexagon": ["grasp-roll-hexagon", "roll-back-hexagon"],
         "bar": ["roll-back-bar"]}


def _tool():
    spec = importlib.util.spec_from_file_location("write_shape_tasks", ROOT / "tools" / "write_shape_tasks.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_task_files_are_the_ones_the_geometry_gives(capsys):
    # every file the tool writes (package, examples, multi-mode) is byte for byte its computed text
    assert _tool().main(["--check"]) == 0, capsys.readouterr().out


def test_each_shape_has_its_tasks_and_the_command_line_lists_them(capsys):
    single, multi = builtin_task_names(), builtin_hybrid_task_names()
    for shape in SHAPES:
        assert {f"grasp-8.2-{shape}", f"roll-balance-{shape}"} <= set(single)
        assert set(MULTI[shape]) <= set(multi)
        assert sorted(n for n in multi if n.endswith(f"-{shape}")) == sorted(MULTI[shape])
        # a task file names its object
        for name in (f"grasp-8.2-{shape}", f"roll-balance-{shape}"):
            assert load_task(name).physical_params.polygon.plain() == {"name": shape}
        for name in MULTI[shape]:
            assert load_hybrid_task(name).physical_params.polygon.plain() == {"name": shape}
    with pytest.raises(SystemExit):
        main(["plan", "--help"])
    text = capsys.readouterr().out
    listed = next(ln for ln in text.splitlines() if ln.startswith("built-in tasks:"))
    listed_multi = next(ln for ln in text.splitlines() if ln.startswith("built-in multi-mode tasks:"))
    for shape in SHAPES:
        assert f"roll-balance-{shape}," in listed and f"grasp-8.2-{shape}," in listed
        assert all(f"{n}," in listed_multi for n in MULTI[shape])


@pytest.mark.parametrize("shape", SHAPES)
def test_roll_states_have_the_pivot_on_the_palm_and_the_goal_balanced(shape):
    t = load_task(f"roll-balance-{shape}")
    p = t.physical_params
    for which in ("start", "goal"):
        z = np.concatenate([getattr(t, which).array(), t.palm_start.array()])
        assert contact_claim_problem(p, z, "FN", which, face=0) is None
        a = corner_positions_palm(p, z, face=0)[0]
        assert abs(a[1] - p.w_m) < 1e-15  # corner A on the palm surface
    # the goal: the centroid straight above A, tilted from the start
    z = np.concatenate([t.goal.array(), t.palm_start.array()])
    a = corner_positions_palm(p, z, face=0)[0]
    assert abs(t.goal.x - a[0]) < 1e-15 and t.goal.y > a[1]
    assert t.goal.theta > t.start.theta and t.goal.theta < p.shape.exterior_angle(0, 1)
    # the balance of an equilateral triangle and a regular hexagon: 60 and 30 degrees
    expect = {"triangle": math.pi / 3, "hexagon": math.pi / 6, "bar": math.atan(8.0)}[shape]
    assert abs(t.goal.theta - expect) < 1e-12


@pytest.mark.parametrize("shape", SHAPES)
def test_single_mode_plans_are_seeded_solved_and_replay(shape):
    for name in (f"grasp-8.2-{shape}", f"roll-balance-{shape}"):
        for seed in (0, 2):  # (seed 1 of the hexagon's and the bar's grasp: approximate at 100 000 samples)
            r = plan(name, seed=seed, keep_tree=False)
            assert r.status.value == "solved", (name, seed)
            rep = replay(r)
            assert rep.ok and rep.combinations_match, (name, seed, rep.reason)
        again = plan(name, seed=2, keep_tree=False)
        assert _untimed(again) == _untimed(r)  # bit for bit (json: every digit), wall times aside


def _untimed(r) -> str:
    return json.dumps({k: v for k, v in r.to_json_dict().items() if not k.endswith("time_s")}, sort_keys=True)


def _hybrid_ok(name: str, seed: int) -> bool:
    r = plan_hybrid(name, seed=seed)
    if r.status is not HybridStatus.SOLVED:
        return False
    rep = replay(r)
    assert rep.ok and rep.jumps_match, (name, seed, rep.reason)
    assert rep.planned_jumps == rep.simulated_jumps and len(r.jumps) >= 1
    return True


@pytest.mark.parametrize("name, seed", [("roll-back-triangle", 3), ("grasp-roll-hexagon", 1), ("roll-back-bar", 2)])
def test_one_multi_mode_plan_per_shape_replays_through_its_jumps(name, seed):
    # a seed of each solved within a second in benchmarks/results/shapes.json
    assert _hybrid_ok(name, seed)


@pytest.mark.slow
@pytest.mark.parametrize("name", [n for s in SHAPES for n in MULTI[s]])
def test_multi_mode_tasks_over_seeds(name):
    # seeds 0-4: at least 4 of 5 solved (benchmarks/bench_shapes.py: 20 seeds), every one replayed
    assert sum(_hybrid_ok(name, seed) for seed in range(5)) >= 4


def test_a_users_polygon_in_a_task_file_is_checked_with_one_line(tmp_path, capsys):
    # a clockwise outline in a copy of a built-in task: refused, exit 2, naming the field
    text = (ROOT / "examples" / "tasks" / "grasp-8.2-triangle.yaml").read_text()
    bad = text.replace("polygon: {name: triangle}", "polygon: {vertices: [[0.0, 0.0], [0.0, 0.05], [0.05, 0.0]]}")
    assert bad != text
    path = tmp_path / "cw.yaml"
    path.write_text(bad)
    assert main(["plan", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "params.polygon.vertices" in err[0] and "clockwise" in err[0]
