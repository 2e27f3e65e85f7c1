"""The closed-form rigid-grasp flow (model.grasp_flow) against independent references.

The reference is the model's general machinery, not the closed form: the FF combination's
derivative (``state_derivative``, the Delassus solve of ``_kernels.solve``) integrated with
SciPy's ``solve_ivp``, and the FF contact forces and consistency of ``contact_dynamics`` at the
integrated states.  The world <-> z maps are written out here.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from nonprehensile.model import Params, contact_dynamics, state_derivative
from nonprehensile.model.grasp_flow import GraspFlow, grasp_flow, grasp_flow_params, grasp_input
from nonprehensile.model.layout import GF_SIZE

P = Params()
C_Y = P.w_m + P.w_o


def z_of_world(s, cx):
    """Model state z of a flat grasp from the block's world state s (reference map)."""
    x, y, th, xd, yd, om = s
    ct, st = math.cos(th), math.sin(th)
    rcx, rcy = ct * cx - st * C_Y, st * cx + ct * C_Y
    return np.array([cx, C_Y, 0.0, 0.0, 0.0, 0.0, x - rcx, y - rcy, th, xd + om * rcy, yd - om * rcx, om])


def world_of_z(z):
    """The block's world state from z (reference map)."""
    ct, st = math.cos(z[8]), math.sin(z[8])
    px, py = ct * z[0] - st * z[1], st * z[0] + ct * z[1]
    vx, vy = ct * z[3] - st * z[4], st * z[3] + ct * z[4]
    om = z[11]
    return np.array([z[6] + px, z[7] + py, z[8] + z[2], z[9] + vx - om * py, z[10] + vy + om * px, om + z[5]])


CASES = [  # (start world state, palm acceleration, x_on_palm)
    ([0.1, 0.2, 0.3, 0.4, -0.2, 1.5], [1.0, 2.0, 3.0], 0.0),
    ([-0.3, 0.05, -0.4, -0.1, 0.3, -2.0], [-2.0, 4.0, -8.0], 0.03),
    ([0.0, C_Y, 0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0], 0.0),
]


@pytest.mark.parametrize("s0, u, x_on_palm", CASES)
def test_flow_matches_integrated_ff_derivative(s0, u, x_on_palm):
    h, n = 0.05, 5
    r = grasp_flow(P, s0, u, h, x_on_palm=x_on_palm, n_check=n)
    z0 = z_of_world(s0, x_on_palm)
    sol = solve_ivp(lambda t, z: state_derivative(P, z, u, "FF"), (0.0, h), z0, method="DOP853",
                    rtol=1e-12, atol=1e-14, t_eval=r.times, dense_output=False)
    assert sol.success
    # the block stays put on the palm (the FF derivative keeps it) and its world state agrees
    assert np.allclose(sol.y[:6, -1], z0[:6], atol=1e-9)
    assert np.allclose(r.state, world_of_z(sol.y[:, -1]), rtol=0, atol=1e-9)
    # the holding wrench and the corner normals at every checked instant: the model's FF solve
    for j in range(n):
        cs = contact_dynamics(P, sol.y[:, j], u, "FF")
        (fa, na), (fb, nb) = cs.forces["A"], cs.forces["B"]
        assert r.normals[j] == pytest.approx([na, nb], abs=1e-9)
        assert r.wrenches[j, 0] == pytest.approx(fa + fb, abs=1e-9)
        assert r.wrenches[j, 1] == pytest.approx(na + nb, abs=1e-9)
        assert r.wrenches[j, 2] == pytest.approx(P.I_o * u[2], abs=1e-12)


def test_consistency_is_the_models_ff_test():
    rng = np.random.default_rng(3)
    agree = 0
    for _ in range(300):
        s0 = np.concatenate([rng.uniform(-0.2, 0.2, 3), rng.uniform(-1, 1, 3)])
        u = rng.uniform([-8, -8, -60], [8, 8, 60])
        r = grasp_flow(P, s0, u, 0.0 + 1e-3, n_check=1)
        z = z_of_world(r.state, 0.0)
        cs = contact_dynamics(P, z, u, "FF")
        margins = list(cs.margins.values()) if isinstance(cs.margins, dict) else None
        m = min(r.normals[0].min(), P.mu * r.normals[0].sum() - abs(r.wrenches[0, 0]))
        if abs(m) < 1e-6:  # too close to the boundary for the tolerances to agree
            continue
        assert r.consistent == cs.consistent, (s0, u, margins)
        agree += 1
    assert agree > 200
    # a positive floor makes the test stricter
    s = [0.0, C_Y, 0.0, 0.0, 0.0, 0.0]
    weight_per_corner = 0.5 * P.m * P.g
    assert grasp_flow(P, s, [0, 0, 0], 0.01, floor=0.9 * weight_per_corner).consistent
    assert not grasp_flow(P, s, [0, 0, 0], 0.01, floor=1.1 * weight_per_corner).consistent


def test_input_realises_the_wrench():
    s = np.array([0.05, 0.1, 0.25, 0.3, -0.1, 2.0])
    w = np.array([0.02, 0.3, -0.001])
    u = grasp_input(P, s, w, x_on_palm=0.02)
    cs = contact_dynamics(P, z_of_world(s, 0.02), u, "FF")
    (fa, na), (fb, nb) = cs.forces["A"], cs.forces["B"]
    torque = -P.l_o * na + P.w_o * fa + P.l_o * nb + P.w_o * fb
    assert [fa + fb, na + nb, torque] == pytest.approx(w, abs=1e-12)
    # and the flow's holding wrench at its first instant, for a tiny interval, is that wrench
    r = grasp_flow(P, s, u, 1e-9, x_on_palm=0.02)
    assert r.wrenches[0] == pytest.approx(w, abs=1e-9)


def test_results_are_read_only_and_packed_vector():
    r = grasp_flow(P, CASES[0][0], CASES[0][1], 0.01, n_check=3)
    assert isinstance(r, GraspFlow) and r.times.shape == (3,) and r.times[-1] == 0.01
    for a in (r.state, r.times, r.wrenches, r.normals):
        with pytest.raises(ValueError):
            a[0] = 1.0
    gp = grasp_flow_params(P, 0.01)
    assert not gp.flags.writeable and gp.shape == (GF_SIZE,)


def test_planner_step_is_the_model_flow():
    from nonprehensile.planning.palm.propagators import GraspPropagator

    prop = GraspPropagator(P, dt=0.02, n_check=4, margin=1e-3, x_on_palm=0.01)
    s0, u = np.array(CASES[0][0]), np.array(CASES[0][1])
    new, ok = prop.step(s0, u)
    r = grasp_flow(P, s0, u, 0.02, x_on_palm=0.01, n_check=4, floor=1e-3 * (P.m * P.g))
    assert np.array_equal(new, r.state) and bool(ok) == r.consistent
    assert np.array_equal(prop.wrench_to_input(s0, [0.01, 0.2, 0.0]),
                          grasp_input(P, s0, [0.01, 0.2, 0.0], x_on_palm=0.01))


@pytest.mark.parametrize("call, message", [
    (lambda: grasp_flow("p", CASES[0][0], [0, 0, 0], 0.01), "params: expected"),
    (lambda: grasp_flow(P, [0, 0, 0], [0, 0, 0], 0.01), "state: expected 6 finite numbers"),
    (lambda: grasp_flow(P, CASES[0][0], [0, math.nan, 0], 0.01), "u: expected 3 finite numbers"),
    (lambda: grasp_flow(P, CASES[0][0], [0, 0, 0], -1.0), "h: must be >= 0"),
    (lambda: grasp_flow(P, CASES[0][0], [0, 0, 0], "x"), "h: expected a number"),
    (lambda: grasp_flow(P, CASES[0][0], [0, 0, 0], 0.01, n_check=0), "n_check: expected an integer"),
    (lambda: grasp_flow(P, CASES[0][0], [0, 0, 0], 0.01, floor=math.inf), "floor: must be finite"),
    (lambda: grasp_flow(P, CASES[0][0], [0, 0, 0], 0.01, x_on_palm=1.0), "x_on_palm: the block must lie"),
    (lambda: grasp_input(P, CASES[0][0], "abc"), "wrench: expected 3 finite numbers"),
])
def test_bad_input_one_line_errors(call, message):
    with pytest.raises(ValueError) as e:
        call()
    assert str(e.value).startswith(message) and "\n" not in str(e.value)
