"""The palm's actuator: a first-order lag and a pure latency between the commanded palm
acceleration and the one the plant integrates (issue 22 item 3; ``docs/control.md``).

A robot's palm does not take the controller's acceleration at once: its drives lag (time
constant ``lag_s``) and the command arrives late (``latency_s``).  With the actuator on, the
acceleration the plant integrates, ``a(t)``, follows the command ``c(t)`` (held for each
control period) as

    τ ȧ(t) = c(t − d) − a(t),        a(0) = 0, c(t) = 0 for t < 0 (the palm held before the run),

with τ = ``lag_s`` and d = ``latency_s``.  :class:`Actuator` is the setting (frozen, checked:
one line naming the field), :class:`ActuatorFilter` the state of one run.  The filter is
exact for piecewise-constant commands: on each piece of constant delayed command it uses the
lag's closed form ``a(s) = c + (a0 − c) exp(−s/τ)``, and it hands the plant the *mean* of
``a`` over each of the plant's substeps (the exact integral, so that the palm's velocity is
exact at every substep's end).  Both plants (:class:`~.plant.SimulatedPlant`,
:class:`~nonprehensile.validation.mujoco_plant.MujocoPlant`) take one and use it the same way;
off (both zero, the default) they run exactly as without one.

Examples
--------
>>> f = Actuator(lag_s=0.01).filter()
>>> for _ in range(10):                        # a unit step held for 10 ms = τ
...     _ = f.step([1.0, 0.0, 0.0], 0.001, 1)
>>> abs(float(f.acceleration[0]) - (1 - math.exp(-1.0))) < 1e-12
True
>>> Actuator(lag_s=-0.01)
Traceback (most recent call last):
...
nonprehensile.errors.InputError: lag_s: must be >= 0 (got -0.01)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nonprehensile import checks
from nonprehensile.errors import InputError
from nonprehensile.model.layout import INPUT_DIM

__all__ = ["Actuator", "ActuatorFilter", "MAX_ACTUATOR_S", "SUBSTEP_S", "actuator_or_none", "substeps"]

#: the largest lag or latency taken (s)
MAX_ACTUATOR_S = 1.0
#: the substep (s) over which a plant without its own (the simulator) holds the actuator's
#: mean acceleration: MuJoCo's time step, ten a 1 ms control period
SUBSTEP_S = 1e-4
#: slack (s) below which a piece of a substep is dropped (a delayed command's switch that
#: falls a few ulps off a substep's edge)
_SLACK_S = 1e-12


@dataclass(frozen=True)
class Actuator:
    """The palm's actuator: a first-order lag ``lag_s`` (s, its time constant) and a pure
    latency ``latency_s`` (s) on the commanded palm acceleration, both in [0, 1] s; both zero
    (the default) is off.

    Examples
    --------
    >>> Actuator(0.01, 0.005).to_json_dict(), Actuator().off
    ({'lag_s': 0.01, 'latency_s': 0.005}, True)
    >>> Actuator(latency_s=float("nan"))
    Traceback (most recent call last):
    ...
    nonprehensile.errors.InputError: latency_s: must be finite (got nan)
    """

    lag_s: float = 0.0
    latency_s: float = 0.0

    def __post_init__(self) -> None:
        for name in ("lag_s", "latency_s"):
            object.__setattr__(self, name, checks.number(name, getattr(self, name), low=0.0, high=MAX_ACTUATOR_S,
                                                         strict=False))

    @property
    def off(self) -> bool:
        """No lag and no latency: the plant integrates the command itself."""
        return self.lag_s == 0.0 and self.latency_s == 0.0

    def filter(self) -> ActuatorFilter:
        """A fresh filter (at rest: zero acceleration, no command in flight) for one run."""
        return ActuatorFilter(self)

    def to_json_dict(self) -> dict[str, float]:
        return {"lag_s": self.lag_s, "latency_s": self.latency_s}


def actuator_or_none(actuator: Any) -> Actuator | None:
    """``actuator`` checked: an :class:`Actuator` that is on, or None (None or an actuator
    that is off: the plant integrates the command itself, bit for bit as without one)."""
    if actuator is None:
        return None
    if not isinstance(actuator, Actuator):
        raise InputError(f"actuator: expected an Actuator or None, got {type(actuator).__name__}")
    return None if actuator.off else actuator


def substeps(dt: float, step: float = SUBSTEP_S) -> int:
    """The number of substeps of ``step`` in a period ``dt`` (at least one)."""
    return max(1, int(round(dt / step)))


class ActuatorFilter:
    """One run of an :class:`Actuator` (mutable): the commands it took, the acceleration now.

    :meth:`step` takes the command held for the next period and returns the mean acceleration
    over each of the period's ``n`` equal substeps, exact (closed form) for the
    piecewise-constant commands a control loop holds.

    Examples
    --------
    >>> f = Actuator(latency_s=0.0025).filter()
    >>> [float(f.step([1.0, 0.0, 0.0], 0.001, 1)[0, 0]) for _ in range(4)]
    [0.0, 0.0, 0.5, 1.0]
    """

    def __init__(self, actuator: Actuator) -> None:
        if not isinstance(actuator, Actuator):
            raise InputError(f"actuator: expected an Actuator, got {type(actuator).__name__}")
        self.actuator = actuator
        self.reset()

    def reset(self) -> None:
        """At rest: zero acceleration, no command in flight, the clock at 0."""
        self.t = 0.0
        self._a = np.zeros(INPUT_DIM)
        # the commands taken, (start time, value), oldest first; before the first, zero
        self._commands: list[tuple[float, NDArray[np.float64]]] = []

    @property
    def acceleration(self) -> NDArray[np.float64]:
        """The acceleration the actuator gives now (3,), a copy."""
        return self._a.copy()

    def _delayed(self, t: float) -> NDArray[np.float64]:
        # the command that acts at t (issued at t - latency): the last one started by then
        d = self.actuator.latency_s
        held = np.zeros(INPUT_DIM)
        for t0, c in self._commands:
            if t0 + d <= t + _SLACK_S:
                held = c
            else:
                break
        return held

    def step(self, u: ArrayLike, dt: float, n: int) -> NDArray[np.float64]:
        """Take the command ``u`` (3,) held from now for ``dt`` s; return the mean acceleration
        over each of the period's ``n`` equal substeps, (n, 3), and advance the clock by ``dt``."""
        u = np.array(u, dtype=float).reshape(INPUT_DIM)
        tau, d = self.actuator.lag_s, self.actuator.latency_s
        t0 = self.t
        self._commands.append((t0, u))
        h = dt / n
        # where the delayed command switches within the period
        switches = [tc + d for tc, _ in self._commands if t0 + _SLACK_S < tc + d < t0 + dt - _SLACK_S]
        out = np.empty((n, INPUT_DIM))
        a = self._a
        for j in range(n):
            lo, hi = t0 + j * h, t0 + (j + 1) * h
            edges = [lo, *[s for s in switches if lo + _SLACK_S < s < hi - _SLACK_S], hi]
            total = np.zeros(INPUT_DIM)
            for e0, e1 in zip(edges[:-1], edges[1:], strict=True):
                s = e1 - e0
                c = self._delayed(e0)
                if tau == 0.0:
                    total += c * s
                    a = c.copy()
                else:
                    decay = math.exp(-s / tau)
                    total += c * s + (a - c) * (tau * -math.expm1(-s / tau))
                    a = c + (a - c) * decay
            out[j] = total / h
        self._a = a
        self.t = t0 + dt
        # forget the commands no longer acting: keep the last one started by the clock's
        # time minus the latency, and all after it
        keep = 0
        for i, (tc, _) in enumerate(self._commands):
            if tc + d <= self.t + _SLACK_S:
                keep = i
        del self._commands[:keep]
        return out
