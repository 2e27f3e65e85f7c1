import math

import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st

from nonprehensile.model import (
    COMBINATIONS, MODE_OF, Params, active_combinations, classify, contact_dynamics,
    flat_rest_state, grasp_normal_forces, make_state, state_derivative,
)
from nonprehensile.model.dynamics import GAP_TOL, VEL_TOL

from model_test_helpers import one_corner_state, rel_close
from reference.contact import palm_frame_contact_dynamics, world_frame_contact_dynamics

P = Params()


# ---------------------------------------------------------------- analytic figures (docs/model.md)

def test_tipping_threshold_value(p):
    # Closed form from the thesis's numbers, not from Params: a flat block on a horizontal palm
    # accelerating at a along +x. Forces on the block: total (m a, m g); moments about the
    # COM, corners at (∓l_o, -w_o): l_o (N_B - N_A) + w_o (m a) = 0, so
    # N_A = m (g l_o + a w_o) / (2 l_o), N_B = m (g l_o - a w_o) / (2 l_o); B unloads at a = g l_o / w_o.
    m, l_o, w_o = 0.075, 0.0255, 0.0225
    g = 9.81 * math.sin(math.radians(23.0))
    a_tip = g * l_o / w_o
    assert math.isclose(a_tip, 4.344, abs_tol=5e-4)
    z = flat_rest_state(p)
    for a in (0.0, 1.0, 0.5 * a_tip, 0.99 * a_tip, -2.0):
        sol = contact_dynamics(p, z, (a, 0.0, 0.0), "FF")
        assert sol.consistent
        np.testing.assert_allclose(sol.qdd_o, 0.0, atol=1e-12)  # it moves with the palm
        (fa, na), (fb, nb) = sol.forces["A"], sol.forces["B"]
        assert math.isclose(fa + fb, m * a, rel_tol=1e-9, abs_tol=1e-12)
        assert math.isclose(na, m * (g * l_o + a * w_o) / (2 * l_o), rel_tol=1e-9)
        assert math.isclose(nb, m * (g * l_o - a * w_o) / (2 * l_o), rel_tol=1e-9)
    # the model's own switch sits at the closed form
    assert active_combinations(p, z, (a_tip * (1 - 1e-6), 0.0, 0.0)) == ["FF"]
    assert active_combinations(p, z, (a_tip * (1 + 1e-6), 0.0, 0.0)) == ["FN"]


@pytest.mark.parametrize("u, expected", [
    ((4.3, 0.0, 0.0), ["FF"]),
    ((4.4, 0.0, 0.0), ["FN"]),      # tips counterclockwise about A (the left corner)
    ((-4.4, 0.0, 0.0), ["NF"]),     # mirror image: clockwise about B
    ((0.0, -3.9, 0.0), ["NN"]),     # palm falls faster than in-plane gravity
    ((0.0, 0.0, 0.0), ["FF"]),
])
def test_flat_object_on_horizontal_palm(p, u, expected):
    z = flat_rest_state(p)
    assert active_combinations(p, z, u) == expected


def test_tipping_is_counterclockwise_about_A(p):
    z = flat_rest_state(p)
    sol = contact_dynamics(p, z, (4.4, 0.0, 0.0), "FN")
    assert sol.consistent
    assert sol.qdd_o[2] > 0  # counterclockwise
    assert sol.forces["B"] == (0.0, 0.0) and sol.forces["A"][1] > 0


def test_threshold_bisection(p):
    z = flat_rest_state(p)
    lo, hi = 4.0, 5.0
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        if active_combinations(p, z, (mid, 0, 0)) == ["FF"]:
            lo = mid
        else:
            hi = mid
    assert math.isclose(lo, p.g * p.l_o / p.w_o, rel_tol=1e-6)
    assert lo < p.mu * p.g  # tips before it could slide


def test_grasp_normals_match_erratum_formula(p):
    z = flat_rest_state(p)
    u = (2.0, 1.0, 30.0)
    sol = contact_dynamics(p, z, u, "FF")
    f, N = sol.total_force
    NA, NB = grasp_normal_forces(p, f, N, u[2])
    assert math.isclose(sol.forces["A"][1], NA, rel_tol=1e-9)
    assert math.isclose(sol.forces["B"][1], NB, rel_tol=1e-9)
    # the COM sits y_o above the palm origin: the Euler term -θ̈_m y_o enters the tangential force
    assert math.isclose(f, p.m * (2.0 - 30.0 * z[1]), rel_tol=1e-9)
    assert math.isclose(N, p.m * (p.g + 1.0), rel_tol=1e-9)


def test_ll_example_on_rotating_palm(p):
    th = -0.3
    z = flat_rest_state(p, q_m=(0.0, 0.0, th))
    u = (12 * math.cos(th), 12 * math.sin(th), 150.0)
    assert active_combinations(p, z, u) == ["LL"]
    sol = contact_dynamics(p, z, u, "LL")
    assert sol.qdd_o[0] < 0 and sol.forces["A"][1] > 0 and sol.forces["B"][1] > 0
    # mirror: RR
    z = flat_rest_state(p, q_m=(0.0, 0.0, -th))
    assert active_combinations(p, z, (-12 * math.cos(-th), -12 * math.sin(-th), -150.0)) == ["RR"]


@settings(max_examples=150, deadline=None)
@given(st.floats(-1.5, 1.5), st.floats(-40, 40), st.floats(-40, 40), st.floats(-1, 1),
       st.floats(-0.05, 0.05))
def test_no_two_point_slide_on_non_rotating_palm(th_m, ux, uy, slip, x_o):
    # μ w_o / l_o = 1.32 > 1: the block always tips before it slides flat
    z = flat_rest_state(P, x_o=x_o, q_m=(0.0, 0.0, th_m), qd_o=(slip, 0.0, 0.0), qd_m=(0.2, -0.1, 0.0))
    act = active_combinations(P, z, (ux, uy, 0.0))
    assert "LL" not in act and "RR" not in act


def test_ll_possible_with_small_friction():
    p = Params(mu=0.5)  # μ w_o / l_o < 1
    z = flat_rest_state(p, qd_o=(-0.1, 0.0, 0.0))
    assert active_combinations(p, z, (1.0, 0.0, 0.0)) == ["LL"]


def test_unknown_combination_rejected(p):
    with pytest.raises(ValueError, match="^combination:"):
        contact_dynamics(p, flat_rest_state(p), (0, 0, 0), "FL")


def test_free_flight_is_ballistic(p):
    z = make_state((0.0, 0.2, 0.4), (0.1, 0.2, 3.0), (0.1, 0.0, 0.3), (0.2, 0.1, -1.0))
    sol = contact_dynamics(p, z, (3.0, -2.0, 5.0), "NN")
    assert np.allclose(sol.object_accel_world, (0.0, -p.g, 0.0), atol=1e-12)
    assert sol.consistent


# ------------------------------------------------------------------- property tests

def _generic(draw_th, thd, slip, palm, u):
    return one_corner_state(P, draw_th, thd, slip, palm), np.asarray(u)


states = st.tuples(
    st.floats(-0.9, 0.9).filter(lambda t: abs(t) > 1e-3),
    st.floats(-5, 5), st.floats(-1, 1),
    st.lists(st.floats(-1, 1), min_size=6, max_size=6),
    st.tuples(st.floats(-15, 15), st.floats(-15, 15), st.floats(-100, 100)),
)


@settings(max_examples=200, deadline=None)
@given(states, st.sampled_from(COMBINATIONS))
def test_product_agrees_with_both_references(s, comb):
    """The compiled solve (contact_dynamics, state_derivative) against the world-frame and
    the full palm-frame reference formulations (tests/reference): accelerations, forces,
    margins and consistency."""
    z, u = _generic(*s)
    a = contact_dynamics(P, z, u, comb)
    w = world_frame_contact_dynamics(P, z, u, comb)
    b = palm_frame_contact_dynamics(P, z, u, comb)
    c = state_derivative(P, z, u, comb)
    assume(not w.singular and not b.singular and not a.singular)
    for ref in (w, b):
        assert rel_close(a.qdd_o, ref.qdd_o)
        assert rel_close(a.object_accel_world, ref.object_accel_world)
        for k in "AB":
            assert rel_close(a.forces[k], ref.forces[k])
        assert a.geometric == ref.geometric
        assert sorted(a.margins) == sorted(ref.margins)
        for name, v in a.margins.items():
            assert rel_close(v, ref.margins[name])
    assert rel_close(a.qdd_o, c[3:6])
    assert a.consistent == w.consistent == b.consistent


@settings(max_examples=200, deadline=None)
@given(st.floats(-1.5, 1.5), st.floats(-3, 3), st.floats(-0.5, 0.5),
       st.tuples(st.floats(-15, 15), st.floats(-15, 15), st.floats(-100, 100)),
       st.sampled_from(COMBINATIONS))
def test_agree_on_flat_states(th_m, om, slip, u, comb):
    z = flat_rest_state(P, x_o=0.01, q_m=(0.0, 0.0, th_m), qd_o=(slip, 0.0, 0.0), qd_m=(0.3, -0.2, om))
    a = contact_dynamics(P, z, u, comb)
    for ref in (world_frame_contact_dynamics(P, z, u, comb), palm_frame_contact_dynamics(P, z, u, comb)):
        assert rel_close(a.qdd_o, ref.qdd_o)
        assert rel_close(a.object_accel_world, ref.object_accel_world)
    assert rel_close(a.qdd_o, state_derivative(P, z, u, comb)[3:6])


@settings(max_examples=300, deadline=None)
@given(states)
def test_classification_and_inequalities(s):
    z, u = _generic(*s)
    cl = classify(P, z, u)
    assert list(cl.combinations) == active_combinations(P, z, u)
    assert cl.status == {0: "none", 1: "unique"}.get(len(cl.combinations), "several")
    if cl.status != "unique":
        with pytest.raises(ValueError):
            cl.combination
    for comb in cl.combinations:
        sol = contact_dynamics(P, z, u, comb)
        assert sol.consistent and sol.geometric
        tol = 1e-7
        for k, letter in zip("AB", comb):
            f, N = sol.forces[k]
            if letter == "N":
                assert (f, N) == (0.0, 0.0)
            else:
                assert N >= -tol
                if letter == "F":
                    assert abs(f) <= P.mu * N + tol
                else:
                    assert math.isclose(f, (P.mu if letter == "L" else -P.mu) * N, rel_tol=1e-12, abs_tol=1e-15)


@settings(max_examples=200, deadline=None)
@given(st.floats(-1.2, 1.2), st.floats(-2, 2),
       st.tuples(st.floats(-12, 12), st.floats(-12, 12), st.floats(-60, 60)))
def test_flat_rest_generic_is_unique(th_m, om, u):
    # A flat object at rest relative to the palm: generically exactly one combination.
    z = flat_rest_state(P, q_m=(0.0, 0.0, th_m), qd_m=(0.0, 0.0, om))
    cl = classify(P, z, u)
    assert len(cl.possible) == 10
    assert cl.status == "unique", cl


def test_painleve_cases_are_reported_not_hidden():
    rng = np.random.default_rng(7)
    status = {"none": 0, "several": 0, "unique": 0}
    for _ in range(400):
        th = rng.uniform(-0.9, 0.9)
        z = one_corner_state(P, th, rng.uniform(-5, 5), rng.choice([-1, 1]) * rng.uniform(0.01, 1),
                             tuple(rng.uniform(-1, 1, 6)))
        u = rng.uniform(-10, 10, 3) * (1, 1, 10)
        status[classify(P, z, u).status] += 1
    # μ = 1.5: a sliding corner is Painlevé-inconsistent over part of its state space
    assert status["none"] > 0 and status["several"] > 0 and status["unique"] > 200


def test_boundary_u_equals_minus_g_is_several(p):
    z = flat_rest_state(p)
    cl = classify(p, z, (0.0, -p.g, 0.0))
    assert cl.status == "several" and "NN" in cl.combinations and "FF" in cl.combinations


def test_fixed_geometry_required(p):
    z = flat_rest_state(p)
    z[1] += 10 * GAP_TOL
    assert active_combinations(p, z, (0, 0, 0)) == ["NN"]
    z = flat_rest_state(p, qd_o=(10 * VEL_TOL, 0, 0))
    assert "FF" not in active_combinations(p, z, (0, 0, 0))


def test_modes_cover_all():
    assert set(MODE_OF) == set(COMBINATIONS)
    assert [MODE_OF[c] for c in ("FF", "LL", "FN", "LN", "NN")] == ["grasp", "slide", "roll", "slide-roll", "free-flight"]
