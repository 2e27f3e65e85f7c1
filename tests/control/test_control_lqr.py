"""LQR and the roll linearisation: python-control's lqr, finite differences of the simulator."""

from __future__ import annotations

import control
import numpy as np
import pytest

from nonprehensile.control import embed, linearize_roll, lqr, reduce
from nonprehensile.control.linearize import R_TH, R_THD, REDUCED_DIM, ROLL_FACE
from nonprehensile.hybrid import PiecewiseConstantInput
from nonprehensile.model import Params
from nonprehensile.model.simulator import simulate

P = Params()


@pytest.fixture(scope="module")
def lin():
    return linearize_roll(P)


def test_gains_equal_python_control(lin):
    rng = np.random.default_rng(3)
    for Q, R in ((np.eye(8), np.eye(3)),
                 (np.diag([100.0, 1.0, 10.0, 10.0, 30.0, 1.0, 1.0, 1.0]), np.diag([1.0, 1.0, 0.01]))):
        ours = lqr(lin.A, lin.B, Q, R)
        K, S, E = control.lqr(lin.A, lin.B, Q, R)
        assert np.allclose(ours.K, K, rtol=1e-8, atol=1e-8 * abs(K).max())
        assert np.allclose(ours.S, S, rtol=1e-8, atol=1e-8 * abs(S).max())
        assert np.all(ours.E.real < 0)
    # a random stabilisable system too: the agreement is not special to this one
    A = rng.normal(size=(5, 5)); B = rng.normal(size=(5, 2))
    K, _, _ = control.lqr(A, B, np.eye(5), np.eye(2))
    assert np.allclose(lqr(A, B, np.eye(5), np.eye(2)).K, K, rtol=1e-8, atol=1e-8 * abs(K).max())


def test_linearisation_matches_pendulum_about_the_pivot(lin):
    # independent form: a rigid body pinned at A on a level palm at rest, m g r sin / (I_o + m r^2)
    r2 = P.l_o ** 2 + P.w_o ** 2
    assert lin.A[R_THD, R_TH] == pytest.approx(P.m * P.g * np.sqrt(r2) / (P.I_o + P.m * r2), rel=1e-7)
    assert np.allclose(lin.A[R_TH], np.eye(REDUCED_DIM)[R_THD])


def _sim_step(x, u, h):
    z = embed(P, x, lin_pivot())
    tr = simulate(P, z, PiecewiseConstantInput([0.0], [u]), h, combination="FN", face=ROLL_FACE)
    assert tr.final_combination == "FN"
    return reduce(tr.final_state)


def lin_pivot():
    return -P.l_o


def test_linearisation_agrees_with_simulator_differences(lin):
    # rate from the simulator by Richardson on two horizons (O(h^2)), then central differences
    h, eps = 2e-3, 1e-5

    def rate(x, u):
        d1 = _sim_step(x, u, h) - x
        d2 = _sim_step(x, u, h / 2) - x
        return (4 * d2 - d1) / h

    u0 = np.zeros(3)
    A = np.column_stack([(rate(lin.x_eq + e, u0) - rate(lin.x_eq - e, u0)) / (2 * eps)
                         for e in eps * np.eye(REDUCED_DIM)])
    B = np.column_stack([(rate(lin.x_eq, e) - rate(lin.x_eq, -e)) / (2 * eps) for e in eps * np.eye(3)])
    assert np.allclose(A, lin.A, atol=2e-3 * abs(lin.A).max())
    assert np.allclose(B, lin.B, atol=2e-3 * abs(lin.B).max())
    # and a combined perturbation: x(h) - x_eq ~ h (A dx + B du)
    rng = np.random.default_rng(0)
    dx, du = 1e-4 * rng.normal(size=REDUCED_DIM), 1e-2 * rng.normal(size=3)
    pred = lin.A @ dx + lin.B @ du
    assert np.allclose(rate(lin.x_eq + dx, du), pred, atol=5e-3 * abs(pred).max())


@pytest.mark.parametrize("bad, match", [
    (dict(A=np.eye(2), B=np.ones((3, 1)), Q=np.eye(2), R=np.eye(1)), "^B:"),
    (dict(A=np.eye(2), B=np.ones((2, 1)), Q=-np.eye(2), R=np.eye(1)), "^Q:"),
    (dict(A=np.eye(2), B=np.ones((2, 1)), Q=np.eye(2), R=np.zeros((1, 1))), "^R:"),
    (dict(A=[[np.nan, 0], [0, 0]], B=np.ones((2, 1)), Q=np.eye(2), R=np.eye(1)), "^A:"),
    (dict(A=np.eye(2), B=np.zeros((2, 1)), Q=np.eye(2), R=np.eye(1)), "^A:"),
])
def test_bad_input_one_line(bad, match):
    with pytest.raises(ValueError, match=match) as e:
        lqr(**bad)
    assert "\n" not in str(e.value)


def test_linearize_bad_input():
    for kw, match in ((dict(eps=0.0), "^eps:"), (dict(x_pivot=np.inf), "^x_pivot:"),
                      (dict(palm_position=(0.0,)), "^palm_position:")):
        with pytest.raises(ValueError, match=match):
            linearize_roll(P, **kw)
    with pytest.raises(ValueError, match="^params:"):
        linearize_roll("p")
    with pytest.raises(ValueError, match="^x:"):
        embed(P, [0.0] * 7, 0.0)
