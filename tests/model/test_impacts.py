import math

import numpy as np
from hypothesis import given, settings, strategies as st

from nonprehensile.model import (
    Params, active_combinations, flat_rest_state, impact, make_state, relative_kinetic_energy,
    role_corners_body, rotation,
)
from nonprehensile.model.dynamics import corner_state
from nonprehensile.model.layout import PALM, Q_O, QD_O

from model_test_helpers import rel_close
from reference.impact import reference_impact

P = Params()


def _against_reference(res, z):
    """The compiled impact against the list-based reference: the same admissible patterns,
    post-impact velocities and impulses to 1e-9."""
    ref = reference_impact(P, z)
    assert tuple(ref) == res.admissible
    (vel, (pa, pb)) = ref[res.combination]
    assert rel_close(res.z_plus[QD_O], vel)
    if res.combination == "FF":  # only the totals are determined (the split divides by N_A + N_B)
        assert rel_close(np.add(res.impulses["A"], res.impulses["B"]), np.add(pa, pb))
    else:
        assert rel_close(res.impulses["A"], pa) and rel_close(res.impulses["B"], pb)


def _check(res, z):
    mu = P.mu
    cs = corner_state(P, res.z_plus)
    _against_reference(res, z)
    scale = 1.0 + float(np.abs(np.asarray(z)[QD_O]).max())
    assert res.energy_after <= res.energy_before * (1 + 1e-12) + 1e-15
    assert math.isclose(res.energy_after, relative_kinetic_energy(P, res.z_plus))
    assert np.array_equal(res.z_plus[Q_O], np.asarray(z)[Q_O])
    assert np.array_equal(res.z_plus[PALM], np.asarray(z)[PALM])
    comb = res.combination
    for k, letter in zip("AB", comb):
        Pt, Pn = res.impulses[k]
        if letter == "N":
            assert (Pt, Pn) == (0.0, 0.0)
            continue
        assert abs(cs[f"normal_vel_{k}"]) <= 1e-9 * scale
        assert Pn >= -1e-9 * P.m * scale
        if letter == "F" and comb != "FF":
            assert abs(Pt) <= mu * Pn + 1e-9 * P.m * scale
            assert abs(cs[f"slip_vel_{k}"]) <= 1e-9 * scale
        elif letter in "LR":
            assert math.isclose(Pt, (mu if letter == "L" else -mu) * Pn, rel_tol=1e-9, abs_tol=1e-15)
            v = cs[f"slip_vel_{k}"]
            assert (v <= 1e-9 * scale) if letter == "L" else (v >= -1e-9 * scale)
    if comb == "FF":
        f = res.impulses["A"][0] + res.impulses["B"][0]
        N = res.impulses["A"][1] + res.impulses["B"][1]
        assert abs(f) <= mu * N + 1e-9 * P.m * scale
    # no corner ends up moving into the palm
    for k in "AB":
        if abs(corner_state(P, res.z_plus)[f"gap_{k}"]) < 1e-9:
            assert cs[f"normal_vel_{k}"] >= -1e-9 * scale


@settings(max_examples=300, deadline=None)
@given(st.floats(-0.9, 0.9).filter(lambda t: abs(t) > 1e-3), st.floats(-2, 2), st.floats(-2, 2),
       st.floats(-20, 20), st.lists(st.floats(-1, 1), min_size=6, max_size=6))
def test_single_corner_landing(th, vx, vy, thd, palm):
    i = 0 if th > 0 else 1
    rho = rotation(th) @ role_corners_body(P, th)[i]
    z = make_state((0.01, P.w_m - rho[1], th), (vx, vy, thd), palm[:3], palm[3:])
    res = impact(P, z)
    _check(res, z)


@settings(max_examples=200, deadline=None)
@given(st.floats(-2, 2), st.floats(-2, 0), st.floats(-20, 20))
def test_flat_landing(vx, vy, thd):
    z = flat_rest_state(P, qd_o=(vx, vy, thd))
    _check(impact(P, z), z)


def test_straight_landing_sticks(p):
    res = impact(p, flat_rest_state(p, qd_o=(0.0, -0.5, 0.0)))
    assert res.combination == "FF" and res.energy_after < 1e-20
    assert "FF" in res.candidates and active_combinations(p, res.z_plus, (0, 0, 0)) == ["FF"]


def test_low_friction_landing_slides():
    p = Params(mu=0.1)
    res = impact(p, flat_rest_state(p, qd_o=(1.0, -0.5, 0.0)))
    assert res.combination == "RR"
    assert res.z_plus[3] > 0 and abs(res.z_plus[4]) < 1e-12


def test_separating_corner_gets_no_impulse(p):
    th = 0.3
    rho = rotation(th) @ role_corners_body(p, th)[0]
    # corner A moving away from the palm
    z = make_state((0.0, p.w_m - rho[1], th), (0.0, 0.5, 0.0))
    res = impact(p, z)
    assert res.combination == "NN" and res.energy_after == res.energy_before
