"""Compiled test of the palm's limits (layout ``PL_*``), shared by the planners' kernels.

Both the grasp kernel and the mode kernel call :func:`palm_within` at every checked instant
of a step, with the palm's position, velocity and the step's (constant) acceleration.  The
public side is :class:`nonprehensile.planning.palm_limits.PalmLimits`, which packs the
limits; ``inf`` switches one off.
"""

from __future__ import annotations

import math

from nonprehensile.model._kernels import cached_njit
from nonprehensile.planning.palm.layout import (
    PL_ACCEL,
    PL_ALPHA,
    PL_OMEGA,
    PL_POINT_X,
    PL_POINT_Y,
    PL_REACH_R,
    PL_REACH_X,
    PL_REACH_Y,
    PL_SPEED,
    PL_TILT,
)

__all__: list[str] = []


@cached_njit(inline="always")
def palm_within(lim, k, x, y, th, vx, vy, w, ax, ay, alpha):
    """Whether the palm at pose (x, y, th), velocity (vx, vy, w) and acceleration
    (ax, ay, alpha) is inside the limits packed in ``lim[k:k + PL_SIZE]``."""
    if math.hypot(vx, vy) > lim[k + PL_SPEED] or abs(w) > lim[k + PL_OMEGA]:
        return False
    if math.hypot(ax, ay) > lim[k + PL_ACCEL] or abs(alpha) > lim[k + PL_ALPHA]:
        return False
    if abs(th) > lim[k + PL_TILT]:
        return False
    r = lim[k + PL_REACH_R]
    if r < math.inf:
        c = math.cos(th)
        s = math.sin(th)
        px = x + c * lim[k + PL_POINT_X] - s * lim[k + PL_POINT_Y]
        py = y + s * lim[k + PL_POINT_X] + c * lim[k + PL_POINT_Y]
        if math.hypot(px - lim[k + PL_REACH_X], py - lim[k + PL_REACH_Y]) > r:
            return False
    return True
