"""Planning in the non-grasp modes: slide (LL), roll (FN), slide-roll (LN), flight (NN).

Seeded statistical tests of the built-in tasks, open-loop replay in the forward simulator,
determinism, and the consistency of every sampled input with ``model.contact_dynamics``.
"""

from __future__ import annotations

import numpy as np
import pytest

from nonprehensile.hybrid import PiecewiseConstantInput
from nonprehensile.model import active_combinations, contact_dynamics
from nonprehensile.model.simulator import simulate
from nonprehensile.planning.search.interface import RG_RRT, TreeSearch
from nonprehensile.planning.palm.propagators import ModelPropagator
from nonprehensile.planning.replay import replay
from nonprehensile.planning.registry import plan
from nonprehensile.planning.palm.rrt import RRTPlanner
from nonprehensile.planning.tasks.single_mode import load_task

#: task -> (combination, seeds tried, seeds that must solve)
TASKS = {
    "roll-balance": ("FN", 6, 6),
    "slide-5cm": ("LL", 6, 6),
    "slide-roll": ("LN", 4, 3),
    "flight-catch": ("NN", 5, 3),
}

_CACHE: dict[tuple[str, int], object] = {}


def _plan(name: str, seed: int):
    key = (name, seed)
    if key not in _CACHE:
        _CACHE[key] = plan(name, seed=seed, keep_tree=False)
    return _CACHE[key]


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n == "flight-catch" else n
                                  for n in sorted(TASKS)])
def test_task_start_is_consistent(name):
    task = load_task(name)
    problem, prop = task.build()
    assert isinstance(prop, ModelPropagator)
    assert prop.combination == TASKS[name][0]
    rng = np.random.default_rng(0)
    us = prop.sample_inputs(problem.start_z, rng, 50)
    ok = [prop.step(problem.start_z, u)[1] for u in us if np.all(np.isfinite(u))]
    assert sum(ok) >= 5, "too few admissible inputs at the start state"


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n in ("slide-roll", "flight-catch") else n
                                  for n in sorted(TASKS)])
def test_solved_in_most_seeds(name):
    comb, n, k = TASKS[name]
    results = [_plan(name, s) for s in range(n)]
    solved = [r for r in results if r.status]
    assert len(solved) >= k, [(r.status.value, r.samples) for r in results]
    for r in solved:
        assert r.samples <= load_task(name).max_samples
        assert set(r.path.combinations) == {comb}
        assert np.all(np.abs(r.path.object_palm[-1] - r.goal) <= r.tolerance)


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n == "slide-roll" else n
                                  for n in sorted(TASKS)])
def test_replay_matches_plan(name):
    task = load_task(name)
    problem, prop = task.build()
    tol = np.array(task.tolerance)
    comb, n, _ = TASKS[name]
    checked = 0
    for s in range(n):
        r = _plan(name, s)
        if not r.status:
            continue
        rep = replay(r)
        assert rep.combinations_match, (s, rep.simulated_combinations, rep.termination)
        assert rep.simulated_combinations == (comb,)
        assert rep.max_object_deviation_m <= 0.1 * min(tol[0], tol[1])
        assert rep.max_angle_deviation_rad <= 0.1 * tol[2]
        assert rep.max_velocity_deviation <= 0.1 * min(tol[3:])
        # the replayed final relative state lies in the goal region
        u = PiecewiseConstantInput(r.path.times[:-1], r.path.palm_accel)
        traj = simulate(prop.params, r.start_z, u, float(r.path.times[-1]), combination=comb, face=prop.face)
        z_end = traj.state_at(np.array([r.path.times[-1]]))[0]
        assert np.all(np.abs(z_end[:6] - problem.goal.goal) <= tol), (s, z_end[:6] - problem.goal.goal)
        checked += 1
    assert checked >= 1


@pytest.mark.parametrize("name", ["roll-balance", "flight-catch"])
def test_same_seed_same_plan(name):
    a = plan(name, seed=7, keep_tree=False)
    b = plan(name, seed=7, keep_tree=False)
    assert a.status == b.status and a.samples == b.samples and a.iterations == b.iterations
    np.testing.assert_array_equal(a.path.palm_accel, b.path.palm_accel)
    np.testing.assert_array_equal(a.path.object_palm, b.path.object_palm)
    np.testing.assert_array_equal(a.path.contact_forces, b.path.contact_forces)


def _grow(name: str, seed: int, cap: int):
    """Run the generic search to get every node's full state and input."""
    task = load_task(name)
    problem, prop = task.build()
    r = TreeSearch(problem.space, prop, problem.start_z, problem.goal, strategy=RG_RRT, seed=seed,
                   goal_bias=task.goal_bias, max_samples=cap).solve()
    return prop, r.nodes, r.parent, r.inputs, r.forces


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n == "flight-catch" else n
                                  for n in sorted(TASKS)])
def test_every_node_input_consistent(name):
    prop, Z, parent, inputs, forces = _grow(name, 3, 300)
    assert len(Z) > 5
    comb = prop.combination
    for i in range(1, len(Z)):
        z0, u = Z[parent[i]], inputs[i]
        sol = contact_dynamics(prop.params, z0, u, comb, face=prop.face)
        assert sol.consistent, (i, comb)
        assert comb in active_combinations(prop.params, z0, u, face=prop.face)
        fa, fb = sol.forces.get("A", (0.0, 0.0)), sol.forces.get("B", (0.0, 0.0))
        np.testing.assert_allclose(forces[i], [fa[0], fa[1], fb[0], fb[1]], atol=1e-9)
        for letter, (f, nrm) in zip(comb, (fa, fb)):
            if letter != "N":
                assert nrm >= prop.n_min - 1e-12
            if letter == "F":
                assert prop.params.mu * nrm - abs(f) >= prop.n_min - 1e-12
        # the node is the true dynamics' RK4 step, consistent at its end as well
        z1, ok = prop.step(z0, u)
        assert ok
        np.testing.assert_allclose(z1, Z[i], rtol=0, atol=1e-12)
        assert contact_dynamics(prop.params, Z[i], u, comb, face=prop.face).consistent


def test_roll_keeps_face_past_quarter_turn():
    """The roll goal (0.848 rad) is past π/4: the pivot keeps its role (face 0)."""
    r = _plan("roll-balance", 0)
    assert r.status
    assert r.path.object_palm[-1, 2] > np.pi / 4
    _, prop = load_task("roll-balance").build()
    assert prop.face == 0
    for z, u in zip(np.hstack([r.path.object_palm, r.path.palm])[:-1], r.path.palm_accel):
        assert contact_dynamics(prop.params, z, u, "FN", face=0).consistent


def test_slide_spins_the_palm_up():
    """Model notes §3: LL needs the palm's angular acceleration (μ w_o / l_o > 1)."""
    r = _plan("slide-5cm", 0)
    assert r.status
    assert np.all(r.path.palm_accel[:, 2] > 0)


# ------------------------------------------------------------------ goals on switching surfaces
@pytest.mark.slow
def test_a_switching_surface_goal_stops_on_the_guard():
    """Slide until the slip speed is nearly zero: the goal of the edge LL -> FF (stick_AB)."""
    from nonprehensile.planning.search.goals import GoalUnion, SwitchingSurfaceGoal
    from nonprehensile.planning.search.problem import PlanningProblem

    task = load_task("slide-5cm")
    problem, prop = task.build()
    goal = SwitchingSurfaceGoal(prop.params, prop.combination, "FF", 0.01, face=prop.face, target=problem.goal.goal)
    assert goal.guard == "stick_AB" and goal.value(problem.start_z) > 0.01  # sliding at the start
    for seed in range(3):
        r = RRTPlanner(PlanningProblem(problem.space, problem.start, goal, problem.start_z), prop, seed=seed,
                       max_samples=3000).solve()
        assert r.solved
        z, u = r.path.z, r.path.palm_accel
        assert goal.contains(z[-1], u[-1])  # the compiled test agrees with the Python guard
        assert not any(goal.contains(z[k + 1], u[k]) for k in range(len(u) - 1))  # it stopped at the first
        assert 0 < goal.value(z[-1], u[-1]) <= 0.01  # still sliding (the margin), within the tolerance
    # a union: whichever member is met first ends the search
    union = GoalUnion((problem.goal, goal))
    a = RRTPlanner(PlanningProblem(problem.space, problem.start, union, problem.start_z), prop, seed=0,
                   max_samples=3000).solve()
    b = RRTPlanner(PlanningProblem(problem.space, problem.start, goal, problem.start_z), prop, seed=0,
                   max_samples=3000).solve()
    assert a.solved and a.samples <= b.samples


@pytest.mark.parametrize("guard, fragment", [
    ("FN", "guard: 'FN' of LL: no such guard or edge"),
    ("separation_Q", "guard: 'separation_Q' of LL: no such guard or edge"),
])
def test_a_switching_surface_goal_names_a_guard_of_its_combination(guard, fragment):
    from nonprehensile.model import Params
    from nonprehensile.planning.search.goals import SwitchingSurfaceGoal

    with pytest.raises(ValueError) as exc:
        SwitchingSurfaceGoal(Params(), "LL", guard, 0.01)
    assert str(exc.value).startswith(fragment)
