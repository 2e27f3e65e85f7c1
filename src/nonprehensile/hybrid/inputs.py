"""Inputs of a hybrid system: u as a function of (t, x), or piecewise-constant samples.

The simulator asks an input for its value and for its *breakpoints*: instants where it may
be discontinuous, at which integration is restarted so that no integrator step straddles a
jump in u (the thesis's palm accelerations are held constant over each Δt).
"""

from __future__ import annotations

from bisect import bisect_left, bisect_right
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["Input", "PiecewiseConstantInput", "FunctionInput", "ZeroInput", "as_input"]


@runtime_checkable
class Input(Protocol):
    """What the simulator needs of an input signal."""

    def __call__(self, t: float, x: NDArray[np.float64]) -> NDArray[np.float64]: ...

    def breakpoints(self, t0: float, t1: float) -> NDArray[np.float64]:
        """Instants in the open interval (t0, t1) where u may jump, ascending."""
        ...

    def right_limit(self, t: float, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """u(t⁺): the value that holds just after ``t``."""
        ...

    def left_limit(self, t: float, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """u(t⁻): the value that held just before ``t``."""
        ...


@dataclass(frozen=True)
class PiecewiseConstantInput:
    """u(t) = values[k] for times[k] ≤ t < times[k+1]; the last value holds afterwards.

    Before ``times[0]`` the first value holds.

    Examples
    --------
    >>> u = PiecewiseConstantInput([0.0, 0.1], [[1.0], [2.0]])
    >>> float(u(0.05, None)[0]), float(u(0.1, None)[0])
    (1.0, 2.0)
    >>> u.breakpoints(0.0, 1.0).tolist()
    [0.1]
    """

    times: NDArray[np.float64]
    values: NDArray[np.float64]

    def __init__(self, times: ArrayLike, values: ArrayLike) -> None:
        t = np.asarray(times, dtype=float).reshape(-1)
        v = np.asarray(values, dtype=float)
        if v.ndim == 1:
            v = v.reshape(-1, 1) if t.size != 1 or v.size == 1 else v.reshape(1, -1)
        if t.size == 0:
            raise ValueError("times: at least one sample is needed")
        if v.shape[0] != t.size:
            raise ValueError(f"values: {v.shape[0]} rows for {t.size} times")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
            raise ValueError("values: must be finite (NaN or inf found)")
        if np.any(np.diff(t) <= 0):
            raise ValueError("times: must be strictly increasing")
        t.setflags(write=False)
        v.setflags(write=False)
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "values", v)
        # The simulator asks for u at every step and event: bisect on a tuple costs a
        # fraction of a microsecond, np.searchsorted several (measured on the tip-over run).
        object.__setattr__(self, "_times_list", tuple(t.tolist()))

    @classmethod
    def uniform(cls, dt: float, values: ArrayLike, t0: float = 0.0) -> "PiecewiseConstantInput":
        """Values held for ``dt`` each, starting at ``t0``."""
        v = np.asarray(values, dtype=float)
        return cls(t0 + dt * np.arange(v.shape[0]), v)

    def _index(self, t: float) -> int:
        return max(bisect_right(self._times_list, t) - 1, 0)

    def __call__(self, t: float, x: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        return self.values[self._index(t)]

    def right_limit(self, t: float, x: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        return self.values[self._index(t)]

    def left_limit(self, t: float, x: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        k = max(bisect_left(self._times_list, t) - 1, 0)
        return self.values[k]

    def breakpoints(self, t0: float, t1: float) -> NDArray[np.float64]:
        lo = bisect_right(self._times_list, t0)
        hi = bisect_left(self._times_list, t1)
        return self.times[lo:max(hi, lo)]


@dataclass(frozen=True)
class FunctionInput:
    """u given as a function ``u(t, x)`` (continuous between the declared breakpoints)."""

    function: Callable[[float, NDArray[np.float64]], ArrayLike]
    jumps_at: tuple[float, ...] = field(default=())

    def __call__(self, t: float, x: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.atleast_1d(np.asarray(self.function(t, x), dtype=float))

    def right_limit(self, t: float, x: NDArray[np.float64]) -> NDArray[np.float64]:
        return self(t, x)

    def left_limit(self, t: float, x: NDArray[np.float64]) -> NDArray[np.float64]:
        # A declared discontinuity: approximate the left limit just before it.
        if t in self.jumps_at:
            return self(np.nextafter(t, -np.inf) - 1e-12 * max(1.0, abs(t)), x)
        return self(t, x)

    def breakpoints(self, t0: float, t1: float) -> NDArray[np.float64]:
        b = np.asarray(sorted(self.jumps_at), dtype=float)
        return b[(b > t0) & (b < t1)]


@dataclass(frozen=True)
class ZeroInput:
    """No input: u is an empty vector (autonomous systems such as the ball on fixed ground)."""

    def __call__(self, t: float, x: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        return np.zeros(0)

    right_limit = __call__
    left_limit = __call__

    def breakpoints(self, t0: float, t1: float) -> NDArray[np.float64]:
        return np.zeros(0)


def as_input(u: object) -> Input:
    """Wrap ``None``, a callable ``u(t, x)`` or an :class:`Input` as an :class:`Input`."""
    if u is None:
        return ZeroInput()
    if isinstance(u, (PiecewiseConstantInput, FunctionInput, ZeroInput)):
        return u
    if isinstance(u, Input):
        return u
    if callable(u):
        return FunctionInput(u)
    raise TypeError(f"u: expected a callable u(t, x) or an Input, got {type(u).__name__}")
