"""Exact start and goal states of a roll for any convex object, from its faces' geometry.

A roll (FN about corner A, NF about corner B) holds one corner of a face on the palm surface
``y_M = w_m``: the object's palm-frame state follows from the tilt ``θ_o`` and where the corner
sits, by the kinematics of a pinned body.  The built-in roll tasks are written from these
functions with every digit, so a task file's start is the same bit for bit as the computed one
(docs/planning.md, "Exact start states"); nothing here knows a shape by its name, only its
:class:`~nonprehensile.model.shape.ConvexPolygon` (``params.shape``).

* :func:`pivot_state`: the object at tilt ``θ_o`` on corner A (or B) of a face, at rest or
  turning at ``ω`` about the corner (the corner still on the palm).
* :func:`balance_angle`: ``θ_o`` with the centre of mass straight above the corner on a level
  palm (the roll-to-balance goal), for any face and either corner.
* :func:`roll_workspace`: a palm-relative workspace box around a roll from one tilt to another.
* :func:`contact_face`: the face a state of a combination is on — the face nearest the palm
  (``face_index``) where that face's corners have the combination's contacts, else the
  neighbouring face whose corners have them (a roll started past the midway between two faces,
  the bar's from 0.9 rad on face 0's corner A, is still on face 0).

Examples
--------
>>> from nonprehensile.model import Params
>>> p = Params()
>>> round(balance_angle(p), 6)                      # atan2(l_o, w_o) for the block
0.847817
>>> s = pivot_state(p, balance_angle(p))            # COM above A: x = A's x = -l_o
>>> round(s[0], 6), round(s[1] - p.w_m, 6)
(-0.0255, 0.034007)
>>> t = Params(polygon={"name": "triangle"})
>>> round(balance_angle(t), 12) == round(math.pi / 3, 12)   # equilateral: the vertex at 60 deg
True
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["pivot_state", "balance_angle", "roll_workspace", "rest_state", "contact_face"]


def _corner(params: Any, face: int, corner: str) -> NDArray[np.float64]:
    if corner not in ("A", "B"):
        raise ValueError(f"corner: expected 'A' or 'B' (got {corner!r})")
    return np.array(params.shape.face_corners(int(face))[0 if corner == "A" else 1], dtype=float)


def _rot(theta: float) -> NDArray[np.float64]:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


def pivot_state(params: Any, theta: float, *, face: int = 0, corner: str = "A", x_pivot: float | None = None,
                omega: float = 0.0) -> tuple[float, float, float, float, float, float]:
    """The object's palm-frame state ``(x, y, θ, vx, vy, ω)`` pinned on a corner of ``face``.

    The corner (A or B of ``face``, in the body frame ``r``) is at ``(x_pivot, w_m)`` in M and at
    rest relative to the palm: ``q = (x_pivot, w_m) - R(θ) r`` and ``q̇ = -ω J R(θ) r``.
    ``x_pivot`` defaults to where the corner is when the face lies flat with the centre of mass
    at ``x = 0`` (the corner's ``x`` relative to the COM at the face's rest angle).

    Examples
    --------
    >>> from nonprehensile.model import Params
    >>> [round(v, 12) for v in pivot_state(Params(), 0.3)[:3]]
    [-0.007788124177, 0.039030836275, 0.3]
    """
    r = _corner(params, face, corner)
    if x_pivot is None:
        x_pivot = float((_rot(params.shape.rest_angle(int(face))) @ r)[0])
    d = _rot(float(theta)) @ r
    x = float(x_pivot) - float(d[0])
    y = float(params.w_m) - float(d[1])
    # -ω J d, J = [[0, -1], [1, 0]]
    vx, vy = float(omega) * float(d[1]), -float(omega) * float(d[0])
    # + 0.0: at rest the velocities are 0.0, not -0.0 (a task file written from them reads clean)
    return (x, y, float(theta), vx + 0.0, vy + 0.0, float(omega) + 0.0)


def rest_state(params: Any, face: int = 0, x: float = 0.0) -> tuple[float, float, float, float, float, float]:
    """The object lying at rest on ``face`` with its centre of mass at ``x`` on the palm."""
    return (float(x), float(params.w_m + params.shape.rest_height(int(face))),
            float(params.shape.rest_angle(int(face))), 0.0, 0.0, 0.0)


def balance_angle(params: Any, *, face: int = 0, corner: str = "A") -> float:
    """``θ_o`` with the centre of mass straight above a corner of ``face`` on a level palm.

    The corner's body offset ``r`` turned by ``θ`` must point straight down: ``R(θ) r = (0, -|r|)``.
    Rolling counterclockwise about A the angle lies between the face's rest angle and the next
    face's; about B (clockwise) between the previous face's and this one's.

    Examples
    --------
    >>> from nonprehensile.model import Params
    >>> h = Params(polygon={"name": "hexagon"})
    >>> abs(balance_angle(h) - math.pi / 6) < 1e-12, abs(balance_angle(h, corner="B") + math.pi / 6) < 1e-12
    (True, True)
    """
    r = _corner(params, face, corner)
    phi = math.atan2(-r[0], -r[1])  # the turn taking r to straight down, within (-pi, pi]
    # the branch next to the face's rest angle
    rest = params.shape.rest_angle(int(face))
    return phi + 2.0 * math.pi * round((rest - phi) / (2.0 * math.pi))


def roll_workspace(params: Any, theta_from: float, theta_to: float, *, face: int = 0, corner: str = "A",
                   x_pivot: float | None = None, pad_theta: float = 0.55, pad_xy: float = 0.02,
                   v_max: float = 0.5, omega_max: float = 8.0) -> dict[str, Any]:
    """A workspace box (a task file's ``workspace`` mapping) for a roll on a corner of ``face``
    between the tilts ``theta_from`` and ``theta_to``.

    The tilt range is the two ends widened by ``pad_theta`` past the far end and kept inside the
    angles at which a face lands (the face itself and the next face about the corner, short by
    0.01 rad); the position box holds the pinned centre of mass over that range with ``pad_xy``
    around it (``y`` from the palm surface's level 0 up).
    """
    rest = params.shape.rest_angle(int(face))
    sign = 1.0 if corner == "A" else -1.0
    ext = params.shape.exterior_angle(int(face), 1 if corner == "A" else -1)
    lo_t, hi_t = sorted((float(theta_from), float(theta_to)))
    if sign > 0:
        lo, hi = min(lo_t, rest), min(hi_t + pad_theta, rest + ext - 0.01)
    else:
        lo, hi = max(lo_t - pad_theta, rest - ext + 0.01), max(hi_t, rest)
    ths = np.linspace(lo, hi, 201)
    pts = np.array([pivot_state(params, t, face=face, corner=corner, x_pivot=x_pivot)[:2] for t in ths])
    x0, x1 = float(pts[:, 0].min()) - pad_xy, float(pts[:, 0].max()) + pad_xy
    y1 = float(pts[:, 1].max()) + pad_xy
    r3 = lambda v: round(v, 3)  # noqa: E731 - a box's bounds need no more digits
    return {"x": [r3(x0 - 5e-4), r3(x1 + 5e-4)], "y": [0.0, r3(y1 + 5e-4)], "theta": [r3(lo - 5e-4), r3(hi)],
            "v_max": v_max, "omega_max": omega_max}


def contact_face(params: Any, z: Any, combination: str) -> int:
    """The face whose corners A and B have ``combination``'s contacts at the model state ``z``.

    The face nearest the palm (:func:`~nonprehensile.model.geometry.face_index` of ``θ_o``)
    when its corners have them (always so for a state that lies nearer its own face: every
    rectangle task), else the first of the two neighbouring faces whose corners have them, else
    the nearest face (whose contradiction the caller's own check then reports).  Free flight
    (``NN``) has no contact to tell: the nearest face.

    Examples
    --------
    >>> from nonprehensile.model import Params
    >>> bar = Params(polygon={"name": "bar"})
    >>> z = np.concatenate([pivot_state(bar, 0.9), np.zeros(6)])
    >>> bar.shape.face_index(0.9), contact_face(bar, z, "FN")
    (1, 0)
    """
    from nonprehensile.model.layout import TH_O
    from nonprehensile.model.scenarios import contact_claim_problem

    z = np.asarray(z, dtype=float)
    nearest = int(params.shape.face_index(float(z[TH_O])))
    if combination == "NN":
        return nearest
    for face in (nearest, nearest - 1, nearest + 1):
        if contact_claim_problem(params, z, combination, "", face=face) is None:
            return face
    return nearest
