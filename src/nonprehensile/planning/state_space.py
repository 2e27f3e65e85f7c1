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

__all__ = ["DEFAULT_WEIGHTS", "DEFAULT_GOAL_BIAS", "COMPONENTS", "StateSpace", "as_state6"]

DEFAULT_WEIGHTS: tuple[float, ...] = (1.0, 1.0, 0.5, 1 / 6, 1 / 6, 1 / 6)
DEFAULT_GOAL_BIAS = 0.3
#: Names of the planning state's components (for messages).
COMPONENTS = ("x", "y", "theta", "vx", "vy", "omega")


def as_state6(v: ArrayLike, name: str) -> NDArray[np.float64]:
    """``v`` as a finite float array of shape (6,) (a planning state or a per-component
    vector), or a one-line ``ValueError`` naming ``name``.

    Examples
    --------
    >>> try:
    ...     as_state6([0.0, 1.0, float("inf"), 0, 0, 0], "goal")
    ... except ValueError as exc:
    ...     print(exc)
    goal: must be finite (theta is inf)
    """
    arr = _as_array(v, name, "6 numbers (x, y, theta, vx, vy, omega)")
    arr = arr.reshape(-1) if arr.ndim > 1 and arr.size == 6 else arr
    if arr.shape != (6,):
        raise ValueError(f"{name}: expected 6 values (x, y, theta, vx, vy, omega), got shape {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise ValueError(f"{name}: must be finite ({COMPONENTS[bad[0]]} is {arr[bad[0]]})")
    return arr


def _as_array(v: ArrayLike, name: str, what: str) -> NDArray[np.float64]:
    if isinstance(v, (str, bytes)):
        raise ValueError(f"{name}: expected {what}, got a string")
    try:
        return np.array(v, dtype=float)  # a copy: the caller's array may change later
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{name}: expected {what}") from None


def _states(v: ArrayLike, name: str) -> NDArray[np.float64]:
    # states (..., 6) for the vectorised methods; NaN is let through (it compares False)
    arr = _as_array(v, name, "states of 6 numbers")
    if arr.ndim == 0 or arr.shape[-1] != 6:
        raise ValueError(f"{name}: expected states of 6 values (..., 6), got shape {arr.shape}")
    return arr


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
        lo = as_state6(self.low, "low")
        hi = as_state6(self.high, "high")
        w = as_state6(self.weights, "weights")
        bad = np.flatnonzero(~(hi > lo))
        if bad.size:
            i = bad[0]
            raise ValueError(f"high: must exceed low ({COMPONENTS[i]}: {hi[i]:g} <= {lo[i]:g})")
        if np.any(w < 0) or not np.any(w > 0):
            raise ValueError("weights: must be >= 0 and not all zero")
        if isinstance(self.angle_range, bool) or not isinstance(self.angle_range, (int, float, np.floating)) \
                or not (np.isfinite(self.angle_range) and self.angle_range > 0):
            raise ValueError(f"angle_range: must be a finite number > 0 (got {self.angle_range!r})")
        with np.errstate(over="ignore"):
            extent_ok = np.all(np.isfinite(hi - lo))
        if not extent_ok:  # the metric divides by it
            raise ValueError("high: the extent high - low overflows")
        object.__setattr__(self, "low", lo)
        object.__setattr__(self, "high", hi)
        object.__setattr__(self, "weights", w)
        object.__setattr__(self, "angle_range", float(self.angle_range))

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
        d = np.abs(_states(a, "a") - _states(b, "b")) @ self.normalized_weights
        return float(d) if np.ndim(d) == 0 else d

    def contains(self, s: ArrayLike) -> NDArray[np.bool_] | bool:
        """Whether states lie inside the bounds (vectorised over leading axes)."""
        s = _states(s, "s")
        inside = np.all((s >= self.low) & (s <= self.high), axis=-1)
        return bool(inside) if np.ndim(inside) == 0 else inside

    def sample(self, rng: np.random.Generator, goal: ArrayLike, bias: float = DEFAULT_GOAL_BIAS
               ) -> NDArray[np.float64]:
        """Uniform state in the box, or ``goal`` with probability ``bias`` (RandomState)."""
        if not isinstance(rng, np.random.Generator):
            raise ValueError(f"rng: expected a numpy.random.Generator (got {type(rng).__name__})")
        goal = as_state6(goal, "goal")
        if isinstance(bias, bool) or not isinstance(bias, (int, float, np.floating)) or not 0.0 <= bias <= 1.0:
            raise ValueError(f"bias: must be a number in [0, 1] (got {bias!r})")
        if rng.random() < bias:
            return goal
        return self.low + (self.high - self.low) * rng.random(6)
