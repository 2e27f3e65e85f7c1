"""The planning interface is generic: a torque-limited pendulum, written here, planned by the
same compiled RRT / RG-RRT loop as the palm.

The pendulum ``θ̈ = -(g/l) sin θ + τ / (m l²)`` starts hanging at rest (θ = 0) and must reach the
upright (θ = ±π, at rest within a box).  Its torque is bounded by half the gravity torque
``m g l``, so it cannot lift itself: every plan must pump energy by swinging.  Its five
protocol functions are compiled (``@njit``) in this file, and its Python ``step`` /
``sample_inputs`` / ``reachable_set`` call them, as the palm's propagators do.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from numba import njit

from nonprehensile.planning.search.goals import GoalRegion, GoalUnion
from nonprehensile.planning.search.interface import (
    RG_RRT,
    RRT,
    CompiledPropagator,
    Propagator,
    SearchStatus,
    StopReason,
    Termination,
    TreeSearch,
)
from nonprehensile.planning.search.state_space import StateSpace

# the pendulum's packed parameters
G_OVER_L, INV_INERTIA, TAU_MAX, DT, N_SUB = range(5)
THETA, OMEGA = range(2)  # the node (= planning state)
REACH_ROWS = 3  # the torque at -max, 0, +max


@njit(cache=False)
def _accel(p, th, om, tau):
    return -p[G_OVER_L] * math.sin(th) + p[INV_INERTIA] * tau


@njit(cache=False)
def _rk4(p, node, tau, out):
    n = int(p[N_SUB])
    h = p[DT] / n
    th = node[THETA]
    om = node[OMEGA]
    for _ in range(n):
        k1t, k1w = om, _accel(p, th, om, tau)
        k2t, k2w = om + 0.5 * h * k1w, _accel(p, th + 0.5 * h * k1t, om + 0.5 * h * k1w, tau)
        k3t, k3w = om + 0.5 * h * k2w, _accel(p, th + 0.5 * h * k2t, om + 0.5 * h * k2w, tau)
        k4t, k4w = om + h * k3w, _accel(p, th + h * k3t, om + h * k3w, tau)
        th += h / 6.0 * (k1t + 2 * k2t + 2 * k3t + k4t)
        om += h / 6.0 * (k1w + 2 * k2w + 2 * k3w + k4w)
    out[THETA] = th
    out[OMEGA] = om


@njit(cache=False)
def prepare(params, scratch, node):
    return True


@njit(cache=False)
def sample(params, scratch, node, rng, u, extra):
    p = params[0]
    u[0] = p[TAU_MAX] * (2.0 * rng.random() - 1.0)
    return True


@njit(cache=False)
def step(params, scratch, node, u, out):
    _rk4(params[0], node, u[0], out)
    return math.isfinite(out[THETA]) and math.isfinite(out[OMEGA])


@njit(cache=False)
def reach(params, scratch, node, rows):
    p = params[0]
    for r in range(REACH_ROWS):
        _rk4(p, node, (r - 1) * p[TAU_MAX], rows[r])


@njit(cache=False)
def forces(params, scratch, node, u, extra, out):
    out[0] = u[0]  # the record of an edge: its torque


@dataclass(frozen=True)
class Pendulum:
    """A torque-limited pendulum (m = l = 1) implementing the Propagator protocol."""

    g: float = 9.81
    tau_max: float = 0.5 * 9.81  # half the gravity torque m g l: it must swing
    dt: float = 0.05
    n_sub: int = 4
    n_inputs: int = 5

    @property
    def packed(self):
        p = np.array([self.g, 1.0, self.tau_max, self.dt, self.n_sub], dtype=float)
        p.setflags(write=False)
        return (p,)

    def compiled(self) -> CompiledPropagator:
        return CompiledPropagator(prepare, sample, step, reach, forces, params=self.packed, scratch=(),
                                  state_dim=2, input_dim=1, forces_dim=1, reach_rows=REACH_ROWS, cache=False)

    def sample_inputs(self, node, rng, n):
        u = np.empty((n, 1))
        for i in range(n):
            sample(self.packed, (), np.asarray(node, float), rng, u[i], np.empty(4))
        return u

    def step(self, node, u):
        out = np.empty(2)
        ok = step(self.packed, (), np.asarray(node, float), np.asarray(u, float).reshape(1), out)
        return out, bool(ok)

    def reachable_set(self, node):
        rows = np.empty((REACH_ROWS, 2))
        reach(self.packed, (), np.asarray(node, float), rows)
        return rows


SPACE = StateSpace([-4.0, -8.0], [4.0, 8.0], [1.0, 0.5], angle_index=None, names=("theta", "omega"))
TOL = [0.2, 0.5]
UPRIGHT = GoalUnion((GoalRegion([math.pi, 0.0], TOL), GoalRegion([-math.pi, 0.0], TOL)))
START = np.zeros(2)
CAP = 6000


def search(rg: bool, seed: int, goal=UPRIGHT, **kw) -> TreeSearch:
    return TreeSearch(SPACE, Pendulum(), START, goal, strategy=RG_RRT if rg else RRT, seed=seed, goal_bias=0.05,
                      max_samples=CAP, **kw)


def test_the_pendulum_is_a_propagator_and_cannot_lift_itself():
    pend = Pendulum()
    assert isinstance(pend, Propagator)
    assert pend.tau_max < 1.0 * pend.g * 1.0  # below the gravity torque m g l
    # from the horizontal, full torque upwards still falls: no static path to the upright
    z, ok = pend.step([math.pi / 2, 0.0], [pend.tau_max])
    assert ok and z[OMEGA] < 0


@pytest.mark.parametrize("rg", [pytest.param(False, marks=pytest.mark.slow), True], ids=["rrt", "rg-rrt"])
def test_rrt_and_rg_rrt_swing_the_pendulum_up(rg):
    results = [search(rg, seed).solve() for seed in range(10)]
    solved = [r for r in results if r.status is SearchStatus.SOLVED]
    assert len(solved) >= 8, [r.samples for r in results]
    for r in solved:
        assert r.stop is StopReason.GOAL
        end = r.nodes[r.path[-1]]
        assert UPRIGHT.contains(end)
        assert abs(end[THETA]) > 2.5  # the upright, either way round
        # the path is the propagator's own steps: replay it through the Python step
        pend = Pendulum()
        node = r.nodes[r.path[0]]
        for k in r.path[1:]:
            node, ok = pend.step(node, r.inputs[k])
            assert ok
            np.testing.assert_array_equal(node, r.nodes[k])
            assert abs(r.inputs[k][0]) <= pend.tau_max and r.forces[k][0] == r.inputs[k][0]
        swings = np.sign(r.nodes[r.path, OMEGA])
        assert np.count_nonzero(np.diff(swings[swings != 0])) >= 1  # it swung back at least once


def test_the_same_seed_gives_the_same_plan():
    a, b = search(True, 3).solve(), search(True, 3).solve()
    assert a.samples == b.samples and a.iterations == b.iterations
    np.testing.assert_array_equal(a.nodes, b.nodes)
    np.testing.assert_array_equal(a.path, b.path)


@pytest.mark.parametrize("nearest", ["brute", "kdtree"])
def test_every_nearest_neighbour_method_gives_the_same_tree(nearest):
    a, b = search(True, 1).solve(), search(True, 1, nearest=nearest).solve()
    np.testing.assert_array_equal(a.nodes, b.nodes)


def test_chunks_do_not_change_the_tree():
    """A time budget or a condition runs the loop in chunks; it resumes exactly."""
    whole = search(False, 2).solve()
    calls = []
    chunked = search(False, 2).solve(Termination(condition=lambda: calls.append(1) and False, check_every=7))
    assert len(calls) > 3
    np.testing.assert_array_equal(whole.nodes, chunked.nodes)
    assert whole.iterations == chunked.iterations and chunked.stop is whole.stop


def test_termination_by_condition_time_and_cap():
    n = []
    r = search(False, 0).solve(Termination(condition=lambda: len(n) > 2 or n.append(1), check_every=10))
    assert r.stop is StopReason.CONDITION and r.iterations == 40
    assert r.status is SearchStatus.APPROXIMATE and np.isfinite(r.goal_distance)
    r = search(False, 0).solve(Termination(time_s=1e-9, check_every=5))
    assert r.stop is StopReason.TIME and r.iterations == 5
    r = search(False, 0).solve(Termination(max_samples=50))
    assert r.stop is StopReason.SAMPLES and r.samples == 50
    r = search(False, 0).solve(Termination(max_samples=50, max_iterations=20))
    assert r.stop is StopReason.ITERATIONS and r.iterations == 20


def test_grow_to_the_cap_without_stopping_at_the_goal():
    solved = search(True, 0).solve()
    assert solved.status is SearchStatus.SOLVED
    grown = search(True, 0).solve(Termination(max_samples=solved.samples + 200, stop_at_goal=False))
    assert grown.stop is StopReason.SAMPLES and grown.samples == solved.samples + 200
    np.testing.assert_array_equal(grown.nodes[: solved.samples], solved.nodes)  # the same draws
    assert grown.status is SearchStatus.APPROXIMATE  # no goal was tested


def test_a_goal_without_a_target_draws_no_goal_samples():
    class NoTarget:
        target = None

        def __init__(self):
            self.box = GoalRegion([math.pi, 0.0], TOL)

        def contains(self, s, u=None):
            return self.box.contains(s)

        def compiled(self):
            return self.box.compiled()

    r = search(False, 0, goal=NoTarget()).solve(Termination(max_samples=300))
    assert r.status is SearchStatus.APPROXIMATE and math.isnan(r.goal_distance)
    assert r.path[-1] == r.samples - 1


@pytest.mark.parametrize("bad, fragment", [
    ({"propagator": object()}, "propagator: expected a Propagator"),
    ({"goal": (math.pi, 0.0)}, "goal: expected a goal"),
    ({"start": [0.0, float("nan")]}, "start: expected 2 or more finite values"),
    ({"nearest": "octree"}, "nearest: expected one of grid, brute, kdtree"),
    ({"goal_bias": 1.0}, "goal_bias: must be a number in [0, 1)"),
])
def test_bad_arguments_are_one_line_errors(bad, fragment):
    kw = {"space": SPACE, "propagator": Pendulum(), "start": START, "goal": UPRIGHT} | bad
    with pytest.raises(ValueError) as exc:
        TreeSearch(**kw)
    assert str(exc.value).startswith(fragment) and "\n" not in str(exc.value)


@pytest.mark.parametrize("bad, fragment", [
    ({"time_s": 0}, "time_s: must be a finite number"),
    ({"max_samples": 0}, "max_samples: must be between 1"),
    ({"condition": 3}, "condition: must be a callable"),
    ({"stop_at_goal": "no"}, "stop_at_goal: must be True or False"),
    ({"check_every": 0}, "check_every: must be between 1"),
])
def test_bad_terminations_are_one_line_errors(bad, fragment):
    with pytest.raises(ValueError) as exc:
        Termination(**bad)
    assert str(exc.value).startswith(fragment)


@pytest.mark.slow
def test_the_documented_example_runs():
    """docs/planning.md's pendulum example, executed as written."""
    from pathlib import Path

    text = (Path(__file__).parents[2] / "docs" / "planning.md").read_text()
    start = text.index("```python\nimport math\nimport numpy as np\nfrom dataclasses")
    code = text[start + len("```python\n"): text.index("```", start + 10)]
    ns: dict = {}
    exec(compile(code, "docs/planning.md", "exec"), ns)  # noqa: S102 - our own documentation
    r = ns["result"]
    assert r.status is SearchStatus.SOLVED and r.stop is StopReason.GOAL
    assert isinstance(ns["Pendulum"](), Propagator)
