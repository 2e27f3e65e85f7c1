import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from nonprehensile.model.dynamics import VEL_TOL
from nonprehensile.model import (
    COMBINATIONS, GUARD_KINDS, Params, active_combinations, flat_rest_state, guards,
)

from model_test_helpers import one_corner_state

P = Params()


@pytest.mark.parametrize("comb", COMBINATIONS)
def test_guard_structure(comb):
    gs = guards(P, comb)
    assert gs
    for g in gs:
        assert g.direction == -1 and g.kind in GUARD_KINDS and g.source == comb
        assert all(t in COMBINATIONS for t in g.targets)
        assert g.impact == (g.kind in ("impact", "flip"))
    if comb != "NN":
        assert any(g.kind == "separation" and "NN" in g.targets for g in gs)


def test_separation_guard_crosses_at_tipping_threshold(p):
    z = flat_rest_state(p)
    g = {x.name: x for x in guards(p, "FF")}["separation_B"]
    a_star = p.g * p.l_o / p.w_o
    assert g(z, (a_star - 0.01, 0, 0)) > 0 > g(z, (a_star + 0.01, 0, 0))
    assert g.targets == ("FN",)


def test_slip_guard_direction(p):
    # horizontal palm, object flat: in FN the friction at A is +x when the palm pushes +x;
    # the slip-left guard mu N - f shrinks as the push grows.
    gs = {x.name: x for x in guards(p, "FF")}
    z = flat_rest_state(p)
    assert gs["slip_onset_AB_left"](z, (2.0, 0, 0)) < gs["slip_onset_AB_left"](z, (1.0, 0, 0))
    assert gs["slip_onset_AB_left"].targets == ("LL",) and gs["slip_onset_AB_right"].targets == ("RR",)


def test_stick_and_impact_guards(p):
    z = one_corner_state(p, 0.3, 1.0, -0.2)   # A sliding left
    gs = {x.name: x for x in guards(p, "LN")}
    assert gs["stick_A"](z, (0, 0, 0)) == pytest.approx(0.2)
    assert gs["stick_A"].targets == ("FN",)
    assert gs["impact_B"](z, (0, 0, 0)) == pytest.approx(2 * p.l_o * math.sin(0.3))
    assert gs["impact_B"].impact
    assert gs["roll_over_A"](z, (0, 0, 0)) == pytest.approx(math.pi / 2 - 0.3)


def test_palm_end(p):
    z = flat_rest_state(p, x_o=p.l_m - p.l_o - 0.001)
    g = {x.name: x for x in guards(p, "FF")}["palm_end_B"]
    assert g(z, (0, 0, 0)) == pytest.approx(0.001)


@settings(max_examples=200, deadline=None)
@given(st.floats(-0.9, 0.9).filter(lambda t: abs(t) > 1e-3), st.floats(-5, 5), st.floats(-1, 1),
       st.lists(st.floats(-1, 1), min_size=6, max_size=6),
       st.tuples(st.floats(-15, 15), st.floats(-15, 15), st.floats(-100, 100)))
def test_guards_nonnegative_while_consistent(th, thd, slip, palm, u):
    z = one_corner_state(P, th, thd, slip, palm)
    for comb in active_combinations(P, z, u):
        for g in guards(P, comb):
            if g.kind in ("palm-end",):
                continue
            # A sliding corner counts as sticking within VEL_TOL of zero slip speed, so a
            # consistent stick guard may read down to -VEL_TOL; force guards to -1e-7.
            bound = VEL_TOL if g.kind == "stick" else 1e-7
            assert g(z, u) >= -bound, (comb, g.name)


@settings(max_examples=100, deadline=None)
@given(st.floats(-1.2, 1.2), st.tuples(st.floats(-12, 12), st.floats(-12, 12), st.floats(-60, 60)))
def test_guards_nonnegative_flat(th_m, u):
    z = flat_rest_state(P, q_m=(0, 0, th_m))
    for comb in active_combinations(P, z, u):
        for g in guards(P, comb):
            # A sliding corner counts as sticking within VEL_TOL of zero slip speed, so a
            # consistent stick guard may read down to -VEL_TOL; force guards to -1e-7.
            bound = VEL_TOL if g.kind == "stick" else 1e-7
            assert g(z, u) >= -bound, (comb, g.name)
