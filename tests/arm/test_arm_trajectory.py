"""A plan's joint trajectory: exported, it reproduces the plan's palm path (through an
independent forward map), its branch never jumps, and the checks catch planted violations."""

from __future__ import annotations

import json
import math

import modern_robotics as mr
import numpy as np
import pytest

from nonprehensile.arm import (
    COLUMNS,
    ArmParams,
    check,
    follow,
    forward_kinematics,
    inverse_kinematics,
    joint_trajectory,
    palm_samples,
    write_csv,
    write_json,
)
from nonprehensile.planning.hybrid.planner import plan_hybrid
from nonprehensile.planning.palm.result import PlanPath
from nonprehensile.planning.registry import plan

ARM = ArmParams()


@pytest.fixture(scope="module")
def grasp():
    return plan("grasp-8.2", seed=0)


@pytest.fixture(scope="module")
def hybrid():
    return plan_hybrid("grasp-roll-8.3", seed=0)


def mr_positions(arm: ArmParams, q: np.ndarray) -> np.ndarray:
    """Palm positions by modern_robotics' product of exponentials (independent of ours)."""
    u = np.array([math.cos(arm.base_angle), math.sin(arm.base_angle)])
    b = np.array(arm.base_xy)
    joints = [b, b + arm.l1 * u, b + (arm.l1 + arm.l2) * u]
    s = np.array([[0.0, 0.0, 1.0, p[1], -p[0], 0.0] for p in joints]).T
    c, sn = u
    w = arm.wrist_in_palm
    o = joints[2] - np.array([c * w[0] - sn * w[1], sn * w[0] + c * w[1]])
    home = np.array([[c, -sn, 0, o[0]], [sn, c, 0, o[1]], [0, 0, 1, 0], [0, 0, 0, 1]])
    return np.array([mr.FKinSpace(home, s, qi)[:2, 3] for qi in q])


def plan_nodes(result) -> tuple[np.ndarray, np.ndarray]:
    """Every node of the plan (times, palm poses), the jump nodes once."""
    paths = [s.path for s in result.segments] if hasattr(result, "segments") else [result.path]
    t, p = [], []
    for path in paths:
        for ti, pi in zip(path.times, path.palm):
            if t and ti == t[-1]:
                t[-1], p[-1] = ti, pi
                continue
            t.append(ti)
            p.append(pi)
    return np.array(t), np.array(p)


@pytest.mark.parametrize("which", ["grasp", "hybrid"])
def test_exported_csv_reproduces_the_palm_path(which, request, tmp_path):
    result = request.getfixturevalue(which)
    report = follow(result, ARM)
    assert report.ok, report.message
    f = tmp_path / "joints.csv"
    write_csv(report.trajectory, f)
    header = f.read_text().splitlines()[0].split(",")
    assert tuple(header) == COLUMNS
    table = np.loadtxt(f, delimiter=",", skiprows=1)
    t, palm = plan_nodes(result)
    assert np.array_equal(table[:, 0], t)
    q = table[:, 1:4]
    err = np.hypot(*(mr_positions(ARM, q) - palm[:, :2]).T)
    assert err.max() < 1e-9
    ang = ARM.base_angle + q.sum(axis=1) - palm[:, 2]
    assert np.abs(np.angle(np.exp(1j * ang))).max() < 1e-9
    # the JSON holds the same rows
    g = tmp_path / "joints.json"
    write_json(report, g, plan=which)
    data = json.loads(g.read_text())
    assert data["plan"] == which and data["ok"] is True
    assert data["trajectory"]["columns"] == list(COLUMNS)
    assert np.allclose(np.array(data["trajectory"]["rows"]), table, rtol=0, atol=0)


@pytest.mark.parametrize("which", ["grasp", "hybrid"])
@pytest.mark.parametrize("branch", [1, -1])
def test_branch_never_jumps(which, branch, request):
    traj = joint_trajectory(request.getfixturevalue(which), ARM, branch)
    assert traj.reachable.all()
    assert (np.sign(traj.q[:, 1]) == branch).all()
    # each step's change of angle is what its joint speeds integrate to (no 2 pi, no flip)
    dt = np.diff(traj.t)
    dq = np.diff(traj.q, axis=0)
    mean_qd = 0.5 * (traj.qd[1:] + traj.qd[:-1])
    assert np.abs(dq - mean_qd * dt[:, None]).max() < 0.02
    assert np.abs(dq).max() < 0.3


def test_hybrid_segments_join_at_the_jump(hybrid):
    t, palm, after, before, seg = palm_samples(hybrid)
    first = hybrid.segments[0].path
    k = first.times.shape[0] - 1           # the jump node: once, with the next segment's input
    assert t.shape[0] == sum(s.path.times.shape[0] for s in hybrid.segments) - (len(hybrid.segments) - 1)
    assert t[k] == hybrid.segments[1].path.times[0] == first.times[-1]
    assert seg[k] == 1 and seg[k - 1] == 0
    assert np.array_equal(after[k], hybrid.segments[1].path.palm_accel[0])
    assert np.array_equal(before[k], first.palm_accel[-1])
    assert np.all(np.diff(t) > 0)


def test_joint_accelerations_either_side_of_a_node(grasp):
    traj = joint_trajectory(grasp, ARM)
    u = grasp.path.palm_accel
    # qdd uses the step starting at a node, qdd_before the one ending there: the palm's
    # acceleration from the joints' (J qdd + dJ/dt qd) is that step's input
    from nonprehensile.arm import jacobian, jdot_qdot

    j = np.asarray(jacobian(ARM, traj.q))
    bias = np.asarray(jdot_qdot(ARM, traj.q, traj.qd))
    after = np.einsum("nij,nj->ni", j, traj.qdd) + bias
    before = np.einsum("nij,nj->ni", j[1:], traj.qdd_before[1:]) + bias[1:]
    assert np.allclose(after[:-1], u, atol=1e-9)
    assert np.allclose(before, u, atol=1e-9)
    assert np.isnan(traj.qdd_before[0]).all()


def line_path(n=21, dt=0.01, x0=-0.15, y0=0.0, th=0.0, vx=0.0, ux=0.0):
    t = np.arange(n) * dt
    palm = np.zeros((n, 6))
    palm[:, 0] = x0 + vx * t + 0.5 * ux * t**2
    palm[:, 1] = y0
    palm[:, 2] = th
    palm[:, 3] = vx + ux * t
    u = np.tile([ux, 0.0, 0.0], (n - 1, 1))
    return PlanPath(t, np.zeros((n, 6)), np.zeros((n, 6)), palm, u, np.zeros((n - 1, 4)), ("FF",) * (n - 1))


def planted(path: PlanPath, index: int, pose=None, vel=None) -> PlanPath:
    palm = np.array(path.palm)
    if pose is not None:
        palm[index, :3] = pose
    if vel is not None:
        palm[index, 3:] = vel
    return PlanPath(path.times, path.object_world, path.object_palm, palm, path.palm_accel,
                    path.contact_forces, path.combinations)


def test_a_feasible_line_passes():
    report = follow(line_path(vx=0.2, ux=1.0), ARM)
    assert report.ok and report.violations == () and report.first is None
    assert "can follow" in report.message


def test_reach_violation_says_where_and_why():
    path = planted(line_path(), 7, pose=(0.3, 0.4, 0.0))
    report = follow(path, ARM)
    assert not report.ok
    reach = [v for v in report.violations if v.kind == "reach"]
    assert [(v.index, v.t) for v in reach] == [(7, pytest.approx(0.07))]
    assert reach[0].value > 0.4 and reach[0].limit == pytest.approx(0.4)
    assert "out of reach" in reach[0].why and "t = 0.0700 s (sample 7)" in report.message
    assert np.isnan(report.trajectory.q[7]).all() and report.trajectory.reachable.sum() == 20


def test_joint_limit_violation():
    # the pose the arm reaches with q = (0.4, -1.0, 2.9): joint 3 over a 2.5 rad limit
    arm = ArmParams(q_min=(-2.5, -2.5, -2.5), q_max=(2.5, 2.5, 2.5))
    pose = np.asarray(forward_kinematics(arm, [0.4, -1.0, 2.9]))
    report = follow(planted(line_path(x0=pose[0], y0=pose[1], th=pose[2]), 4,
                            pose=pose + [1e-4, 0, 0]), arm, branch=-1)
    lim = [v for v in report.violations if v.kind == "joint_limit"]
    assert {v.joint for v in lim} == {3} and len(lim) == 21
    assert lim[0].value == pytest.approx(2.9) and lim[0].limit == 2.5


def test_speed_and_acceleration_violations():
    path = planted(line_path(), 12, vel=(3.0, 0.0, 0.0))   # a 3 m/s palm at one node
    report = follow(path, ARM)
    speed = [v for v in report.violations if v.kind == "joint_speed"]
    assert speed and {v.index for v in speed} == {12}
    assert all(abs(v.value) > v.limit for v in speed)
    fast = follow(line_path(ux=200.0), ARM)
    acc = [v for v in fast.violations if v.kind == "joint_accel"]
    assert acc and acc[0].index == 0 and "acceleration" in acc[0].why
    assert fast.peak_qdd.max() > max(ARM.qdd_max)


def test_singularity_violation():
    # the stretched arm: q2 = 0, |det J| = 0 (reachable, exactly at the edge)
    pose = np.asarray(forward_kinematics(ARM, [0.2, 0.0, -1.0]))
    report = follow(planted(line_path(), 3, pose=pose), ARM)
    sing = [v for v in report.violations if v.kind == "singularity"]
    assert [v.index for v in sing] == [3]
    assert sing[0].value < ARM.min_abs_det


def test_other_branch_taken_and_said():
    # an elbow that cannot bend to q2 > 0: the preferred branch +1 fails, -1 follows
    arm = ArmParams(elbow=1, q_min=(-3.0, -3.0, -3.0), q_max=(3.0, -0.05, 3.0))
    report = follow(line_path(), arm)
    assert report.ok and report.trajectory.branch == -1
    assert "elbow +1 cannot" in report.note and "elbow -1 can" in report.note
    kept = follow(line_path(), arm, branch=1)
    assert not kept.ok and "the other branch (elbow -1) can follow it" in kept.note


def test_report_is_immutable(grasp):
    report = follow(grasp, ARM)
    with pytest.raises(AttributeError):
        report.ok = False
    with pytest.raises(ValueError):
        report.trajectory.q[0, 0] = 1.0
    with pytest.raises(ValueError):
        report.peak_qd[0] = 0.0
    d = report.to_json_dict(trajectory=False)
    assert "trajectory" not in d and d["violations_total"] == 0


@pytest.mark.parametrize("call, message", [
    (lambda: follow("plan.json"), "plan: expected a Plan or a PlanPath"),
    (lambda: follow(line_path(), {"l1": 1}), "arm: expected ArmParams"),
    (lambda: check(ARM, "traj"), "traj: expected a JointTrajectory"),
    (lambda: joint_trajectory(line_path(), ARM, branch=2), "branch: must be 1 or -1"),
])
def test_bad_input(call, message):
    with pytest.raises(ValueError, match="^" + message):
        call()


def test_ik_is_what_the_trajectory_holds(grasp):
    traj = joint_trajectory(grasp, ARM)
    ik = inverse_kinematics(ARM, grasp.path.palm[:, :3], continuous=True)
    assert np.array_equal(traj.q, ik.q)
