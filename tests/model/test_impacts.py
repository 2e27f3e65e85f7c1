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


def _corner_speeds(z):
    """The corners' speeds relative to the palm, from the body's rigid motion (NumPy)."""
    th, w = float(z[2]), float(z[5])
    out = []
    for c in role_corners_body(P, th):
        rho = rotation(th) @ np.asarray(c)
        out.append(math.hypot(z[3] - w * rho[1], z[4] + w * rho[0]))
    return out


def test_a_rocking_block_is_put_down_at_the_rest_speed_and_not_before():
    """Tilted 0.3 rad on corner A on a level palm at rest and let go, the block rolls down;
    each plastic impact makes it pivot on the corner that hit, so it rocks from corner to
    corner ever more slowly.  The resting rule ends the chain: the first impact after which
    both corners touch and move slower than REST_SPEED puts it down at rest (FF), in a few
    jumps and no Zeno run, the compiled and the Python paths alike; every earlier impact
    leaves a corner faster than that (the reference impact says so), and none adds energy."""
    from nonprehensile.hybrid import PiecewiseConstantInput
    from nonprehensile.model.constants import REST_SPEED
    from nonprehensile.model.simulator import simulate

    th = 0.3
    flat = flat_rest_state(P)
    a = np.asarray(role_corners_body(P, 0.0)[0])  # corner A in the body frame
    corner = flat[Q_O][:2] + a  # where A rests on the palm
    q = corner - rotation(th) @ a  # the COM, turned by th about A
    z0 = make_state(q_o=(q[0], q[1], th))
    runs = [simulate(P, z0, PiecewiseConstantInput([0.0], [[0.0, 0.0, 0.0]]), 2.0, combination="FN", face=0,
                     fast=fast) for fast in (True, False)]
    for r in runs:
        assert str(r.termination) == "end time reached"
        assert [e.target for e in r.events][-1] == "FF"
        assert 3 <= len(r.events) <= 20
    assert [(e.source, e.target) for e in runs[0].events] == [(e.source, e.target) for e in runs[1].events]
    traj = runs[0]
    t = np.asarray(traj.t)
    for k, e in enumerate(traj.events):
        at = np.flatnonzero(t == e.t)
        zb, za = np.asarray(traj.z[at[0]]), np.asarray(traj.z[at[-1]])
        assert e.impact
        assert relative_kinetic_energy(P, za) <= relative_kinetic_energy(P, zb) * (1 + 1e-12) + 1e-15
        ref = reference_impact(P, zb)
        fastest = min(max(_corner_speeds(np.concatenate([zb[:3], vel, zb[6:]]))) for vel, _ in ref.values())
        if k < len(traj.events) - 1:
            assert fastest > REST_SPEED, (k, fastest)  # not put down: it rocks on
        else:
            assert fastest <= REST_SPEED and not np.any(za[QD_O]), (k, fastest)  # put down at rest
    assert np.all(np.abs(np.asarray(traj.z[-1])[QD_O]) < 1e-12)  # and stays at rest
