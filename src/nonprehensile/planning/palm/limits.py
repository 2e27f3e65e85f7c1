"""What a plan must respect so that a robot can execute it: contact margins and palm limits.

Two task fields (single-mode and multi-mode tasks alike), each a small validated object:

``margins`` (:class:`Margins`)
    ``friction``: the fraction of μ a contact that must not slip keeps in reserve — the
    planner plans its fixed corners (a roll's pivot, the grasp's cone) with μ (1 − friction),
    so a plan keeps its contacts in a world whose μ is that much lower.  Sliding corners
    slide with the full μ N (their friction is the dynamics, not a limit).
    ``normal_floor``: the smallest normal force of a corner in contact, as a fraction of the
    block's weight m g (g the table's effective gravity), so that a small error in μ, m or
    the palm's acceleration does not lift a corner.  It is also the floor of a fixed corner's
    distance to its cone's edge.

``palm_limits`` (:class:`PalmLimits`)
    The palm's speed, angular speed, acceleration and angular acceleration, its tilt |θ_m|
    (default none), and optionally its reach: a disc in W about the arm's base.  Every planned step keeps them (the
    planners' kernels check them at every checked instant, ``_palm_limits``).

The defaults (:data:`DEFAULT_MARGINS`, :data:`DEFAULT_PALM_LIMITS`) are the product's,
chosen from measurements (``docs/planning.md``): plans made with them keep their contact
state open loop under μ − 10 %, and the default 3R arm (``data/arm/3r.yaml``) can follow
them.  ``Margins.none()`` and ``PalmLimits.none()`` switch them off (the thesis's planner).

Examples
--------
>>> from nonprehensile.planning.palm.limits import Margins, PalmLimits
>>> Margins().friction, Margins().normal_floor
(0.2, 0.05)
>>> PalmLimits(speed=1.0).packed()[:2].tolist()
[1.0, 15.0]
>>> PalmLimits.none().speed
inf
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, field_validator, model_serializer

from nonprehensile.files import Number, bounded
from nonprehensile.planning.palm.layout import (
    PL_ACCEL,
    PL_ALPHA,
    PL_OMEGA,
    PL_POINT_X,
    PL_POINT_Y,
    PL_REACH_R,
    PL_REACH_X,
    PL_REACH_Y,
    PL_SIZE,
    PL_SPEED,
    PL_TILT,
)

__all__ = ["Margins", "PalmLimits", "Reach", "DEFAULT_MARGINS", "DEFAULT_PALM_LIMITS"]


class _Strict(BaseModel):
    # inf is "no limit": it is written to YAML as .inf (JSON: Infinity), never as null
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=True, ser_json_inf_nan="constants")


def _positive_or_inf(v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or math.isnan(v) or v <= 0:
        raise ValueError(f"must be a number > 0, or .inf for no limit (got {v!r})")
    if v > 1e6 and v != math.inf:
        raise ValueError(f"must be at most 1e6, or .inf for no limit (got {v!r})")
    return float(v)


class Margins(_Strict):
    """Contact margins of the planners (module docstring)."""

    friction: bounded(0.0, 0.99) = 0.2
    normal_floor: bounded(0.0, 1.0) = 0.05

    @classmethod
    def none(cls) -> Margins:
        """No margins (the thesis's planner: strict inequalities only)."""
        return cls(friction=0.0, normal_floor=0.0)

    @property
    def mu_fraction(self) -> float:
        """The fraction of μ a fixed contact may use, 1 − ``friction``."""
        return 1.0 - self.friction

    def floor_newtons(self, params: Any) -> float:
        """The normal-force floor in newtons for ``params`` (``normal_floor`` m g)."""
        return float(self.normal_floor * params.m * params.g)


class Reach(_Strict):
    """The palm's reach: its ``point`` (m, in the palm frame M; for a 3R arm the wrist, e.g.
    the default arm's (−0.1, 0)) within ``radius`` (m) of ``center`` (m, in W; the arm's base)."""

    center: tuple[Number, Number] = (0.0, 0.0)
    radius: bounded(0.0, 100.0, low_open=True)
    point: tuple[Number, Number] = (0.0, 0.0)


class PalmLimits(_Strict):
    """Limits on the palm's motion (module docstring); ``inf`` is no limit."""

    speed: float = 2.0
    angular_speed: float = 15.0
    accel: float = 25.0
    angular_accel: float = 250.0
    tilt: float = math.inf
    reach: Reach | None = None

    @field_validator("speed", "angular_speed", "accel", "angular_accel", "tilt", mode="before")
    @classmethod
    def _positive(cls, v: Any) -> float:
        return _positive_or_inf(v)

    @model_serializer(mode="wrap")
    def _drop_no_reach(self, handler: Any) -> dict[str, Any]:
        # task files refuse nulls: no reach is written as no ``reach`` key
        d = handler(self)
        if d.get("reach") is None:
            d.pop("reach", None)
        return d

    @classmethod
    def none(cls) -> PalmLimits:
        """No limits."""
        return cls(speed=math.inf, angular_speed=math.inf, accel=math.inf, angular_accel=math.inf, tilt=math.inf)

    def packed(self) -> NDArray[np.float64]:
        """The limits in the kernels' layout (``PL_*``), read-only."""
        v = np.empty(PL_SIZE)
        v[PL_SPEED], v[PL_OMEGA] = self.speed, self.angular_speed
        v[PL_ACCEL], v[PL_ALPHA] = self.accel, self.angular_accel
        v[PL_TILT] = self.tilt
        if self.reach is None:
            v[PL_REACH_X] = v[PL_REACH_Y] = v[PL_POINT_X] = v[PL_POINT_Y] = 0.0
            v[PL_REACH_R] = math.inf
        else:
            v[PL_REACH_X], v[PL_REACH_Y] = self.reach.center
            v[PL_REACH_R] = self.reach.radius
            v[PL_POINT_X], v[PL_POINT_Y] = self.reach.point
        v.flags.writeable = False
        return v


#: the product's defaults (module docstring)
DEFAULT_MARGINS = Margins()
DEFAULT_PALM_LIMITS = PalmLimits()
