"""Planning problem: the state space, the start, the goal (Appendix C's ``r`` is the box goal)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nonprehensile.planning.search.goals import DEFAULT_TOLERANCE, Goal, GoalRegion
from nonprehensile.planning.search.state_space import COMPONENTS, StateSpace, as_state6

__all__ = ["DEFAULT_TOLERANCE", "GoalRegion", "PlanningProblem"]


@dataclass(frozen=True)
class PlanningProblem:
    """A single-mode planning query of the palm (read-only arrays).

    Parameters
    ----------
    space : StateSpace
        Bounds and metric of the 6-D planning state.
    start : ndarray (6,)
        Start planning state (object in W for grasp, object in M for the other modes).
    goal : Goal
        A :class:`~nonprehensile.planning.search.goals.GoalRegion`, a
        :class:`~nonprehensile.planning.search.goals.SwitchingSurfaceGoal` or a
        :class:`~nonprehensile.planning.search.goals.GoalUnion` of them.
    start_z : ndarray (12,)
        The full model state at the start (object in M, palm in W).
    """

    space: StateSpace
    start: NDArray[np.float64]
    goal: Any
    start_z: NDArray[np.float64]

    def __post_init__(self) -> None:
        from nonprehensile.model.state import as_state

        if not isinstance(self.space, StateSpace):
            raise ValueError(f"space: expected a StateSpace (got {type(self.space).__name__})")
        if not isinstance(self.goal, Goal):
            raise ValueError(f"goal: expected a GoalRegion (got {type(self.goal).__name__})")
        s = as_state6(self.start, "start")
        z = self.start_z
        if isinstance(z, np.ndarray) and z.size == 12:
            z = z.reshape(-1)  # (1, 12) and (12, 1) were always accepted
        z = as_state(z, "start_z").copy()
        for i, c in enumerate(COMPONENTS):
            if not self.space.low[i] <= s[i] <= self.space.high[i]:
                raise ValueError(f"start.{c}: outside the state space ({s[i]:g} not in "
                                 f"[{self.space.low[i]:g}, {self.space.high[i]:g}])")
        s.setflags(write=False)
        z.setflags(write=False)
        object.__setattr__(self, "start", s)
        object.__setattr__(self, "start_z", z)
