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

__all__ = ["ConvexPolygon", "Rectangle", "rectangle_inertia", "BUILTIN_SHAPES", "builtin_shape",
           "builtin_outline"]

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


def _shoelace(v: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
    # each corner's coordinates, the next corner's, and their cross products: the terms of the
    # shoelace sums (area, centroid, second moment)
    x, y = v[:, 0], v[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    return x, y, xn, yn, x * yn - xn * y


def _turns(v: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    # the edges and the cross product of each edge with the next (> 0: a left turn, convex)
    e = np.roll(v, -1, axis=0) - v
    en = np.roll(e, -1, axis=0)
    return e, e[:, 0] * en[:, 1] - e[:, 1] * en[:, 0]


def _uniform_inertia(v: NDArray[np.float64], m: float) -> float:
    # polar second moment of a uniform polygon about the origin (the shoelace sum), per unit area
    x, y, xn, yn, cross = _shoelace(v)
    area = 0.5 * float(cross.sum())
    j = float((cross * (x * x + x * xn + xn * xn + y * y + y * yn + yn * yn)).sum()) / 12.0
    return m * j / area


def _outline(vertices: Any) -> tuple[NDArray[np.float64], float]:
    """The vertices as an (n, 2) float array and the signed area, or a one-line InputError."""
    try:
        v = np.array(vertices, dtype=float)
    except (TypeError, ValueError):
        raise InputError("vertices: expected a list of (x, y) pairs of numbers") from None
    if v.ndim != 2 or v.shape[1] != 2:
        raise InputError(f"vertices: expected a list of (x, y) pairs (got shape {v.shape})")
    if v.shape[0] < 3:
        raise InputError(f"vertices: a polygon needs at least 3 corners (got {v.shape[0]})")
    if not np.all(np.isfinite(v)):
        raise InputError("vertices: every coordinate must be finite")
    area = 0.5 * float(_shoelace(v)[4].sum())
    scale = float(np.max(np.abs(v - v.mean(axis=0)))) ** 2
    if not abs(area) > 1e-12 * scale or scale == 0.0:
        raise InputError(f"vertices: the polygon has zero area (area {area:.3g})")
    if area < 0.0:
        raise InputError("vertices: the corners run clockwise; give them counterclockwise")
    turn = _turns(v)[1]
    if not np.all(turn > 1e-12 * scale):
        k = int(np.argmin(turn)) + 1
        raise InputError(f"vertices: not strictly convex (corner {k % v.shape[0]} is reflex or collinear)")
    return v, area


def _centroid(v: NDArray[np.float64], area: float) -> NDArray[np.float64]:
    # the shoelace centroid of a polygon of signed area ``area``
    x, y, xn, yn, cross = _shoelace(v)
    return np.array([float(((x + xn) * cross).sum()), float(((y + yn) * cross).sum())]) / (6.0 * area)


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
        e, turn = _turns(v)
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

    # ------------------------------------------------------------------ outline in any frame
    @classmethod
    def uniform(cls, vertices: Any, mass: float) -> ConvexPolygon:
        """A uniform-density polygon from its outline given in any frame, with any origin.

        The centroid and the polar moment of inertia about it are the exact shoelace sums; the
        outline is translated so that the centroid is the origin and then, if the user's edge
        from vertex 0 to vertex 1 does not already point along +x, turned about the centroid so
        that it does: that edge is face 0 (the face resting on the palm at ``θ_o = 0``), and
        the vertex order is kept.  (After a turn vertex 1's ``y`` is set to vertex 0's, a
        change at round-off, so that face 0 lies exactly along +x.)

        Parameters
        ----------
        vertices : array_like, shape (n, 2)
            The corners, counterclockwise, ``n >= 3``, strictly convex.
        mass : float
            Mass in kg, > 0.

        Raises
        ------
        InputError
            One line naming ``vertices`` or ``mass``: fewer than 3 corners, a value not finite,
            clockwise order, zero area, not strictly convex (a reflex or collinear corner),
            the centroid not strictly inside.

        Examples
        --------
        >>> t = ConvexPolygon.uniform([[0, 0], [3, 0], [0, 3]], 1.0)
        >>> t.vertices.tolist(), t.inertia
        ([[-1.0, -1.0], [2.0, -1.0], [-1.0, 2.0]], 1.0)
        """
        v, area = _outline(vertices)
        if not (isinstance(mass, (int, float, np.integer, np.floating)) and not isinstance(mass, bool)
                and math.isfinite(mass) and mass > 0.0):
            raise InputError(f"mass: must be a finite number > 0 (got {mass!r})")
        c = _centroid(v, area)
        v = v - c
        d = v[1] - v[0]
        if not (d[1] == 0.0 and d[0] > 0.0):
            phi = math.atan2(d[1], d[0])
            cs, sn = math.cos(-phi), math.sin(-phi)
            v = v @ np.array([[cs, sn], [-sn, cs]])
            v[1, 1] = v[0, 1]
        return cls(v, float(mass), _uniform_inertia(v, float(mass)))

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


# ---------------------------------------------------------------------- built-in shapes
#: The built-in shapes' names (:func:`builtin_shape`).
BUILTIN_SHAPES = ("rectangle", "triangle", "pentagon", "hexagon", "bar")
#: The default block's half-sizes (Params' l_o, w_o) and its area.
_BLOCK_L, _BLOCK_W = 0.0255, 0.0225
_BLOCK_AREA = 4.0 * _BLOCK_L * _BLOCK_W
#: The bar's length along the palm by default (half the default palm) and its aspect ratio.
_BAR_LENGTH, _BAR_ASPECT = 0.10, 8.0


def _regular(n: int, size: float | None) -> NDArray[np.float64]:
    # a regular n-gon with face 0 (vertex 0 -> 1) at the bottom, extent ``size`` along x at
    # θ_o = 0; by default the circumradius that gives it the default block's area
    ang = -0.5 * math.pi - math.pi / n + 2.0 * math.pi * np.arange(n) / n
    unit = np.column_stack([np.cos(ang), np.sin(ang)])
    if size is None:
        r = math.sqrt(_BLOCK_AREA / (0.5 * n * math.sin(2.0 * math.pi / n)))
    else:
        r = size / float(unit[:, 0].max() - unit[:, 0].min())
    return r * unit


def builtin_outline(name: str, size: float | None = None) -> NDArray[np.float64]:
    """The outline (counterclockwise, face 0 first along +x) of a built-in shape.

    ``size`` is the outline's extent along the palm when face 0 rests on it (m); by default
    each shape has the default block's area (0.051 m x 0.045 m) except the bar, which is half
    the default palm long (0.10 m x 0.0125 m).  See :func:`builtin_shape`.

    Examples
    --------
    >>> np.round(builtin_outline("triangle", 0.06), 6).tolist()
    [[-0.03, 0.0], [0.03, 0.0], [0.0, 0.051962]]
    """
    if name not in BUILTIN_SHAPES:
        raise InputError(f"name: unknown shape {name!r} (known: {', '.join(BUILTIN_SHAPES)})")
    if size is not None and not (isinstance(size, (int, float, np.integer, np.floating))
                                 and not isinstance(size, bool) and math.isfinite(size) and size > 0.0):
        raise InputError(f"size: must be a finite number > 0 (got {size!r})")
    if name in ("rectangle", "bar"):
        if name == "rectangle":
            l, w = (_BLOCK_L, _BLOCK_W) if size is None else (0.5 * size, 0.5 * size * _BLOCK_W / _BLOCK_L)  # noqa: E741
        else:
            length = _BAR_LENGTH if size is None else float(size)
            l, w = 0.5 * length, 0.5 * length / _BAR_ASPECT  # noqa: E741
        return np.array([[-l, -w], [l, -w], [l, w], [-l, w]])
    if name == "triangle":
        s = math.sqrt(4.0 * _BLOCK_AREA / math.sqrt(3.0)) if size is None else float(size)
        return np.array([[-0.5 * s, 0.0], [0.5 * s, 0.0], [0.0, 0.5 * math.sqrt(3.0) * s]])
    return _regular(5 if name == "pentagon" else 6, size)


def builtin_shape(name: str, mass: float = 0.075, size: float | None = None) -> ConvexPolygon:
    """A built-in shape of uniform density: ``rectangle`` (the default block, 0.051 m x
    0.045 m), ``triangle`` (equilateral), ``pentagon``, ``hexagon`` (regular) or ``bar``
    (an 8:1 rectangle lying on its long face).

    ``size`` is the extent along the palm when face 0 rests on it (m).  By default each shape
    has the default block's area, 2.295e-3 m^2 (the same density at the default mass): the
    triangle's side 0.0728 m, the pentagon's circumradius 0.0311 m (0.0591 m along the palm),
    the hexagon's 0.0297 m (0.0594 m along the palm); the bar is 0.10 m x 0.0125 m (half the
    default palm long).  All fit the default palm (0.20 m).  ``rectangle`` and ``bar`` are
    :class:`Rectangle` s, the others :meth:`ConvexPolygon.uniform`.

    Examples
    --------
    >>> builtin_shape("rectangle") == Rectangle(0.0255, 0.0225, 0.075)
    True
    >>> h = builtin_shape("hexagon")
    >>> h.n_faces, round(float(np.ptp(h.vertices[:, 0])), 4)
    (6, 0.0594)
    """
    v = builtin_outline(name, size)
    if name in ("rectangle", "bar"):
        return Rectangle(float(v[1, 0]), float(v[2, 1]), mass)
    return ConvexPolygon.uniform(v, mass)
