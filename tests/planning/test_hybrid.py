"""The two-level hybrid planner: transitions, candidates, plans that replay through their jumps.

Statistical tests are seeded (the same seeds every run); the full 20-seed study of every
built-in multi-mode task is ``benchmarks/bench_hybrid.py``.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from nonprehensile.hybrid import PiecewiseConstantInput
from nonprehensile.model import Params, flat_rest_state
from nonprehensile.model.simulator import simulate
from nonprehensile.model.layout import OBJECT, TH_M, THD_M, THD_O, XD_O, YD_O
from nonprehensile.planning.search.goals import SwitchingSurfaceGoal
from nonprehensile.planning.hybrid.planner import HybridPlanner, HybridStatus, plan_hybrid
from nonprehensile.planning.tasks.multi_mode import (
    builtin_hybrid_task_names,
    hybrid_task_from_mapping,
    load_hybrid_task,
)
from nonprehensile.planning.replay import JUMP_TIME_TOL, POSITION_TOL
from nonprehensile.planning.palm.propagators import object_world_state
from nonprehensile.planning.hybrid.transitions import EdgeKind, JumpKind, bridge, candidates, transition
from reference.contact import corner_quantities, fields, world_frame_contact_dynamics
from reference.impact import reference_impact

TIMINGS = ("time_s", "time_sequence_s", "time_segments_s")


# ------------------------------------------------------------------------ transitions
def test_edges_are_taken_by_the_input_or_by_the_flow():
    p = Params()
    assert transition(p, "FF", "FN").kind is EdgeKind.INPUT  # separation: a force
    assert transition(p, "FF", "LL").kind is EdgeKind.INPUT  # slip onset: a force
    t = transition(p, "FN", "FF")
    assert (t.kind, t.guard, t.impact) == (EdgeKind.FLOW, "impact_B", True)
    assert transition(p, "LL", "FF").kind is EdgeKind.FLOW  # stick: a velocity
    with pytest.raises(ValueError, match="no edge FF -> LN"):
        transition(p, "FF", "LN")


def test_a_bridge_refuses_a_block_that_leaves_its_target_within_the_dwell():
    # A block sliding right on a palm that turns at 1 rad/s (μ = 0.3) sticks (RR -> FF) at
    # ~0.235 s and slips again (FF -> LL) at ~0.399 s as the tilt passes atan μ; the profile
    # ends at t_end = 0.2 s, so the bridge's times (from t_end) and the plan's (from 0) differ
    # by more than the 0.164 s the block stays stuck.
    p = Params(mu=0.3)
    z0 = flat_rest_state(p, q_m=(0.0, 0.0, -0.1))
    z0[XD_O], z0[THD_M] = 0.3, 1.0
    edge = transition(p, "RR", "FF")
    args = (p, z0, "RR", 0, np.array([0.0]), np.zeros((1, 3)), 0.2, edge)
    full = simulate(p, z0, PiecewiseConstantInput([0.0], [[0.0, 0.0, 0.0]]), 0.7, combination="RR", face=0)
    stick, slip = full.events[0], full.events[1]
    assert (stick.target, slip.source, slip.target) == ("FF", "FF", "LL")
    stuck_for = slip.t - stick.t
    assert 0.2 > stuck_for > 0.1 and stick.t > 0.2
    b = bridge(*args, dwell=0.5 * stuck_for)  # leaves after the dwell: a bridge
    assert b.ok, b.reason
    assert b.jumps[-1].t == pytest.approx(stick.t - 0.2, abs=1e-9)  # times from t_end
    np.testing.assert_allclose(b.z_dwell, full.state_at([stick.t + 0.5 * stuck_for])[0], atol=1e-6)
    b = bridge(*args, dwell=1.2 * stuck_for)  # leaves within the dwell: refused
    assert not b.ok and "left FF again" in b.reason, b.reason


#: slide-grasp-roll's last slide node of a plan (seed 4, before item 1 of issue 18 was built):
#: the block sliding left at 3.6 mm/s, the palm tilted -0.144 rad turning at 5.0 rad/s, and
#: the input of the step into it (the palm's rotation speeding up at 66 rad/s²)
SLIDE_NODE = np.array([1.6300979172690817e-02, 3.2500000000000001e-02, 0.0, -3.5746587900737621e-03, 0.0, 0.0,
                       1.5226178576250135e-03, -5.4964446582029397e-03, -1.4427738622668998e-01,
                       7.0769599574674089e-02, -1.9980448936543554e-01, 5.0220944515080381e+00])
SLIDE_INPUT = np.array([3.253189994809759, -3.578018985287372, 66.35388242811216])


def _reference_forces_hold(p, z, u, combination):
    ref = world_frame_contact_dynamics(p, z, u, combination)
    (fa, na), (fb, nb) = ref.forces["A"], ref.forces["B"]
    return min(na, nb), p.mu * (na + nb) - abs(fa + fb)


def test_a_stick_is_bridged_under_the_held_input_and_never_through_another_combination():
    """LL on this steep palm holds only while the palm's rotation speeds up: coasting lifts
    corner B at once (LL -> LN, then A sticks and the block rocks down into FF).  The stick's
    bridge holds the last input, and the block sticks on both corners (LL -> FF, one jump);
    the coasting bridge, which reaches FF only through LN, FN and NF, is refused."""
    p = load_hybrid_task("slide-grasp-roll").physical_params
    edge = transition(p, "LL", "FF")
    assert edge.bridge_input == "hold" and transition(p, "FN", "FF").bridge_input == "coast"
    # the independent model: LL's normal forces under each input at the node
    assert min(world_frame_contact_dynamics(p, SLIDE_NODE, SLIDE_INPUT, "LL").forces[c][1] for c in "AB") > 0
    assert min(world_frame_contact_dynamics(p, SLIDE_NODE, np.zeros(3), "LL").forces[c][1] for c in "AB") < 0
    held = bridge(p, SLIDE_NODE, "LL", 0, np.array([0.0]), SLIDE_INPUT[None, :], 1e-3, edge)
    assert held.ok, held.reason
    (jump,) = held.jumps
    assert (jump.source, jump.target, jump.guard, jump.kind) == ("LL", "FF", "stick_AB", "stick")
    assert np.array_equal(held.inputs[0][1], SLIDE_INPUT) and 0 < jump.t < 0.02
    # the grasp holds where the slide stops: both corners pressed, inside the cone, under the
    # held input and with the palm coasting (the dwell)
    for u in (SLIDE_INPUT, np.zeros(3)):
        n_min, cone = _reference_forces_hold(p, np.asarray(jump.z_after), u, "FF")
        assert n_min > 0 and cone > 0, (u, n_min, cone)
    coasting = dataclasses.replace(edge, guard_kind="")  # the same edge, bridged coasting
    assert coasting.bridge_input == "coast"
    b = bridge(p, SLIDE_NODE, "LL", 0, np.array([0.0]), SLIDE_INPUT[None, :], 1e-3, coasting)
    assert not b.ok and b.jumps[0].target == "LN", b.reason
    # a chain that does reach FF, but through LN, FN and NF (the start's slide, the palm
    # turning at 6 rad/s and tilted -0.3 rad, coasting after 1 ms): refused, naming them
    z0 = load_hybrid_task("slide-grasp-roll").start_z().copy()
    z0[THD_M], z0[TH_M] = 6.0, -0.3
    b = bridge(p, z0, "LL", 0, np.array([0.0]), np.array([[0.0, 0.0, 20.0]]), 1e-3, coasting)
    assert not b.ok and "does not name" in b.reason, b.reason
    assert "FN, LN, NF" in b.reason and [j.target for j in b.jumps][:2] == ["LN", "FN"] and b.jumps[-1].target == "FF"


def test_the_stick_goal_tests_the_flow_its_bridge_will_have():
    p = load_hybrid_task("slide-grasp-roll").physical_params
    tol = 1e-2
    on = SwitchingSurfaceGoal(p, "LL", "FF", tol)
    assert on.contains(SLIDE_NODE, SLIDE_INPUT)  # on the surface
    assert SwitchingSurfaceGoal(p, "LL", "FF", tol, approach="hold").contains(SLIDE_NODE, SLIDE_INPUT)
    # coasting, a corner lifts before the slip stops: not a node to coast from
    assert not SwitchingSurfaceGoal(p, "LL", "FF", tol, approach="coast").contains(SLIDE_NODE, SLIDE_INPUT)
    assert SwitchingSurfaceGoal(p, "LL", "FF", tol, approach=True).approach == "coast"
    with pytest.raises(ValueError, match="approach"):
        SwitchingSurfaceGoal(p, "LL", "FF", tol, approach="push")


@pytest.mark.slow
def test_slide_grasp_roll_sticks_into_the_grasp_over_seeds():
    """Seeds 0-19: at least 19 solved, and in each the slide ends in a stick straight into the
    grasp (LL -> FF, no combination between), as the forward simulator replays it, with both
    corners pressed and inside the cone there by the independent contact model."""
    task = load_hybrid_task("slide-grasp-roll")
    p = task.physical_params
    solved = 0
    for seed in range(20):
        r = HybridPlanner(task, seed=seed).solve()
        if not r.status:
            continue
        solved += 1
        assert r.sequence == ("LL", "FF", "FN"), (seed, r.sequence)
        events = [(j.source, j.target, j.guard) for j in r.jumps]
        assert events[0] == ("LL", "FF", "stick_AB"), (seed, events)
        stick = r.jumps[0]
        for u in (np.asarray(r.segments[0].path.palm_accel[-1]), np.zeros(3)):
            n_min, cone = _reference_forces_hold(p, np.asarray(stick.z_after), u, "FF")
            assert n_min > 0 and cone > 0, (seed, u, n_min, cone)
        _check_replays(r)  # the simulator's jumps are the plan's
    assert solved >= 19, f"{solved} of 20 seeds solved"


def test_candidates_are_seeded_and_cover_the_box():
    a = [c.copy() for c, _ in zip(candidates(np.zeros(2), np.ones(2), seed=3), range(256))]
    b = [c.copy() for c, _ in zip(candidates(np.zeros(2), np.ones(2), seed=3), range(256))]
    other = [c.copy() for c, _ in zip(candidates(np.zeros(2), np.ones(2), seed=4), range(256))]
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not all(np.array_equal(x, y) for x, y in zip(a, other))
    pts = np.array(a)
    # every cell of an 8 x 8 grid holds a candidate (a random sample of 256 misses ~1.3 cells)
    cells = {(int(x * 8), int(y * 8)) for x, y in pts}
    assert len(cells) == 64
    first = next(candidates(np.zeros(2), np.ones(2), seed=0, first=np.array([0.25, 0.75])))
    assert first.tolist() == [0.25, 0.75] and not first.flags.writeable


# ------------------------------------------------------------------------ plans
def _check_replays(result):
    rep = result.replay
    assert rep is not None and rep.ok, rep and rep.reason
    assert rep.jumps_match and rep.max_jump_time_error_s <= JUMP_TIME_TOL
    assert rep.max_object_deviation_m <= POSITION_TOL
    # the plan's jumps chain its segments
    seq = result.sequence
    assert result.segments[0].combination == seq[0] and result.segments[-1].combination == seq[-1]
    assert [s.combination for s in result.segments] == list(seq)
    # the jumps chain (a landing may rock through the other corner before it settles)
    js = result.jumps
    assert js[0].source == seq[0] and js[-1].target == seq[-1]
    assert all(a.target == b.source and a.t <= b.t for a, b in zip(js[:-1], js[1:]))


def _relative_energy(p, z):
    v = z[OBJECT]
    return 0.5 * p.m * (v[XD_O] ** 2 + v[YD_O] ** 2) + 0.5 * p.I_o * v[THD_O] ** 2


@pytest.mark.parametrize("name, seeds, least", [
    ("grasp-roll-8.3", range(10), 10),
    pytest.param("roll-back", range(20), 19, marks=pytest.mark.slow),  # issue 18: >= 19 of seeds 0-19
    pytest.param("toss-catch", range(5), 4, marks=pytest.mark.slow),
    ("slide-grasp-roll", range(5), 4),
])
def test_builtin_tasks_are_planned_and_replay_through_their_jumps(name, seeds, least):
    task = load_hybrid_task(name)
    solved = 0
    for seed in seeds:
        r = HybridPlanner(task, seed=seed).solve()
        if not r.status:
            assert r.message  # an unsolved result says why
            continue
        solved += 1
        _check_replays(r)
        for j in r.jumps:
            if j.impact:  # a plastic impact never adds kinetic energy (relative to the palm)
                assert _relative_energy(task.physical_params, j.z_after) <= \
                    _relative_energy(task.physical_params, j.z_before) + 1e-12
                assert j.impulse is not None and np.all(np.isfinite(j.impulse))
    assert solved >= least, f"{name}: {solved} of {len(seeds)} seeds solved"


def test_grasp_roll_is_the_thesis_task():
    r = plan_hybrid("grasp-roll-8.3", seed=0)
    assert r.status is HybridStatus.SOLVED
    assert r.sequence == ("FF", "FN")
    (jump,) = r.jumps
    assert (jump.guard, jump.kind, jump.impact) == ("separation_B", JumpKind.SEPARATION, False)
    assert jump.taken_by is EdgeKind.INPUT and jump.to_json_dict()["kind"] == "separation"
    end = r.segments[-1].path.object_palm[-1]
    goal = load_hybrid_task("grasp-roll-8.3").goal
    assert np.all(np.abs(end - goal.state.array()) <= np.array(goal.tolerance))
    motion = r.palm_motion()
    assert set(motion) == {"peak_speed_m_s", "peak_angular_speed_rad_s", "peak_accel_m_s2",
                           "peak_angular_accel_rad_s2"}
    assert 0 < motion["peak_accel_m_s2"] <= np.hypot(10.0, 10.0) + 1e-9  # the grasp's input box


def test_toss_catch_flies():
    r = plan_hybrid("toss-catch", seed=1)
    assert r.status and "NN" in r.sequence
    impacts = [j for j in r.jumps if j.impact]
    assert impacts and impacts[0].source == "NN"
    _check_impulses(r.params, impacts)


def _check_impulses(p, impacts):
    """Each impact's recorded impulse on the block is its momentum change,
    (m Δv_x, m Δv_y, I_o Δω) in W, with I_o the thesis's m ((2 l)² + (2 w)²) / 12, and the
    independent impact model gives the same change and the same angular impulse
    Σ r × P of its corner impulses (a cross product is the same in M and in W)."""
    inertia = p.m * ((2 * p.l_o) ** 2 + (2 * p.w_o) ** 2) / 12
    for j in impacts:
        zb, za = np.asarray(j.z_before), np.asarray(j.z_after)
        vb, va = object_world_state(zb)[3:], object_world_state(za)[3:]
        expected = np.array([p.m * (va[0] - vb[0]), p.m * (va[1] - vb[1]), inertia * (va[2] - vb[2])])
        np.testing.assert_allclose(j.impulse, expected, rtol=1e-9, atol=1e-12)
        # the reference impact from the state before: one of its admissible patterns is the
        # recorded jump's (same velocities after, relative to the palm), with that impulse
        ref = reference_impact(p, zb)
        if j.target == "FF" and not np.any(za[[XD_O, YD_O, THD_O]]):
            # the resting rule ended the rocking (the block put down at rest): the reference
            # impact leaves it rocking ever more slowly, which is what the rule cuts short
            assert all(abs(vel[2]) < abs(zb[THD_O]) for vel, _ in ref.values()), (j.t, ref)
            continue
        matches = [(vel, imp) for vel, imp in ref.values()
                   if np.allclose(vel, za[[XD_O, YD_O, THD_O]], rtol=1e-7, atol=1e-9)]
        assert matches, (j.t, j.guard, ref)
        (vel, (pa, pb)), *_ = matches
        corners = corner_quantities(fields(p), zb)
        angular = sum(corners[c]["rho"][0] * P[1] - corners[c]["rho"][1] * P[0] for c, P in zip("AB", (pa, pb)))
        assert j.impulse[2] == pytest.approx(angular, rel=1e-7, abs=1e-12)


def _strip(d):
    d = dict(d)
    for k in TIMINGS:
        d.pop(k)
    d["attempts"] = [{k: v for k, v in a.items() if k != "time_s"} for a in d["attempts"]]
    return d


@pytest.mark.parametrize("name, seed", [("grasp-roll-8.3", 3), pytest.param("roll-back", 1, marks=pytest.mark.slow)])
def test_same_seed_same_plan(name, seed):
    a = plan_hybrid(name, seed=seed).to_json_dict()
    b = plan_hybrid(name, seed=seed).to_json_dict()
    assert json.dumps(_strip(a), sort_keys=True) == json.dumps(_strip(b), sort_keys=True)
    c = plan_hybrid(name, seed=seed + 1).to_json_dict()
    assert json.dumps(_strip(a)["segments"]) != json.dumps(_strip(c)["segments"])


# ------------------------------------------------------------------------ feedback
def _failing_grasp_roll():
    """grasp-roll-8.3 whose grasp -> roll transition region is out of a small tree's reach."""
    d = load_hybrid_task("grasp-roll-8.3").to_yaml_dict()
    d["via"][0]["state"]["x"] = -0.3
    d["via"][0]["tolerance"] = [0.01] * 6
    d["modes"]["grasp"]["max_samples"] = 1000
    d["modes"]["free-flight"] = {"max_samples": 500}
    d["budget"].update(candidates=1, max_sequences=2, time_s=30.0)
    return hybrid_task_from_mapping(d)


def test_failure_feedback_steers_the_next_sequences_round_the_failed_edge():
    task = _failing_grasp_roll()
    with_fb = HybridPlanner(task, seed=0).solve()
    without = HybridPlanner(task, seed=0, feedback=False).solve()
    assert with_fb.sequences_tried[0] == without.sequences_tried[0] == ("FF", "FN")
    first_attempt = next(a for a in with_fb.attempts if a.sequence == 0)
    assert not first_attempt.solved
    # with the feedback the next sequence avoids the edge that failed; without, it retries it
    edges = lambda s: set(zip(s[:-1], s[1:]))  # noqa: E731
    assert ("FF", "FN") not in edges(with_fb.sequences_tried[1])
    assert ("FF", "FN") in edges(without.sequences_tried[1])


# ------------------------------------------------------------------------ bad input
@pytest.mark.parametrize("change, message", [
    ({"goal": {"modes": "XX"}}, "goal.modes: unknown mode or combination 'XX'"),
    ({"start": {"combination": "ZZ"}}, "start.combination: unknown combination 'ZZ'"),
    ({"start": {"combination": "FN"}}, "start.state.y: corner A is"),  # not in its mode
    ({"goal": {"modes": ["FN"], "state": {"x": 0.5}}}, "goal.state.x: outside the roll workspace"),
    ({"through": ["QQ"]}, "through: unknown mode or combination 'QQ'"),
    ({"via": [{"edge": "FF-FN"}]}, "via.0.edge: expected 'SOURCE->TARGET'"),
    ({"modes": {"glide": {}}}, "modes: unknown mode 'glide'"),
    ({"budget": {"max_samples": 0}}, "budget.max_samples"),
    ({"params": {"m": -1}}, "params.m: must be > 0"),
])
def test_bad_tasks_get_one_line_naming_the_field(change, message):
    d = {"kind": "multi-mode", **change}
    with pytest.raises(ValueError) as exc:
        hybrid_task_from_mapping(d)
    assert message in str(exc.value) and "\n" not in str(exc.value)


def test_an_unreachable_requirement_is_an_unsolved_result_that_says_why():
    d = load_hybrid_task("grasp-roll-8.3").to_yaml_dict()
    d["through"] = ["slide"]
    d["budget"].update(max_sequences=1, max_samples=2000)
    d["modes"]["slide"] = {"max_samples": 200}
    r = HybridPlanner(hybrid_task_from_mapping(d), seed=0).solve()
    assert not r.status and r.message
    assert all(any(c in ("LL", "RR") for c in s) for s in r.sequences_tried)


def test_planner_arguments_are_checked():
    task = load_hybrid_task("grasp-roll-8.3")
    for kw, msg in (({"seed": -1}, "seed:"), ({"seed": 1.5}, "seed:"), ({"feedback": "yes"}, "feedback:")):
        with pytest.raises(ValueError, match=msg):
            HybridPlanner(task, **kw)
    with pytest.raises(ValueError, match="task:"):
        HybridPlanner({"kind": "multi-mode"})


def test_builtins_are_listed():
    assert {"grasp-roll-8.3", "roll-back", "toss-catch", "slide-grasp-roll"} <= set(builtin_hybrid_task_names())
