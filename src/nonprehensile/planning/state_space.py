"""Planning state space: bounds, the weighted normalised metric and goal-biased sampling.

The metric is Appendix C's ``NearestState``: a weighted L1 distance in which each component
is divided by its range of variation (the workspace extent for x and y, 2π for θ, the extent
of the velocity bounds for the velocities)::

    ρ(a, b) = Σ_i w_i |a_i - b_i| / range_i,   w = (1, 1, 1/2, 1/6, 1/6, 1/6)

Angles are not wrapped (θ is bounded to [-π, π] and plans never need to wrap).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["DEFAULT_WEIGHTS", "DEFAULT_GOAL_BIAS", "StateSpace"]

DEFAULT_WEIGHTS: tuple[float, ...] = (1.0, 1.0, 0.5, 1 / 6, 1 / 6, 1 / 6)
DEFAULT_GOAL_BIAS = 0.3


@dataclass(frozen=True)
class StateSpace:
    """A box of 6-D object states with the weighted normalised L1 metric.

    Parameters
    ----------
    low, high : array_like, shape (6,)
        Bounds of (x, y, θ, ẋ, ẏ, θ̇).
    weights : array_like, shape (6,)
        Metric weights (default Appendix C's ``weight``).
    angle_range : float
        Normaliser of the θ component (2π in Appendix C).
    """

    low: NDArray[np.float64]
    high: NDArray[np.float64]
    weights: NDArray[np.float64] = field(default_factory=lambda: np.array(DEFAULT_WEIGHTS))
    angle_range: float = 2 * np.pi

    def __post_init__(self) -> None:
        lo = np.asarray(self.low, dtype=float).reshape(-1)
        hi = np.asarray(self.high, dtype=float).reshape(-1)
        w = np.asarray(self.weights, dtype=float).reshape(-1)
        if lo.shape != (6,) or hi.shape != (6,) or w.shape != (6,):
            raise ValueError("state space: low, high and weights must have 6 components")
        if np.any(hi <= lo):
            raise ValueError("state space: every high bound must exceed its low bound")
        if np.any(w < 0) or not np.any(w > 0):
            raise ValueError("state space: weights must be >= 0 and not all zero")
        object.__setattr__(self, "low", lo)
        object.__setattr__(self, "high", hi)
        object.__setattr__(self, "weights", w)

    @property
    def ranges(self) -> NDArray[np.float64]:
        """Normalisers of each component."""
        r = self.high - self.low
        r[2] = self.angle_range
        return r

    @property
    def normalized_weights(self) -> NDArray[np.float64]:
        """``weights / ranges``: the metric is ``Σ wn_i |a_i - b_i|``."""
        return self.weights / self.ranges

    def distance(self, a: ArrayLike, b: ArrayLike) -> NDArray[np.float64] | float:
        """Weighted normalised L1 distance, broadcasting over leading axes."""
        d = np.abs(np.asarray(a, dtype=float) - np.asarray(b, dtype=float)) @ self.normalized_weights
        return float(d) if np.ndim(d) == 0 else d

    def contains(self, s: ArrayLike) -> NDArray[np.bool_] | bool:
        """Whether states lie inside the bounds (vectorised over leading axes)."""
        s = np.asarray(s, dtype=float)
        inside = np.all((s >= self.low) & (s <= self.high), axis=-1)
        return bool(inside) if np.ndim(inside) == 0 else inside

    def sample(self, rng: np.random.Generator, goal: ArrayLike, bias: float = DEFAULT_GOAL_BIAS
               ) -> NDArray[np.float64]:
        """Uniform state in the box, or ``goal`` with probability ``bias`` (RandomState)."""
        if rng.random() < bias:
            return np.array(goal, dtype=float)
        return self.low + (self.high - self.low) * rng.random(6)
