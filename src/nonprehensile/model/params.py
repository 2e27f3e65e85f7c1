"""Physical parameters of the palm–object system.

The defaults are the seed thesis's chapter 8 table (see ``shared/docs/model-notes.md``):
a 0.051 m x 0.045 m block of 75 g with friction coefficient 1.5 on a table inclined at
23 degrees.  The palm size is not in the thesis; we choose a 0.20 m x 0.02 m palm
(semi-dimensions ``l_m = 0.10``, ``w_m = 0.01``).

All lengths are *semi*-dimensions in metres, SI units throughout.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, PrivateAttr

__all__ = ["Params", "DEFAULT_INCLINE_DEG", "G_EARTH", "rectangle_inertia"]

#: Table incline of the thesis setup, degrees.
DEFAULT_INCLINE_DEG = 23.0
#: Standard gravity, m/s^2.
G_EARTH = 9.81

# Order of the packed tuple used by the hot loops (``Params.packed``).
_PACKED = ("m", "mu", "g", "l_o", "w_o", "l_m", "w_m", "I_o")

# field -> (lower bound, strict?) ; None: no bound.  Upper bounds handled separately.
_BOUNDS: dict[str, tuple[float, bool]] = {
    "m": (0.0, True),
    "mu": (0.0, False),
    "g": (0.0, False),
    "g_earth": (0.0, True),
    "incline_deg": (0.0, False),
    "l_o": (0.0, True),
    "w_o": (0.0, True),
    "l_m": (0.0, True),
    "w_m": (0.0, True),
    "I_o": (0.0, True),
}
_FIELDS = tuple(_BOUNDS)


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


def _as_number(name: str, value: Any) -> float:
    # bool is an int subclass; a flag is never a physical quantity.
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        try:
            import numpy as np  # numpy scalars are fine

            if isinstance(value, np.generic) and np.issubdtype(type(value), np.number):
                value = float(value)
            else:
                raise TypeError
        except TypeError:
            raise ValueError(f"{name}: must be a number (got {value!r})") from None
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name}: must be finite (got {value!r})")
    return value


def _check_bound(name: str, value: float) -> None:
    low, strict = _BOUNDS[name]
    if strict and not value > low:
        raise ValueError(f"{name}: must be > {low:g} (got {value!r})")
    if not strict and not value >= low:
        raise ValueError(f"{name}: must be >= {low:g} (got {value!r})")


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
        Object inertia about its COM [kg m^2], default ``m((2l_o)^2 + (2w_o)^2)/12``.

    Raises
    ------
    ValueError
        On any invalid value, with a one-line message that starts with the field name,
        e.g. ``"m: must be > 0 (got -1.0)"``.

    Examples
    --------
    >>> p = Params()
    >>> round(p.g, 3)
    3.833
    >>> Params(mu=0.5).mu
    0.5
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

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

    _packed: tuple = PrivateAttr(default=())

    def __init__(self, **data: Any) -> None:
        clean = self._validated(data)
        super().__init__(**clean)

    @staticmethod
    def _validated(data: Mapping[str, Any]) -> dict[str, float]:
        # Validate by hand so that every error is one line starting with the field name
        # (pydantic's ValidationError is multi-line).
        for key in data:
            if key not in _FIELDS:
                raise ValueError(f"{key}: unknown parameter (known: {', '.join(_FIELDS)})")
        clean = {k: _as_number(k, v) for k, v in data.items() if v is not None}
        for k, v in clean.items():
            _check_bound(k, v)
        if clean.get("incline_deg", 0.0) > 90.0:
            raise ValueError(f"incline_deg: must be <= 90 (got {clean['incline_deg']!r})")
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
        m = clean.setdefault("m", 0.075)
        l_o = clean.setdefault("l_o", 0.0255)
        w_o = clean.setdefault("w_o", 0.0225)
        clean.setdefault("I_o", rectangle_inertia(m, l_o, w_o))
        return clean

    def model_post_init(self, __context: Any) -> None:
        # A plain tuple for the hot loops: attribute access on a pydantic model is slow.
        self._packed = tuple(float(getattr(self, k)) for k in _PACKED)

    @property
    def packed(self) -> tuple[float, ...]:
        """Plain tuple ``(m, mu, g, l_o, w_o, l_m, w_m, I_o)`` for inner loops."""
        return self._packed

    @property
    def friction_angle(self) -> float:
        """Friction angle ``sigma = atan(mu)`` [rad]."""
        return math.atan(self.mu)

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> Params:
        """Build from a mapping of field names to values (unknown keys are errors)."""
        if not isinstance(data, Mapping):
            raise ValueError(f"params: expected a mapping (got {type(data).__name__})")
        return cls(**dict(data))

    @classmethod
    def from_yaml(cls, path: str | Path) -> Params:
        """Read a YAML file holding a mapping of field names to values.

        An empty file gives the defaults.  A top-level ``params:`` key is also accepted.
        """
        from nonprehensile.files import read_yaml

        try:
            data = read_yaml(path)
        except ValueError as exc:
            raise ValueError(f"params: {exc}") from None
        if data is None:
            data = {}
        if isinstance(data, Mapping) and set(data) == {"params"}:
            data = data["params"] or {}
        return cls.from_mapping(data)

    def to_dict(self) -> dict[str, float]:
        """All fields as a plain ``dict`` (round-trips through :meth:`from_mapping`
        except that ``g`` and ``incline_deg`` are both present and consistent)."""
        return {k: float(getattr(self, k)) for k in _FIELDS}
