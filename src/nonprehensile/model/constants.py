"""The contact combinations, modes and tolerances of the model (no physics here).

Kept apart from :mod:`.dynamics` so that the compiled kernels (:mod:`._kernels`) and the
Python wrappers over them can both import them without a cycle.

Examples
--------
>>> COMBINATIONS.index("NN"), MODE_OF["FN"]
(9, 'roll')
"""

from __future__ import annotations

from types import MappingProxyType

__all__ = ["COMBINATIONS", "MODES", "MODE_OF", "CORNERS", "GAP_TOL", "VEL_TOL", "REL_TOL",
           "IMPACT_GAP_TOL", "REST_SPEED"]

#: The ten feasible combinations; first letter corner A (left), second corner B (right).
COMBINATIONS = ("FF", "LL", "RR", "FN", "NF", "LN", "NL", "RN", "NR", "NN")
#: The five modes.
MODES = ("grasp", "slide", "roll", "slide-roll", "free-flight")
#: combination -> mode
MODE_OF = MappingProxyType({
    "FF": "grasp", "LL": "slide", "RR": "slide", "FN": "roll", "NF": "roll",
    "LN": "slide-roll", "NL": "slide-roll", "RN": "slide-roll", "NR": "slide-roll",
    "NN": "free-flight",
})
CORNERS = ("A", "B")

#: A corner is "on" the palm if its gap is within GAP_TOL [m] ...
GAP_TOL = 1e-7
#: ... and its relative normal (and, for F, tangential) speed within VEL_TOL [m/s].
VEL_TOL = 1e-6
#: Relative tolerance on force / acceleration inequalities, scaled by the problem's
#: magnitude (m (g + |u_x| + |u_y| + ...)), so that exact ties are not decided by round-off.
REL_TOL = 1e-9
#: A corner within this gap [m] counts as touching for an impact.
IMPACT_GAP_TOL = 1e-6
#: The resting rule [m/s]: an impact that leaves both corners touching and every corner
#: moving relative to the palm slower than this puts the block down at rest on the palm.
#: A plastic impact at one corner of a block landing flat makes it pivot on that corner, so
#: it rocks from corner to corner ever more slowly, without end (Zeno); at this speed a
#: corner would rise ~0.1 µm (v² / 2g), far below anything a camera or a plan can tell.
REST_SPEED = 1e-3
