"""Kinematics of the planar 3R arm: forward and closed-form inverse kinematics, the
Jacobian, joint velocities and accelerations, vectorised over samples.

With absolute angles ``a1 = base_angle + q1``, ``a12 = a1 + q2`` and ``theta = a12 + q3``
(the palm is rigid on link 3), the palm frame's origin is

    p_m = base + l1 (cos a1, sin a1) + l2 (cos a12, sin a12) - R(theta) w,

``w`` being joint 3's position in M (``ArmParams.wrist_in_palm``).  ``det J = l1 l2 sin q2``,
whatever ``w``: the arm is singular only with the elbow straight or folded.

The inverse is the two-link solution for joint 3 (``p_m + R(theta) w``) and ``q3`` from the
palm's angle; ``branch`` is the sign of ``q2`` (the elbow's side).  Angles come back in
(-pi, pi]; :func:`inverse_kinematics` unwraps ``q1`` and ``q3`` along the samples when asked
(``continuous=True``), so a trajectory never jumps by 2 pi.

Examples
--------
>>> import numpy as np
>>> from nonprehensile.arm import ArmParams
>>> arm = ArmParams()
>>> q = np.array([0.3, 1.2, -2.0])
>>> pose = forward_kinematics(arm, q)
>>> bool(np.allclose(inverse_kinematics(arm, pose, branch=1).q, q))
True
>>> bool(np.isclose(np.linalg.det(jacobian(arm, q)), arm.l1 * arm.l2 * np.sin(1.2)))
True
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nonprehensile.arm.params import ArmParams

__all__ = ["forward_kinematics", "inverse_kinematics", "jacobian", "jacobian_det", "jdot_qdot",
           "joint_velocities", "joint_accelerations", "palm_velocities", "reach_margin", "IKSolution"]


def _frozen(a: Any) -> NDArray[np.float64]:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


def _rows(value: Any, name: str) -> tuple[NDArray[np.float64], bool]:
    """``value`` as (N, 3) finite floats, and whether it was one row (3,)."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected numbers, shape (3,) or (N, 3)") from None
    single = a.ndim == 1
    if single:
        a = a[None, :]
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"{name}: expected shape (3,) or (N, 3), got {np.shape(value)}")
    return a, single


def _finite(a: NDArray[np.float64], name: str) -> None:
    if not np.isfinite(a).all():
        i = int(np.argwhere(~np.isfinite(a))[0][0])
        raise ValueError(f"{name}: must be finite (row {i})")


def _check_arm(arm: Any) -> ArmParams:
    if not isinstance(arm, ArmParams):
        raise ValueError(f"arm: expected ArmParams (got {type(arm).__name__})")
    return arm


def _angles(arm: ArmParams, q: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
    a1 = arm.base_angle + q[:, 0]
    a12 = a1 + q[:, 1]
    return a1, a12, a12 + q[:, 2]


def _wrist_offset(arm: ArmParams, theta: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``R(theta) w``: joint 3 relative to M's origin, in W."""
    wx, wy = arm.wrist_in_palm
    c, s = np.cos(theta), np.sin(theta)
    return c * wx - s * wy, s * wx + c * wy


def _out(a: NDArray[np.float64], single: bool) -> NDArray[np.float64]:
    return _frozen(a[0] if single else a)


def forward_kinematics(arm: ArmParams, q: Any) -> NDArray[np.float64]:
    """Palm pose ``(x_m, y_m, theta_m)`` in W for joint angles ``q`` ((3,) or (N, 3)).

    ``theta_m`` is ``base_angle + q1 + q2 + q3`` (not wrapped). Read-only result, same shape.
    """
    arm = _check_arm(arm)
    q, single = _rows(q, "q")
    _finite(q, "q")
    a1, a12, th = _angles(arm, q)
    rx, ry = _wrist_offset(arm, th)
    bx, by = arm.base_xy
    out = np.column_stack([bx + arm.l1 * np.cos(a1) + arm.l2 * np.cos(a12) - rx,
                           by + arm.l1 * np.sin(a1) + arm.l2 * np.sin(a12) - ry, th])
    return _out(out, single)


def jacobian(arm: ArmParams, q: Any) -> NDArray[np.float64]:
    """``d(x_m, y_m, theta_m) / dq``: (3, 3), or (N, 3, 3) for (N, 3) joint angles."""
    arm = _check_arm(arm)
    q, single = _rows(q, "q")
    _finite(q, "q")
    a1, a12, th = _angles(arm, q)
    rx, ry = _wrist_offset(arm, th)
    # d(-R(theta) w)/dtheta = (ry, -rx): every joint turns the palm
    j = np.empty((q.shape[0], 3, 3))
    j[:, 0, 2], j[:, 1, 2] = ry, -rx
    j[:, 0, 1] = j[:, 0, 2] - arm.l2 * np.sin(a12)
    j[:, 1, 1] = j[:, 1, 2] + arm.l2 * np.cos(a12)
    j[:, 0, 0] = j[:, 0, 1] - arm.l1 * np.sin(a1)
    j[:, 1, 0] = j[:, 1, 1] + arm.l1 * np.cos(a1)
    j[:, 2, :] = 1.0
    return _frozen(j[0] if single else j)


def jacobian_det(arm: ArmParams, q: Any) -> NDArray[np.float64] | float:
    """``det J = l1 l2 sin q2`` (a float for one row, (N,) for N)."""
    arm = _check_arm(arm)
    q, single = _rows(q, "q")
    _finite(q, "q")
    d = arm.l1 * arm.l2 * np.sin(q[:, 1])
    return float(d[0]) if single else _frozen(d)


def jdot_qdot(arm: ArmParams, q: Any, qd: Any) -> NDArray[np.float64]:
    """``dJ/dt qd``: the palm acceleration at zero joint acceleration ((3,) or (N, 3))."""
    arm = _check_arm(arm)
    q, single = _rows(q, "q")
    qd, single_d = _rows(qd, "qd")
    if q.shape != qd.shape:
        raise ValueError(f"qd: expected the shape of q {q.shape}, got {qd.shape}")
    _finite(q, "q")
    _finite(qd, "qd")
    a1, a12, th = _angles(arm, q)
    w1 = qd[:, 0]
    w12 = w1 + qd[:, 1]
    w = w12 + qd[:, 2]
    rx, ry = _wrist_offset(arm, th)
    out = np.column_stack([-arm.l1 * np.cos(a1) * w1**2 - arm.l2 * np.cos(a12) * w12**2 + rx * w**2,
                           -arm.l1 * np.sin(a1) * w1**2 - arm.l2 * np.sin(a12) * w12**2 + ry * w**2,
                           np.zeros(q.shape[0])])
    return _out(out, single)


def palm_velocities(arm: ArmParams, q: Any, qd: Any) -> NDArray[np.float64]:
    """``J(q) qd``: the palm velocity ``(xd_m, yd_m, thd_m)`` in W."""
    q2, single = _rows(q, "q")
    qd2, _ = _rows(qd, "qd")
    if q2.shape != qd2.shape:
        raise ValueError(f"qd: expected the shape of q {q2.shape}, got {qd2.shape}")
    _finite(qd2, "qd")
    j = np.asarray(jacobian(arm, q2))
    return _out(np.einsum("nij,nj->ni", j, qd2), single)


def _solve(j: NDArray[np.float64], rhs: NDArray[np.float64]) -> NDArray[np.float64]:
    # J is singular only at sin q2 = 0 (reported by the checks): NaN rows there, never an error
    out = np.full(rhs.shape, np.nan)
    ok = np.abs(np.linalg.det(j)) > 1e-12
    if ok.any():
        out[ok] = np.linalg.solve(j[ok], rhs[ok][..., None])[..., 0]
    return out


def joint_velocities(arm: ArmParams, q: Any, palm_vel: Any) -> NDArray[np.float64]:
    """``J(q)^-1 (xd_m, yd_m, thd_m)``; NaN rows where J is singular."""
    q2, single = _rows(q, "q")
    v, _ = _rows(palm_vel, "palm_vel")
    if q2.shape != v.shape:
        raise ValueError(f"palm_vel: expected the shape of q {q2.shape}, got {v.shape}")
    _finite(v, "palm_vel")
    return _out(_solve(np.asarray(jacobian(arm, q2)).reshape(-1, 3, 3), v), single)


def joint_accelerations(arm: ArmParams, q: Any, qd: Any, palm_accel: Any) -> NDArray[np.float64]:
    """``J(q)^-1 (palm_accel - dJ/dt qd)``; NaN rows where J is singular."""
    q2, single = _rows(q, "q")
    u, _ = _rows(palm_accel, "palm_accel")
    if q2.shape != u.shape:
        raise ValueError(f"palm_accel: expected the shape of q {q2.shape}, got {u.shape}")
    _finite(u, "palm_accel")
    rhs = u - np.asarray(jdot_qdot(arm, q2, qd)).reshape(-1, 3)
    return _out(_solve(np.asarray(jacobian(arm, q2)).reshape(-1, 3, 3), rhs), single)


def reach_margin(arm: ArmParams, pose: Any) -> NDArray[np.float64] | float:
    """How far inside the arm's reach palm poses are [m]: the distance from joint 3 (at the
    pose) to the nearer edge of the annulus ``|l1 - l2| <= |joint 3 - joint 1| <= l1 + l2``;
    negative outside.  For a planner's constraint (a float for one pose, (N,) for N).

    Examples
    --------
    >>> from nonprehensile.arm import ArmParams
    >>> round(float(reach_margin(ArmParams(), [-0.25, 0.13, 1.5707963267948966])), 6)
    0.2
    """
    arm = _check_arm(arm)
    p, single = _rows(pose, "pose")
    _finite(p, "pose")
    rx, ry = _wrist_offset(arm, p[:, 2])
    d = np.hypot(p[:, 0] + rx - arm.base_xy[0], p[:, 1] + ry - arm.base_xy[1])
    lo, hi = arm.reach
    m = np.minimum(d - lo, hi - d)
    return float(m[0]) if single else _frozen(m)


@dataclass(frozen=True)
class IKSolution:
    """Joint angles of palm poses on one branch.

    ``q`` (N, 3) or (3,) (NaN where unreachable), ``reachable`` (N,) or bool, ``branch`` the
    sign of ``q2``, ``cos_q2`` (N,) the elbow's cosine before clipping (|.| > 1: out of
    reach; the joint-3 distance is then too long or too short).  Read-only arrays.
    """

    q: NDArray[np.float64]
    reachable: Any
    branch: int
    cos_q2: Any


def inverse_kinematics(arm: ArmParams, pose: Any, branch: int | None = None, *,
                       continuous: bool = False) -> IKSolution:
    """Closed-form joint angles for palm poses ``(x_m, y_m, theta_m)`` ((3,) or (N, 3)).

    Parameters
    ----------
    arm : ArmParams
    pose : array_like
        Palm poses in W.
    branch : {1, -1}, optional
        The sign of ``q2`` (default ``arm.elbow``).
    continuous : bool
        Unwrap ``q1`` and ``q3`` along the samples (a trajectory: no 2 pi jumps); the first
        sample stays in (-pi, pi].
    """
    arm = _check_arm(arm)
    branch = arm.elbow if branch is None else branch
    if branch not in (1, -1) or isinstance(branch, bool):
        raise ValueError(f"branch: must be 1 or -1 (got {branch!r})")
    p, single = _rows(pose, "pose")
    _finite(p, "pose")
    rx, ry = _wrist_offset(arm, p[:, 2])
    bx, by = arm.base_xy
    dx, dy = p[:, 0] + rx - bx, p[:, 1] + ry - by   # joint 3 relative to joint 1
    l1, l2 = arm.l1, arm.l2
    c2 = (dx * dx + dy * dy - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    ok = np.abs(c2) <= 1.0
    q2 = branch * np.arccos(np.clip(c2, -1.0, 1.0))
    a1 = np.arctan2(dy, dx) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
    q1 = a1 - arm.base_angle
    q3 = p[:, 2] - a1 - q2
    q = np.column_stack([q1, q2, q3])
    q = np.angle(np.exp(1j * q))   # (-pi, pi]
    if continuous and q.shape[0] > 1:
        q[:, 0] = np.unwrap(q[:, 0])
        q[:, 2] = np.unwrap(q[:, 2])
    q[~ok] = np.nan
    if single:
        return IKSolution(_frozen(q[0]), bool(ok[0]), branch, float(c2[0]))
    ok.setflags(write=False)
    return IKSolution(_frozen(q), ok, branch, _frozen(c2))
