"""One plan type for every planner: :class:`Plan` (schema in ``docs/planning.md``).

A single-mode planner (:mod:`~nonprehensile.planning.palm.rrt`) and the multi-mode planner
(:mod:`~nonprehensile.planning.hybrid.planner`) record their searches in their own result types
(:class:`~nonprehensile.planning.palm.result.PlanResult`,
:class:`~nonprehensile.planning.hybrid.result.HybridPlanResult`); what reads a plan (replay,
control, the viewers, the arm, the CLI) reads a :class:`Plan`, made from either by
:func:`as_plan` (here, so that the planners' records know nothing of it).  A single-mode plan
is one segment and no jump.

A plan carries the task's settings it was made with (:class:`PlanSettings`: margins, palm
limits, each mode's workspace and input box), so that a plan made from a user's own task file
is drawn with that file's limits, not a built-in task's of the same name.  A plan pickles (its
``Params`` leaves its cache of compiled objects behind).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from nonprehensile.planning.cost import CostSpec
from nonprehensile.planning.hybrid.result import Attempt, HybridPlanResult, PlanJump, _step
from nonprehensile.planning.palm.limits import Margins, PalmLimits
from nonprehensile.planning.palm.result import (
    PlanPath,
    PlanResult,
    PlanStatus,
    PlanTree,
    SegmentSteps,
    frozen_array,
    palm_motion,
)

__all__ = ["Plan", "Segment", "Jump", "Diagnostics", "PlanSettings", "ModeBox", "as_plan", "is_plan_source", "LEVELS"]

#: Which planner level made a plan: one tree in one mode, or the two-level hybrid planner.
LEVELS = ("single-mode", "multi-mode")

#: A jump between two segments (the hybrid planner's record, unchanged).
Jump = PlanJump


def _same(a: Any, b: Any) -> bool:
    """Equal values, arrays included (a dataclass's ``==`` cannot compare arrays): what makes
    a plan equal to its copy read back from a file or a pickle."""
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        return type(a) is type(b) and all(_same(getattr(a, f.name), getattr(b, f.name))
                                          for f in dataclasses.fields(a) if f.compare)
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return (isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and a.shape == b.shape
                and bool(np.array_equal(a, b, equal_nan=a.dtype.kind == "f")))
    if isinstance(a, (tuple, list)):
        return isinstance(b, (tuple, list)) and len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return bool(a == b)


class _Equal:
    """``==`` by :func:`_same` (frozen dataclasses holding arrays)."""

    def __eq__(self, other: object) -> bool:
        return _same(self, other)

    __hash__ = None  # type: ignore[assignment]  # arrays inside: not hashable


@dataclass(frozen=True)
class ModeBox:
    """One mode's planning region: the workspace (a :class:`~nonprehensile.planning.tasks.single_mode.Workspace`)
    and the sampled input box, ``accel_center`` ± ``accel_bounds`` (ẍ_m, ÿ_m, θ̈_m)."""

    workspace: Any
    accel_center: tuple[float, float, float]
    accel_bounds: tuple[float, float, float]

    def __post_init__(self) -> None:
        object.__setattr__(self, "accel_center", tuple(float(v) for v in self.accel_center))
        object.__setattr__(self, "accel_bounds", tuple(float(v) for v in self.accel_bounds))

    @property
    def input_lo(self) -> NDArray[np.float64]:
        return frozen_array(np.subtract(self.accel_center, self.accel_bounds))

    @property
    def input_hi(self) -> NDArray[np.float64]:
        return frozen_array(np.add(self.accel_center, self.accel_bounds))


@dataclass(frozen=True)
class PlanSettings:
    """The task's settings a plan was made with: contact margins, palm limits and, per mode,
    the workspace and input box (a snapshot: the task file may change or be gone)."""

    margins: Margins
    palm_limits: PalmLimits
    modes: tuple[tuple[str, ModeBox], ...]
    cost: CostSpec = CostSpec()  # the task's objective (a file from before costs: the default)

    def __post_init__(self) -> None:
        object.__setattr__(self, "modes", tuple((str(m), b) for m, b in self.modes))

    def box(self, mode: str) -> ModeBox | None:
        """The mode's workspace and input box (None when the task did not plan in it)."""
        return dict(self.modes).get(mode)

    @classmethod
    def from_task(cls, task: Any) -> PlanSettings:
        """The snapshot of a single-mode :class:`~nonprehensile.planning.tasks.single_mode.Task` or a
        :class:`~nonprehensile.planning.tasks.multi_mode.HybridTask`."""
        from nonprehensile.planning.palm.result import MODE_NAMES

        # a multi-mode task has settings per mode; a single-mode task is its one mode's
        per_mode = ([(m, task.settings(m)) for m in MODE_NAMES] if getattr(task, "kind", None) == "multi-mode"
                    else [(task.mode, task)])
        return cls(task.margins, task.palm_limits,
                   tuple((m, ModeBox(s.workspace, s.accel_center, s.accel_bounds)) for m, s in per_mode),
                   getattr(task, "cost", None) or CostSpec())


@dataclass(frozen=True, eq=False)
class Segment(_Equal):
    """One mode of a plan: its combination, mode, face (the block's face on the palm), planned
    path (times in the plan's clock; a bridged segment's last steps are the simulator's way to
    the jump) and its tree's statistics: nodes (``samples``), draws (``iterations``), the seed
    of its search, ``stats`` (the planner's counters) and the tree when it was kept."""

    combination: str
    mode: str
    face: int
    path: PlanPath
    dt: float
    samples: int
    iterations: int = 0
    seed: int | None = None
    bridged: bool = False
    stats: tuple[tuple[str, int], ...] = ()
    tree: PlanTree | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "stats", tuple((str(k), int(v)) for k, v in dict(self.stats).items()))


@dataclass(frozen=True, eq=False)
class Diagnostics(_Equal):
    """What the search did: tree nodes (``samples``) and draws (``iterations``) over every
    tree, the times (``time_s`` the search, ``compile_time_s`` loading the kernels, apart),
    the goal (state, tolerance and the distance left; a multi-mode task's goal is a region:
    none), a one-line ``message``, whether the wall-time stop ended it (``time_limited``), and
    the multi-mode level's record: the sequences tried, every segment attempt, the time in
    each level; an anytime planner's ``anytime`` curve (the best cost each time it improved)."""

    samples: int
    iterations: int
    time_s: float
    compile_time_s: float = 0.0
    goal: NDArray[np.float64] | None = None
    tolerance: NDArray[np.float64] | None = None
    goal_distance: float | None = None
    message: str = ""
    time_limited: bool = False
    sequences_tried: tuple[tuple[str, ...], ...] = ()
    attempts: tuple[Attempt, ...] = ()
    time_sequence_s: float = 0.0
    time_segments_s: float = 0.0
    anytime: Any = field(default=None, compare=False)  # an anytime planner's curve (search.sst.AnytimeCurve)

    def __post_init__(self) -> None:
        for name in ("goal", "tolerance"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, frozen_array(getattr(self, name)))
        object.__setattr__(self, "sequences_tried", tuple(tuple(s) for s in self.sequences_tried))
        object.__setattr__(self, "attempts", tuple(self.attempts))


@dataclass(frozen=True, eq=False)
class Plan(SegmentSteps, _Equal):
    """A plan (module docstring): ``status`` (truthy only when solved), the planner, task name
    and seed, the block's ``params``, the task's ``settings`` (None for a plan file written
    before they were recorded), the ``start_z``, the ``segments`` and the ``jumps`` between
    them, the solved mode ``sequence`` (combinations), ``diagnostics`` and the open-loop
    ``replay`` report (None when it was not run).  ``level`` says which planner made it."""

    status: PlanStatus
    planner: str
    task: str | None
    seed: int | None
    params: Any
    settings: PlanSettings | None
    start_z: NDArray[np.float64]
    segments: tuple[Segment, ...]
    jumps: tuple[PlanJump, ...]
    diagnostics: Diagnostics
    level: Literal["single-mode", "multi-mode"] = "single-mode"
    sequence: tuple[str, ...] | None = None
    replay: Any = None

    def __post_init__(self) -> None:
        from nonprehensile.model import Params

        p = self.params
        object.__setattr__(self, "params", p if isinstance(p, Params) else Params.from_mapping(p or {}))
        object.__setattr__(self, "status", PlanStatus(self.status.value if hasattr(self.status, "value")
                                                      else self.status))
        object.__setattr__(self, "start_z", frozen_array(self.start_z))
        object.__setattr__(self, "segments", tuple(self.segments))
        object.__setattr__(self, "jumps", tuple(self.jumps))
        if self.sequence is not None:
            object.__setattr__(self, "sequence", tuple(self.sequence))
        if self.level not in LEVELS:
            raise ValueError(f"level: expected one of {', '.join(LEVELS)} (got {self.level!r})")

    @property
    def solved(self) -> bool:
        return bool(self.status)

    @property
    def multi_mode(self) -> bool:
        return self.level == "multi-mode"

    @property
    def samples(self) -> int:
        return self.diagnostics.samples

    @property
    def n_steps(self) -> int:
        return int(sum(s.path.n_steps for s in self.segments))

    @property
    def combinations(self) -> tuple[str, ...]:
        """The combination held over each step, in order."""
        return tuple(c for s in self.segments for c in s.path.combinations)

    @property
    def distinct_combinations(self) -> list[str]:
        out: list[str] = []
        for c in self.combinations:
            if c not in out:
                out.append(c)
        return out

    def palm_motion(self) -> dict[str, float]:
        """Peak palm speed (m/s), angular speed (rad/s), acceleration (m/s²) and angular
        acceleration (rad/s²) over the plan: what an arm must be able to follow."""
        return palm_motion([s.path for s in self.segments], self.palm_accel)


def _from_single_mode(r: PlanResult, settings: PlanSettings | None) -> Plan:
    """A single-mode planner's result: one segment, no jump."""
    from nonprehensile.model.geometry import face_index
    from nonprehensile.model.layout import TH_O
    from nonprehensile.planning.tasks.shapes import contact_face

    # a single-mode plan keeps the face of its start throughout (its propagator's: the start's
    # contact face, tasks/shapes.py)
    comb = r.path.combinations[0] if r.path.combinations else ""
    face = contact_face(r.params, r.start_z, comb) if comb else face_index(r.params, float(r.start_z[TH_O]))
    seg = Segment(comb, r.mode, face, r.path, r.dt, r.samples,
                  r.iterations, r.seed, False, tuple(r.stats.items()), r.tree)
    diag = Diagnostics(r.samples, r.iterations, r.time_s, r.compile_time_s, r.goal, r.tolerance, r.goal_distance,
                       anytime=r.anytime)
    return Plan(r.status, r.planner, r.task, r.seed, r.params, r.settings if settings is None else settings,
                r.start_z, (seg,), (), diag, "single-mode")


def _from_multi_mode(r: HybridPlanResult, settings: PlanSettings | None) -> Plan:
    """The hybrid planner's result: its segments and jumps."""
    # a segment's step: its path's (every node k dt after its first but a bridge's tail)
    segs = tuple(Segment(s.combination, s.mode, s.face, s.path, _step(s.path), s.samples, 0, s.seed, s.bridged)
                 for s in r.segments)
    diag = Diagnostics(r.samples, r.iterations, r.time_s, r.compile_time_s, message=r.message,
                       time_limited=r.time_limited, sequences_tried=r.sequences_tried, attempts=r.attempts,
                       time_sequence_s=r.time_sequence_s, time_segments_s=r.time_segments_s)
    return Plan(PlanStatus(r.status.value), r.planner, r.task, r.seed, r.params,
                r.settings if settings is None else settings, r.start_z, segs, r.jumps, diag, "multi-mode",
                r.sequence, r.replay)


#: How each planner's record becomes a Plan, by its exact type.
_FROM: dict[type, Any] = {PlanResult: _from_single_mode, HybridPlanResult: _from_multi_mode}


def is_plan_source(obj: Any) -> bool:
    """Whether :func:`as_plan` reads ``obj``: a Plan or a planner's result."""
    return isinstance(obj, Plan) or type(obj) in _FROM


def as_plan(source: Any, settings: PlanSettings | None = None) -> Plan:
    """``source`` as a :class:`Plan`: a Plan as it is, a planner's result made into one
    (``settings``: the task's, where the caller has the task; default the result's own).

    Examples
    --------
    >>> try:
    ...     as_plan({"path": []})
    ... except ValueError as exc:
    ...     print(exc)
    plan: expected a Plan (got dict); read plan files with planning.plan_file.load_plan
    """
    if isinstance(source, Plan):
        return source
    convert = _FROM.get(type(source))
    if convert is None:
        raise ValueError(f"plan: expected a Plan (got {type(source).__name__}); "
                         "read plan files with planning.plan_file.load_plan")
    return convert(source, settings)
