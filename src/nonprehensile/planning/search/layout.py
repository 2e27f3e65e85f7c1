"""The search layer's array layout, declared once with names: the planning state.

Examples
--------
>>> PLAN_DIM, PS_THD
(6, 5)
"""

from __future__ import annotations

__all__ = ["PS_X", "PS_Y", "PS_TH", "PS_XD", "PS_YD", "PS_THD", "PLAN_DIM"]

# ---------------------------------------------------------------------- planning state
#: The six planning coordinates: the object's pose and velocity, in W in grasp and in M in
#: the other modes (the same order as the object's slots of ``z``).
PS_X, PS_Y, PS_TH, PS_XD, PS_YD, PS_THD = range(6)
PLAN_DIM = 6
