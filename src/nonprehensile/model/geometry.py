"""Planar geometry of the palm–object system: frames W, M, B, corners, wrenches, cones.

Frames (see docs/model.md): W world (y up the incline), M palm frame at the palm's
centre with x along the palm and the contact surface at ``y_M = w_m``, B object frame at
its centre of mass.  Angles are counterclockwise positive.

Contact *roles*: the corner playing "A" (left, first letter of a combination) and "B"
(right, second letter) are the two bottom corners of the face the object rests on: the
shape's corner pair of that face (:mod:`nonprehensile.model.shape`, ``params.shape``).  The
face index is the shape's face nearest the palm at ``theta_o`` (:func:`face_index`) unless
given explicitly.  A caller that tracks a roll past the midway between two faces (e.g. a
simulator) passes ``face`` explicitly, so that the pivot keeps its role until the next face
lands.

The role corners and their kinematics (offsets, positions, gaps, velocities relative to M)
are thin wrappers over the compiled kernels (:func:`nonprehensile.model._kernels.role_corners`
and :func:`~nonprehensile.model._kernels.common_into`), the product's one implementation;
``tests/reference/geometry.py`` checks them against an independent formulation.
"""

from __future__ import annotations

import math

import numpy as np

from ._kernel_calls import _ZERO3, _kernels, _pk
from .layout import CM_GAP_A, CM_GAP_B, CM_RAX, CM_RAY, CM_RBX, CM_RBY, CM_VAX, CM_VAY, CM_VBX, CM_VBY
from .state import (
    STATE_DIM, TH_M, TH_O, THD_M, THD_O, X_M, X_O, XD_M, XD_O, Y_M, Y_O, YD_M, YD_O, as_state,
)

__all__ = [
    "J",
    "rotation",
    "face_index",
    "role_corners_body",
    "corner_offsets_palm",
    "corner_positions_palm",
    "corner_velocities_palm",
    "corner_gaps",
    "all_corners_body",
    "object_pose_world",
    "object_velocity_world",
    "corner_positions_world",
    "palm_to_world",
    "world_to_palm",
    "adjoint_wrench_matrix",
    "transform_wrench",
    "friction_cone",
    "composite_wrench_cone",
]

#: Planar cross-product matrix: ``J v`` is ``v`` turned by +90 degrees.
J = np.array([[0.0, -1.0], [1.0, 0.0]])


def rotation(theta: float) -> np.ndarray:
    """2x2 rotation matrix ``R(theta)`` (counterclockwise).

    Examples
    --------
    >>> np.round(rotation(math.pi / 2) @ [1.0, 0.0], 12)
    array([0., 1.])
    """
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


def face_index(params, theta_o: float) -> int:
    """Index ``k`` of the face nearest the palm at ``theta_o`` (the object's shape decides:
    ``params.shape.face_index``).

    Examples
    --------
    >>> from nonprehensile.model.params import Params
    >>> face_index(Params(), 0.3), face_index(Params(), 1.4), face_index(Params(), -0.9)
    (0, 1, -1)
    """
    return params.shape.face_index(float(theta_o))


def _face(params, theta_o, face):
    return face_index(params, float(theta_o)) if face is None else int(face)


def role_corners_body(params, theta_o: float = 0.0, face: int | None = None) -> np.ndarray:
    """Body-frame coordinates of the corners playing roles A (row 0) and B (row 1).

    The compiled table :func:`nonprehensile.model._kernels.role_corners` is the one source.

    Examples
    --------
    >>> from nonprehensile.model.params import Params
    >>> role_corners_body(Params())
    array([[-0.0255, -0.0225],
           [ 0.0255, -0.0225]])
    """
    ax, ay, bx, by = _kernels().role_corners(_pk(params), _face(params, theta_o, face))
    return np.array([[ax, ay], [bx, by]])


def all_corners_body(params) -> np.ndarray:
    """The shape's corners in B, counterclockwise from face 0's corner A (a copy)."""
    return np.array(params.shape.vertices)


def _corner_kinematics(params, z, face):
    """``(z, common quantities CM_*)`` from the compiled :func:`~._kernels.common_into`, the
    one implementation of the role corners' offsets, gaps and relative velocities."""
    za = np.asarray(z, dtype=float)
    if za.shape != (STATE_DIM,):
        as_state(za, "z")  # raises its one-line message (the kernel would read past the end)
    return za, _kernels().common(_pk(params), za, _ZERO3, _face(params, za[TH_O], face))


def corner_offsets_palm(params, z, face=None) -> np.ndarray:
    """Offsets ``rho_i = R(theta_o) c_i`` of the role corners from the COM, in M axes."""
    _, cm = _corner_kinematics(params, z, face)
    return np.array([[cm[CM_RAX], cm[CM_RAY]], [cm[CM_RBX], cm[CM_RBY]]])


def corner_positions_palm(params, z, face=None) -> np.ndarray:
    """Role corner positions ``s_i`` in M (rows A, B).

    Examples
    --------
    >>> from nonprehensile.model.params import Params
    >>> from nonprehensile.model.state import flat_rest_state
    >>> p = Params(); s = corner_positions_palm(p, flat_rest_state(p))
    >>> np.round(s[:, 1], 12)        # both on the surface y_M = w_m
    array([0.01, 0.01])
    """
    za, cm = _corner_kinematics(params, z, face)
    x, y = za[X_O], za[Y_O]
    return np.array([[x + cm[CM_RAX], y + cm[CM_RAY]], [x + cm[CM_RBX], y + cm[CM_RBY]]])


def corner_velocities_palm(params, z, face=None) -> np.ndarray:
    """Role corner velocities relative to M, ``ṡ_i = q̇_o + θ̇_o J rho_i`` (rows A, B)."""
    _, cm = _corner_kinematics(params, z, face)
    return np.array([[cm[CM_VAX], cm[CM_VAY]], [cm[CM_VBX], cm[CM_VBY]]])


def corner_gaps(params, z, face=None) -> np.ndarray:
    """Signed gaps ``s_i,y - w_m`` of the role corners above the contact surface."""
    _, cm = _corner_kinematics(params, z, face)
    return np.array([cm[CM_GAP_A], cm[CM_GAP_B]])


def palm_to_world(z, points_m) -> np.ndarray:
    """Map points given in M (rows) to W using the palm pose in ``z``."""
    R = rotation(z[TH_M])
    return np.asarray(points_m, dtype=float) @ R.T + np.array([z[X_M], z[Y_M]])


def world_to_palm(z, points_w) -> np.ndarray:
    """Map points given in W (rows) to M."""
    R = rotation(z[TH_M])
    return (np.asarray(points_w, dtype=float) - np.array([z[X_M], z[Y_M]])) @ R


def object_pose_world(z) -> np.ndarray:
    """Object COM position and orientation in W: ``(x, y, phi)``, ``phi = θ_m + θ_o``.

    Examples
    --------
    >>> from nonprehensile.model.state import make_state
    >>> z = make_state(q_o=(0.1, 0.0, 0.0), q_m=(1.0, 2.0, math.pi / 2))
    >>> np.round(object_pose_world(z), 12)
    array([1.        , 2.1       , 1.57079633])
    """
    p = palm_to_world(z, [[z[X_O], z[Y_O]]])[0]
    return np.array([p[0], p[1], z[TH_M] + z[TH_O]])


def object_velocity_world(z) -> np.ndarray:
    """Object COM velocity and angular velocity in W.

    ``v_o = v_m + R(θ_m)(q̇_o + θ̇_m J q_o)``, ``φ̇ = θ̇_m + θ̇_o``.
    """
    R = rotation(z[TH_M])
    q = np.array([z[X_O], z[Y_O]])
    qd = np.array([z[XD_O], z[YD_O]])
    v = np.array([z[XD_M], z[YD_M]]) + R @ (qd + z[THD_M] * (J @ q))
    return np.array([v[0], v[1], z[THD_M] + z[THD_O]])


def corner_positions_world(params, z, which: str = "all") -> np.ndarray:
    """Object corners in W: ``which="all"`` (the shape's corners, see :func:`all_corners_body`)
    or ``"roles"`` (rows A, B)."""
    corners = all_corners_body(params) if which == "all" else role_corners_body(params, z[TH_O])
    pose = object_pose_world(z)
    return corners @ rotation(pose[2]).T + pose[:2]


# --------------------------------------------------------------------------- wrenches

def adjoint_wrench_matrix(theta_ab: float, p_ab) -> np.ndarray:
    """Planar wrench transform ``A^T`` of Appendix B (B.2), 3x3.

    A wrench ``(f_x, f_y, tau)`` given in frame b (force components in b's axes, torque
    about b's origin) is expressed in frame a (components in a's axes, torque about a's
    origin), where frame b has orientation ``theta_ab`` and origin ``p_ab`` in a:
    ``f_a = R f_b``, ``tau_a = tau_b + p_ab x (R f_b)``.  This is (B.2) in the plane,
    with ``R_bw^T = R(theta_ab)`` and ``-R^T p̂_bw f_b = p_ab x f_a``.

    Examples
    --------
    >>> A = adjoint_wrench_matrix(0.0, (1.0, 0.0))
    >>> A @ [0.0, 2.0, 0.0]          # 2 N up, applied 1 m to the right: +2 N m
    array([0., 2., 2.])
    """
    c, s = math.cos(theta_ab), math.sin(theta_ab)
    px, py = float(p_ab[0]), float(p_ab[1])
    # tau_a = tau_b + px*(f_a,y) - py*(f_a,x), with f_a = R f_b
    return np.array([
        [c, -s, 0.0],
        [s, c, 0.0],
        [px * s - py * c, px * c + py * s, 1.0],
    ])


def transform_wrench(wrench_b, theta_ab: float, p_ab) -> np.ndarray:
    """Apply :func:`adjoint_wrench_matrix` to one wrench or to rows of wrenches."""
    A = adjoint_wrench_matrix(theta_ab, p_ab)
    w = np.asarray(wrench_b, dtype=float)
    return w @ A.T if w.ndim == 2 else A @ w


def friction_cone(mu: float) -> np.ndarray:
    """Unit edges of the Coulomb cone in contact coordinates (tangential, normal).

    Row 0 is the *left* edge ``(-sin σ, cos σ)`` (friction pointing -x: the object slides
    right, R), row 1 the *right* edge ``(sin σ, cos σ)`` (object slides left, L), with
    ``σ = atan(mu)``.

    Examples
    --------
    >>> np.round(friction_cone(1.0), 6)
    array([[-0.707107,  0.707107],
           [ 0.707107,  0.707107]])
    """
    sigma = math.atan(mu)
    s, c = math.sin(sigma), math.cos(sigma)
    return np.array([[-s, c], [s, c]])


def composite_wrench_cone(params, theta_o: float = 0.0, face: int | None = None) -> np.ndarray:
    """Generators of the composite wrench cone of the two role-corner contacts.

    Rows (in the order of (7.1)): corner A left edge, corner A right edge, corner B left
    edge, corner B right edge.  Each row is a wrench ``(f_x, f_y, tau)`` on the object
    with force components in the *palm* axes M and torque about the object's COM.  For a
    flat object (``theta_o = 0``) M and B axes coincide, which is (7.1) with the
    corrected ``δ = atan(w_o/l_o)`` for the rectangle (tests/model/test_geometry.py checks it
    against that closed form).  Any non-negative combination is a contact wrench that the
    fixed contacts can apply.

    Examples
    --------
    >>> from nonprehensile.model.params import Params
    >>> C = composite_wrench_cone(Params())
    >>> C.shape, bool(np.allclose(C[0, :2], friction_cone(Params().mu)[0]))
    ((4, 3), True)
    """
    edges = friction_cone(params.mu)
    R = rotation(theta_o)
    rows = []
    for c in role_corners_body(params, theta_o, face):
        rho = R @ c
        for f in edges:
            rows.append((f[0], f[1], rho[0] * f[1] - rho[1] * f[0]))
    return np.array(rows)
