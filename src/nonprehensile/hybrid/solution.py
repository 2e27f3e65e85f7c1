"""The solution of a hybrid system on its hybrid time domain (t, j): immutable result data."""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass, field
from enum import Enum

import numpy as np
from numpy.typing import NDArray

__all__ = ["Termination", "Jump", "Ambiguity", "HybridSolution"]


class Termination(Enum):
    """Why a simulation stopped."""

    END_TIME = "end time reached"
    JUMP_CAP = "jump cap reached"
    ZENO = "Zeno behaviour detected"
    LEFT_DOMAIN = "state left C ∪ D"
    NAN_STATE = "NaN state"
    TERMINAL_EVENT = "terminal event"
    SOLVER_FAILURE = "integrator failure"

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True)
class Jump:
    """One jump: at time ``t`` the jump counter goes from ``j`` to ``j + 1``.

    ``competing`` names other guards that were located later in the same integration step
    (they lost to this one, the earliest).
    """

    t: float
    j: int
    source: Hashable
    target: Hashable
    guard: str
    guard_value: float = 0.0
    competing: tuple[tuple[str, float], ...] = ()


@dataclass(frozen=True)
class Ambiguity:
    """A point where the rules could not decide between flowing and jumping."""

    t: float
    mode: Hashable
    guard: str
    rule: str


@dataclass(frozen=True)
class HybridSolution:
    """A hybrid arc: samples (t, j, x, mode), the jumps and why the run ended.

    At a jump two samples share the same ``t``: the state before (``j``) and after (``j+1``).
    """

    t: NDArray[np.float64]
    j: NDArray[np.int64]
    x: NDArray[np.float64]
    modes: tuple[Hashable, ...]
    jumps: tuple[Jump, ...]
    termination: Termination
    ambiguities: tuple[Ambiguity, ...] = field(default=())
    message: str = ""

    def __post_init__(self) -> None:
        for name in ("t", "j", "x"):
            arr = getattr(self, name)
            if arr.flags.writeable:
                arr = arr.copy()
                arr.setflags(write=False)
                object.__setattr__(self, name, arr)

    @property
    def jump_times(self) -> NDArray[np.float64]:
        return np.array([jp.t for jp in self.jumps], dtype=float)

    @property
    def final_state(self) -> NDArray[np.float64]:
        return self.x[-1]

    @property
    def final_mode(self) -> Hashable:
        return self.modes[-1]

    @property
    def final_time(self) -> float:
        return float(self.t[-1])

    def __len__(self) -> int:
        return int(self.t.size)
