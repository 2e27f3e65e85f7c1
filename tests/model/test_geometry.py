import math

import numpy as np
from hypothesis import given, strategies as st

from nonprehensile.model import (
    Params, adjoint_wrench_matrix, composite_wrench_cone,
    corner_gaps, corner_positions_palm, corner_positions_world, corner_velocities_palm, face_index,
    flat_rest_state,
    friction_cone, make_state, object_pose_world, object_velocity_world, role_corners_body, rotation,
    transform_wrench,
)
from nonprehensile.model.geometry import palm_to_world

ang = st.floats(-math.pi, math.pi)
small = st.floats(-1.0, 1.0)


def test_flat_corners_on_surface(p):
    z = flat_rest_state(p, x_o=0.03)
    assert np.allclose(corner_gaps(p, z), 0.0)
    assert np.allclose(corner_positions_palm(p, z)[:, 0], [0.03 - p.l_o, 0.03 + p.l_o])


@given(ang, ang, small, small)
def test_world_corners_match_palm_map(th_o, th_m, x, y):
    p = Params()
    z = make_state((0.01, 0.05, th_o), q_m=(x, y, th_m))
    roles = corner_positions_world(p, z, which="roles")
    assert np.allclose(roles, palm_to_world(z, corner_positions_palm(p, z)))


@given(ang, st.floats(-3, 3), st.floats(-3, 3))
def test_object_velocity_by_finite_difference(th_m, om, thd):
    z = make_state((0.02, 0.04, 0.1), (0.3, -0.2, thd), (0.1, 0.2, th_m), (0.5, -0.4, om))
    zd = np.concatenate([z[3:6], np.zeros(3), z[9:12], np.zeros(3)])
    h = 1e-6
    fd = (object_pose_world(z + h * zd) - object_pose_world(z - h * zd)) / (2 * h)
    assert np.allclose(fd, object_velocity_world(z), atol=1e-6)


def test_role_corners_rotate_with_faces(p):
    for th in (0.0, math.pi / 2, math.pi, -math.pi / 2, 0.7, 2.0):
        k = face_index(p, th)
        R = rotation(k * math.pi / 2)
        c = role_corners_body(p, th) @ R.T  # roles after the quarter turns: bottom-left, bottom-right
        assert c[0, 0] < 0 < c[1, 0] and np.isclose(c[0, 1], c[1, 1]) and c[0, 1] < 0


def test_friction_cone_edges():
    e = friction_cone(1.5)
    s = math.atan(1.5)
    assert np.allclose(e, [[-math.sin(s), math.cos(s)], [math.sin(s), math.cos(s)]])
    assert np.allclose(np.abs(e[:, 0] / e[:, 1]), 1.5)


def composite_wrench_cone_closed_form(mu: float, l_o: float, w_o: float) -> np.ndarray:
    """The reference: the thesis's (7.1) for the rectangle, with the erratum fixed: ``δ = atan(w_o / l_o)``.

    ``d = sqrt(l_o^2 + w_o^2)``, ``σ = atan(mu)``; rows
    ``(-sin σ, cos σ, -d cos(σ-δ))``, ``(sin σ, cos σ, -d cos(σ+δ))``,
    ``(-sin σ, cos σ, d cos(σ+δ))``, ``(sin σ, cos σ, d cos(σ-δ))``.

    """
    sigma = math.atan(mu)
    d = math.hypot(l_o, w_o)
    delta = math.atan2(w_o, l_o)
    s, c = math.sin(sigma), math.cos(sigma)
    return np.array([
        [-s, c, -d * math.cos(sigma - delta)],
        [s, c, -d * math.cos(sigma + delta)],
        [-s, c, d * math.cos(sigma + delta)],
        [s, c, d * math.cos(sigma - delta)],
    ])


def test_composite_cone_matches_corrected_7_1(p):
    C = composite_wrench_cone(p)
    assert np.allclose(C, composite_wrench_cone_closed_form(p.mu, p.l_o, p.w_o))
    # and not the printed δ = atan(l_o/w_o) (erratum 5)
    sigma, d = math.atan(p.mu), math.hypot(p.l_o, p.w_o)
    wrong = -d * math.cos(sigma - math.atan(p.l_o / p.w_o))
    assert not np.isclose(C[0, 2], wrong)


@given(ang, small, small, small, small, small)
def test_adjoint_equals_direct_moment(th, px, py, fx, fy, tau):
    A = adjoint_wrench_matrix(th, (px, py))
    f = rotation(th) @ [fx, fy]
    direct = [f[0], f[1], tau + px * f[1] - py * f[0]]
    assert np.allclose(A @ [fx, fy, tau], direct)
    assert np.allclose(transform_wrench(np.array([[fx, fy, tau]]), th, (px, py))[0], direct)


@given(ang, small, small, ang, small, small)
def test_adjoint_composes(t1, x1, y1, t2, x2, y2):
    A1 = adjoint_wrench_matrix(t1, (x1, y1))
    A2 = adjoint_wrench_matrix(t2, (x2, y2))
    p12 = np.array([x1, y1]) + rotation(t1) @ [x2, y2]
    assert np.allclose(A1 @ A2, adjoint_wrench_matrix(t1 + t2, p12))


# ---------------------------------------------- the compiled kinematics against the reference

@given(st.floats(-7.0, 7.0), small, small, st.floats(-5, 5), st.floats(-5, 5), st.floats(-9, 9),
       st.one_of(st.none(), st.integers(-4, 4)))
def test_corner_kinematics_match_the_reference(th_o, x, y, xd, yd, thd, face):
    from nonprehensile.model.geometry import corner_offsets_palm
    from reference.geometry import corner_kinematics, role_corners

    p = Params()
    z = make_state((x, y, th_o), (xd, yd, thd), (0.2, -0.1, 0.3), (0.4, 0.5, -0.6))
    ref = corner_kinematics(p, z, face)
    assert np.allclose(role_corners_body(p, th_o, face), role_corners(p.l_o, p.w_o, th_o, face),
                       rtol=0, atol=1e-15)
    assert np.allclose(corner_offsets_palm(p, z, face), ref["offsets"], rtol=0, atol=1e-12)
    assert np.allclose(corner_positions_palm(p, z, face), ref["positions"], rtol=0, atol=1e-12)
    assert np.allclose(corner_velocities_palm(p, z, face), ref["velocities"], rtol=0, atol=1e-11)
    assert np.allclose(corner_gaps(p, z, face), ref["gaps"], rtol=0, atol=1e-12)


def test_corner_kinematics_take_sequences_and_give_one_line_errors(p):
    z = flat_rest_state(p, x_o=0.01)
    assert np.array_equal(corner_gaps(p, list(z)), corner_gaps(p, z))
    assert corner_positions_palm(p, z).shape == corner_velocities_palm(p, z).shape == (2, 2)
    try:
        corner_gaps(p, [0.0] * 6)
    except ValueError as exc:
        assert str(exc) == "z: expected 12 values (x_o ... thd_m), got shape (6,)"
    else:
        raise AssertionError("a short state was accepted")


def test_corner_kinematics_run_without_the_jit_and_agree():
    # NUMBA_DISABLE_JIT=1 (for debugging) runs the same kernels as plain Python
    import json
    import os
    import subprocess
    import sys

    probe = ("import json, numpy as np\nfrom nonprehensile.model import Params, make_state\n"
             "from nonprehensile.model.geometry import corner_gaps, corner_velocities_palm\n"
             "p = Params(); z = make_state((0.01, 0.04, 0.7), (0.3, -0.2, 1.5), (0.1, 0.2, 0.3))\n"
             "print(json.dumps([corner_gaps(p, z, 1).tolist(), corner_velocities_palm(p, z, 1).tolist()]))")
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True, env=env)
    gaps, vel = json.loads(out.stdout.strip().splitlines()[-1])
    p = Params()
    z = make_state((0.01, 0.04, 0.7), (0.3, -0.2, 1.5), (0.1, 0.2, 0.3))
    assert np.allclose(gaps, corner_gaps(p, z, 1), rtol=0, atol=1e-15)
    assert np.allclose(vel, corner_velocities_palm(p, z, 1), rtol=0, atol=1e-15)
