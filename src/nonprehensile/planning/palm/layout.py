"""The palm planners' array layouts, declared once with names: the packed vectors of the grasp
kernel (``GP_*``, starting with the model's grasp-flow slots ``GF_*``), of the mode kernel
(``PM_*``) and of the palm's limits (``PL_*``), and a body wrench's components.

Examples
--------
>>> GP_SIZE == GP_LIMITS + PL_SIZE, PM_SIZE == PM_LIMITS + PL_SIZE
(True, True)
"""

from __future__ import annotations

__all__ = [
    "GP_M", "GP_G", "GP_MU", "GP_AX", "GP_BX", "GP_H", "GP_I", "GP_CX", "GP_CY", "GP_MARGIN",
    "GP_DT", "GP_COEF", "GP_LIMITS", "W_F", "W_N", "W_TAU", "WRENCH_DIM", "CONE_EDGES",
    "PM_NMIN", "PM_VMIN", "PM_GAP", "PM_FLIP", "PM_PALM", "PM_LIFT", "PM_MUF", "PM_LIMITS",
    "PL_SPEED", "PL_OMEGA", "PL_ACCEL", "PL_ALPHA", "PL_REACH_X", "PL_REACH_Y", "PL_REACH_R",
    "PL_POINT_X", "PL_POINT_Y", "PL_TILT", "PL_SIZE", "GP_SIZE", "PM_SIZE"
]

# ---------------------------------------------------------------------- grasp kernel
#: The grasp propagator's packed vector ``phys``: the block's mass, gravity, friction, face 0's
#: corners (A's and B's x, the COM's rest height) and the inertia, the COM's constant position
#: (c_x, c_y) in M (the model's ``GF_*``), the relative consistency margin, then the holding
#: time Δt and the cone-coefficient bound.
#: ``GP_MU`` is the friction coefficient the planner plans with (μ less its friction margin;
#: in a rigid grasp μ enters only the cone).  The palm's limits (``PL_*``) follow from
#: ``GP_LIMITS``.
GP_M, GP_G, GP_MU, GP_AX, GP_BX, GP_H, GP_I, GP_CX, GP_CY, GP_MARGIN, GP_DT, GP_COEF = range(12)
GP_LIMITS = 12
#: Components of a body wrench (f, N, τ) in B, e.g. a row of the composite wrench cone.
W_F, W_N, W_TAU = range(3)
WRENCH_DIM = 3
#: Edges of the composite wrench cone: corner A's two friction-cone edges, then corner B's.
CONE_EDGES = 4

# ---------------------------------------------------------------------- mode kernel
#: Strict margins of a non-grasp step: normal force and cone margin, slip speed, free-corner
#: gap, distance to the next face landing, distance to the palm's ends; then the lift-off flag
#: (1: a free corner below the gap margin passes while it moves away from the palm).
#: ``PM_MUF``: the fraction of μ a fixed corner may use (1 − the friction margin); the palm's
#: limits (``PL_*``) follow from ``PM_LIMITS``.
PM_NMIN, PM_VMIN, PM_GAP, PM_FLIP, PM_PALM, PM_LIFT, PM_MUF = range(7)
PM_LIMITS = 7

# ---------------------------------------------------------------------- palm limits
#: What the arm lets the palm do, checked at every planned step (``inf``: no limit): its
#: speed (m/s), angular speed (rad/s), acceleration (m/s²), angular acceleration (rad/s²),
#: and its reach: the palm's point (``PL_POINT_X``, ``PL_POINT_Y``) in M (an arm's wrist) within
#: ``PL_REACH_R`` of (``PL_REACH_X``, ``PL_REACH_Y``) in W.
#: ``PL_TILT``: the largest |θ_m| (rad), the palm's tilt from level.
PL_SPEED, PL_OMEGA, PL_ACCEL, PL_ALPHA, PL_REACH_X, PL_REACH_Y, PL_REACH_R, PL_POINT_X, PL_POINT_Y, PL_TILT = range(10)
PL_SIZE = 10
GP_SIZE = GP_LIMITS + PL_SIZE
PM_SIZE = PM_LIMITS + PL_SIZE
