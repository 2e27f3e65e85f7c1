"""The result of the two-level hybrid planner (:mod:`nonprehensile.planning.hybrid.planner`): a
multi-mode plan's segments and jumps, what the planner tried, and why it ended.

The types live apart from the planner so that what reads a plan (the open-loop
:func:`~nonprehensile.planning.replay.replay`, the plan files, the viewers) does not import the
planner, and the planner, which replays every plan it solves, imports them and the replay
alike; :mod:`nonprehensile.planning.hybrid.planner` re-exports every name here.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nonprehensile.planning.hybrid.transitions import EdgeKind, JumpKind, jump_kind
from nonprehensile.planning.palm.result import PlanPath, SegmentSteps, frozen_array, palm_motion

__all__ = ["HybridStatus", "PlanSegment", "PlanJump", "Attempt", "HybridPlanResult", "HYBRID_SCHEMA_VERSION",
           "HYBRID_FORMAT"]

HYBRID_FORMAT = "nonprehensile-hybrid-plan"
HYBRID_SCHEMA_VERSION = 1


class HybridStatus(enum.Enum):
    """Outcome of a hybrid planning query; truthy only when solved."""

    SOLVED = "solved"
    FAILED = "failed"  # every sequence within the budget was tried and failed
    BUDGET = "budget"  # the budget (samples or seconds) ran out first
    NO_SEQUENCE = "no-sequence"  # the mode graph has no sequence from the start to the goal

    def __bool__(self) -> bool:
        return self is HybridStatus.SOLVED


@dataclass(frozen=True)
class PlanSegment:
    """One contact mode of a hybrid plan: its combination, face and planned path (times in
    the plan's clock; the last step may be the simulator's bridge to the jump)."""

    combination: str
    mode: str
    face: int
    path: PlanPath
    samples: int
    seed: int
    bridged: bool = False

    def to_json_dict(self) -> dict[str, Any]:
        return {"combination": self.combination, "mode": self.mode, "face": self.face, "samples": self.samples,
                "seed": self.seed, "bridged": self.bridged, "path": self.path.to_json_dict()}


@dataclass(frozen=True)
class PlanJump:
    """A jump between two segments: when, through which guard and of which kind (the guard's
    kind in the model's guard table, as the simulator names its events: a separation, an
    impact, a stick...; :attr:`taken_by` says whether an input set it off or the flow reached
    it), the state before and after, and the impulse on the block (linear in W, N s; angular,
    N m s) where it is an impact."""

    t: float
    source: str
    target: str
    guard: str
    kind: JumpKind
    impact: bool
    z_before: NDArray[np.float64]
    z_after: NDArray[np.float64]
    impulse: NDArray[np.float64] | None

    def __post_init__(self) -> None:
        if not isinstance(self.kind, JumpKind):
            # an edge's kind (how it is taken) is no jump's kind: the guard's, from the table
            kind = (jump_kind(self.source, self.target, self.guard, self.impact) if isinstance(self.kind, EdgeKind)
                    else JumpKind(self.kind))
            object.__setattr__(self, "kind", kind)
        object.__setattr__(self, "z_before", frozen_array(self.z_before))
        object.__setattr__(self, "z_after", frozen_array(self.z_after))
        if self.impulse is not None:
            object.__setattr__(self, "impulse", frozen_array(self.impulse))

    @property
    def taken_by(self) -> EdgeKind:
        """How the jump is taken: by the input (at a step boundary) or by the flow."""
        return self.kind.taken_by

    def to_json_dict(self) -> dict[str, Any]:
        return {"t": self.t, "source": self.source, "target": self.target, "guard": self.guard,
                "kind": self.kind.value, "impact": self.impact, "z_before": self.z_before.tolist(),
                "z_after": self.z_after.tolist(),
                "impulse": None if self.impulse is None else self.impulse.tolist()}


@dataclass(frozen=True)
class Attempt:
    """One segment the planner tried: sequence index, segment index, candidate, outcome;
    ``samples`` the tree's nodes, ``iterations`` the draws it took (RG rejections included)."""

    sequence: int
    segment: int
    candidate: int
    combination: str
    solved: bool
    samples: int
    time_s: float
    reason: str = ""
    iterations: int = 0

    def to_json_dict(self) -> dict[str, Any]:
        return {"sequence": self.sequence, "segment": self.segment, "candidate": self.candidate,
                "combination": self.combination, "solved": self.solved, "samples": self.samples,
                "iterations": self.iterations, "time_s": self.time_s, "reason": self.reason}


@dataclass(frozen=True)
class HybridPlanResult(SegmentSteps):
    """A hybrid plan: segments and the jumps between them, what was tried, and why it ended.

    ``sequence`` is the solved mode sequence (combinations), None unless solved;
    ``sequences_tried`` every sequence taken up, in order; ``attempts`` every segment tried;
    ``time_sequence_s`` and ``time_segments_s`` the time spent in each level; ``time_s`` the
    whole search, less ``compile_time_s`` (loading or compiling the kernels, reported apart).
    ``time_limited`` is True when the task's wall-time stop (``budget.time_s``) ended the
    search: such a result depends on the machine; every other outcome is the same on any.
    """

    status: HybridStatus
    task: str
    seed: int
    planner: str
    sequence: tuple[str, ...] | None
    segments: tuple[PlanSegment, ...]
    jumps: tuple[PlanJump, ...]
    start_z: NDArray[np.float64]
    params: Any
    sequences_tried: tuple[tuple[str, ...], ...]
    attempts: tuple[Attempt, ...]
    time_s: float
    time_sequence_s: float
    time_segments_s: float
    message: str = ""
    replay: Any = None  # the open-loop replay report of the solved plan
    compile_time_s: float = 0.0  # loading or compiling the kernels, not in time_s
    time_limited: bool = False  # the wall-time stop (budget.time_s) ended the search
    settings: Any = field(default=None, compare=False, repr=False)  # the task's (plan.PlanSettings)

    def __post_init__(self) -> None:
        object.__setattr__(self, "start_z", frozen_array(self.start_z))

    # the plan as one input profile: duration, step_times, palm_accel (SegmentSteps)

    @property
    def samples(self) -> int:
        """Tree nodes over every segment attempt (the budget's count)."""
        return int(sum(a.samples for a in self.attempts))

    @property
    def iterations(self) -> int:
        """Draws over every segment attempt (the budget's other count)."""
        return int(sum(a.iterations for a in self.attempts))

    def palm_motion(self) -> dict[str, float]:
        """Peak palm speed (m/s), angular speed (rad/s), acceleration (m/s²) and angular
        acceleration (rad/s²) over the plan: what an arm must be able to follow."""
        return palm_motion([s.path for s in self.segments], self.palm_accel)

    def to_json_dict(self) -> dict[str, Any]:
        p = self.params
        return {
            "format": HYBRID_FORMAT, "version": HYBRID_SCHEMA_VERSION,
            "status": self.status.value, "task": self.task, "seed": self.seed, "planner": self.planner,
            "sequence": None if self.sequence is None else list(self.sequence),
            "duration_s": self.duration, "start_z": self.start_z.tolist(),
            "params": None if p is None else p.to_dict(),
            "segments": [s.to_json_dict() for s in self.segments],
            "jumps": [j.to_json_dict() for j in self.jumps],
            "palm_motion": self.palm_motion(),
            "sequences_tried": [list(s) for s in self.sequences_tried],
            "attempts": [a.to_json_dict() for a in self.attempts],
            "samples": self.samples, "iterations": self.iterations, "time_limited": self.time_limited,
            "time_s": self.time_s, "time_sequence_s": self.time_sequence_s,
            "time_segments_s": self.time_segments_s, "compile_time_s": self.compile_time_s,
            "message": self.message,
            "replay": None if self.replay is None else self.replay.to_json_dict(),
        }


def _step(path: PlanPath) -> float:
    """A segment's planning step: its first step of positive length (0 for a path without one;
    a jump at a step boundary leaves a step of zero length)."""
    d = np.diff(np.asarray(path.times, dtype=float))
    d = d[d > 0]
    return float(d[0]) if d.size else 0.0
