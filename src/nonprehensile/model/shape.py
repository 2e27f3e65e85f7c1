"""The object as a shape: its geometry and inertia, the one place that knows them.

A :class:`ConvexPolygon` is the object's outline in its body frame B (origin at the centre of
mass, vertices counterclockwise) with its mass and moment of inertia about the COM.  Every
other module asks it, never the outline's size or number of sides:

* **faces** in the order the block lands on them: face ``k + 1`` is the face that lands when
  the block rolls counterclockwise (``θ_o`` increasing) about face ``k``'s corner A, so face
  ``k`` rests at the angle :meth:`~ConvexPolygon.rest_angle` ``(k)``, increasing with ``k``.  A
  face index is any integer (a tracked roll goes past a full turn); ``k mod n`` names the side.
* the **corner pair** of face ``k``: the corners playing roles A (left, the first letter of a
  combination) and B (right, the second letter) when the face rests on the palm;
* the COM's **rest height** above face ``k`` and the **rest angle** ``θ_o`` at which it lies
  flat; the **exterior angles** to the neighbouring faces (how far a one-corner roll turns
  before the next face lands);
* :meth:`~ConvexPolygon.face_index`, the face nearest the palm at an orientation;
* :meth:`~ConvexPolygon.packed`, the float array the compiled kernels read (layout ``SH_*`` and
  ``FC_*`` in :mod:`nonprehensile.model.layout`), built once.

:class:`Rectangle` is the first instance (``Params.shape``); a later shape is another
subclass or a ``ConvexPolygon`` of its own vertices (see docs/architecture.md, "To add a new
shape").

Examples
--------
>>> r = Rectangle(0.0255, 0.0225, 0.075)
>>> r.n_faces, r.face_corners(0).tolist(), r.rest_height(1)
(4, [[-0.0255, -0.0225], [0.0255, -0.0225]], 0.0255)
>>> r.face_index(1.4), r.rest_angle(-1) == -0.5 * math.pi
(1, True)
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nonprehensile.errors import InputError

from .layout import (
    FACE_SIZE,
    FC_AX,
    FC_AY,
    FC_BX,
    FC_BY,
    FC_EXT_CCW,
    FC_EXT_CW,
    FC_HEIGHT,
    FC_REST,
    SH_FACES,
    SH_N,
    SH_REACH,
)

__all__ = ["ConvexPolygon", "Rectangle", "rectangle_inertia"]

_TWO_PI = 2.0 * math.pi


def rectangle_inertia(m: float, l_o: float, w_o: float) -> float:
    """Moment of inertia of a uniform rectangle about its centre of mass.

    Parameters
    ----------
    m : float
        Mass in kg.
    l_o, w_o : float
        Semi-length and semi-width in m.

    Returns
    -------
    float
        ``m ((2 l_o)^2 + (2 w_o)^2) / 12`` in kg m^2.

    Examples
    --------
    >>> round(rectangle_inertia(0.075, 0.0255, 0.0225) * 1e6, 3)
    28.913
    """
    return m * ((2.0 * l_o) ** 2 + (2.0 * w_o) ** 2) / 12.0


def _uniform_inertia(v: NDArray[np.float64], m: float) -> float:
    # polar second moment of a uniform polygon about the origin (the shoelace sum), per unit area
    x, y = v[:, 0], v[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    area = 0.5 * float(cross.sum())
    j = float((cross * (x * x + x * xn + xn * xn + y * y + y * yn + yn * yn)).sum()) / 12.0
    return m * j / area


class ConvexPolygon:
    """A convex polygonal object: outline, mass and inertia, and what the model reads of them.

    Parameters
    ----------
    vertices : array_like, shape (n, 2)
        The corners in the body frame B (origin at the COM), counterclockwise, ``n >= 3``;
        vertex 0 and vertex 1 are face 0's corners A and B (face 0 rests at ``θ_o = 0``, so
        the edge from vertex 0 to vertex 1 must point along +x).
    mass : float
        Mass in kg, > 0.
    inertia : float, optional
        Moment of inertia about the COM in kg m^2, > 0; default: a uniform polygon's.

    Raises
    ------
    InputError
        One line naming ``vertices``, ``mass`` or ``inertia`` when it is not valid (not
        convex and counterclockwise, the COM not inside, face 0 not along +x, ...).
    """

    def __init__(self, vertices: Any, mass: float, inertia: float | None = None) -> None:
        v = np.array(vertices, dtype=float)
        if v.ndim != 2 or v.shape[1] != 2 or v.shape[0] < 3 or not np.all(np.isfinite(v)):
            raise InputError(f"vertices: expected n >= 3 finite (x, y) pairs (got shape {v.shape})")
        if not (math.isfinite(mass) and mass > 0.0):
            raise InputError(f"mass: must be > 0 (got {mass!r})")
        e = np.roll(v, -1, axis=0) - v
        turn = e[:, 0] * np.roll(e, -1, axis=0)[:, 1] - e[:, 1] * np.roll(e, -1, axis=0)[:, 0]
        if not np.all(turn > 0.0):
            raise InputError("vertices: must be a strictly convex polygon, counterclockwise")
        # the origin is the COM: it must lie strictly inside (left of every edge)
        if not np.all(e[:, 0] * (-v[:, 1]) - e[:, 1] * (-v[:, 0]) > 0.0):
            raise InputError("vertices: the origin (the centre of mass) must lie inside the polygon")
        if not (e[0, 1] == 0.0 and e[0, 0] > 0.0):
            raise InputError("vertices: the edge from vertex 0 to vertex 1 (face 0) must point along +x")
        self._v = v
        self._v.setflags(write=False)
        self.mass = float(mass)
        self.inertia = _uniform_inertia(v, self.mass) if inertia is None else float(inertia)
        if not (math.isfinite(self.inertia) and self.inertia > 0.0):
            raise InputError(f"inertia: must be > 0 (got {inertia!r})")
        n = v.shape[0]
        # face k (landing order) is the edge from vertex (-k) mod n to vertex (-k + 1) mod n
        self._pairs = np.array([[v[(-k) % n], v[(-k + 1) % n]] for k in range(n)])
        self._pairs.setflags(write=False)
        normals = []
        for a, b in self._pairs:
            d = b - a
            length = math.hypot(d[0], d[1])
            normals.append((d[1] / length, -d[0] / length))  # outward: right of a CCW edge
        self._normals = np.array(normals)
        self._normals.setflags(write=False)
        nx, ny = self._normals[:, 0], self._normals[:, 1]
        self._heights = tuple(float(a[0] * nx[k] + a[1] * ny[k]) for k, (a, _) in enumerate(self._pairs))
        # rolling counterclockwise about A from face k turns by the angle between the normals
        self._ext = tuple(
            math.atan2(abs(nx[k] * ny[(k + 1) % n] - ny[k] * nx[(k + 1) % n]),
                       nx[k] * nx[(k + 1) % n] + ny[k] * ny[(k + 1) % n])
            for k in range(n)
        )
        rests = [-0.5 * math.pi - math.atan2(ny[0], nx[0])]
        for k in range(1, n):
            rests.append(rests[-1] + self._ext[k - 1])
        self._rests = tuple(rests)
        self._reach = float(np.max(np.abs(v[:, 0]) + np.abs(v[:, 1])))
        self._packed = self._pack()

    # ------------------------------------------------------------------ outline
    @property
    def vertices(self) -> NDArray[np.float64]:
        """The corners in B, counterclockwise, shape (n, 2) (read-only)."""
        return self._v

    @property
    def n_faces(self) -> int:
        """The number of faces (sides)."""
        return int(self._v.shape[0])

    def edges(self) -> NDArray[np.float64]:
        """The faces as (corner A, corner B) pairs, shape (n, 2, 2), in landing order."""
        return self._pairs

    def normals(self) -> NDArray[np.float64]:
        """Each face's outward unit normal in B, shape (n, 2), in landing order."""
        return self._normals

    @property
    def reach(self) -> float:
        """The largest ``|x| + |y|`` of a corner in B (a bound on a corner's lever arm)."""
        return self._reach

    # ------------------------------------------------------------------ per face
    def side(self, face: int) -> int:
        """The side ``face mod n`` a face index names."""
        return int(face) % self.n_faces

    def face_corners(self, face: int) -> NDArray[np.float64]:
        """Face ``face``'s corners A (row 0) and B (row 1) in B."""
        return self._pairs[self.side(face)]

    def rest_height(self, face: int) -> float:
        """The COM's height above face ``face`` when it lies on a flat surface."""
        return self._heights[self.side(face)]

    def rest_angle(self, face: int) -> float:
        """``θ_o`` at which face ``face`` lies flat (a full turn per ``n`` faces)."""
        k = int(face)
        j = k % self.n_faces
        return self._rests[j] + ((k - j) // self.n_faces) * _TWO_PI

    def exterior_angle(self, face: int, sign: int) -> float:
        """How far a one-corner roll from face ``face`` turns before the next face lands:
        ``sign = +1`` counterclockwise about A (face + 1 lands), ``-1`` clockwise about B."""
        j = self.side(face)
        return self._ext[j] if sign > 0 else self._ext[(j - 1) % self.n_faces]

    def face_index(self, theta_o: float) -> int:
        """The face nearest the palm at orientation ``theta_o``: the one whose rest angle is
        nearest."""
        th = float(theta_o)
        q = math.floor((th - self._rests[0]) / _TWO_PI)
        best = min((abs(th - self.rest_angle(k)), k)
                    for k in range((q - 1) * self.n_faces, (q + 2) * self.n_faces))
        return best[1]

    # ------------------------------------------------------------------ compiled
    def _pack(self) -> NDArray[np.float64]:
        n = self.n_faces
        out = np.zeros(SH_FACES + n * FACE_SIZE)
        out[SH_N] = n
        out[SH_REACH] = self._reach
        for k in range(n):
            b = SH_FACES + k * FACE_SIZE
            (ax, ay), (bx, by) = self._pairs[k]
            out[b + FC_AX], out[b + FC_AY], out[b + FC_BX], out[b + FC_BY] = ax, ay, bx, by
            out[b + FC_HEIGHT] = self._heights[k]
            out[b + FC_REST] = self._rests[k]
            out[b + FC_EXT_CCW] = self.exterior_angle(k, 1)
            out[b + FC_EXT_CW] = self.exterior_angle(k, -1)
        out.setflags(write=False)
        return out

    def packed(self) -> NDArray[np.float64]:
        """The float array the compiled kernels read (``SH_*``, then ``FC_*`` per face), built
        once (read-only)."""
        return self._packed

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, ConvexPolygon):
            return NotImplemented
        return (type(self) is type(other) and np.array_equal(self._v, other._v)
                and self.mass == other.mass and self.inertia == other.inertia)

    def __hash__(self) -> int:
        return hash((type(self).__name__, self._v.tobytes(), self.mass, self.inertia))

    def __repr__(self) -> str:
        return f"{type(self).__name__}(vertices={self._v.tolist()}, mass={self.mass}, inertia={self.inertia})"


class Rectangle(ConvexPolygon):
    """A ``2 l x 2 w`` rectangle: ``l`` along the palm at ``θ_o = 0``, ``w`` normal to it.

    Parameters
    ----------
    l, w : float
        Semi-length and semi-width in m, > 0.
    mass : float
        Mass in kg.
    inertia : float, optional
        About the COM, kg m^2; default the uniform block's :func:`rectangle_inertia`.

    Examples
    --------
    >>> r = Rectangle(0.02, 0.005, 1.0)
    >>> r.vertices.tolist()
    [[-0.02, -0.005], [0.02, -0.005], [0.02, 0.005], [-0.02, 0.005]]
    >>> [r.rest_height(k) for k in range(4)], r.face_index(-0.9)
    ([0.005, 0.02, 0.005, 0.02], -1)
    """

    def __init__(self, l: float, w: float, mass: float, inertia: float | None = None) -> None:  # noqa: E741
        for name, value in (("l", l), ("w", w)):
            if not (math.isfinite(value) and value > 0.0):
                raise InputError(f"{name}: must be > 0 (got {value!r})")
        self.l, self.w = float(l), float(w)
        super().__init__([[-l, -w], [l, -w], [l, w], [-l, w]], mass,
                         rectangle_inertia(mass, l, w) if inertia is None else inertia)

    def face_index(self, theta_o: float) -> int:
        """``round(theta_o / (pi/2))``: the quarter turns are equal, so the nearest rest angle
        is a rounding (the same as :meth:`ConvexPolygon.face_index`, in one operation)."""
        return int(round(float(theta_o) / (0.5 * math.pi)))
