"""Issue 18 item 4, a balance a robot can hold: grasp-roll-8.3 closed loop brings the block to
its static balance on corner A with the palm at rest, inside the task's palm limits and the
arm's reach; a run whose executed palm path leaves them fails, with its time; balance_time_s
is measured to a fall, not capped."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nonprehensile.control.execute import (DEFAULT_HOLD_S, REST_ANGULAR_SPEED_RAD_S, REST_SPEED_M_S, execute,
                                           palm_limit_violation, task_palm_limits)
from nonprehensile.control.linearize import balance_angle
from nonprehensile.control.robustness import robustness, run_succeeded, run_world
from nonprehensile.model.layout import PALM, TH_M, TH_O
from nonprehensile.planning.hybrid.planner import plan_hybrid
from nonprehensile.planning.palm.limits import PalmLimits, Reach


@pytest.fixture(scope="module")
def plan():
    return plan_hybrid("grasp-roll-8.3", seed=0)


@pytest.fixture(scope="module")
def run0(plan):
    world, camera_seed = run_world(plan.params, 0, 0)
    return execute(plan, world=world, seed=camera_seed)


def _reach_distance(palm, reach):
    th = palm[:, 2]
    px = palm[:, 0] + np.cos(th) * reach.point[0] - np.sin(th) * reach.point[1]
    py = palm[:, 1] + np.sin(th) * reach.point[0] + np.cos(th) * reach.point[1]
    return np.hypot(px - reach.center[0], py - reach.center[1])


def test_the_balance_ends_static_on_corner_a_with_the_palm_still_inside_the_limits(plan, run0):
    limits, note = task_palm_limits(plan)
    assert note == "" and limits.reach is not None and limits.speed == 1.5
    assert run0.mode_sequence_held and not run0.fell and run0.within_limits and run0.at_rest and run0.succeeded
    palm = run0.z[:, PALM]
    # the checks, recomputed here: speed, angular speed, reach on every sample
    assert np.hypot(palm[:, 3], palm[:, 4]).max() <= limits.speed
    assert np.abs(palm[:, 5]).max() <= limits.angular_speed
    assert _reach_distance(palm, limits.reach).max() <= limits.reach.radius
    # at the end: the block's world tilt at the static balance, the palm nearly still
    zf = run0.z[-1]
    assert abs(zf[TH_O] + zf[TH_M] - balance_angle(plan.params)) < 0.05
    assert run0.final_palm_speed < REST_SPEED_M_S and run0.final_palm_angular_speed < REST_ANGULAR_SPEED_RAD_S
    last = run0.t >= run0.t[-1] - 0.2
    assert np.hypot(palm[last, 3], palm[last, 4]).mean() < REST_SPEED_M_S
    # the run goes on 3 s after the plan; the balance is measured from the transition to the end
    assert abs(run0.t[-1] - (plan.segments[-1].path.times[-1] + DEFAULT_HOLD_S)) < 1e-9
    assert abs(run0.balance_time_s - (run0.t[-1] - run0.transition_time_s)) < 1e-9


def test_an_executed_path_that_leaves_a_tight_reach_fails_with_its_time(plan, run0):
    tight = PalmLimits(speed=1.5, angular_speed=2.0, reach=Reach(center=(-0.25, -0.17), radius=0.25, point=(-0.1, 0.0)))
    r = execute(plan, world=run0.world, seed=run0.seed, palm_limits=tight)
    d = _reach_distance(r.z[:, PALM], tight.reach)
    k = int(np.flatnonzero(d > 0.25)[0])  # the first sample out of the disc, found here
    v = r.limit_violation
    assert v is not None and v["kind"] == "reach" and v["t"] == pytest.approx(r.t[k], abs=1e-12)
    assert v["value"] == pytest.approx(d[k]) and v["limit"] == 0.25 and f"t = {r.t[k]:.3f} s" in v["why"]
    assert not r.within_limits and not r.succeeded and not run_succeeded(r)
    assert r.summary()["limit_violation"]["kind"] == "reach" and r.summary()["succeeded"] is False
    assert any("left the palm limits" in n for n in r.notes)
    # the same world and noise with the task's own limits: kept
    assert run0.limit_violation is None


def test_palm_limit_violation_takes_the_earliest_of_the_kinds():
    t = np.arange(5) * 1e-3
    z = np.zeros((5, 12))
    u = np.zeros((5, 3))
    z[3, 11] = 2.5            # angular speed over 2 rad/s at sample 3
    u[1, 0] = 30.0            # acceleration over 25 m/s² at sample 1
    v = palm_limit_violation(t, z, u, PalmLimits(angular_speed=2.0))
    assert v["kind"] == "accel" and v["t"] == 0.001
    assert palm_limit_violation(t, z, u * 0, PalmLimits(angular_speed=2.0))["kind"] == "angular_speed"
    assert palm_limit_violation(t, z, u * 0, PalmLimits.none()) is None


def test_balance_time_is_measured_to_the_fall_not_capped(plan):
    # open loop: the palm coasts after the plan and the block falls off its corner
    world, camera_seed = run_world(plan.params, 0, 1)
    r = execute(plan, world=world, seed=camera_seed, feedback=False)
    cap = plan.segments[-1].path.times[-1] + DEFAULT_HOLD_S - r.transition_time_s
    assert r.fell and 0.0 < r.balance_time_s < cap - 0.5
    assert r.balance_time_s == pytest.approx(r.t[-1] - r.transition_time_s)
    assert not run_succeeded(r)


def test_ten_seeded_runs_balance_at_rest_within_the_limits(plan):
    res = robustness(plan, runs=10, seed=0)
    assert res.successes >= 9, [o.to_json_dict() for o in res.failures]


@pytest.mark.slow
def test_a_hundred_seeded_runs_balance_at_rest_within_the_limits(plan):
    res = robustness(plan, runs=100, seed=0, workers=2)
    assert res.successes >= 95, [o.to_json_dict() for o in res.failures]
