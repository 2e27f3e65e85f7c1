"""The chapter-2 bouncing ball against its closed forms and the thesis's mode rules."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nonprehensile.bouncing_ball import (
    FLIGHT,
    GRASP,
    apex_heights,
    ground_ball_closed_form,
    impact_times,
    simulate_ground_ball,
    simulate_palm_ball,
)
from nonprehensile.hybrid import PiecewiseConstantInput, Termination

G = 9.81


def test_ground_ball_impact_times_match_closed_form():
    sol = simulate_ground_ball(0.5, 0.8, G, bounces=10)
    cf = ground_ball_closed_form(0.5, 0.8, G, 10)
    times = impact_times(sol)
    assert len(times) == 10
    np.testing.assert_allclose(times, cf.impact_times, atol=1e-6)
    np.testing.assert_allclose(times[:3], [0.3192754, 0.8301161, 1.2387887], atol=1e-6)
    np.testing.assert_allclose(apex_heights(sol, G), cf.apex_heights, rtol=1e-9)
    assert sol.termination is Termination.JUMP_CAP


@pytest.mark.parametrize("lam", [0.3, 0.8, 0.95])
def test_ground_ball_zeno_time(lam):
    sol = simulate_ground_ball(0.5, lam, G, bounces=100_000)
    cf = ground_ball_closed_form(0.5, lam, G, 1)
    assert sol.termination is Termination.ZENO
    assert sol.final_time <= cf.zeno_time + 1e-9
    assert sol.final_time == pytest.approx(cf.zeno_time, abs=1e-4)
    assert cf.zeno_time == pytest.approx(math.sqrt(2 * 0.5 / G) * (1 + lam) / (1 - lam))


def test_ground_ball_impacts_lie_on_the_guard_and_dissipate():
    sol = simulate_ground_ball(0.5, 0.8, G, bounces=8)
    for jp in sol.jumps:
        before = np.flatnonzero(sol.j == jp.j)[-1]
        after = np.flatnonzero(sol.j == jp.j + 1)[0]
        assert abs(sol.x[before, 0]) <= 1e-9
        assert sol.x[after, 1] == pytest.approx(-0.8 * sol.x[before, 1], rel=1e-12)
        assert sol.x[after, 1] ** 2 < sol.x[before, 1] ** 2


def test_palm_release_and_landing_time():
    # Grasp, then u = −2g for 0.1 s: relative acceleration +g; then u = 0: lands.
    u = PiecewiseConstantInput([0.0, 0.1, 0.2], [[0.0], [-2 * G], [0.0]])
    sol = simulate_palm_ball(u, 1.0, restitution=0.5)
    first, second = sol.jumps[0], sol.jumps[1]
    assert (first.source, first.target) == (GRASP, FLIGHT)
    assert first.t == pytest.approx(0.1, abs=1e-12)
    h1, v1 = 0.5 * G * 0.1**2, G * 0.1  # at t = 0.2
    tau = (v1 + math.sqrt(v1**2 + 2 * G * h1)) / G
    assert second.guard.startswith("impact")
    assert second.t == pytest.approx(0.2 + tau, abs=1e-9)


def test_palm_impact_reverses_relative_velocity_and_transfers_palm_motion():
    # A ball above a palm that accelerates upwards: the impact acts on the relative velocity.
    a, lam, h0 = 3.0, 0.6, 0.05
    sol = simulate_palm_ball(lambda t, x: [a], 1.0, height=h0, restitution=lam, max_jumps=1)
    jp = sol.jumps[0]
    assert jp.t == pytest.approx(math.sqrt(2 * h0 / (G + a)), abs=1e-9)
    before = sol.x[np.flatnonzero(sol.j == 0)[-1]]
    after = sol.x[np.flatnonzero(sol.j == 1)[0]]
    v_palm = before[3]
    assert v_palm == pytest.approx(a * jp.t, rel=1e-9)
    v_ball_before, v_ball_after = v_palm + before[1], v_palm + after[1]
    assert v_ball_after - v_palm == pytest.approx(-lam * (v_ball_before - v_palm), rel=1e-12)
    assert after[1] ** 2 <= before[1] ** 2  # relative kinetic energy does not rise


def test_palm_ambiguity_at_u_equal_minus_g_is_reported():
    sol = simulate_palm_ball(lambda t, x: [-G], 0.3)
    assert sol.ambiguities, "the u = -g, x = xdot = 0 ambiguity must be reported"
    amb = sol.ambiguities[0]
    assert amb.t == 0.0 and amb.mode == GRASP and "flow priority" in amb.rule
    assert sol.final_mode == GRASP and sol.jumps == ()


@pytest.mark.parametrize(
    "profile, mode",
    [(lambda t, x: [-G - t], FLIGHT),       # jerk < 0: the palm falls away
     (lambda t, x: [-G - t * t], FLIGHT),   # zero jerk, snap < 0
     (lambda t, x: [-G + t], GRASP)],       # jerk > 0: contact holds
)
def test_palm_higher_derivatives_decide(profile, mode):
    sol = simulate_palm_ball(profile, 0.3)
    assert sol.ambiguities == ()
    assert sol.final_mode == mode


def test_invalid_parameters_name_the_field():
    with pytest.raises(ValueError, match="^restitution"):
        simulate_ground_ball(0.5, 1.5)
    with pytest.raises(ValueError, match="^height"):
        simulate_ground_ball(-1.0, 0.5)
    with pytest.raises(ValueError, match="^gravity"):
        simulate_ground_ball(0.5, 0.5, gravity=0.0)


@pytest.mark.parametrize("lam", [0.3, 0.8, 0.95])
def test_closed_form_stops_where_the_impacts_stop_moving(lam):
    # Asking for a million impacts lists only those a float time can tell apart: the list
    # ends within round-off of the Zeno time, its times strictly increase, and the
    # simulated run (which stops at the Zeno point) has no more impacts than it lists.
    cf = ground_ball_closed_form(0.5, lam, G, 1_000_000)
    n = len(cf.impact_times)
    assert 10 < n < 2000
    assert np.all(np.diff(cf.impact_times) > 0)
    assert cf.impact_times[-1] == pytest.approx(cf.zeno_time, rel=1e-14)
    assert len(cf.apex_heights) == n
    sol = simulate_ground_ball(0.5, lam, G, bounces=1_000_000)
    assert len(impact_times(sol)) <= n


@pytest.mark.parametrize("kwargs, field", [
    ({"bounces": 10**20}, "bounces"), ({"bounces": 2.5}, "bounces"), ({"bounces": True}, "bounces"),
    ({"bounces": -1}, "bounces"), ({"height": float("nan")}, "height"), ({"height": 0.0}, "height"),
    ({"restitution": 1.0}, "restitution"), ({"gravity": float("inf")}, "gravity"),
    ({"restitution": "0.8"}, "restitution"),
])
def test_closed_form_rejects_bad_arguments(kwargs, field):
    args = {"height": 0.5, "restitution": 0.8, "gravity": G, "bounces": 3, **kwargs}
    with pytest.raises(ValueError, match=rf"^{field}: ") as exc:
        ground_ball_closed_form(**args)
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize("call, field", [
    (lambda: simulate_ground_ball(bounces=10**20), "bounces"),
    (lambda: simulate_ground_ball(t_final=float("nan")), "t_final"),
    (lambda: simulate_ground_ball(sample_dt=0.0), "sample_dt"),
    (lambda: simulate_palm_ball(lambda t, x: [0.0], -1.0), "t_final"),
    (lambda: simulate_palm_ball(lambda t, x: [0.0], 1.0, max_jumps=1.5), "max_jumps"),
    (lambda: simulate_palm_ball(lambda t, x: [0.0], 1.0, settle_speed=-1.0), "settle_speed"),
])
def test_ball_simulations_reject_bad_arguments(call, field):
    with pytest.raises(ValueError, match=rf"^{field}: "):
        call()
