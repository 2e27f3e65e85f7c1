"""Public model functions: bad arguments give one-line ValueErrors naming the argument."""

import math

import numpy as np
import pytest

import nonprehensile.model as M
from nonprehensile.model import Params, flat_rest_state

P = Params()
Z = flat_rest_state(P)
U = (1.0, 0.5, 3.0)
NAN, INF = float("nan"), float("inf")

CASES = [
    ("active_combinations", lambda: M.active_combinations(P, Z, (NAN, 0, 0)), "u: must be finite (xdd_m is nan)"),
    ("contact_dynamics", lambda: M.contact_dynamics(P, Z[:5], U, "FF"), "z: expected 12 values"),
    ("contact_dynamics", lambda: M.contact_dynamics(P, Z, (0, INF, 0), "FF"), "u: must be finite (ydd_m is inf)"),
    ("contact_dynamics", lambda: M.contact_dynamics((0.075, 1.5), Z, U, "FF"), "params: expected a Params, got tuple"),
    ("contact_dynamics", lambda: M.contact_dynamics(P, Z, U, "FL"), "combination: must be one of FF, LL"),
    ("contact_dynamics", lambda: M.contact_dynamics(P, Z, U, ["FF"]), "combination: must be one of"),
    ("contact_dynamics", lambda: M.contact_dynamics(P, Z, U, "FF", face=0.5), "face: expected an integer"),
    ("contact_dynamics_palm_frame", lambda: M.contact_dynamics_palm_frame(P, Z, (0, 0), "FN"), "u: expected 3 values"),
    ("contact_dynamics_palm_frame", lambda: M.contact_dynamics_palm_frame({"m": 1}, Z, U, "FN"), "params: expected a Params"),
    ("state_derivative", lambda: M.state_derivative(P, Z, (NAN, 0, 0), "FF"), "u: must be finite (xdd_m is nan)"),
    ("state_derivative", lambda: M.state_derivative(P, np.r_[Z, 0.0], U, "FF"), "z: expected 12 values"),
    ("state_derivative", lambda: M.state_derivative(P, Z.reshape(12, 1), U, "FF"), "z: expected 12 values"),
    ("state_derivative", lambda: M.state_derivative(P, "x" * 12, U, "FF"), "z: expected 12 numbers, got a string"),
    ("state_derivative", lambda: M.state_derivative(P, np.r_[Z[:5], NAN, Z[6:]], U, "FF"), "z: must be finite (thd_o is nan)"),
    ("state_derivative", lambda: M.state_derivative(P, Z, U, "XX"), "combination: must be one of"),
    ("state_derivative", lambda: M.state_derivative(P, Z, U, "FF", face=True), "face: expected an integer"),
    ("state_derivative", lambda: M.state_derivative(None, Z, U, "FF"), "params: expected a Params, got NoneType"),
    ("geometrically_possible", lambda: M.geometrically_possible(P, Z[:3], "FF"), "z: expected 12 values"),
    ("geometrically_possible", lambda: M.geometrically_possible(P, Z, "F"), "combination: must be one of"),
    ("corner_state", lambda: M.corner_state(P, [0.0] * 11 + [NAN]), "z: must be finite (thd_m is nan)"),
    ("fictitious_forces", lambda: M.fictitious_forces(P, Z, (INF, 0, 0)), "u: must be finite"),
    ("fictitious_forces", lambda: M.fictitious_forces(P, None, U), "z: expected 12"),
    ("grasp_normal_forces", lambda: M.grasp_normal_forces(P, NAN, 1.0, 0.0), "f: must be finite"),
    ("grasp_normal_forces", lambda: M.grasp_normal_forces(P, 0.0, "1", 0.0), "N: expected a number"),
    ("grasp_normal_forces", lambda: M.grasp_normal_forces(P, 0.0, 1.0, True), "thdd_m: expected a number"),
    ("object_accel_world_from_relative", lambda: M.object_accel_world_from_relative(Z, U, (0.0, 0.0)), "qdd_o: expected 3 finite"),
    ("object_accel_world_from_relative", lambda: M.object_accel_world_from_relative(Z, U, (0.0, NAN, 0.0)), "qdd_o: expected 3 finite"),
]


@pytest.mark.parametrize("name, call, fragment", CASES, ids=[f"{c[0]}-{i}" for i, c in enumerate(CASES)])
def test_bad_arguments_are_one_line_value_errors(name, call, fragment):
    with pytest.raises(ValueError) as exc:
        call()
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith(fragment), msg


def test_active_combinations_nan_no_longer_returns_everything():
    with pytest.raises(ValueError):
        M.active_combinations(P, Z, (NAN, 0.0, 0.0))
    assert M.active_combinations(P, Z, (4.4, 0.0, 0.0)) == ["FN"]


def test_valid_inputs_still_give_the_model():
    # list, tuple and array inputs are the same call; the answers are the analytic ones
    zd = M.state_derivative(P, list(Z), [0.0, 0.0, 0.0], "FF")
    assert np.array_equal(zd, M.state_derivative(P, Z, np.zeros(3), "FF")) and np.allclose(zd, 0.0)
    a = M.contact_dynamics(P, Z, (4.3, 0.0, 0.0), "FF")
    assert a.consistent and np.allclose(a.object_accel_world, (4.3, 0.0, 0.0), atol=1e-12)
    na, nb = M.grasp_normal_forces(P, 0.0, P.m * P.g, 0.0)
    assert na == pytest.approx(0.5 * P.m * P.g) and nb == pytest.approx(0.5 * P.m * P.g)


def test_large_finite_values_are_not_mistaken_for_infinite():
    # the cheap finiteness test sums the state; a sum that overflows must fall back to the
    # exact check.  The palm's position (x_m, y_m) does not enter the contact dynamics.
    z = Z.copy()
    z[6] = z[7] = 1e308
    zd = M.state_derivative(P, z, U, "FN")
    ref = M.state_derivative(P, Z, U, "FN")
    assert np.array_equal(zd[3:6], ref[3:6]) and all(math.isfinite(v) for v in zd[3:6])
