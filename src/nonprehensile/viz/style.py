"""The pictures' shared conventions: one colour per contact mode, the same in the plan's
picture (:mod:`.hybrid_plan`), the time plots (:mod:`.time_plots`), the animation and the mode
graph."""

from __future__ import annotations

from nonprehensile.model.constants import MODES

__all__ = ["MODE_COLORS"]

#: one colour per mode, in the model's order (its names)
MODE_COLORS = dict(zip(MODES, ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple"), strict=True))
