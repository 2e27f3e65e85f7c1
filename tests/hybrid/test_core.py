"""The generic hybrid core: analytic flows, jumps, guard directions, event precision."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from nonprehensile.hybrid import (
    Guard,
    HybridSystem,
    Mode,
    PiecewiseConstantInput,
    Priority,
    Termination,
    simulate,
)


def one_mode(flow, guards=(), flow_set=(), priority=Priority.JUMP):
    return HybridSystem.from_modes(Mode("q", flow, guards=guards, flow_set=flow_set), priority=priority)


def test_analytic_flow_x_equals_2t():
    sys = one_mode(lambda t, x, u: np.array([2.0]))
    sol = simulate(sys, "q", [0.0], 3.0)
    assert sol.termination is Termination.END_TIME
    np.testing.assert_allclose(sol.x[:, 0], 2.0 * sol.t, atol=1e-12)
    assert sol.final_time == pytest.approx(3.0)
    assert sol.jumps == ()


def test_time_varying_flow_matches_closed_form():
    sys = one_mode(lambda t, x, u: np.array([np.cos(t)]))
    sol = simulate(sys, "q", [0.0], 2.0)
    np.testing.assert_allclose(sol.x[:, 0], np.sin(sol.t), atol=1e-9)


def test_jumps_only_counter_hits_cap_without_time_passing():
    # x ↦ x + 1 at every jump, empty flow set: a discrete-time system (C = ∅, D = everything).
    guard = Guard("tick", lambda t, x, u: -1.0, lambda t, x, u: ("q", x + 1.0))
    sys = one_mode(lambda t, x, u: np.zeros(1), guards=(guard,), flow_set=(lambda t, x, u: -1.0,))
    sol = simulate(sys, "q", [0.0], 1.0, max_jumps=5, zeno_jumps=100)
    assert sol.termination is Termination.JUMP_CAP
    assert len(sol.jumps) == 5
    assert sol.final_state[0] == 5.0
    assert np.all(sol.t == 0.0)
    assert sol.j.tolist() == [0, 1, 2, 3, 4, 5]


def test_jumps_only_zeno_when_jumps_pile_up():
    guard = Guard("tick", lambda t, x, u: -1.0, lambda t, x, u: ("q", x + 1.0))
    sys = one_mode(lambda t, x, u: np.zeros(1), guards=(guard,), flow_set=(lambda t, x, u: -1.0,))
    sol = simulate(sys, "q", [0.0], 1.0, max_jumps=10_000)
    assert sol.termination is Termination.ZENO
    assert len(sol.jumps) == 20


def test_guard_direction_wrong_way_does_not_fire():
    # x = t - 0.5 crosses zero upwards at t = 0.5.
    flow = lambda t, x, u: np.array([1.0])
    up = Guard("up", lambda t, x, u: x[0], lambda t, x, u: ("q", x - 10.0), direction=+1)
    # (x ↦ x − 10 sends the state back below the guard, so it fires once in the horizon.)
    down = Guard("down", lambda t, x, u: x[0], lambda t, x, u: ("q", x + 10.0), direction=-1)
    sol_up = simulate(one_mode(flow, (up,)), "q", [-0.5], 1.0)
    sol_down = simulate(one_mode(flow, (down,)), "q", [-0.5], 1.0)
    assert [jp.guard for jp in sol_up.jumps] == ["up"]
    assert sol_up.jumps[0].t == pytest.approx(0.5, abs=1e-9)
    assert sol_down.jumps == ()
    assert sol_down.termination is Termination.END_TIME


def test_two_guards_in_one_step_earlier_wins_and_both_located():
    # x = t: guards at t = 0.30 and t = 0.31, inside one (large) integration step.
    flow = lambda t, x, u: np.array([1.0])
    late = Guard("late", lambda t, x, u: 0.31 - x[0], lambda t, x, u: ("q", x))
    early = Guard("early", lambda t, x, u: 0.30 - x[0], lambda t, x, u: None)
    sys = HybridSystem.from_modes(Mode("q", flow, guards=(late, early)))
    sol = simulate(sys, "q", [0.0], 1.0, first_step=1.0, max_step=1.0, method="RK45")
    first = sol.jumps[0]
    assert first.guard == "early"
    assert first.t == pytest.approx(0.30, abs=1e-9)
    assert sol.termination is Termination.TERMINAL_EVENT
    (name, t_late), = first.competing
    assert name == "late" and t_late == pytest.approx(0.31, abs=1e-9)
    # There was only one step (from 0 to the event): both lay in it.
    assert np.count_nonzero(sol.t < 0.30 - 1e-6) == 1


def test_located_events_are_on_the_guard():
    # A guard nonlinear in the state AND the time, on a nonlinear flow: x' = -x, guard
    # x - e^-1 - 0.1 sin 5t, reset x = 1. Between jumps x = exp(-(t - t_k)), so the jump times
    # solve exp(-(t - t_k)) = e^-1 + 0.1 sin 5t, found here independently by brentq.
    def level(t, x, u=None):
        return x[0] - np.exp(-1.0) - 0.1 * np.sin(5.0 * t)

    g = Guard("g", level, lambda t, x, u: ("q", np.array([1.0])))
    sol = simulate(one_mode(lambda t, x, u: -x, (g,)), "q", [1.0], 4.0, max_jumps=3)
    expected, t_k = [], 0.0
    for _ in range(3):
        def h(t, t_k=t_k):
            return np.exp(-(t - t_k)) - np.exp(-1.0) - 0.1 * np.sin(5.0 * t)
        grid = np.linspace(t_k + 1e-6, t_k + 3.0, 30001)
        v = h(grid)
        i = np.flatnonzero(np.sign(v[1:]) != np.sign(v[:-1]))[0]  # the first crossing
        t_k = brentq(h, grid[i], grid[i + 1], xtol=1e-14)
        expected.append(t_k)
    assert len(sol.jumps) == 3
    np.testing.assert_allclose(sol.jump_times, expected, atol=1e-9)  # not at 1, 2, 3
    for jp in sol.jumps:
        k = np.flatnonzero(sol.j == jp.j)[-1]
        assert sol.t[k] == pytest.approx(jp.t, abs=1e-12)
        assert abs(level(sol.t[k], sol.x[k])) <= 1e-9


def test_same_inputs_same_result():
    g = Guard("g", lambda t, x, u: x[0], lambda t, x, u: ("q", np.array([1.0, -0.7 * x[1]])))
    sys = one_mode(lambda t, x, u: np.array([x[1], -9.81 + u[0]]), (g,))
    u = PiecewiseConstantInput([0.0, 0.3], [[0.0], [2.0]])
    a = simulate(sys, "q", [1.0, 0.0], 2.0, u)
    b = simulate(sys, "q", [1.0, 0.0], 2.0, u)
    assert np.array_equal(a.t, b.t) and np.array_equal(a.x, b.x)
    assert a.jumps == b.jumps


def test_breakpoint_jump_when_input_switches_into_jump_set():
    g = Guard("u<0", lambda t, x, u: u[0], lambda t, x, u: None)
    sys = one_mode(lambda t, x, u: np.array([u[0]]), (g,))
    u = PiecewiseConstantInput([0.0, 0.4], [[1.0], [-1.0]])
    sol = simulate(sys, "q", [0.0], 1.0, u)
    assert sol.termination is Termination.TERMINAL_EVENT
    assert sol.jumps[0].t == pytest.approx(0.4, abs=1e-12)
    assert sol.final_state[0] == pytest.approx(0.4, abs=1e-12)  # the flow used u=1 up to 0.4


def test_left_flow_set_without_guard_is_reported():
    sys = one_mode(lambda t, x, u: np.array([-1.0]), flow_set=(lambda t, x, u: x[0],))
    sol = simulate(sys, "q", [0.5], 2.0)
    assert sol.termination is Termination.LEFT_DOMAIN
    assert sol.final_time == pytest.approx(0.5, abs=1e-9)


def test_nan_state_is_a_termination_cause():
    sys = one_mode(lambda t, x, u: np.array([np.nan if t > 0.2 else 1.0]))
    sol = simulate(sys, "q", [0.0], 1.0, max_step=0.05)
    assert sol.termination is Termination.NAN_STATE
    assert sol.final_time < 1.0


def test_flow_priority_keeps_flowing_inside_c():
    # Guard crossed while still in C: FLOW priority flows on, JUMP priority jumps.
    g = Guard("half", lambda t, x, u: 0.5 - x[0], lambda t, x, u: None)
    c = (lambda t, x, u: 0.8 - x[0],)
    flow = lambda t, x, u: np.array([1.0])
    jump_first = simulate(one_mode(flow, (g,), c, Priority.JUMP), "q", [0.0], 2.0)
    flow_first = simulate(one_mode(flow, (g,), c, Priority.FLOW), "q", [0.0], 2.0)
    assert jump_first.jumps[0].t == pytest.approx(0.5, abs=1e-9)
    assert flow_first.jumps[0].t == pytest.approx(0.8, abs=1e-9)


def test_bad_initial_state_and_options():
    sys = one_mode(lambda t, x, u: np.array([1.0]))
    with pytest.raises(ValueError, match="x0"):
        simulate(sys, "q", [np.nan], 1.0)
    with pytest.raises(ValueError, match="method"):
        simulate(sys, "q", [0.0], 1.0, method="Euler")
    with pytest.raises(ValueError, match="mode"):
        simulate(sys, "nope", [0.0], 1.0)


def test_solution_is_immutable():
    sol = simulate(one_mode(lambda t, x, u: np.array([1.0])), "q", [0.0], 1.0)
    with pytest.raises(ValueError):
        sol.x[0, 0] = 3.0
    with pytest.raises(AttributeError):
        sol.termination = Termination.ZENO  # type: ignore[misc]


def test_a_guard_that_starts_a_hair_beyond_zero_is_watched_from_its_boundary():
    """A ball hops from a floor it starts 5e-12 below (the drift of a constraint the system held
    before the jump): up at 1 m/s, it lands at t = 2/9.81 s, within the integrator's first step
    (0.3 s: a smooth flow takes long steps).  Watched from its boundary (``boundary_tol`` above
    the drift) the landing is located; with the guard tolerance alone (1e-12) the guard starts
    on its jump side, the step ends there too, no sign change is seen, and the ball falls
    through the floor unseen."""
    g = 9.81
    floor = Guard("floor", lambda t, x, u: x[0], lambda t, x, u: None, direction=-1)
    sys = one_mode(lambda t, x, u: np.array([x[1], -g]), guards=(floor,))
    x0 = [-5e-12, 1.0]
    watched = simulate(sys, "q", x0, 0.5, guard_tol=1e-12, boundary_tol=1e-9, first_step=0.3)
    assert watched.termination is Termination.TERMINAL_EVENT
    assert watched.final_time == pytest.approx(2.0 / g, abs=1e-9)
    missed = simulate(sys, "q", x0, 0.5, guard_tol=1e-12, first_step=0.3)
    assert missed.termination is Termination.END_TIME and missed.final_state[0] < -0.1
    with pytest.raises(ValueError, match="boundary_tol"):
        simulate(sys, "q", x0, 0.5, boundary_tol=-1.0)
