"""States that match their labels: the projection onto a combination's constraints, and a
block that rocks to rest staying exactly at rest over a long horizon (issue 7, item 6)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from nonprehensile.model import (
    GAP_TOL, VEL_TOL, Params, corner_positions_palm, corner_state, relative_kinetic_energy,
)
from nonprehensile.model.modes import constraint_residuals, project_state
from nonprehensile.model.scenarios import load_scenario
from nonprehensile.model.simulator import simulate
from nonprehensile.model.state import flat_rest_state

from model_test_helpers import one_corner_state

P = Params()


@pytest.mark.parametrize("name", ["tip-over", "roll-back"])
@pytest.mark.parametrize("fast", [True, False], ids=["compiled", "reference"])
def test_rocked_to_rest_stays_at_rest_for_10_s(name, fast):
    # Before the projection the last rocking impact left corner A separating at 5.6e-7 m/s
    # (below VEL_TOL, so labelled FF) and after 10 s A was 5.6 µm up, theta_o -1.1e-4 rad.
    sc = load_scenario(name)
    traj = simulate(sc.model_params, sc.initial_state(), sc.palm_input, 10.0, fast=fast)
    assert traj.termination.name == "END_TIME"
    assert traj.final_combination == "FF"
    z = traj.final_state
    cs = corner_state(sc.model_params, z)
    assert abs(cs["gap_A"]) <= 1e-9 and abs(cs["gap_B"]) <= 1e-9
    assert np.abs(z[3:6]).max() <= 1e-9      # at rest relative to the palm
    assert abs(z[2]) <= 1e-9                 # flat
    # every FF sample after the last impact is flat at rest too
    k = int(np.flatnonzero(np.array(traj.combinations) != "FF")[-1]) + 1
    assert np.abs(traj.z[k:, 3:6]).max() <= 1e-9 and np.abs(traj.z[k:, 2]).max() <= 1e-9


def _perturbed(z, comb, rng):
    """``z`` moved within the acceptance tolerances of ``comb`` (gaps, corner speeds)."""
    for _ in range(200):
        zz = z.copy()
        zz[1] += rng.uniform(-0.4, 0.4) * GAP_TOL
        zz[2] += rng.uniform(-0.4, 0.4) * GAP_TOL / (2 * P.l_o)
        zz[3:6] += rng.uniform(-0.2, 0.2, 3) * VEL_TOL * np.array([1.0, 1.0, 1.0 / P.l_o])
        try:
            project_state(P, zz, comb)
        except ValueError:
            continue
        return zz
    raise AssertionError("no perturbed state within the tolerances")


def _check_projection(z, comb, face=None):
    zp = project_state(P, z, comb, face)
    res = constraint_residuals(P, zp, comb, face)
    assert max(abs(v) for v in res.values()) <= 1e-12, res         # exact to round-off
    assert relative_kinetic_energy(P, zp) <= relative_kinetic_energy(P, z) * (1 + 1e-12) + 1e-30
    assert np.array_equal(zp[6:], z[6:])                           # the palm is not touched
    assert zp[0] == z[0]                                           # nor the position along it
    before = constraint_residuals(P, z, comb, face)
    # the projection moves the constrained quantities by what it accepted, no more
    for k, v in before.items():
        if k.startswith("gap"):
            assert abs(v) <= GAP_TOL
        elif k != "qd":
            assert abs(v) <= VEL_TOL
    moved = corner_state(P, zp, face)
    orig = corner_state(P, z, face)
    for key in ("gap_A", "gap_B"):
        assert abs(moved[key] - orig[key]) <= 2 * GAP_TOL + 1e-15
    for key in ("slip_vel_A", "normal_vel_A", "slip_vel_B", "normal_vel_B"):
        assert abs(moved[key] - orig[key]) <= 4 * VEL_TOL
    return zp


@pytest.mark.parametrize("comb, qd_keep", [("FF", (0, 0, 0)), ("LL", (1, 0, 0)), ("RR", (1, 0, 0))])
def test_two_contacts_lie_flat(comb, qd_keep):
    rng = np.random.default_rng(1)
    base = flat_rest_state(P, x_o=0.01, qd_o=(-0.3 if comb == "LL" else 0.3 if comb == "RR" else 0.0, 0, 0))
    for _ in range(20):
        z = _perturbed(base, comb, rng)
        zp = _check_projection(z, comb)
        assert zp[2] == 0.0 and zp[1] == P.w_m + P.w_o
        np.testing.assert_array_equal(zp[3:6] * (1 - np.array(qd_keep)), 0.0)
        if comb != "FF":
            assert zp[3] == z[3]        # sliding keeps its slip speed


@settings(max_examples=150, deadline=None)
@given(st.floats(-0.75, 0.75).filter(lambda t: abs(t) > 1e-2), st.floats(-5, 5), st.floats(0.01, 1),
       st.lists(st.floats(-1, 1), min_size=3, max_size=3), st.sampled_from("FLR"))
def test_one_contact_projection_is_the_closest_state_in_energy(th, thd, slip, dv, letter):
    # One corner on the palm (A for th > 0, B otherwise), moved within the tolerances.
    i = 0 if th > 0 else 1
    comb = (letter + "N") if i == 0 else ("N" + letter)
    z = one_corner_state(P, th, thd, 0.0 if letter == "F" else (-slip if letter == "L" else slip))
    z[1] += 0.5 * GAP_TOL * dv[0]
    z[4] += 0.5 * VEL_TOL * dv[1]
    if letter == "F":
        z[3] += 0.5 * VEL_TOL * dv[2]
    zp = _check_projection(z, comb)
    # Optimal in the kinetic-energy metric W = diag(m, m, I_o): the change is W-orthogonal
    # to every velocity that meets the constraints (null space of the rows, found by SVD).
    rho = corner_positions_palm(P, zp)[i] - zp[0:2]
    rows = [[0.0, 1.0, rho[0]]] + ([[1.0, 0.0, -rho[1]]] if letter == "F" else [])
    _, sv, vt = np.linalg.svd(np.array(rows))
    null = vt[len(rows):]
    W = np.array([P.m, P.m, P.I_o])
    dq = zp[3:6] - z[3:6]
    tol = 1e-9 * np.sqrt(np.sum(W * dq ** 2) * np.max(W)) + 1e-15 * np.max(W) * (1 + np.abs(z[3:6]).max())
    for n in null:
        assert abs(float(np.sum(W * dq * n))) <= tol
    assert np.all(np.abs(np.array(rows) @ zp[3:6]) <= 1e-12)


def test_projection_refuses_a_state_off_its_combination():
    z = flat_rest_state(P)
    z[1] += 1.0  # 1 m above the palm
    with pytest.raises(ValueError, match=r"^z: not in combination FF"):
        project_state(P, z, "FF")
    with pytest.raises(ValueError, match=r"^combination: "):
        project_state(P, flat_rest_state(P), "XX")
