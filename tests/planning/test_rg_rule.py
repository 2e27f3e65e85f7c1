"""The RG-RRT acceptance rule itself (thesis Algorithm 2, lines 3-5), in both compiled loops.

Rule: the nearest node z_near is extended towards z_rand exactly when SOME state r of its
reachable-set approximation R(z_near) is strictly closer to z_rand, in the planner's weighted
L1 metric, than z_near itself:  ∃ r ∈ R(z_near): ρ(r, z_rand) < ρ(z_near, z_rand).

The rule has no function of its own: it is inlined in the one compiled loop
(``_loop._grow``), which every propagator runs.  The loop is therefore run for ONE iteration
from a one-node tree with goal bias 1 and the metric set directly, so z_rand is the goal we
choose, z_near is the start, and the rejection count (0 or 1) is the rule's verdict.  R(start)
comes from the propagator's own ``reachable_set`` (the compiled ``reach``); the expected
verdict from a plain-Python transcription of the rule.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from nonprehensile.model import Params
from nonprehensile.planning.search import _loop
from nonprehensile.planning.search.goals import GoalRegion
from nonprehensile.planning.search.interface import RG_RRT, TreeSearch, _Run
from nonprehensile.planning.palm.propagators import GraspPropagator
from nonprehensile.planning.search.state_space import StateSpace
from nonprehensile.planning.tasks.single_mode import load_task

TINY_TOL = np.full(6, 1e-12)  # the start is never in the goal box


def rho(a, b, wn):
    """The planner's metric, summed in the kernels' order (so ties are exact ties)."""
    d = 0.0
    for i in range(6):
        d += wn[i] * abs(a[i] - b[i])
    return d


def rule(R, z_near, q, wn):
    """The RG rule, written out: accept iff a finite state of R is strictly closer."""
    d_near = rho(z_near, q, wn)
    return any(np.all(np.isfinite(r)) and rho(r, q, wn) < d_near for r in R)


def one_iteration(prop, start, q, wn, lo, hi):
    """One RG-RRT iteration of the compiled loop towards ``q`` under metric ``wn``; (run, R(start))."""
    cp = prop.compiled()
    grow = _loop.specialise(cp.prepare, cp.sample, cp.step, cp.reach, cp.forces, RG_RRT.select)
    goal = GoalRegion(np.asarray(q, float), TINY_TOL)
    search = TreeSearch(StateSpace(lo, hi), prop, start, goal, strategy=RG_RRT, nearest="brute", max_samples=3)
    run = _Run(search, cp, goal.compiled(), goal.target, 3, 1, True, np.random.default_rng(0))
    run.reals[_loop.R_BIAS] = 1.0  # z_rand is the goal
    run.space[_loop.SP_WN] = wn  # the metric, exactly
    run.reach[:] = np.nan
    run.chunk(grow, 1)
    return run


# ------------------------------------------------------------------------------ grasp loop
class Grasp:
    def __init__(self, s0):
        self.prop = GraspPropagator(Params())
        self.s0 = np.asarray(s0, float)
        self.R = self.prop.reachable_set(self.s0)

    def accepts(self, q, wn):
        """One iteration of the loop towards ``q``; True when the RG test let it extend."""
        big = np.full(6, 1e3)  # bounds never limit the extension here
        run = one_iteration(self.prop, self.s0, q, wn, -big, big)
        n, it, rejected = (int(run.counters[k]) for k in (_loop.C_N, _loop.C_IT, _loop.C_REJECTED))
        assert it == 1 and rejected in (0, 1)
        np.testing.assert_array_equal(run.reach[0], self.R)  # the loop tested this R(z_near)
        if rejected:
            assert n == 1  # a rejected sample never extends the tree
        return rejected == 0


@pytest.fixture(scope="module")
def grasp():
    # θ̇ = 0: the zero-force member of R keeps θ exactly (θ̈ = 0, θ̇ = 0), used for exact ties
    return Grasp([0.01, -0.02, 0.2, 0.1, 0.05, 0.0])


def test_grasp_rule_matches_its_definition_on_random_goals(grasp):
    rng = np.random.default_rng(42)
    s0, R = grasp.s0, grasp.R
    scale = np.abs(R - s0).max(axis=0) + 1e-6
    verdicts = []
    for _ in range(400):
        wn = rng.dirichlet(np.full(6, 0.5)) * rng.uniform(0.1, 10)  # random metric, some ~0 weights
        q = s0 + rng.normal(size=6) * scale * rng.choice([0.3, 1.0, 3.0])  # around the start
        expected = rule(R, s0, q, wn)
        assert grasp.accepts(q, wn) == expected, (q, wn)
        verdicts.append(expected)
    assert 50 < sum(verdicts) < 350  # both outcomes well represented


def only_closer(R, s0, j, rng, tries=2000):
    """A goal q and metric wn under which R[j] alone is closer to q than s0 (margin 1).

    For a fixed q the conditions are linear in wn >= 0, so a linear program finds wn."""
    others = [k for k in range(len(R)) if k != j]
    for _ in range(tries):
        q = s0 + (R[j] - s0) * rng.uniform(-1.0, 3.0, 6)
        gain = np.array([np.abs(R[k] - q) - np.abs(s0 - q) for k in others])  # want gain @ wn >= 1
        lead = np.abs(R[j] - q) - np.abs(s0 - q)  # want lead @ wn <= -1
        res = linprog(np.ones(6), A_ub=np.vstack([-gain, lead]), b_ub=-np.ones(len(R)),
                      bounds=[(0, None)] * 6)
        if res.status == 0:
            return q, res.x
    raise AssertionError(f"no goal found where only R[{j}] is closer")


@pytest.mark.parametrize("j", range(5))
def test_grasp_accepts_when_only_one_member_of_R_is_closer(grasp, j):
    # Each of the five states (four cone edges, zero force) counts on its own.
    s0, R = grasp.s0, grasp.R
    q, wn = only_closer(R, s0, j, np.random.default_rng(j))
    closer = [rho(r, q, wn) < rho(s0, q, wn) for r in R]
    assert closer == [k == j for k in range(5)]
    assert grasp.accepts(q, wn)


def test_grasp_boundary_equal_distance_is_rejected(grasp):
    """ρ(r, q) == ρ(z_near, q) exactly must reject: the rule's inequality is strict."""
    s0, R = grasp.s0, grasp.R
    assert R[4, 2] == s0[2]  # zero force keeps θ exactly
    dth = R[:4, 2] - s0[2]
    assert np.all(np.abs(dth) > 0)
    wn = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])  # a metric that sees only θ
    off = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0])  # unseen: keeps the start out of the goal box
    for delta in (0.25 * np.abs(dth).min(), -0.25 * np.abs(dth).min(), 0.0):
        q = s0 + off
        q[2] = s0[2] + delta
        assert rho(R[4], q, wn) == rho(s0, q, wn)  # an exact tie with R's zero-force state
        assert not rule(R, s0, q, wn)
        assert not grasp.accepts(q, wn)
    # the same metric, the goal at an edge state's θ: strictly closer, accepted
    for j in range(4):
        q = s0 + off
        q[2] = R[j, 2]
        assert grasp.accepts(q, wn)


def test_grasp_boundary_between_adjacent_floats(grasp):
    """Walk the goal's θ from z_near towards an edge state: the verdict flips at the midpoint,
    and the kernel flips between the same two adjacent floating-point numbers as the rule."""
    s0, R = grasp.s0, grasp.R
    j = int(np.argmax(R[:4, 2] - s0[2]))
    a, b = s0[2], R[j, 2]  # b > a; others are below a + (b-a)/2 or on the other side
    wn = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
    q = s0 + np.array([1.0, 0, 0, 0, 0, 0])

    def at(t):
        q[2] = t
        return rule(R, s0, q, wn)

    lo, hi = a, b  # rule(lo) False, rule(hi) True
    assert not at(lo) and at(hi)
    while np.nextafter(lo, hi) < hi:
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            mid = np.nextafter(lo, hi)
        if at(mid):
            hi = mid
        else:
            lo = mid
    for t, expected in ((lo, False), (hi, True)):
        q[2] = t
        assert grasp.accepts(q.copy(), wn) is expected


# ------------------------------------------------------------------------ other modes' loop
class ModeLoop:
    def __init__(self, task):
        problem, prop = load_task(task).build()
        self.problem, self.prop = problem, prop
        self.z0 = problem.start_z.copy()
        self.s0 = self.z0[:6].copy()
        self.R = prop.reachable_set(self.z0)

    def accepts(self, q, wn):
        sp = self.problem.space
        run = one_iteration(self.prop, self.z0, q, wn, sp.low, sp.high)
        n, it, rejected = (int(run.counters[k]) for k in (_loop.C_N, _loop.C_IT, _loop.C_REJECTED))
        np.testing.assert_array_equal(run.reach[0], self.R)
        assert it == 1 and rejected in (0, 1)
        if rejected:
            assert n == 1
        return rejected == 0


@pytest.mark.parametrize("task", [pytest.param("slide-5cm", marks=pytest.mark.slow), "roll-balance"])
def test_mode_rule_matches_its_definition(task):
    loop = ModeLoop(task)
    s0, R = loop.s0, loop.R
    finite = R[np.all(np.isfinite(R), axis=1)]
    assert len(finite) >= 3  # R(start) is not empty
    rng = np.random.default_rng(7)
    scale = np.abs(finite - s0).max(axis=0) + 1e-6
    verdicts = []
    for _ in range(150):
        wn = rng.dirichlet(np.full(6, 0.5))
        q = s0 + rng.normal(size=6) * scale * rng.choice([0.3, 1.0, 3.0])
        expected = rule(R, s0, q, wn)
        assert loop.accepts(q, wn) == expected
        verdicts.append(expected)
    assert 15 < sum(verdicts) < 135
    # Exact ties: a metric that sees one coordinate k, and q_k halfway between z_near and a
    # member r of R (kept where the float midpoint is exactly equidistant and no other member
    # is strictly closer) must be rejected; one float further towards r, accepted.
    ties = 0
    for r in finite:
        for k in np.flatnonzero(np.abs(r - s0) > 1e-9):  # q stays out of the goal box
            wn = np.zeros(6)
            wn[k] = 1.0
            q = s0.copy()
            q[k] = 0.5 * (s0[k] + r[k])
            for _ in range(4):  # the float midpoint, or a neighbour of it, is an exact tie
                if rho(r, q, wn) == rho(s0, q, wn):
                    break
                q[k] = np.nextafter(q[k], r[k] if rho(r, q, wn) > rho(s0, q, wn) else s0[k])
            if rho(r, q, wn) != rho(s0, q, wn) or rule(R, s0, q, wn):
                continue
            assert not loop.accepts(q, wn)
            q[k] = np.nextafter(q[k], r[k])
            assert loop.accepts(q, wn) == rule(R, s0, q, wn) == True  # noqa: E712
            ties += 1
    assert ties >= 2, ties


@pytest.mark.parametrize("task", ["slide-5cm", "roll-balance"])
def test_mode_accepts_when_only_one_member_of_R_is_closer(task):
    # Every member of R counts, wherever it sits in the kernel's R_MAX rows.
    loop = ModeLoop(task)
    rows = np.flatnonzero(np.all(np.isfinite(loop.R), axis=1))
    finite = loop.R[rows]
    found = []
    for j in range(len(finite)):
        try:
            q, wn = only_closer(finite, loop.s0, j, np.random.default_rng(j), tries=300)
        except AssertionError:
            continue  # no metric isolates this member (it is never alone in being closer)
        assert loop.accepts(q, wn), f"R row {rows[j]}"
        found.append(int(rows[j]))
    assert len(found) >= 8, found
