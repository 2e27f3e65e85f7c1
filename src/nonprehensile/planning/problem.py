"""Planning problem: start, goal and the goal region (Appendix C's ``r``)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from nonprehensile.planning.state_space import StateSpace

__all__ = ["DEFAULT_TOLERANCE", "GoalRegion", "PlanningProblem"]

DEFAULT_TOLERANCE: tuple[float, ...] = (0.05, 0.05, np.radians(10.0), 0.1, 0.1, np.radians(10.0))


@dataclass(frozen=True)
class GoalRegion:
    """Box ``|s_i - goal_i| <= tolerance_i`` around a goal state (6-D)."""

    goal: NDArray[np.float64]
    tolerance: NDArray[np.float64] = field(default_factory=lambda: np.array(DEFAULT_TOLERANCE))

    def __post_init__(self) -> None:
        g = np.asarray(self.goal, dtype=float).reshape(-1)
        t = np.asarray(self.tolerance, dtype=float).reshape(-1)
        if g.shape != (6,) or t.shape != (6,):
            raise ValueError("goal region: goal and tolerance must have 6 components")
        if np.any(t <= 0):
            raise ValueError("goal region: tolerances must be > 0")
        object.__setattr__(self, "goal", g)
        object.__setattr__(self, "tolerance", t)

    def contains(self, s: NDArray[np.float64]) -> bool | NDArray[np.bool_]:
        """Whether state(s) lie in the region (vectorised over leading axes)."""
        inside = np.all(np.abs(np.asarray(s, dtype=float) - self.goal) <= self.tolerance, axis=-1)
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
        s = np.asarray(self.start, dtype=float).reshape(-1)
        z = np.asarray(self.start_z, dtype=float).reshape(-1)
        if s.shape != (6,) or z.shape != (12,):
            raise ValueError("problem: start must have 6 and start_z 12 components")
        object.__setattr__(self, "start", s)
        object.__setattr__(self, "start_z", z)
