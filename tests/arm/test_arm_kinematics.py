"""The 3R arm's kinematics against an independent library (modern_robotics: product of
exponentials on a planar screw description), finite differences and round trips."""

from __future__ import annotations

import math

import modern_robotics as mr
import numpy as np
import pytest

from nonprehensile.arm import (
    ArmParams,
    forward_kinematics,
    inverse_kinematics,
    jacobian,
    jacobian_det,
    joint_accelerations,
    joint_velocities,
    palm_velocities,
)

ARM = ArmParams()
# a second arm with an offset wrist, another base and the other preferred branch
ODD = ArmParams(l1=0.25, l2=0.15, wrist_in_palm=(-0.07, -0.02), base_xy=(0.1, -0.3), base_angle=0.3, elbow=1)


def screws(arm: ArmParams) -> tuple[np.ndarray, np.ndarray]:
    """Space-frame screw axes (revolute about z) and the home pose of M, from the arm's
    geometry at q = 0 alone."""
    u = np.array([math.cos(arm.base_angle), math.sin(arm.base_angle)])
    b = np.array(arm.base_xy)
    joints = [b, b + arm.l1 * u, b + (arm.l1 + arm.l2) * u]
    s = np.array([[0.0, 0.0, 1.0, p[1], -p[0], 0.0] for p in joints]).T
    c, sn = u
    w = np.array(arm.wrist_in_palm)
    origin = joints[2] - np.array([c * w[0] - sn * w[1], sn * w[0] + c * w[1]])
    home = np.array([[c, -sn, 0, origin[0]], [sn, c, 0, origin[1]], [0, 0, 1, 0], [0, 0, 0, 1]])
    return s, home


def mr_pose(arm: ArmParams, q: np.ndarray) -> np.ndarray:
    s, home = screws(arm)
    t = mr.FKinSpace(home, s, np.asarray(q, float))
    return np.array([t[0, 3], t[1, 3], math.atan2(t[1, 0], t[0, 0])])


def pose_matrix(pose: np.ndarray) -> np.ndarray:
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return np.array([[c, -s, 0, pose[0]], [s, c, 0, pose[1]], [0, 0, 1, 0], [0, 0, 0, 1]])


def wrap(a):
    return np.angle(np.exp(1j * np.asarray(a)))


def grid_poses():
    """A grid of palm poses over the plans' workspace and beyond."""
    xs, ys, ths = np.linspace(-0.35, 0.05, 5), np.linspace(-0.15, 0.12, 4), np.linspace(-1.5, 2.0, 4)
    return np.array([(x, y, t) for x in xs for y in ys for t in ths])


@pytest.mark.parametrize("arm", [ARM, ODD], ids=["default", "offset"])
def test_ik_agrees_with_modern_robotics(arm):
    poses = grid_poses()
    checked = 0
    for branch in (1, -1):
        ik = inverse_kinematics(arm, poses, branch)
        for pose, q, ok in zip(poses, ik.q, ik.reachable):
            if not ok:
                continue
            # the product-of-exponentials forward map puts M at the pose asked for
            got = mr_pose(arm, q)
            assert np.allclose(got[:2], pose[:2], atol=1e-12)
            assert abs(wrap(got[2] - pose[2])) < 1e-12
            assert np.sign(q[1]) == branch
            if abs(math.sin(q[1])) < 0.3:
                continue  # Newton's method is ill-conditioned near the singularity
            # and modern_robotics' own Newton IK, started 0.05 rad off, converges to our angles
            s, home = screws(arm)
            guess = q + np.array([0.05, -0.05 * branch, 0.05])
            theta, success = mr.IKinSpace(s, home, pose_matrix(pose), guess, 1e-12, 1e-12)
            assert success
            assert np.allclose(wrap(np.asarray(theta) - q), 0.0, atol=1e-9)
            checked += 1
    assert checked >= 60


def test_fk_agrees_with_modern_robotics():
    rng = np.random.default_rng(7)
    q = rng.uniform(-math.pi, math.pi, (50, 3))
    for arm in (ARM, ODD):
        ours = np.asarray(forward_kinematics(arm, q))
        for qi, p in zip(q, ours):
            ref = mr_pose(arm, qi)
            assert np.allclose(p[:2], ref[:2], atol=1e-14)
            assert abs(wrap(p[2] - ref[2])) < 1e-12


@pytest.mark.parametrize("branch", [1, -1])
def test_ik_of_fk_is_identity_per_branch(branch):
    rng = np.random.default_rng(11 + branch)
    for arm in (ARM, ODD):
        q = rng.uniform(-math.pi, math.pi, (500, 3))
        q[:, 1] = branch * rng.uniform(0.05, math.pi - 0.05, 500)
        ik = inverse_kinematics(arm, forward_kinematics(arm, q), branch)
        assert ik.reachable.all()
        assert np.allclose(wrap(ik.q - q), 0.0, atol=1e-9)
        # the other branch reaches the same pose with the elbow mirrored
        other = inverse_kinematics(arm, forward_kinematics(arm, q), -branch)
        assert np.allclose(np.asarray(forward_kinematics(arm, other.q))[:, :2],
                           np.asarray(forward_kinematics(arm, q))[:, :2], atol=1e-12)
        assert np.allclose(other.q[:, 1], -ik.q[:, 1], atol=1e-9)


def test_unreachable_poses_are_nan():
    poses = np.array([[0.6, 0.5, 0.0], [-0.25, 0.33, math.pi / 2]])   # beyond 0.4 m; the arm stretched
    ik = inverse_kinematics(ARM, poses)
    assert not ik.reachable[0] and np.isnan(ik.q[0]).all()
    assert ik.cos_q2[0] > 1.0
    assert ik.reachable[1] and np.allclose(ik.q[1], 0.0, atol=1e-7)   # the edge of the reach


def test_jacobian_against_finite_differences_of_fk():
    rng = np.random.default_rng(3)
    h = 1e-6
    for arm in (ARM, ODD):
        q = rng.uniform(-3, 3, (40, 3))
        j = np.asarray(jacobian(arm, q))
        for n in range(3):
            dq = np.zeros(3)
            dq[n] = h
            fd = (np.asarray(forward_kinematics(arm, q + dq)) - np.asarray(forward_kinematics(arm, q - dq))) / (2 * h)
            assert np.allclose(j[:, :, n], fd, atol=1e-8)
        assert np.allclose(np.linalg.det(j), jacobian_det(arm, q), atol=1e-14)
        assert np.allclose(jacobian_det(arm, q), arm.l1 * arm.l2 * np.sin(q[:, 1]))


def smooth_palm(t, arm):
    """An analytic palm trajectory about a pose the arm reaches with its elbow at -1.2 rad:
    pose, velocity and acceleration."""
    w = np.array([3.0, 2.0, 4.0])
    a = np.array([0.04, 0.03, 0.6])
    c = np.asarray(forward_kinematics(arm, [0.3, -1.2, 0.5]))
    ph = np.array([0.0, 0.5, 1.0])
    s = np.sin(w * t[:, None] + ph)
    co = np.cos(w * t[:, None] + ph)
    return c + a * s, a * w * co, -a * w * w * s


def test_joint_rates_against_finite_differences():
    h = 1e-5
    t = np.linspace(0.0, 2.0, 201)
    for arm in (ARM, ODD):
        def joints(tt):
            p, v, u = smooth_palm(tt, arm)
            q = inverse_kinematics(arm, p, -1, continuous=True).q
            qd = joint_velocities(arm, q, v)
            return np.asarray(q), np.asarray(qd), np.asarray(joint_accelerations(arm, q, qd, u))

        q, qd, qdd = joints(t)
        assert np.isfinite(qdd).all()
        qp, qdp, _ = joints(t + h)
        qm, qdm, _ = joints(t - h)
        assert np.allclose(wrap(qp - qm) / (2 * h), qd, atol=1e-6)
        assert np.allclose((qdp - qdm) / (2 * h), qdd, rtol=1e-6, atol=1e-4)
        # and J qd gives the palm velocity back
        assert np.allclose(palm_velocities(arm, q, qd), smooth_palm(t, arm)[1], atol=1e-12)


def test_singular_jacobian_gives_nan_rows_not_errors():
    q = np.array([[0.1, 0.0, 0.2], [0.1, 0.5, 0.2]])
    qd = np.asarray(joint_velocities(ARM, q, np.ones((2, 3))))
    assert np.isnan(qd[0]).all() and np.isfinite(qd[1]).all()


@pytest.mark.parametrize("call, message", [
    (lambda: forward_kinematics(ARM, [1.0, 2.0]), "q: expected shape (3,) or (N, 3)"),
    (lambda: forward_kinematics(ARM, [[1.0, math.nan, 0.0]]), "q: must be finite (row 0)"),
    (lambda: forward_kinematics(ARM, "abc"), "q: expected numbers"),
    (lambda: forward_kinematics({"l1": 0.2}, [0.0, 0.0, 0.0]), "arm: expected ArmParams"),
    (lambda: inverse_kinematics(ARM, [0.0, 0.0, 0.0], branch=0), "branch: must be 1 or -1"),
    (lambda: inverse_kinematics(ARM, [0.0, 0.0, 0.0], branch=True), "branch: must be 1 or -1"),
    (lambda: inverse_kinematics(ARM, np.zeros((2, 4))), "pose: expected shape"),
    (lambda: joint_velocities(ARM, np.zeros((2, 3)), np.zeros((3, 3))), "palm_vel: expected the shape of q"),
    (lambda: joint_accelerations(ARM, np.zeros(3), np.zeros(3), [math.inf, 0, 0]), "palm_accel: must be finite"),
])
def test_bad_input_is_one_line_naming_the_field(call, message):
    with pytest.raises(ValueError) as exc:
        call()
    assert str(exc.value).startswith(message)
    assert "\n" not in str(exc.value)


def test_reach_margin_is_the_distance_to_the_reach_edge():
    from nonprehensile.arm import reach_margin

    rng = np.random.default_rng(5)
    for arm in (ARM, ODD):
        poses = np.column_stack([rng.uniform(-0.8, 0.6, 400), rng.uniform(-0.8, 0.6, 400), rng.uniform(-3, 3, 400)])
        m = np.asarray(reach_margin(arm, poses))
        ok = np.asarray(inverse_kinematics(arm, poses).reachable)
        assert np.array_equal(m >= 0, ok)
        # at a pose made with a known elbow angle, joint 3 is |l1 + l2 e^{i q2}| from joint 1
        q2 = rng.uniform(-3, 3, 50)
        q = np.column_stack([rng.uniform(-3, 3, 50), q2, rng.uniform(-3, 3, 50)])
        d = np.abs(arm.l1 + arm.l2 * np.exp(1j * q2))
        lo, hi = arm.reach
        assert np.allclose(reach_margin(arm, forward_kinematics(arm, q)), np.minimum(d - lo, hi - d), atol=1e-12)
