"""A hybrid system H = (C, F, D, G) in the thesis's formalism (its equations (1.1) and (4.1)).

* Each :class:`Mode` q has a flow map F_q(t, x, u) and a flow set C_q, given as signed
  constraint functions: C_q = {c_k(t, x, u) ≥ 0 for all k}.
* Each :class:`Guard` of mode q is a signed scalar *witness* function g(t, x, u) with a
  crossing direction; the jump set D is where g crosses zero in that direction (or lies on
  its far side). Its jump map G(t, x, u) returns the next mode and the state after the jump.
* :class:`Priority` decides what happens where flowing and jumping are both allowed
  (x ∈ C ∩ D), as the ``rule`` option of the Hybrid Equations Toolbox does.

The core knows nothing of palms or blocks.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Mapping
from dataclasses import dataclass, field
from enum import Enum
from types import MappingProxyType

import numpy as np
from numpy.typing import NDArray

__all__ = ["Priority", "Guard", "Mode", "HybridSystem", "JumpMap", "FlowMap", "Witness"]

Vector = NDArray[np.float64]
FlowMap = Callable[[float, Vector, Vector], Vector]
Witness = Callable[[float, Vector, Vector], float]
#: A jump map returns ``(next_mode, x_plus)``, or ``None`` to end the run at this event.
JumpMap = Callable[[float, Vector, Vector], "tuple[Hashable, Vector] | None"]


class Priority(Enum):
    """What to do where x ∈ C ∩ D.

    ``JUMP`` (HyEQ rule 1): jump as soon as the state reaches D.
    ``FLOW`` (HyEQ rule 2): keep flowing while the state is in C; jump when it would leave C.
    """

    JUMP = "jump"
    FLOW = "flow"


@dataclass(frozen=True)
class Guard:
    """A jump set D given by a signed witness function and its jump map.

    Parameters
    ----------
    name
        Shown in the list of jumps of a solution.
    function
        g(t, x, u) → float. A jump is triggered when g crosses zero in ``direction``.
    jump
        The jump map G(t, x, u) → (next mode, x⁺), or ``None`` to stop (a terminal event).
    direction
        −1: fires when g goes from positive to negative (the convention used throughout the
        project: g > 0 while the mode is valid); +1: negative to positive; 0: either way.

    Examples
    --------
    The ground of a bouncing ball: height crossing zero downwards, velocity reversed.

    >>> import numpy as np
    >>> HEIGHT, SPEED = 0, 1  # the ball's state slots
    >>> impact = Guard("impact", lambda t, x, u: x[HEIGHT],
    ...                lambda t, x, u: ("flight", np.array([0.0, -0.8 * x[SPEED]])))
    >>> impact.in_jump_set(-1e-3), impact.in_jump_set(0.2)
    (True, False)
    """

    name: str
    function: Witness
    jump: JumpMap
    direction: int = -1

    def __post_init__(self) -> None:
        if self.direction not in (-1, 0, 1):
            raise ValueError(f"direction: must be -1, 0 or +1 (got {self.direction})")

    def crossed(self, before: float, after: float) -> bool:
        """Whether going from ``before`` to ``after`` crosses zero in the guard's direction."""
        if self.direction < 0:
            return before > 0.0 >= after
        if self.direction > 0:
            return before < 0.0 <= after
        return (before > 0.0 >= after) or (before < 0.0 <= after)

    def in_jump_set(self, value: float, tol: float = 0.0) -> bool:
        """Whether ``value`` lies strictly on the jump side of the guard (beyond ``tol``)."""
        if self.direction < 0:
            return value < -tol
        if self.direction > 0:
            return value > tol
        return False  # a two-sided guard's jump set is its zero level only


@dataclass(frozen=True)
class Mode:
    """One discrete state: its flow map F, flow set C (constraints ≥ 0) and guards.

    Examples
    --------
    >>> import numpy as np
    >>> HEIGHT, SPEED = 0, 1  # the ball's state slots
    >>> flight = Mode("flight", lambda t, x, u: np.array([x[SPEED], -9.81]),
    ...               flow_set=(lambda t, x, u: x[HEIGHT],))
    >>> flight.in_flow_set(0.0, np.array([0.3, 0.0]), np.zeros(0))
    True
    """

    name: Hashable
    flow: FlowMap
    guards: tuple[Guard, ...] = ()
    flow_set: tuple[Witness, ...] = ()

    def in_flow_set(self, t: float, x: Vector, u: Vector, tol: float = 1e-12) -> bool:
        """x ∈ C_q (within ``tol``)."""
        return all(c(t, x, u) >= -tol for c in self.flow_set)


@dataclass(frozen=True)
class HybridSystem:
    """A hybrid automaton: modes by name, and the priority rule on C ∩ D."""

    modes: Mapping[Hashable, Mode]
    priority: Priority = Priority.JUMP
    name: str = "hybrid system"
    state_names: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        if not self.modes:
            raise ValueError("modes: a hybrid system needs at least one mode")
        for key, mode in self.modes.items():
            if key != mode.name:
                raise ValueError(f"modes: key {key!r} does not match mode name {mode.name!r}")
        object.__setattr__(self, "modes", MappingProxyType(dict(self.modes)))

    @classmethod
    def from_modes(cls, *modes: Mode, priority: Priority = Priority.JUMP, name: str = "hybrid system",
                   state_names: tuple[str, ...] = ()) -> "HybridSystem":
        return cls({m.name: m for m in modes}, priority=priority, name=name, state_names=state_names)

    def __getitem__(self, name: Hashable) -> Mode:
        try:
            return self.modes[name]
        except KeyError:
            raise ValueError(f"mode: unknown mode {name!r} (known: {list(self.modes)})") from None
