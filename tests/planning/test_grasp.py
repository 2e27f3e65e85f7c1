"""Grasp propagator and planner: physics cross-checks, determinism, replay."""

import json

import numpy as np
import pytest

from nonprehensile.model import Params, contact_dynamics
from nonprehensile.planning.palm import _grasp_kernel as K
from nonprehensile.planning.search.interface import RG_RRT, RRT
from nonprehensile.planning.search.problem import GoalRegion, PlanningProblem
from nonprehensile.planning.palm.propagators import GraspPropagator
from nonprehensile.planning.replay import replay
from nonprehensile.planning.palm.result import PlanResult, PlanStatus
from nonprehensile.planning.registry import plan
from nonprehensile.planning.palm.rrt import RRTPlanner
from nonprehensile.planning.search.state_space import StateSpace
from nonprehensile.planning.tasks.single_mode import load_task


@pytest.fixture(scope="module")
def prop():
    return GraspPropagator(Params())


def test_cone_matches_thesis_7_1_with_corrected_delta(prop):
    p = prop.params
    s, d = np.arctan(p.mu), np.hypot(p.l_o, p.w_o)
    delta = np.arctan(p.w_o / p.l_o)  # erratum 5
    expected = np.array([[-np.sin(s), np.cos(s), -d * np.cos(s - delta)],
                         [np.sin(s), np.cos(s), -d * np.cos(s + delta)],
                         [-np.sin(s), np.cos(s), d * np.cos(s + delta)],
                         [np.sin(s), np.cos(s), d * np.cos(s - delta)]])
    np.testing.assert_allclose(prop.cone(), expected, atol=1e-15)


def test_sampled_inputs_are_ff_consistent_and_give_predicted_acceleration(prop):
    rng = np.random.default_rng(3)
    states = np.column_stack([rng.uniform(-0.2, 0.2, 20), rng.uniform(-0.2, 0.2, 20),
                              rng.uniform(-1, 1, 20), rng.uniform(-0.3, 0.3, (20, 2)),
                              rng.uniform(-2, 2, 20)])
    k = prop.sample_coefficients(rng, (20, 8))
    w = k @ prop.cone()
    s = np.broadcast_to(states[:, None], (20, 8, 6))
    u = prop.wrench_to_input(s, w)
    p = prop.params
    for i in range(20):
        z = prop.full_state(states[i])
        for j in range(8):
            sol = contact_dynamics(p, z, u[i, j], "FF")
            assert sol.consistent
            np.testing.assert_allclose(sol.qdd_o, 0.0, atol=1e-9)
            th = states[i, 2]
            R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
            a = R @ w[i, j, :2] / p.m + np.array([0.0, -p.g])
            np.testing.assert_allclose(sol.object_accel_world, [a[0], a[1], w[i, j, 2] / p.I_o], rtol=1e-9, atol=1e-9)
            fa, fb = sol.forces["A"], sol.forces["B"]
            np.testing.assert_allclose(fa[0] + fb[0], w[i, j, 0], atol=1e-10)
            np.testing.assert_allclose(fa[1] + fb[1], w[i, j, 1], atol=1e-10)


def test_kernel_matches_vectorised_propagator(prop):
    rng = np.random.default_rng(0)
    s = np.array([0.01, -0.02, 0.2, 0.1, 0.05, 0.7])
    w = (prop.sample_coefficients(rng, (10,)) @ prop.cone())
    u = prop.wrench_to_input(np.broadcast_to(s, (10, 6)), w)
    new, ok = prop.step(np.broadcast_to(s, (10, 6)), u)
    for i in range(10):
        uk = np.empty(3)
        K.wrench_to_input(prop.phys, s, w[i, 0], w[i, 1], w[i, 2], uk)  # the compiled function itself
        np.testing.assert_allclose(uk, u[i], rtol=1e-13, atol=1e-12)
        out = np.empty(6)
        assert K.step_exact(prop.phys, s, uk, prop.dt, prop.n_check, out) == ok[i]
        np.testing.assert_allclose(out, new[i], rtol=1e-12, atol=1e-13)


def test_full_state_round_trip(prop):
    s = np.array([0.1, -0.05, 0.4, 0.2, -0.1, 1.5])
    np.testing.assert_allclose(prop.planning_state(prop.full_state(s)), s, atol=1e-15)


def test_reachable_set_has_five_states(prop):
    r = prop.reachable_set(np.zeros(6))
    assert r.shape == (5, 6)
    assert r[4, 4] < 0  # zero force: free fall


def test_state_space_metric_is_appendix_c():
    sp = StateSpace(np.array([-0.25, -0.25, -np.pi, -1, -1, -2]), np.array([0.25, 0.25, np.pi, 1, 1, 2]))
    d = sp.distance(np.zeros(6), np.array([0.5, 0, np.pi, 0, 2, 0]))
    assert d == pytest.approx(1.0 + 0.5 * 0.5 + (1 / 6) * 1.0)


def test_status_truthiness():
    assert PlanStatus.SOLVED and not PlanStatus.APPROXIMATE and not PlanStatus.FAILED


@pytest.mark.parametrize("planner", ["rg-rrt", "rrt"])
def test_same_seed_same_plan(planner):
    a = plan("grasp-8.1", planner=planner, seed=5, max_samples=3000).to_json_dict()
    b = plan("grasp-8.1", planner=planner, seed=5, max_samples=3000).to_json_dict()
    for d in (a, b):
        d.pop("time_s"), d.pop("compile_time_s")
    assert json.dumps(a) == json.dumps(b)
    c = plan("grasp-8.1", planner=planner, seed=6, max_samples=3000).to_json_dict()
    assert c["path"] != a["path"]


@pytest.mark.parametrize("planner", ["rg-rrt", "rrt"])
def test_nearest_neighbour_methods_give_identical_plans(planner):
    # The grid, the scan and the k-d tree are all exact: the same node, so the same plan.
    plans = []
    for nearest in ("grid", "brute", "kdtree"):
        d = plan("grasp-8.2", planner=planner, seed=1, max_samples=6000, nearest=nearest).to_json_dict()
        d.pop("time_s"), d.pop("compile_time_s")
        plans.append(d)
    assert plans[0]["samples"] > 1000
    assert plans[0] == plans[1] == plans[2]


def test_json_round_trip():
    r = plan("grasp-8.1", seed=1, max_samples=2000)
    d = json.loads(json.dumps(r.to_json_dict(include_tree=True)))
    r2 = PlanResult.from_json_dict(d)
    assert r2.to_json_dict(include_tree=True) == r.to_json_dict(include_tree=True)


def test_grasp_81_statistics_and_replay():
    """Seeded statistical test: grasp-8.1 (10 000 samples) solved in most seeds; every plan replays."""
    solved = 0
    for seed in range(10):
        r = plan("grasp-8.1", seed=seed, keep_tree=False)
        assert r.path.combinations and set(r.path.combinations) == {"FF"}
        rep = replay(r)
        assert rep.max_object_deviation_m <= 1e-3
        assert rep.max_angle_deviation_rad <= 1e-3
        assert rep.combinations_match
        if r.solved:
            solved += 1
            last = r.path.object_world[-1]
            assert np.all(np.abs(last - r.goal) <= r.tolerance)
    assert solved >= 5


@pytest.mark.slow
def test_grasp_82_statistics():
    """Thesis 8.2 task, 100 000-sample cap: solved in >= 19 of 20 seeds; plans replay."""
    solved = 0
    for s in range(20):
        r = plan("grasp-8.2", seed=s, keep_tree=False)
        solved += r.solved
        if s < 3:
            rep = replay(r)
            assert rep.combinations_match and rep.max_object_deviation_m <= 1e-3
    assert solved >= 19


@pytest.mark.slow
def test_rg_rrt_never_extends_without_passing_the_test():
    task = load_task("grasp-8.1")
    problem, prop = task.build()
    sp = problem.space
    # Each iteration is a rejection, a new node or a failed extension — never two of them.
    r = RRTPlanner(problem, prop, strategy=RG_RRT, seed=0, max_samples=500).solve()
    rejected = r.stats["rg_rejections"]
    assert rejected > 0
    assert r.iterations >= (r.samples - 1) + rejected
    plain = RRTPlanner(problem, prop, strategy=RRT, seed=0, max_samples=500).solve()
    assert plain.stats["rg_rejections"] == 0
    assert plain.iterations >= plain.samples - 1

    # A goal 1 mm beside the start that no state of R(start) comes closer to: with (almost)
    # only goal samples, RG-RRT must reject every one and keep the one-node tree, while plain
    # RRT extends towards it. A goal ON a state of R(start) is accepted at once.
    start = problem.start
    reach = prop.reachable_set(start)
    beside = start + np.array([1e-3, 0, 0, 0, 0, 0])
    assert np.all(sp.distance(reach, beside) > sp.distance(start, beside))
    tiny = np.full(6, 1e-9)

    def run(goal, strategy):
        pb = PlanningProblem(sp, start, GoalRegion(goal, tiny), problem.start_z)
        return RRTPlanner(pb, prop, strategy=strategy, seed=0, max_samples=50, goal_bias=1 - 1e-12,
                          max_iterations=200).solve()

    r = run(beside, RG_RRT)
    assert (r.samples, r.iterations, r.stats["rg_rejections"]) == (1, 200, 200)
    assert run(beside, RRT).samples > 1
    r = run(reach[4], RG_RRT)  # the zero-force member
    assert r.samples > 1 and r.stats["rg_rejections"] < r.iterations


def test_end_of_step_check_agrees_with_model(prop):
    """The in-step FF check equals contact_dynamics(..., 'FF').consistent at the step's end."""
    p = prop.params
    one = GraspPropagator(p, n_check=1, margin=0.0)
    rng = np.random.default_rng(11)
    agree = 0
    for _ in range(300):
        s = np.array([0.0, 0.0, rng.uniform(-1, 1), 0.0, 0.0, rng.uniform(-4, 4)])
        w = prop.sample_coefficients(rng, ()) @ prop.cone()
        u = prop.wrench_to_input(s, w)
        new, ok = one.step(s, u)
        sol = contact_dynamics(p, one.full_state(new), u, "FF")
        agree += bool(ok) == bool(sol.consistent)
        np.testing.assert_allclose(sol.qdd_o, 0.0, atol=1e-8)
    assert agree >= 297
