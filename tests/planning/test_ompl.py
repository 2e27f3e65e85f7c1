"""OMPL's control planners on our model (planning/palm/ompl_planners.py): an optional extra.

The first tests run without OMPL (the import boundary and the one-line error); the others
need OMPL's Python bindings and skip, saying so, where they cannot be imported.
"""

from __future__ import annotations

import hashlib
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from nonprehensile.planning.search.interface import Termination
from nonprehensile.planning.palm.ompl_planners import (
    OMPL_PLANNERS,
    OMPLPlanner,
    OMPLUnavailable,
    control_bounds,
    import_ompl,
    plan_ompl,
    planner_kind,
)
from nonprehensile.planning.tasks.single_mode import load_task

try:
    import_ompl()
    HAVE_OMPL = True
except OMPLUnavailable:
    HAVE_OMPL = False
needs_ompl = pytest.mark.skipif(not HAVE_OMPL, reason="OMPL's Python bindings cannot be imported "
                                                      "(pip install 'nonprehensile[compare]')")


def _digest(result) -> str:
    h = hashlib.sha256()
    for a in (result.path.object_world, result.path.palm_accel, result.path.palm):
        h.update(np.ascontiguousarray(a).tobytes())
    h.update(f"{result.samples} {result.iterations} {result.status.value}".encode())
    return h.hexdigest()


# --------------------------------------------------------------------- without OMPL

def test_the_package_never_imports_ompl():
    code = ("import sys, nonprehensile, nonprehensile.planning, nonprehensile.planning.palm.rrt, "
            "nonprehensile.planning.tasks.single_mode, nonprehensile.cli\n"
            "import nonprehensile.planning.palm.ompl_planners\n"  # nor does this module, until a solve
            "print(sorted(m for m in sys.modules if m == 'ompl' or m.startswith('ompl.')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    assert out.stdout.strip() == "[]"


def test_missing_ompl_is_one_line_naming_the_extra(monkeypatch):
    for name in ("ompl", "ompl.base", "ompl.control", "ompl.util"):
        monkeypatch.setitem(sys.modules, name, None)  # import then raises ImportError
    problem, prop = load_task("roll-balance").build()
    with pytest.raises(OMPLUnavailable) as exc:
        OMPLPlanner(problem, prop, seed=0).solve()
    msg = str(exc.value)
    assert "\n" not in msg and "pip install 'nonprehensile[compare]'" in msg
    assert isinstance(exc.value, ImportError)


@pytest.mark.parametrize("kwargs, fragment", [
    ({"planner": "sst"}, "planner: expected one of ompl-rrt, ompl-kpiece1, ompl-est"),
    ({"planner": 3}, "planner: expected one of"),
    ({"max_samples": 1}, "max_samples: must be between 2"),
    ({"max_samples": 2.5}, "max_samples: must be an integer"),
    ({"seed": -1}, "seed: must be an integer in [0, 2**63)"),
    ({"seed": True}, "seed: must be an integer"),
    ({"goal_bias": 1.0}, "goal_bias: must be a number in [0, 1)"),
    ({"time_limit_s": 0.0}, "time_limit_s: must be a finite number"),
    ({"time_limit_s": True}, "time_limit_s: must be a finite number"),
    ({"keep_tree": 1}, "keep_tree: must be True or False"),
    ({"control_bounds": ([1, 1, 1], [0, 0, 0])}, "control_bounds: expected finite bounds with high > low"),
    ({"control_bounds": "box"}, "control_bounds: expected (low, high)"),
])
def test_bad_arguments_are_one_line(kwargs, fragment):
    problem, prop = load_task("roll-balance").build()
    with pytest.raises(ValueError) as exc:
        OMPLPlanner(problem, prop, **kwargs)
    msg = str(exc.value)
    assert "\n" not in msg and fragment in msg, msg
    assert msg.split(":")[0] == next(iter(kwargs))


def test_a_goal_that_needs_the_input_is_refused():
    from dataclasses import replace

    from nonprehensile.planning.search.goals import SwitchingSurfaceGoal

    problem, prop = load_task("roll-balance").build()
    surface = SwitchingSurfaceGoal(prop.params, "FN", "impact_B", tolerance=0.01)
    with pytest.raises(ValueError, match="^goal: the OMPL planners take box goals"):
        OMPLPlanner(replace(problem, goal=surface), prop)


def test_planner_names():
    assert [planner_kind(n) for n in OMPL_PLANNERS] == ["rrt", "kpiece1", "est"]
    assert planner_kind("est") == "est"


def test_control_box_of_a_mode_is_its_propagators_and_the_grasps_covers_our_draws():
    problem, prop = load_task("roll-balance").build()
    lo, hi = control_bounds(prop, problem.start_z)
    assert lo.tolist() == [-10.0, -10.0, -50.0] and hi.tolist() == [10.0, 10.0, 50.0]
    problem, prop = load_task("grasp-8.2").build()
    lo, hi = control_bounds(prop, problem.start)
    u = prop.sample_inputs(problem.start, np.random.default_rng(7), 500)
    assert np.all(u >= lo) and np.all(u <= hi)
    assert np.all(hi - lo > 0) and lo[1] < 0 < hi[1]  # the palm must be able to lift and lower


# --------------------------------------------------------------------- with OMPL

@needs_ompl
@pytest.mark.parametrize("planner", ["rrt", "kpiece1"])
def test_a_solved_plan_replays_in_our_simulator(planner):
    from nonprehensile.planning.replay import replay

    task = load_task("roll-balance")
    problem, prop = task.build()
    r = OMPLPlanner(problem, prop, planner=planner, seed=0, max_samples=20_000, goal_bias=task.goal_bias,
                    task=task.name).solve(Termination(time_s=30.0))
    assert r.solved, (r.status, r.goal_distance)
    assert r.planner == f"ompl-{planner}" and r.task == "roll-balance" and r.mode == "roll"
    assert problem.goal.contains(r.path.object_palm[-1])  # the goal box, as ours
    assert np.allclose(r.path.times, np.arange(len(r.path.times)) * prop.dt)
    assert r.path.palm_accel.shape == (len(r.path.times) - 1, 3)
    assert set(r.path.combinations) == {"FN"}
    rep = replay(r)
    assert rep.ok, rep.reason
    assert rep.max_object_deviation_m < 1e-6
    # every planned step is one our propagator accepts, and it lands on the next node
    for k in range(len(r.path.times) - 1):
        z = np.concatenate([r.path.object_palm[k], r.path.palm[k]])
        nxt, ok = prop.step(z, r.path.palm_accel[k])
        assert ok
        assert np.allclose(nxt[:6], r.path.object_palm[k + 1], atol=1e-12)
    # the tree: every parent before its child, the root first, the path's nodes among its nodes
    assert r.tree.parent[0] == -1 and np.all(r.tree.parent[1:] < np.arange(1, r.samples))
    assert r.tree.states.shape == (r.samples, 6)


@needs_ompl
def test_a_grasp_plan_keeps_the_grasp_and_replays():
    from nonprehensile.planning.replay import replay

    problem, prop = load_task("grasp-8.2").build()
    r = OMPLPlanner(problem, prop, planner="rrt", seed=3, max_samples=1500).solve()
    assert r.samples <= 1500 and r.stats["propagations"] >= r.samples - 1
    assert len(r.path.times) > 5  # an approximate plan towards the goal within so few nodes
    for k in range(len(r.path.times) - 1):
        nxt, ok = prop.step(r.path.object_world[k], r.path.palm_accel[k])
        assert bool(ok)
        assert np.allclose(nxt, r.path.object_world[k + 1], atol=1e-12)
    assert np.all(r.path.contact_forces[:, [1, 3]] > 0)  # both corners pressed: FF held
    rep = replay(r)
    assert rep.ok, rep.reason


@needs_ompl
def test_the_sample_cap_and_the_iteration_cap_bind():
    problem, prop = load_task("grasp-8.2").build()
    r = OMPLPlanner(problem, prop, planner="rrt", seed=1, max_samples=300).solve()
    assert not r.solved and r.samples == 300  # RRT adds one node per valid propagation
    assert r.stats["propagations"] - r.stats["invalid_propagations"] == 299
    r = OMPLPlanner(problem, prop, planner="est", seed=1, max_samples=10_000).solve(
        Termination(max_iterations=400))
    assert r.iterations == 400 and r.samples < 400


@needs_ompl
def test_a_condition_stops_the_search():
    problem, prop = load_task("grasp-8.2").build()
    calls = []
    r = OMPLPlanner(problem, prop, planner="rrt", seed=1, max_samples=50_000).solve(
        Termination(condition=lambda: calls.append(1) or len(calls) >= 2))
    assert len(calls) == 2 and r.iterations < 50_000


@needs_ompl
@pytest.mark.parametrize("planner", ["rrt", "est"])
def test_the_same_seed_gives_the_same_plan(planner):
    problem, prop = load_task("grasp-8.2").build()
    runs = [OMPLPlanner(problem, prop, planner=planner, seed=s, max_samples=800).solve() for s in (5, 6, 5)]
    assert _digest(runs[0]) == _digest(runs[2])
    assert np.array_equal(runs[0].tree.states, runs[2].tree.states)
    assert _digest(runs[0]) != _digest(runs[1])


@needs_ompl
def test_the_same_seed_gives_the_same_plan_in_another_process():
    code = textwrap.dedent("""
        import hashlib, numpy as np
        from nonprehensile.planning.palm.ompl_planners import plan_ompl
        r = plan_ompl("roll-balance", planner="ompl-rrt", seed=11)
        h = hashlib.sha256()
        for a in (r.path.object_world, r.path.palm_accel, r.path.palm):
            h.update(np.ascontiguousarray(a).tobytes())
        h.update(f"{r.samples} {r.iterations} {r.status.value}".encode())
        print(h.hexdigest())
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=True)
    here = plan_ompl("roll-balance", planner="ompl-rrt", seed=11)
    assert out.stdout.strip().splitlines()[-1] == _digest(here)


@needs_ompl
def test_stop_at_goal_false_is_refused():
    problem, prop = load_task("roll-balance").build()
    with pytest.raises(ValueError, match="^termination: stop_at_goal=False"):
        OMPLPlanner(problem, prop).solve(Termination(stop_at_goal=False))
