"""Palm–object physics: parameters, geometry, contact dynamics, modes, guards, impacts,
and the mode graph.  (The forward simulator and scenarios live in ``simulator`` and
``scenarios``.)

Conventions (frames W, M, B; the state z; the combination letters) and the thesis's
corrected equations: ``docs/model.md``.

The mode graph (:mod:`.graph`) needs networkx, which takes a few tenths of a second to
import; it is loaded on first use of one of its names (``from nonprehensile.model import
mode_graph`` works as before), so that commands that never draw the graph do not pay; the
same for the rigid grasp's :func:`~.grasp_flow.grasp_input` (Numba).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from .dynamics import (
    COMBINATIONS,
    CORNERS,
    GAP_TOL,
    MODE_OF,
    MODES,
    REL_TOL,
    VEL_TOL,
    ContactSolution,
    contact_dynamics,
    contact_dynamics_palm_frame,
    corner_state,
    fictitious_forces,
    geometrically_possible,
    grasp_normal_forces,
    object_accel_world_from_relative,
    state_derivative,
)
from .geometry import (
    J,
    adjoint_wrench_matrix,
    composite_wrench_cone,
    corner_gaps,
    corner_positions_palm,
    corner_positions_world,
    corner_velocities_palm,
    face_index,
    friction_cone,
    object_pose_world,
    object_velocity_world,
    role_corners_body,
    rotation,
    transform_wrench,
)
from .guards import GUARD_KINDS, Guard, guards
from .impacts import ImpactResult, impact, relative_kinetic_energy, touching_corners
from .modes import Classification, active_combinations, classify, possible_combinations
from .params import Params
from .shape import ConvexPolygon, Rectangle
from .state import flat_rest_state, make_state, split_state

if TYPE_CHECKING:  # for type checkers and IDEs; at run time these load lazily
    from .graph import control_state_dimension, mode_graph, to_dot, to_json_dict
    from .grasp_flow import grasp_input

#: public names loaded on first access, by the submodule that defines them (the grasp flow's
#: typed API loads Numba, which `import nonprehensile.model` does not)
_LAZY = {name: ".graph" for name in ("control_state_dimension", "mode_graph", "to_dot",
                                     "to_json_dict")}
_LAZY["grasp_input"] = ".grasp_flow"

__all__ = [
    "Params", "ConvexPolygon", "Rectangle",
    "COMBINATIONS", "MODES", "MODE_OF", "CORNERS", "GAP_TOL", "VEL_TOL", "REL_TOL",
    "ContactSolution", "contact_dynamics", "contact_dynamics_palm_frame", "state_derivative",
    "fictitious_forces", "grasp_normal_forces", "object_accel_world_from_relative",
    "geometrically_possible", "corner_state",
    "active_combinations", "possible_combinations", "classify", "Classification",
    "Guard", "guards", "GUARD_KINDS",
    "ImpactResult", "impact", "relative_kinetic_energy", "touching_corners",
    "mode_graph", "to_json_dict", "to_dot", "control_state_dimension",
    "grasp_input",
    "J", "rotation", "face_index", "role_corners_body", "corner_positions_palm",
    "corner_velocities_palm", "corner_gaps", "corner_positions_world", "object_pose_world",
    "object_velocity_world", "adjoint_wrench_matrix", "transform_wrench", "friction_cone",
    "composite_wrench_cone",
    "make_state", "split_state", "flat_rest_state",
]


def __getattr__(name: str) -> Any:
    # PEP 562: import the submodule of a lazy name on first access and keep the value
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name], __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
