"""Planning problem: start, goal and the goal region (Appendix C's ``r``)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from nonprehensile.planning.state_space import COMPONENTS, StateSpace, _states, as_state6

__all__ = ["DEFAULT_TOLERANCE", "GoalRegion", "PlanningProblem"]

DEFAULT_TOLERANCE: tuple[float, ...] = (0.05, 0.05, np.radians(10.0), 0.1, 0.1, np.radians(10.0))


@dataclass(frozen=True)
class GoalRegion:
    """Box ``|s_i - goal_i| <= tolerance_i`` around a goal state (6-D)."""

    goal: NDArray[np.float64]
    tolerance: NDArray[np.float64] = field(default_factory=lambda: np.array(DEFAULT_TOLERANCE))

    def __post_init__(self) -> None:
        g = as_state6(self.goal, "goal")
        t = as_state6(self.tolerance, "tolerance")
        bad = np.flatnonzero(~(t > 0))
        if bad.size:
            raise ValueError(f"tolerance: must be > 0 ({COMPONENTS[bad[0]]} is {t[bad[0]]:g})")
        object.__setattr__(self, "goal", g)
        object.__setattr__(self, "tolerance", t)

    def contains(self, s: NDArray[np.float64]) -> bool | NDArray[np.bool_]:
        """Whether state(s) lie in the region (vectorised over leading axes)."""
        inside = np.all(np.abs(_states(s, "s") - self.goal) <= self.tolerance, axis=-1)
        return bool(inside) if np.ndim(inside) == 0 else inside


@dataclass(frozen=True)
class PlanningProblem:
    """A single-mode planning query.

    Parameters
    ----------
    space : StateSpace
        Bounds and metric of the 6-D planning state.
    start : ndarray (6,)
        Start planning state (object in W for grasp, object in M for the other modes).
    goal : GoalRegion
    start_z : ndarray (12,)
        The full model state at the start (object in M, palm in W).
    """

    space: StateSpace
    start: NDArray[np.float64]
    goal: GoalRegion
    start_z: NDArray[np.float64]

    def __post_init__(self) -> None:
        from nonprehensile.model.state import as_state

        if not isinstance(self.space, StateSpace):
            raise ValueError(f"space: expected a StateSpace (got {type(self.space).__name__})")
        if not isinstance(self.goal, GoalRegion):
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
        object.__setattr__(self, "start", s)
        object.__setattr__(self, "start_z", z)
