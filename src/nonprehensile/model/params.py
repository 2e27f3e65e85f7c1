"""Physical parameters of the palm–object system.

The defaults are the seed thesis's chapter 8 table:
a 0.051 m x 0.045 m block of 75 g with friction coefficient 1.5 on a table inclined at
23 degrees.  The palm size is not in the thesis; we choose a 0.20 m x 0.02 m palm
(semi-dimensions ``l_m = 0.10``, ``w_m = 0.01``).

All lengths are *semi*-dimensions in metres, SI units throughout.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, PrivateAttr, field_serializer, model_validator

from nonprehensile.errors import InputError
from nonprehensile.files import as_number
from nonprehensile.model.layout import PACKED_FIELDS as _PACKED  # order of Params.packed
from nonprehensile.model.shape import BUILTIN_SHAPES, ConvexPolygon, Rectangle, builtin_outline, rectangle_inertia

__all__ = ["Params", "PolygonSpec", "DEFAULT_INCLINE_DEG", "G_EARTH", "rectangle_inertia"]

#: Table incline of the thesis setup, degrees.
DEFAULT_INCLINE_DEG = 23.0
#: Standard gravity, m/s^2.
G_EARTH = 9.81


# field -> (low, low is strict?, smallest accepted, largest accepted).  The caps keep every
# product and quotient of the contact dynamics (m g, I_o, 1/m, 1/I_o, g l_o / w_o, ...) far
# from overflow and underflow while leaving any laboratory set-up well inside: 1 mg .. 10 t,
# lengths 10 µm .. 100 m.
# A level table (g = 0) leaves nothing pressing the block on a resting palm: every rest state
# sits on the boundary between FF and NN and the contact forces vanish.
_G_MIN = 1e-3
_BOUNDS: dict[str, tuple[float, bool, float, float]] = {
    "m": (0.0, True, 1e-6, 1e4),
    "mu": (0.0, False, 0.0, 100.0),
    "g": (0.0, True, _G_MIN, 1e3),
    "g_earth": (0.0, True, _G_MIN, 1e3),
    "incline_deg": (0.0, True, 0.0, 90.0),
    "l_o": (0.0, True, 1e-5, 100.0),
    "w_o": (0.0, True, 1e-5, 100.0),
    "l_m": (0.0, True, 1e-5, 100.0),
    "w_m": (0.0, True, 1e-5, 100.0),
    "I_o": (0.0, True, 0.0, math.inf),  # bounded above by the block's mass and size (below)
}
_FIELDS = tuple(_BOUNDS)
#: The optional object outline (not a number: see :func:`polygon_shape`).
_POLYGON = "polygon"
_POLYGON_KEYS = ("name", "size", "vertices", "body_vertices")


def _pairs(key: str, value: Any) -> list[list[float]]:
    if not isinstance(value, (list, tuple)) or not all(
            isinstance(r, (list, tuple)) and len(r) == 2 for r in value):
        raise ValueError(f"polygon.{key}: expected a list of [x, y] pairs (got {value!r})"[:200])
    return [[_as_number(f"polygon.{key}", a), _as_number(f"polygon.{key}", b)] for a, b in value]


def polygon_spec(value: Any) -> dict[str, Any]:
    """The canonical form of a ``polygon`` mapping (plain floats and lists), or a one-line
    ``ValueError`` naming ``polygon.<key>``.

    One of ``{name: <built-in>, size: <m, optional>}`` (:func:`~nonprehensile.model.shape.builtin_shape`),
    ``{vertices: [[x, y], ...]}`` (an outline in any frame, uniform density:
    :meth:`~nonprehensile.model.shape.ConvexPolygon.uniform`) or ``{body_vertices: [[x, y], ...]}``
    (the corners in the body frame as they are: COM at the origin, counterclockwise, face 0
    along +x; what :meth:`Params.with_shape` writes).
    """
    if not isinstance(value, Mapping):
        raise ValueError("polygon: expected a mapping with name, vertices or body_vertices "
                         f"(got {type(value).__name__})")
    for key in value:
        if key not in _POLYGON_KEYS:
            raise ValueError(f"polygon.{key}: unknown key (known: {', '.join(_POLYGON_KEYS)})")
    given = [k for k in ("name", "vertices", "body_vertices") if k in value]
    if len(given) != 1:
        raise ValueError("polygon: give exactly one of name, vertices, body_vertices"
                         + (f" (got {', '.join(given)})" if given else ""))
    if "size" in value and given[0] != "name":
        raise ValueError("polygon.size: only with polygon.name (a built-in shape)")
    key = given[0]
    if key == "name":
        name = value["name"]
        if name not in BUILTIN_SHAPES:
            raise ValueError(f"polygon.name: unknown shape {name!r} (known: {', '.join(BUILTIN_SHAPES)})")
        spec: dict[str, Any] = {"name": str(name)}
        if value.get("size") is not None or "size" in value:
            spec["size"] = _as_number("polygon.size", value["size"])
        return spec
    return {key: _pairs(key, value[key])}


def _frozen(value: Any) -> Any:
    # lists (of lists) as tuples (of tuples): an outline nobody can edit in place
    return tuple(_frozen(v) for v in value) if isinstance(value, (list, tuple)) else value


def _thawed(value: Any) -> Any:
    # the plain form of a spec's value: tuples (and lists) as new lists, mappings as new dicts
    if isinstance(value, Mapping):
        return {str(k): _thawed(v) for k, v in value.items()}
    return [_thawed(v) for v in value] if isinstance(value, (list, tuple)) else value


class PolygonSpec(Mapping):
    """A canonical ``polygon`` spec (:func:`polygon_spec`), read-only: ``Params.polygon``.

    A mapping like the one it was made from (``spec["name"]``, ``spec["vertices"]``, ``"size" in
    spec``), with outlines as tuples of ``(x, y)`` tuples; it cannot be changed in place (``Params``
    is frozen, and its shape, packed arrays and caches are built from this spec once, so an edit
    would have left them describing another object).  :meth:`plain` gives a plain ``dict`` copy
    (lists), as files hold it; equality compares plain forms, so a spec equals the ``dict`` it
    came from.

    Examples
    --------
    >>> s = PolygonSpec({"vertices": [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]})
    >>> s["vertices"][1], s == {"vertices": [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]}
    ((1.0, 0.0), True)
    >>> s.plain()
    {'vertices': [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]}
    """

    __slots__ = ("_items",)
    _items: tuple[tuple[str, Any], ...]

    def __init__(self, spec: Mapping[str, Any]) -> None:
        object.__setattr__(self, "_items", tuple((str(k), _frozen(v)) for k, v in spec.items()))

    def __getitem__(self, key: str) -> Any:
        for k, v in self._items:
            if k == key:
                return v
        raise KeyError(key)

    def __iter__(self) -> Iterator[str]:
        return (k for k, _ in self._items)

    def __len__(self) -> int:
        return len(self._items)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("PolygonSpec is read-only (Params are frozen): build a new Params instead")

    def __delattr__(self, name: str) -> None:
        raise AttributeError("PolygonSpec is read-only (Params are frozen): build a new Params instead")

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Mapping):
            return NotImplemented
        return self.plain() == _thawed(other)

    def __hash__(self) -> int:
        return hash(self._items)

    def __reduce__(self) -> tuple[Any, ...]:
        return (PolygonSpec, (self.plain(),))

    def __repr__(self) -> str:
        return f"PolygonSpec({self.plain()!r})"

    def plain(self) -> dict[str, Any]:
        """A plain ``dict`` copy (outlines as lists of ``[x, y]`` lists), as a file holds it."""
        return {k: _thawed(v) for k, v in self._items}


def polygon_shape(spec: Mapping[str, Any], mass: float, inertia: float | None = None) -> ConvexPolygon:
    """The shape a canonical ``polygon`` spec (:func:`polygon_spec`) names, of mass ``mass`` and
    inertia ``inertia`` (default the uniform polygon's); errors name ``polygon.<key>``."""
    try:
        if "name" in spec:
            v = builtin_outline(spec["name"], spec.get("size"))
            if spec["name"] in ("rectangle", "bar"):
                return Rectangle(float(v[1, 0]), float(v[2, 1]), mass, inertia)
            shape = ConvexPolygon.uniform(v, mass)
        elif "vertices" in spec:
            shape = ConvexPolygon.uniform(spec["vertices"], mass)
        else:
            return ConvexPolygon(spec["body_vertices"], mass, inertia)
    except InputError as exc:
        raise ValueError(f"polygon.{exc}") from None
    return shape if inertia is None else ConvexPolygon(shape.vertices, mass, inertia)


def _half_extents(shape: ConvexPolygon) -> tuple[float, float]:
    # l_o, w_o of a polygon: the half-sizes of the smallest box about the COM (axes of B) that
    # holds it; a rectangle's own half-sizes
    v = shape.vertices
    return float(abs(v[:, 0]).max()), float(abs(v[:, 1]).max())


def _as_number(name: str, value: Any) -> float:
    # The files' one rule for numbers: no bool, no None, no word; finite (nonprehensile.files).
    try:
        return as_number(value)
    except ValueError as exc:
        raise ValueError(f"{name}: {exc}") from None


def _check_bound(name: str, value: float) -> None:
    low, strict, smallest, largest = _BOUNDS[name]
    if strict and not value > low:
        raise ValueError(f"{name}: must be > {low:g} (got {value!r})")
    if not strict and not value >= low:
        raise ValueError(f"{name}: must be >= {low:g} (got {value!r})")
    if value < smallest:
        raise ValueError(f"{name}: must be >= {smallest:g} (got {value!r})")
    if value > largest:
        raise ValueError(f"{name}: must be <= {largest:g} (got {value!r})")


class Params(BaseModel):
    """Frozen, validated parameters of the palm–object system.

    Parameters
    ----------
    m : float
        Object mass [kg], default 0.075.
    mu : float
        Coulomb friction coefficient palm–object, default 1.5.
    g : float
        In-plane gravity [m/s^2], default ``g_earth * sin(incline_deg)`` = 3.833.  When
        given explicitly, ``incline_deg`` is derived from it (giving both inconsistently
        is an error).
    incline_deg : float
        Table incline [deg], default 23.
    g_earth : float
        Gravity magnitude [m/s^2], default 9.81.
    l_o, w_o : float
        Object semi-length (along the palm at theta_o = 0) and semi-width [m],
        defaults 0.0255 and 0.0225.
    l_m, w_m : float
        Palm semi-length and semi-thickness [m], defaults 0.10 and 0.01 (our choice: the
        thesis does not give a palm size).
    I_o : float
        Object inertia about its COM [kg m^2], default ``m((2l_o)^2 + (2w_o)^2)/12`` (with
        ``polygon``, the uniform polygon's).
    polygon : mapping, optional
        The object as any convex polygon (:func:`polygon_spec`; kept as a read-only
        :class:`PolygonSpec`): ``{name: hexagon, size: 0.06}``
        (a built-in shape, :func:`~nonprehensile.model.shape.builtin_shape`), ``{vertices:
        [[x, y], ...]}`` (an outline in any frame, uniform density) or ``{body_vertices: ...}``
        (corners in the body frame as given).  Its mass is ``m``, its inertia ``I_o``.  Then
        ``l_o`` and ``w_o`` are derived, not given: the polygon's half-extents about its COM
        (the largest ``|x|``, ``|y|`` of a corner in B), and the palm fit is ``l_o < l_m``.
        Absent (or None), the object is the ``2 l_o x 2 w_o`` rectangle, as always.

    Ranges (so that nothing downstream overflows, and the block fits the palm):
    ``m`` in [1e-6, 1e4] kg; ``mu`` in [0, 100]; ``g_earth`` in [1e-3, 1000] m/s^2 and
    ``1e-3 <= g <= g_earth`` (a level table, g = 0, holds nothing on the palm);
    ``incline_deg`` in (0, 90]; ``l_o, w_o, l_m, w_m`` in
    [1e-5, 100] m with ``l_o < l_m`` (a flat block lies wholly on the palm);
    ``0 < I_o <= m (l_o^2 + w_o^2)`` (no mass distribution inside the block exceeds it).

    Raises
    ------
    ValueError
        On any invalid value, with a one-line message that starts with the field name,
        e.g. ``"m: must be > 0 (got -1.0)"`` or ``"l_o: the block (2 l_o = 10 m) must be
        shorter than the palm (2 l_m = 0.2 m)"``.

    Examples
    --------
    >>> p = Params()
    >>> round(p.g, 3)
    3.833
    >>> Params(mu=0.5).mu
    0.5
    """

    model_config = ConfigDict(frozen=True, extra="forbid", arbitrary_types_allowed=True)

    m: float = 0.075
    mu: float = 1.5
    g: float = G_EARTH * math.sin(math.radians(DEFAULT_INCLINE_DEG))
    incline_deg: float = DEFAULT_INCLINE_DEG
    g_earth: float = G_EARTH
    l_o: float = 0.0255
    w_o: float = 0.0225
    l_m: float = 0.10
    w_m: float = 0.01
    I_o: float = rectangle_inertia(0.075, 0.0255, 0.0225)
    polygon: PolygonSpec | None = None

    _shape: Any = PrivateAttr(default=None)
    _packed: tuple = PrivateAttr(default=())
    _packed_array: Any = PrivateAttr(default=None)
    _derived: dict = PrivateAttr(default_factory=dict)

    def __init__(self, **data: Any) -> None:
        clean = self._validated(data)
        super().__init__(**clean)

    @model_validator(mode="before")
    @classmethod
    def _validate_any_way(cls, data: Any) -> Any:
        # ``Params.model_validate(...)`` skips ``__init__``: the same checks apply.
        if not isinstance(data, Mapping):
            raise ValueError(f"params: expected a mapping (got {type(data).__name__})")
        return cls._validated(data)

    @staticmethod
    def _validated(data: Mapping[str, Any]) -> dict[str, Any]:
        # Validate by hand so that every error is one line starting with the field name
        # (pydantic's ValidationError is multi-line).
        for key in data:
            if not isinstance(key, str):
                raise ValueError(f"params: parameter names must be strings (got {key!r})")
            if key not in _FIELDS and key != _POLYGON:
                raise ValueError(f"{key}: unknown parameter (known: {', '.join(_FIELDS)}, {_POLYGON})")
        # the outline: absent (or None, as model_dump writes it) is the l_o x w_o rectangle
        raw_polygon = data.get(_POLYGON)
        spec = None if raw_polygon is None else polygon_spec(raw_polygon)
        data = {k: v for k, v in data.items() if k != _POLYGON}
        # An explicit None is an error, not "the default": a file cut off after ``mu:`` must
        # not run on the thesis's friction.
        clean: dict[str, Any] = {k: _as_number(k, v) for k, v in data.items()}
        for k, v in clean.items():
            _check_bound(k, v)
        g_earth = clean.setdefault("g_earth", G_EARTH)
        if "g" in clean:
            g = clean["g"]
            if g > g_earth:
                raise ValueError(f"g: must be <= g_earth = {g_earth:g} (got {g!r})")
            incline = math.degrees(math.asin(g / g_earth))
            if "incline_deg" in clean and not math.isclose(
                clean["incline_deg"], incline, rel_tol=1e-9, abs_tol=1e-9
            ):
                raise ValueError(
                    f"g: inconsistent with incline_deg={clean['incline_deg']!r} "
                    f"(g_earth sin(incline) = {g_earth * math.sin(math.radians(clean['incline_deg'])):.6g}, got {g!r})"
                )
            clean["incline_deg"] = incline
        else:
            incline = clean.setdefault("incline_deg", DEFAULT_INCLINE_DEG)
            clean["g"] = g_earth * math.sin(math.radians(incline))
            if clean["g"] < _G_MIN:
                raise ValueError(f"incline_deg: too small (in-plane gravity g_earth sin(incline) = {clean['g']:.3g} "
                                 f"m/s^2 < {_G_MIN:g}; nothing would hold the block on the palm)")
        m = clean.setdefault("m", 0.075)
        if spec is not None:
            # l_o, w_o are the polygon's half-extents about its COM (derived; given, they must agree)
            shape = polygon_shape(spec, m, clean.get("I_o"))
            for name, value in zip(("l_o", "w_o"), _half_extents(shape), strict=True):
                if name in clean and not math.isclose(clean[name], value, rel_tol=1e-12, abs_tol=0.0):
                    raise ValueError(f"{name}: set by polygon (its half-extent about the COM, {value:.12g} m; "
                                     f"got {clean[name]!r}): leave it out")
                clean[name] = value
                try:
                    _check_bound(name, value)
                except ValueError as exc:
                    raise ValueError(f"polygon: its half-extent {exc}") from None
            clean["I_o"] = shape.inertia
            clean[_POLYGON] = PolygonSpec(spec)
        l_o = clean.setdefault("l_o", 0.0255)
        w_o = clean.setdefault("w_o", 0.0225)
        clean.setdefault("I_o", rectangle_inertia(m, l_o, w_o))
        l_m = clean.setdefault("l_m", 0.10)
        clean.setdefault("w_m", 0.01)
        if spec is not None and not l_o < l_m:
            raise ValueError(f"polygon: the object (reaching {l_o:g} m along the palm from its COM) must fit "
                             f"the palm (half-length l_m = {l_m:g} m)")
        if not l_o < l_m:
            # Both bottom corners of a flat block must rest on the palm (the palm-end guard
            # |s_x| = l_m ends every run at once otherwise).
            name = "l_o" if "l_o" in data or "l_m" not in data else "l_m"
            raise ValueError(f"{name}: the block (2 l_o = {2 * l_o:g} m) must be shorter than the palm "
                             f"(2 l_m = {2 * l_m:g} m)")
        i_max = m * (l_o * l_o + w_o * w_o)
        if clean["I_o"] > i_max:
            # Every mass distribution inside the 2 l_o x 2 w_o rectangle has I <= m (l_o^2 + w_o^2)
            # about its centre (all the mass at the corners).
            raise ValueError(f"I_o: larger than any block of this mass and size can have "
                             f"(m (l_o^2 + w_o^2) = {i_max:.6g} kg m^2, got {clean['I_o']!r})")
        return clean

    @field_serializer(_POLYGON)
    def _dump_polygon(self, value: PolygonSpec | None) -> dict[str, Any] | None:
        # model_dump (and model_dump_json) write the plain form, a copy
        return None if value is None else value.plain()

    def model_post_init(self, __context: Any) -> None:
        import numpy as np

        # the fields feed the object's one shape; the model reads the shape, not l_o and w_o
        if self.polygon is None:
            self._shape = Rectangle(self.l_o, self.w_o, self.m, self.I_o)
        else:
            self._shape = polygon_shape(self.polygon, self.m, self.I_o)
        values = {k: float(getattr(self, k)) for k in _PACKED}
        values["I_o"] = self._shape.inertia
        # A plain tuple for the hot loops: attribute access on a pydantic model is slow.
        self._packed = tuple(values[k] for k in _PACKED) + tuple(float(v) for v in self._shape.packed())
        arr = np.array(self._packed, dtype=np.float64)
        arr.setflags(write=False)
        self._packed_array = arr
        self._derived = {}

    def __getstate__(self) -> dict[Any, Any]:
        # The derived cache holds compiled closures that do not pickle: a copy rebuilds its own.
        state = dict(super().__getstate__())
        private = dict(state.get("__pydantic_private__") or {})
        private["_derived"] = {}
        state["__pydantic_private__"] = private
        return state

    def __eq__(self, other: object) -> bool:
        # The fields decide; the private caches (arrays, derived objects) do not.
        if not isinstance(other, Params):
            return NotImplemented
        return self.to_dict() == other.to_dict()

    def __hash__(self) -> int:
        if self.polygon is None:
            return hash(tuple(sorted(self.to_dict().items())))
        import json

        return hash(json.dumps(self.to_dict(), sort_keys=True))

    @property
    def shape(self) -> ConvexPolygon:
        """The object's shape, built once: without ``polygon`` a
        :class:`~nonprehensile.model.shape.Rectangle` ``2 l_o x 2 w_o`` of mass ``m`` and inertia
        ``I_o``; with it the polygon it names, of mass ``m`` and inertia ``I_o``."""
        return self._shape

    def with_shape(self, shape: ConvexPolygon) -> Params:
        """These parameters with the object ``shape`` (its outline, mass and inertia).

        A :class:`~nonprehensile.model.shape.Rectangle` goes into the fields ``l_o``, ``w_o``,
        ``m``, ``I_o`` (no ``polygon``); any other convex polygon into ``polygon:
        {body_vertices: ...}`` with ``m`` and ``I_o`` (``l_o``, ``w_o`` then its half-extents).
        Either way the copy's ``shape`` equals ``shape``.

        Examples
        --------
        >>> p = Params().with_shape(Rectangle(0.005, 0.02, 0.05))
        >>> (p.l_o, p.w_o, p.m), p.shape.rest_height(0)
        ((0.005, 0.02, 0.05), 0.02)
        >>> t = ConvexPolygon([[-0.02, -0.01], [0.02, -0.01], [0.0, 0.02]], 0.05)
        >>> q = Params().with_shape(t)
        >>> q.shape == t, (q.l_o, q.w_o)
        (True, (0.02, 0.02))
        """
        if not isinstance(shape, ConvexPolygon):
            raise InputError(f"shape: expected a ConvexPolygon, got {type(shape).__name__}")
        fields = {k: v for k, v in self.to_dict().items() if k not in ("incline_deg", "l_o", "w_o", _POLYGON)}
        if type(shape) is Rectangle:
            return Params(**{**fields, "l_o": shape.l, "w_o": shape.w, "m": shape.mass, "I_o": shape.inertia})
        return Params(**{**fields, _POLYGON: {"body_vertices": shape.vertices.tolist()},
                         "m": shape.mass, "I_o": shape.inertia})

    @property
    def packed(self) -> tuple[float, ...]:
        """Plain tuple for inner loops: ``(m, mu, g, l_m, w_m, I_o)`` then the shape's packed
        array (layout ``P_*``, ``SH_*``, ``FC_*`` in :mod:`nonprehensile.model.layout`)."""
        return self._packed

    @property
    def packed_array(self) -> Any:
        """The same values as a read-only float64 array, built once (what compiled kernels take;
        slots named in :mod:`nonprehensile.model.layout`)."""
        return self._packed_array

    def derived(self, key: str, make: Any) -> Any:
        """``make(self)``, computed once per ``Params`` object and kept on it under ``key``.

        The cache for what is built from the parameters alone (a compiled system, packed
        kernel arguments): it lives and dies with this frozen object, so it never outlives or
        confuses the values it was made from.

        Examples
        --------
        >>> p = Params()
        >>> p.derived("weight", lambda q: q.m * q.g) is p.derived("weight", lambda q: 0.0)
        True
        """
        try:
            return self._derived[key]
        except KeyError:
            value = self._derived[key] = make(self)
            return value

    @property
    def friction_angle(self) -> float:
        """Friction angle ``sigma = atan(mu)`` [rad]."""
        return math.atan(self.mu)

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> Params:
        """Build from a mapping of field names to values (unknown keys are errors)."""
        if not isinstance(data, Mapping):
            raise ValueError(f"params: expected a mapping (got {type(data).__name__})")
        for key in data:
            if not isinstance(key, str):
                raise ValueError(f"params: parameter names must be strings (got {key!r})")
        return cls(**dict(data))

    @classmethod
    def from_yaml(cls, path: str | Path) -> Params:
        """Read a YAML file holding a mapping of field names to values.

        An empty file gives the defaults.  A top-level ``params:`` key is also accepted (an
        empty ``params:`` is an error: a file cut off there must not run on the defaults).
        """
        from nonprehensile.files import read_yaml

        try:
            data = read_yaml(path)
        except ValueError as exc:
            raise ValueError(f"params: {exc}") from None
        if data is None:
            data = {}
        if isinstance(data, Mapping) and set(data) == {"params"}:
            data = data["params"]
            if data is None:
                raise ValueError("params: empty (null); give a mapping of parameters, or {} for the defaults")
        return cls.from_mapping(data)

    def to_dict(self) -> dict[str, Any]:
        """All fields as a plain ``dict`` (round-trips through :meth:`from_mapping`
        except that ``g`` and ``incline_deg`` are both present and consistent); ``polygon``
        (a copy of its canonical mapping) only when the object is one."""
        out: dict[str, Any] = {k: float(getattr(self, k)) for k in _FIELDS}
        if self.polygon is not None:
            out[_POLYGON] = self.polygon.plain()
        return out
