"""Time-varying LQR along a planned segment: the Riccati integration against the algebraic
solution, the linearisation against the simulator, convergence from perturbed starts."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from nonprehensile.control.controllers import BalanceLQR
from nonprehensile.control.execute import closed_loop
from nonprehensile.control.tvlqr import (
    DEFAULT_SEGMENT_Q, DEFAULT_SEGMENT_R, TVLQR, SegmentCoordinates, linearize_along, riccati_backward,
)
from nonprehensile.hybrid import PiecewiseConstantInput
from nonprehensile.model import Params
from nonprehensile.model.simulator import simulate
from nonprehensile.planning.registry import plan as rrt_plan

P = Params()


@pytest.fixture(scope="module")
def slide_plan():
    return rrt_plan("slide-5cm", seed=0)


def test_riccati_on_a_time_invariant_reference_tends_to_the_care_solution():
    b = BalanceLQR.design(P)
    coords = SegmentCoordinates(P, "FN", 0, b.z_eq)
    A, B = linearize_along(coords, [coords.reduce(b.z_eq)], [[0.0, 0.0, 0.0]])
    Q, R = np.diag(DEFAULT_SEGMENT_Q), np.diag(DEFAULT_SEGMENT_R)
    care = scipy.linalg.solve_continuous_are(A[0], B[0], Q, R)
    errors = []
    for horizon in (0.1, 1.0, 20.0):
        t = np.array([0.0, horizon])
        S = riccati_backward(t, np.repeat(A, 2, 0), np.repeat(B, 2, 0), Q, R, np.zeros((8, 8)))
        assert np.allclose(S[-1], 0.0)
        errors.append(np.abs(S[0] - care).max() / np.abs(care).max())
    assert errors[0] > errors[1] > errors[2]            # the horizon grows: S(0) -> the CARE solution
    assert errors[2] < 1e-6
    # from the CARE solution itself, S stays there (it is the fixed point)
    S = riccati_backward([0.0, 1.0], np.repeat(A, 2, 0), np.repeat(B, 2, 0), Q, R, care)
    assert np.abs(S[0] - care).max() / np.abs(care).max() < 1e-6


def test_linearisation_agrees_with_the_simulator_on_a_plans_nodes(slide_plan):
    path = slide_plan.path
    comb = str(path.combinations[0])
    coords = SegmentCoordinates(P, comb, 0, path.z[0])
    h, eps = 1e-4, 1e-5
    for k in (2, path.times.size // 2, path.times.size - 4):
        z, u = path.z[k], path.palm_accel[k]
        x = coords.reduce(z)
        A, B = linearize_along(coords, [x], [u])

        def step(xx, uu):
            tr = simulate(P, coords.embed(xx), PiecewiseConstantInput([0.0], [uu]), h, combination=comb, face=0,
                          rtol=1e-12, atol=1e-14)
            assert tr.final_combination == comb
            return coords.reduce(tr.final_state)

        # over a short step h, d x(h)/d x0 = I + A h + O(h^2) and d x(h)/d u = B h + O(h^2)
        Phi = np.empty((8, 8))
        for j in range(8):
            d = np.zeros(8)
            d[j] = eps
            Phi[:, j] = (step(x + d, u) - step(x - d, u)) / (2 * eps)
        Gam = np.empty((8, 3))
        for j in range(3):
            d = np.zeros(3)
            d[j] = 1e-3
            Gam[:, j] = (step(x, u + d) - step(x, u - d)) / 2e-3
        assert np.abs((Phi - np.eye(8)) / h - A[0]).max() < 1e-2 * np.abs(A[0]).max()
        assert np.abs(Gam / h - B[0]).max() < 1e-2 * np.abs(B[0]).max()


def test_a_perturbed_roll_start_converges_to_the_balance():
    # a reference at rest at the balance: from seeded perturbed starts the TVLQR brings the
    # block back (the time-invariant case of the tracking law)
    b = BalanceLQR.design(P)
    c = TVLQR.design(P, "FN", 0, [0.0, 1.0, 2.0], [b.z_eq] * 3, [[0.0] * 3] * 2)
    rng = np.random.default_rng(7)
    finals = []
    for _ in range(5):
        x0 = c.coords.reduce(b.z_eq) + rng.normal(size=8) * np.array([0.02, 0.1, 0.01, 0.01, 0.02, 0.05, 0.05, 0.1])
        run = closed_loop(P, c.coords.embed(x0), c, 2.0, combination="FN")
        assert set(run.combinations) == {"FN"}
        finals.append(np.abs(c.coords.error(c.coords.reduce(run.z[-1]), c.x_ref[-1])).max()
                      / np.abs(x0 - c.x_ref[0]).max())
    assert max(finals) < 0.1


def test_slide_tracking_ends_nearer_the_planned_end_than_feedforward(slide_plan):
    path = slide_plan.path
    comb = str(path.combinations[0])
    c = TVLQR.design(P, comb, 0, path.times, path.z, path.palm_accel)
    rng = np.random.default_rng(3)
    errs_fb, errs_ff = [], []
    ff = lambda t, z: path.palm_accel[min(int(np.searchsorted(path.times, t, side="right")) - 1, path.palm_accel.shape[0] - 1)]
    for _ in range(3):
        z0 = np.array(path.z[0])
        z0[3] += rng.normal() * 0.01  # a start with a sliding speed 1 cm/s off the plan's
        for ctrl, errs in ((c, errs_fb), (ff, errs_ff)):
            run = closed_loop(P, z0, ctrl, float(path.times[-1]), combination=comb)
            errs.append(abs(run.z[-1][0] - path.z[-1][0]))
    assert np.mean(errs_fb) < 0.5 * np.mean(errs_ff)


def test_bad_input_is_a_one_line_value_error():
    with pytest.raises(ValueError, match="combination"):
        SegmentCoordinates(P, "FF", 0, np.zeros(12))
    with pytest.raises(ValueError, match="times"):
        riccati_backward([0.0], np.zeros((1, 2, 2)), np.zeros((1, 2, 1)), np.eye(2), np.eye(1), np.eye(2))
    with pytest.raises(ValueError, match="z_ref"):
        TVLQR.design(P, "FN", 0, [0.0, 1.0], np.zeros((3, 12)), np.zeros((1, 3)))


def test_projection_meets_the_margins_and_is_nearer_than_bisection():
    from nonprehensile.control.controllers import keep_consistent
    from nonprehensile.control.tvlqr import project_consistent
    from nonprehensile.model import contact_dynamics

    b = BalanceLQR.design(P)
    low_mu = Params(**{**P.model_dump(), "mu": 0.8})
    floor = 0.2 * P.m * P.g
    rng = np.random.default_rng(11)
    n = 0
    for _ in range(20):
        u_want = rng.normal(size=3) * np.array([6.0, 6.0, 40.0])
        if contact_dynamics(low_mu, b.z_eq, u_want, "FN", 0).consistent:
            continue
        u = project_consistent(low_mu, b.z_eq, u_want, "FN", 0, floor)
        assert u is not None
        sol = contact_dynamics(low_mu, b.z_eq, u, "FN", 0)
        assert sol.consistent and sol.margins["N_A"] >= 0.99 * floor
        # without the floor, the projection is about as near as bisection from zero input or nearer
        # (its margins are affine in u from the wanted input: a friction cone's kink between the
        # two may cost it a few per cent)
        u0 = project_consistent(low_mu, b.z_eq, u_want, "FN", 0)
        u_bis = keep_consistent(low_mu, b.z_eq, np.zeros(3), u_want, "FN", 0)
        assert contact_dynamics(low_mu, b.z_eq, u0, "FN", 0).consistent
        w = 1.0 / np.array([5.0, 5.0, 50.0])
        assert np.linalg.norm(w * (u0 - u_want)) <= 1.05 * np.linalg.norm(w * (u_bis - u_want)) + 1e-6
        n += 1
    assert n >= 5
