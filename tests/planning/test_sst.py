"""SST (planning/search/sst.py, planning/palm/sst.py): anytime, near-optimal, deterministic.

The asymptotics are checked on a system whose optimum is known in closed form, written here: a
double integrator ``ẍ = u``, ``|u| ≤ 1``, from rest at 0 to the box ``|x − 1| ≤ 0.05``,
``|v| ≤ 0.1``.  Its minimum time is bang-bang: accelerate for ``t₁``, brake to ``v = 0.1`` at
``x = 0.95``: ``t₁² − 0.1²/2 = 0.95``, ``T* = 2 t₁ − 0.1 = 1.8545 s``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np
import pytest
from numba import njit
from tests.cli_runner import run_main

from nonprehensile.planning.search import _sst_loop, sst
from nonprehensile.planning.search._tree_kernel import GRID_CELLS, grid_insert
from nonprehensile.planning.search.goals import GoalRegion
from nonprehensile.planning.search.interface import CompiledPropagator, Termination
from nonprehensile.planning.search.sst import SSTSearch, SSTSettings
from nonprehensile.planning.search.state_space import StateSpace

T_STAR = 2.0 * math.sqrt(0.95 + 0.1**2 / 2) - 0.1  # the double integrator's minimum time


@njit(cache=False)
def _prepare(params, scratch, node):
    return True


@njit(cache=False)
def _sample(params, scratch, node, rng, u, extra):
    u[0] = 2.0 * rng.random() - 1.0
    return True


@njit(cache=False)
def _step(params, scratch, node, u, out):
    h = params[0][0]
    out[0] = node[0] + h * node[1] + 0.5 * h * h * u[0]
    out[1] = node[1] + h * u[0]
    return True


@njit(cache=False)
def _reach(params, scratch, node, rows):
    pass


@njit(cache=False)
def _forces(params, scratch, node, u, extra, out):
    pass


@dataclass(frozen=True)
class DoubleIntegrator:
    """``ẍ = u``, ``|u| ≤ 1``, exact steps of Δt (the Propagator protocol)."""

    dt: float = 0.1
    n_inputs: int = 5

    def compiled(self) -> CompiledPropagator:
        return CompiledPropagator(_prepare, _sample, _step, _reach, _forces, params=(np.array([self.dt]),),
                                  scratch=(), state_dim=2, input_dim=1, forces_dim=0, reach_rows=1, cache=False)

    def sample_inputs(self, node, rng, n):
        return 2.0 * rng.random((n, 1)) - 1.0

    def step(self, node, u):
        out = np.empty(2)
        _step((np.array([self.dt]),), (), np.asarray(node, float), np.asarray(u, float).reshape(1), out)
        return out, True

    def reachable_set(self, node):
        return np.full((1, 2), np.nan)


SPACE = StateSpace([-0.5, -1.5], [1.5, 1.5], [1.0, 1.0], angle_index=None, names=("x", "v"))
GOAL = GoalRegion([1.0, 0.0], [0.05, 0.1])
SETTINGS = SSTSettings(selection_radius=0.2, witness_radius=0.02, inputs=5, steps=10)


def _search(seed: int = 0, budget: int = 2000, **kw) -> SSTSearch:
    return SSTSearch(SPACE, DoubleIntegrator(), [0.0, 0.0], GOAL, seed=seed, goal_bias=0.05, settings=SETTINGS,
                     max_samples=budget, **kw)


@pytest.mark.slow
def test_minimum_time_approaches_the_analytic_optimum_as_the_budget_grows():
    r = _search(budget=200_000).solve()
    curve = r.anytime
    costs = [curve.at(b) for b in (10_000, 50_000, 200_000)]
    assert all(math.isfinite(c) for c in costs), costs
    assert costs[0] >= costs[1] >= costs[2] and costs[2] < costs[0], costs
    assert costs[2] >= T_STAR - 1e-9  # no plan beats the optimum
    assert costs[2] <= 1.10 * T_STAR, (costs, T_STAR)  # measured: 2.0 s (1.08 T*) at 200 000
    # the cost is the path's duration: its steps times Δt
    assert r.best_cost == pytest.approx((len(r.path) - 1) * 0.1, rel=1e-12)


def test_the_same_seed_and_budget_give_the_same_tree_bit_for_bit():
    a, b = _search(seed=3).solve(), _search(seed=3).solve()
    for name in ("nodes", "parent", "inputs", "path"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert np.array_equal(a.anytime.cost, b.anytime.cost) and a.witnesses == b.witnesses
    c = _search(seed=4).solve()
    assert not (c.nodes.shape == a.nodes.shape and np.array_equal(c.nodes, a.nodes))


def test_a_budget_is_the_start_of_a_longer_run():
    short, long = _search(budget=1500).solve(), _search(budget=3000).solve()
    n = len(short.anytime.iterations)
    assert np.array_equal(short.anytime.iterations, long.anytime.iterations[:n])
    assert np.array_equal(short.anytime.cost, long.anytime.cost[:n])
    assert short.best_cost == long.anytime.at(1500)


def test_the_arrays_grow_without_changing_the_run(monkeypatch):
    ref = _search(budget=1500).solve()
    monkeypatch.setattr(sst, "FIRST_SLOTS", 16)  # the node and witness arrays double many times
    small = _search(budget=1500).solve()
    assert np.array_equal(ref.nodes, small.nodes) and np.array_equal(ref.anytime.cost, small.anytime.cost)


def test_the_live_tree_is_a_tree_of_the_kept_extensions():
    r = _search(budget=10_000).solve()
    assert r.status.value == "solved"
    n = r.nodes.shape[0]
    assert r.parent[0] == -1 and np.all(r.parent[1:] >= 0) and np.all(r.parent[1:] < n)
    assert r.pruned > 0 and r.witnesses > 1
    # every step of the path is the system's own step under the recorded input
    prop = DoubleIntegrator()
    for a, b in zip(r.path[:-1], r.path[1:], strict=True):
        nxt, _ = prop.step(r.nodes[a], r.inputs[b])
        assert np.allclose(nxt, r.nodes[b], rtol=0, atol=1e-12)
    assert GOAL.contains(r.nodes[r.path[-1]])


def test_best_near_is_the_scan_of_every_representative():
    rng = np.random.default_rng(1)
    dim, n = 6, 3000
    wn = np.array([2.0, 2.0, 0.08, 0.28, 0.28, 0.03])
    lo, hi = -np.ones(dim), np.ones(dim)
    wit = rng.uniform(lo, hi, (n, dim)) * wn
    ds, dbn = 0.03, 0.08
    jitter = rng.uniform(-1, 1, (n, dim))
    rpts = wit + ds * jitter / np.abs(jitter).sum(axis=1, keepdims=True)  # within ds of their witness
    rcost = rng.integers(0, 50, n).astype(float)  # ties in cost, broken by the witness index
    g_lo, g_span = lo[:2] * wn[:2], (hi[:2] - lo[:2]) * wn[:2]
    cells = GRID_CELLS * GRID_CELLS
    head, nxt = np.full(cells, -1, np.int64), np.full(n, -1, np.int64)
    bb_lo, bb_hi = np.full((cells, dim), np.inf), np.full((cells, dim), -np.inf)
    for i in range(n):
        grid_insert(wit, i, g_lo, g_span, head, nxt, bb_lo, bb_hi)
    for _ in range(300):
        q = rng.uniform(lo, hi) * wn
        d = np.abs(rpts - q).sum(axis=1)
        inside = np.flatnonzero(d <= dbn)
        if inside.size:
            want = inside[np.lexsort((inside, rcost[inside]))[0]]
        else:
            want = int(np.flatnonzero(d == d.min())[0])
        got = _sst_loop.best_near(wit, rpts, rcost, q, dbn, ds, g_lo, g_span, head, nxt, bb_lo, bb_hi)
        assert got == want


def test_a_time_budget_stops_it_with_what_it_found():
    r = _search(budget=5_000_000).solve(Termination(time_s=0.3))
    assert r.stop.value == "time" and r.iterations < 5_000_000
    assert np.all(np.diff(r.anytime.cost) < 0) and np.all(np.diff(r.anytime.iterations) > 0)


def test_bad_settings_are_one_line_naming_the_field():
    with pytest.raises(ValueError, match=r"^witness_radius: must be > 0"):
        SSTSettings(witness_radius=0.0)
    with pytest.raises(ValueError, match=r"^steps: must be between 1"):
        SSTSettings(steps=0)
    with pytest.raises(ValueError, match=r"^objective: expected 4 finite weights"):
        _search(objective=(0.0, 0.0, 0.0, 0.0))


# --- the palm: the registry's ``sst``, the task's cost -----------------------------------------

@pytest.fixture(scope="module")
def roll_effort():
    from nonprehensile.planning.registry import PlannerOptions, build
    from nonprehensile.planning.tasks.single_mode import load_task

    task = load_task("roll-balance")
    task = task.model_copy(update={"cost": task.cost.model_copy(update={"objective": "effort"})})
    problem, prop = task.build()

    def run(budget: int):
        opts = PlannerOptions(seed=0, max_samples=budget, goal_bias=task.goal_bias, keep_tree=False, task=task.name,
                              cost=task.cost)
        return build("sst", problem, prop, opts).solve()

    return task, run


def test_the_plan_reports_the_cost_sst_minimised(roll_effort):
    from dataclasses import replace

    from nonprehensile.planning.cost import plan_cost
    from nonprehensile.planning.plan import PlanSettings, as_plan

    task, run = roll_effort
    r = run(600)
    assert r.solved and r.planner == "sst"
    plan = as_plan(replace(r, settings=PlanSettings.from_task(task)))
    c = plan_cost(plan)
    assert c.objective == "effort"
    assert c.value == pytest.approx(float(r.anytime.cost[-1]), rel=1e-12)
    assert plan.diagnostics.anytime is r.anytime


def test_sst_on_the_palm_improves_on_its_first_solution(roll_effort):
    _, run = roll_effort
    curve = run(1500).anytime
    assert len(curve.cost) >= 2 and curve.cost[-1] < curve.cost[0]


@pytest.mark.slow
def test_plan_sst_on_the_command_line_writes_its_anytime_curve(tmp_path, capsys):
    out = tmp_path / "plan.json"
    rc, stdout, _ = run_main(["plan", "roll-balance", "--planner", "sst", "--cost", "effort", "--max-samples", "600",
                              "--json", "--out", str(out)], capsys)
    assert rc == 0
    shown = json.loads(stdout)
    assert shown["planner"] == "sst" and shown["cost"]["objective"] == "effort"
    curve = shown["anytime"]
    assert curve["cost"][-1] == pytest.approx(shown["cost"]["value"], rel=1e-12)
    from nonprehensile.planning.plan_file import load_plan

    plan = load_plan(out)
    assert list(plan.diagnostics.anytime.cost) == curve["cost"]


@pytest.mark.slow
def test_sst_plans_every_segment_of_a_multi_mode_task_and_the_plan_replays_through_its_jumps():
    from nonprehensile.model.simulator import simulate
    from nonprehensile.hybrid import PiecewiseConstantInput
    from nonprehensile.planning.cost import plan_cost
    from nonprehensile.planning.hybrid.planner import HybridStatus, plan_hybrid
    from nonprehensile.planning.plan import as_plan
    from nonprehensile.planning.replay import JUMP_TIME_TOL, replay
    from nonprehensile.planning.tasks.multi_mode import load_hybrid_task

    task = load_hybrid_task("grasp-roll-8.3")
    task = task.model_copy(update={"planner": "sst", "cost": task.cost.model_copy(update={"objective": "effort"})})
    r = plan_hybrid(task, seed=0)
    assert r.status is HybridStatus.SOLVED, r.message
    plan = as_plan(r)
    assert plan.planner == "sst" and plan_cost(plan).objective == "effort"
    assert replay(plan).ok
    # the plan's jumps are the simulator's under its own input profile
    times, accel = np.asarray(plan.step_times), np.asarray(plan.palm_accel)
    keep = np.append(np.diff(times) > 0, True)
    first = plan.segments[0]
    traj = simulate(plan.params, plan.start_z, PiecewiseConstantInput(times[keep], accel[keep]), plan.duration,
                    combination=first.combination, face=first.face, max_jumps=1000)
    assert [(e.source, e.target, e.guard) for e in traj.events] == [(j.source, j.target, j.guard) for j in plan.jumps]
    assert all(abs(e.t - j.t) <= JUMP_TIME_TOL for e, j in zip(traj.events, plan.jumps, strict=True))
