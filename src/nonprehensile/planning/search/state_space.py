"""Planning state spaces: frame, bounds, the weighted normalised metric and goal-biased sampling.

One space per contact mode (:func:`mode_state_space`): the planning state is the object's
pose and velocity ``(x, y, θ, ẋ, ẏ, θ̇)`` — in the world frame W in grasp (the block moves
rigidly with the palm, so its world state is the whole story) and relative to the palm frame
M in every other mode (the propagator's node is then the full model state z, whose first six
slots these are).  A :class:`StateSpace` of another dimension serves any other system (the
pendulum of ``docs/planning.md``).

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

from nonprehensile import checks

__all__ = ["DEFAULT_WEIGHTS", "DEFAULT_GOAL_BIAS", "COMPONENTS", "FRAMES", "StateSpace", "as_state6",
           "mode_state_space", "mode_frame"]

DEFAULT_WEIGHTS: tuple[float, ...] = (1.0, 1.0, 0.5, 1 / 6, 1 / 6, 1 / 6)
DEFAULT_GOAL_BIAS = 0.3
#: Names of the planning state's components (for messages).
COMPONENTS = ("x", "y", "theta", "vx", "vy", "omega")
#: Frames a palm planning state can be written in: the world W (grasp), the palm M (the others).
FRAMES = ("W", "M")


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


def _states(v: ArrayLike, name: str, dim: int = 6, min_dim: int | None = None) -> NDArray[np.float64]:
    # states (..., dim) for the vectorised methods (at least min_dim values when given: a
    # node may carry more than its planning coordinates); NaN is let through (it compares False)
    arr = _as_array(v, name, f"states of {dim} numbers")
    ok = arr.ndim > 0 and (arr.shape[-1] >= min_dim if min_dim is not None else arr.shape[-1] == dim)
    if not ok:
        d = dim if min_dim is None else min_dim
        raise ValueError(f"{name}: expected states of {d} values (..., {d}), got shape {arr.shape}")
    return arr


def _vector(v: ArrayLike, name: str, dim: int | None = None) -> NDArray[np.float64]:
    # a finite (dim,) vector of a space that is not the palm's (any size when dim is None)
    arr = _as_array(v, name, "numbers").reshape(-1)
    if arr.size == 0 or (dim is not None and arr.size != dim):
        raise ValueError(f"{name}: expected {dim or 'some'} values, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: must be finite")
    return arr


@dataclass(frozen=True)
class StateSpace:
    """A box of planning states with the weighted normalised L1 metric (read-only arrays).

    Parameters
    ----------
    low, high : array_like, shape (P,)
        Bounds; for the palm (P = 6) of (x, y, θ, ẋ, ẏ, θ̇).
    weights : array_like, shape (P,)
        Metric weights (default Appendix C's ``weight``; required when P ≠ 6).
    angle_range : float
        Normaliser of the angle component (2π in Appendix C).
    frame : {"W", "M"} or None
        The frame the palm's planning state is written in (:func:`mode_state_space`); None for
        a space that is not the palm's.
    angle_index : int or None
        The component normalised by ``angle_range`` instead of its extent (the palm's θ, 2);
        None: every component by its extent.
    names : tuple of str, optional
        Component names (default the palm's :data:`COMPONENTS` when P = 6).

    Examples
    --------
    >>> sp = StateSpace([-4.0, -8.0], [4.0, 8.0], [1.0, 0.5], angle_index=None, names=("theta", "omega"))
    >>> sp.dim, sp.distance([0.0, 0.0], [1.0, 2.0])
    (2, 0.1875)
    """

    low: NDArray[np.float64]
    high: NDArray[np.float64]
    weights: NDArray[np.float64] = field(default_factory=lambda: np.array(DEFAULT_WEIGHTS))
    angle_range: float = 2 * np.pi
    frame: str | None = None
    angle_index: int | None = 2
    names: tuple[str, ...] = COMPONENTS

    def __post_init__(self) -> None:
        names = self.names
        if not isinstance(names, tuple) or not names or not all(isinstance(c, str) for c in names):
            raise ValueError(f"names: expected a tuple of component names (got {names!r})")
        if names == COMPONENTS:
            lo = as_state6(self.low, "low")
            hi = as_state6(self.high, "high")
            w = as_state6(self.weights, "weights")
        else:
            lo = _vector(self.low, "low", len(names))
            hi = _vector(self.high, "high", len(names))
            w = _vector(self.weights, "weights", len(names))
        bad = np.flatnonzero(~(hi > lo))
        if bad.size:
            i = bad[0]
            raise ValueError(f"high: must exceed low ({names[i]}: {hi[i]:g} <= {lo[i]:g})")
        if self.frame is not None and self.frame not in FRAMES:
            raise ValueError(f"frame: expected one of {', '.join(FRAMES)} or None (got {self.frame!r})")
        ai = self.angle_index
        if ai is not None and (not checks.is_integer(ai)
                               or not 0 <= ai < len(names)):
            raise ValueError(f"angle_index: expected a component index in [0, {len(names)}) or None (got {ai!r})")
        if np.any(w < 0) or not np.any(w > 0):
            raise ValueError("weights: must be >= 0 and not all zero")
        if isinstance(self.angle_range, bool) or not isinstance(self.angle_range, (int, float, np.floating)) \
                or not (np.isfinite(self.angle_range) and self.angle_range > 0):
            raise ValueError(f"angle_range: must be a finite number > 0 (got {self.angle_range!r})")
        with np.errstate(over="ignore"):
            extent_ok = np.all(np.isfinite(hi - lo))
        if not extent_ok:  # the metric divides by it
            raise ValueError("high: the extent high - low overflows")
        for a in (lo, hi, w):
            a.setflags(write=False)
        object.__setattr__(self, "low", lo)
        object.__setattr__(self, "high", hi)
        object.__setattr__(self, "weights", w)
        object.__setattr__(self, "angle_range", float(self.angle_range))
        r = hi - lo
        if ai is not None:
            r[ai] = self.angle_range
        wn = w / r
        for a in (r, wn):
            a.setflags(write=False)
        object.__setattr__(self, "_ranges", r)
        object.__setattr__(self, "_wn", wn)

    @property
    def dim(self) -> int:
        """Number of planning coordinates P."""
        return len(self.names)

    @property
    def ranges(self) -> NDArray[np.float64]:
        """Normalisers of each component."""
        return self._ranges

    @property
    def normalized_weights(self) -> NDArray[np.float64]:
        """``weights / ranges``: the metric is ``Σ wn_i |a_i - b_i|``."""
        return self._wn

    def distance(self, a: ArrayLike, b: ArrayLike) -> NDArray[np.float64] | float:
        """Weighted normalised L1 distance, broadcasting over leading axes."""
        d = np.abs(_states(a, "a", self.dim) - _states(b, "b", self.dim)) @ self.normalized_weights
        return float(d) if np.ndim(d) == 0 else d

    def contains(self, s: ArrayLike) -> NDArray[np.bool_] | bool:
        """Whether states lie inside the bounds (vectorised over leading axes)."""
        s = _states(s, "s", self.dim)
        inside = np.all((s >= self.low) & (s <= self.high), axis=-1)
        return bool(inside) if np.ndim(inside) == 0 else inside

    def sample(self, rng: np.random.Generator, goal: ArrayLike | None, bias: float = DEFAULT_GOAL_BIAS
               ) -> NDArray[np.float64]:
        """Uniform state in the box, or ``goal`` with probability ``bias`` (RandomState).

        The compiled loop draws the same numbers in the same order (one for the bias, then
        one per component; none for the bias when there is no goal state).
        """
        if not isinstance(rng, np.random.Generator):
            raise ValueError(f"rng: expected a numpy.random.Generator (got {type(rng).__name__})")
        if goal is None:
            return self.low + (self.high - self.low) * rng.random(self.dim)
        goal = as_state6(goal, "goal") if self.names == COMPONENTS else _vector(goal, "goal", self.dim)
        if isinstance(bias, bool) or not isinstance(bias, (int, float, np.floating)) or not 0.0 <= bias <= 1.0:
            raise ValueError(f"bias: must be a number in [0, 1] (got {bias!r})")
        if rng.random() < bias:
            return goal
        return self.low + (self.high - self.low) * rng.random(self.dim)


def mode_frame(mode: str) -> str:
    """The frame of a contact mode's planning state: ``"W"`` in grasp, ``"M"`` otherwise.

    Examples
    --------
    >>> mode_frame("grasp"), mode_frame("roll")
    ('W', 'M')
    """
    return "W" if mode == "grasp" else "M"


def mode_state_space(mode: str, low: ArrayLike, high: ArrayLike, weights: ArrayLike = DEFAULT_WEIGHTS,
                     angle_range: float = 2 * np.pi) -> StateSpace:
    """The planning space of a contact mode: the object's (x, y, θ, ẋ, ẏ, θ̇) in the mode's frame.

    Examples
    --------
    >>> sp = mode_state_space("slide", [-1] * 6, [1] * 6)
    >>> sp.frame, sp.dim
    ('M', 6)
    """
    return StateSpace(low, high, weights, angle_range, frame=mode_frame(mode))
