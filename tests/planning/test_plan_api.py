"""plan() and RRTPlanner: argument checks, and compilation kept apart from planning."""

import numpy as np
import pytest

from nonprehensile.planning.search import interface
from nonprehensile.planning.registry import plan
from nonprehensile.planning.palm.rrt import MAX_SAMPLES, RRTPlanner
from nonprehensile.planning.tasks.single_mode import load_task


@pytest.mark.parametrize("kwargs, fragment", [
    ({"max_samples": 0}, "max_samples: must be between 1 and 5,000,000 (got 0)"),
    ({"max_samples": -5}, "max_samples: must be between 1"),
    ({"max_samples": 1.5}, "max_samples: must be an integer (got 1.5)"),
    ({"max_samples": True}, "max_samples: must be an integer (got True)"),
    ({"max_samples": "100"}, "max_samples: must be an integer"),
    ({"max_samples": 10**12}, "max_samples: must be between 1 and 5,000,000 (got 1000000000000)"),
    ({"max_samples": MAX_SAMPLES + 1}, "max_samples: must be between"),
    ({"seed": -1}, "seed: must be an integer in [0, 2**63) or None"),
    ({"seed": 2**63}, "seed: must be an integer in [0, 2**63)"),
    ({"seed": 1.0}, "seed: must be an integer"),
    ({"seed": False}, "seed: must be an integer"),
    ({"seed": "0"}, "seed: must be an integer"),
    ({"planner": "rrt*"}, "planner: expected one of rg-rrt, rrt, got 'rrt*'"),
    ({"planner": ["rrt"]}, "planner: expected one of"),
    ({"nearest": "octree"}, "nearest: expected one of grid, brute, kdtree"),
    ({"keep_tree": 1}, "keep_tree: must be True or False (got 1)"),
    ({"keep_tree": None}, "keep_tree: must be True or False"),
])
def test_plan_rejects_bad_arguments(kwargs, fragment):
    with pytest.raises(ValueError) as exc:
        plan("grasp-8.1", **kwargs)
    msg = str(exc.value)
    assert "\n" not in msg and fragment in msg, msg
    assert msg.split(":")[0] == next(iter(kwargs))


def test_plan_rejects_a_task_that_is_not_one():
    with pytest.raises(ValueError, match="^task: expected a Task"):
        plan(3)


def test_numpy_integers_are_counts():
    r = plan("grasp-8.1", seed=np.int64(3), max_samples=np.int32(40), keep_tree=False)
    assert r.samples <= 40 and r.seed == 3


def test_one_sample_is_the_root_alone():
    r = plan("grasp-8.1", seed=0, max_samples=1)
    assert r.samples == 1 and r.status.value == "failed" and r.path.n_steps == 0


@pytest.fixture(scope="module")
def grasp_build():
    return load_task("grasp-8.1").build()


def test_planner_rejects_bad_rg(grasp_build):
    # rg, the older spelling of strategy, is read at construction only
    problem, prop = grasp_build
    with pytest.raises(ValueError, match="^rg: must be True or False"):
        RRTPlanner(problem, prop, rg=1)
    assert RRTPlanner(problem, prop, rg=False).name == "rrt"


@pytest.mark.parametrize("field, value, fragment", [
    ("strategy", "rrt", "strategy: expected a Strategy"),
    ("max_iterations", 0, "max_iterations: must be between 1"),
    ("max_iterations", True, "max_iterations: must be an integer"),
    ("max_iterations", 2.5, "max_iterations: must be an integer"),
    ("goal_bias", 1.0, "goal_bias: must be a number in [0, 1)"),
    ("goal_bias", float("nan"), "goal_bias: must be a number in [0, 1)"),
    ("task", 5, "task: must be a name or None"),
    ("max_samples", 0, "max_samples: must be between 1"),
])
def test_planner_rejects_bad_fields(grasp_build, field, value, fragment):
    problem, prop = grasp_build
    with pytest.raises(ValueError) as exc:
        RRTPlanner(problem, prop, **{field: value})
    assert str(exc.value).startswith(fragment), str(exc.value)
    # fields can be changed after construction: solve() checks again
    planner = RRTPlanner(problem, prop, max_samples=10)
    setattr(planner, field, value)
    with pytest.raises(ValueError, match="^" + field):
        planner.solve()


def test_planner_rejects_wrong_objects(grasp_build):
    problem, prop = grasp_build
    with pytest.raises(ValueError, match="^problem: expected a PlanningProblem"):
        RRTPlanner("grasp-8.1", prop)
    with pytest.raises(ValueError, match="^propagator: expected a GraspPropagator or ModelPropagator"):
        RRTPlanner(problem, object())


def _same_plan(a, b):
    for f in ("times", "object_world", "object_palm", "palm", "palm_accel", "contact_forces"):
        assert np.array_equal(getattr(a.path, f), getattr(b.path, f)), f
    assert a.path.combinations == b.path.combinations
    assert (a.samples, a.iterations, a.status, a.stats) == (b.samples, b.iterations, b.status, b.stats)
    assert np.array_equal(a.tree.states, b.tree.states) and np.array_equal(a.tree.parent, b.tree.parent)


@pytest.mark.parametrize("task, samples", [("grasp-8.2", 3000), ("slide-5cm", 600), ("roll-balance", 300)])
def test_the_warm_up_does_not_change_the_plan(monkeypatch, task, samples):
    """Run the warm-up call for real (as in a fresh process) and without it: same plan, bit for bit."""
    plan(task, seed=0, max_samples=2)  # the kernel is loaded in this process from here on
    skipped = plan(task, seed=2, max_samples=samples)
    calls = []

    def forced(kernel, call, args):  # ignore "already compiled": always run the warm-up
        calls.append(kernel)
        call()
        return 1.25

    monkeypatch.setattr(interface, "_warm", forced)
    warmed = plan(task, seed=2, max_samples=samples)
    assert len(calls) == 1
    _same_plan(skipped, warmed)
    assert warmed.compile_time_s == 1.25  # reported apart ...
    assert warmed.summary()["compile_time_s"] == 1.25 and warmed.to_json_dict()["compile_time_s"] == 1.25
    assert skipped.compile_time_s == 0.0  # ... and zero once the kernel is loaded in the process


def test_growing_to_the_cap_is_a_termination_not_a_tiny_goal():
    """Termination(stop_at_goal=False) grows the same tree as the old unreachable-goal trick."""
    from nonprehensile.planning.search.interface import RG_RRT, RRT, Termination
    from nonprehensile.planning.search.problem import GoalRegion, PlanningProblem

    problem, prop = load_task("grasp-8.1").build()
    tiny = PlanningProblem(problem.space, problem.start, GoalRegion(problem.goal.goal, np.full(6, 1e-300)),
                           problem.start_z)
    for strategy in (RRT, RG_RRT):
        old = RRTPlanner(tiny, prop, strategy=strategy, seed=4, max_samples=400).solve()
        new = RRTPlanner(problem, prop, strategy=strategy, seed=4, max_samples=400).solve(
            Termination(stop_at_goal=False))
        assert new.samples == old.samples == 400 and new.iterations == old.iterations
        assert new.stats == old.stats and new.goal_distance == old.goal_distance
        _same_plan(old, new)


def test_a_time_budget_stops_the_palm_planner():
    from nonprehensile.planning.search.interface import Termination

    problem, prop = load_task("grasp-8.2").build()
    r = RRTPlanner(problem, prop, seed=0, max_samples=100_000).solve(
        Termination(time_s=1e-6, check_every=50, stop_at_goal=False))
    assert r.iterations == 50 and not r.solved
