"""Multi-mode plan files: a saved :class:`~nonprehensile.planning.hybrid.planner.HybridPlanResult` read back.

A hybrid plan file is the JSON of :meth:`HybridPlanResult.to_json_dict
<nonprehensile.planning.hybrid.planner.HybridPlanResult.to_json_dict>` (``"format":
"nonprehensile-hybrid-plan"``, ``"version": 1``).  :func:`load_hybrid_plan` validates it with
pydantic — every number finite, every shape right, every combination known, the segments
contiguous in time and chained by the jumps, the derived fields (``duration_s``, ``samples``,
``palm_motion``) those of the segments and attempts — and rebuilds the result with one
:class:`~nonprehensile.model.Params` object, built once.  Every error is one line naming the
field, e.g. ``plan.json: segments.0.path.times: Field required``.

One exception to "every number finite": a step whose contact forces were not recorded holds
NaN, which the JSON writer stores as ``null``; such a row of ``contact_forces`` is four ``null`` s
and is read back as NaN (files written before the coasting steps of a bridge and of the dwell
after a jump recorded their own contact solve hold such rows).

Older files are read too: a jump's ``kind`` written as how its edge was taken (``"input"`` /
``"flow"``) is read back as its guard's kind from the model's guard table; attempts without
``iterations`` (draws) count 0, a file without ``time_limited`` was not ended by a wall-time
stop.

This is version 1 of the multi-mode format; :func:`~nonprehensile.planning.plan_file.load_plan`
reads it, the single-mode version 1 and today's one format, as a
:class:`~nonprehensile.planning.plan.Plan`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import AfterValidator, BeforeValidator, Field, Strict, ValidationError, field_validator, model_validator

from nonprehensile.files import format_validation_error, read_json
from nonprehensile.planning.hybrid.result import (
    HYBRID_FORMAT,
    HYBRID_SCHEMA_VERSION,
    Attempt,
    HybridPlanResult,
    HybridStatus,
    PlanJump,
    PlanSegment,
)
from nonprehensile.planning.hybrid.transitions import EdgeKind, JumpKind, jump_kind
from nonprehensile.planning.palm.result import (
    MODE_NAMES,
    PlanPathFile,
    _Num,
    _plan_params,
    _Row3,
    _Row12,
    _Strict,
    plan_planner,
)
from nonprehensile.planning.replay import EMPTY_PLAN, ReplayReport, SegmentReplay

__all__ = ["HybridPlanFile", "hybrid_plan_from_json_dict", "load_hybrid_plan", "TIME_TOL"]

#: Slack (s) on the times that must agree: segment i + 1 starts where segment i ends, the
#: plan's ``duration_s`` is the last segment's end, and jumps fall within the plan.
TIME_TOL = 1e-9

_Str = Annotated[str, Strict()]
_Int = Annotated[int, Strict()]
_Count = Annotated[int, Strict(), Field(ge=0)]
_Seconds = Annotated[_Num, Field(ge=0)]
_Seed = Annotated[int, Strict(), Field(ge=0, lt=2**63)]
#: a contact-force component, or null where the step recorded none (read back as NaN)
_Force = Annotated[float, Strict(), Field(allow_inf_nan=False)] | None


def _combination(v: str) -> str:
    from nonprehensile.model import COMBINATIONS

    if v not in COMBINATIONS:
        raise ValueError(f"unknown combination {v!r} (known: {', '.join(COMBINATIONS)})")
    return v


_Comb = Annotated[str, Strict(), AfterValidator(_combination)]


def _kind(v: str) -> JumpKind | EdgeKind:
    if v in JumpKind._value2member_map_:
        return JumpKind(v)
    if v in EdgeKind._value2member_map_:  # an older file's: how the edge is taken
        return EdgeKind(v)
    known = ", ".join(repr(k.value) for k in JumpKind)
    raise ValueError(f"expected a guard's kind, one of {known} (older files: 'input' or 'flow'); got {v!r}")


_Kind = Annotated[str, Strict(), AfterValidator(_kind)]


class HybridPathFile(PlanPathFile):
    """``segments.i.path``: a single-mode plan's path, except that a step's contact forces may
    be four nulls (not recorded), and times only need to be non-decreasing (a jump at a step
    boundary leaves a step of zero length)."""

    contact_forces: list[tuple[_Force, _Force, _Force, _Force]]

    @model_validator(mode="after")
    def _forces_and_times(self) -> HybridPathFile:
        for k, row in enumerate(self.contact_forces):
            if any(v is None for v in row) and not all(v is None for v in row):
                raise ValueError(f"contact_forces.{k}: four numbers, or four nulls where none were recorded")
        for k in range(1, len(self.times)):
            if self.times[k] < self.times[k - 1]:
                raise ValueError(f"times.{k}: {self.times[k]!r} is before the node before it ({self.times[k - 1]!r})")
        return self


class SegmentFile(_Strict):
    """``segments.i`` (:class:`~nonprehensile.planning.hybrid.planner.PlanSegment`)."""

    combination: _Comb
    mode: Literal[MODE_NAMES]
    face: Annotated[int, Strict(), Field(ge=-1000, le=1000)]  # |θ_o| <= 1e3 rad in every file
    samples: _Count
    seed: _Seed
    bridged: Annotated[bool, Strict()]
    path: HybridPathFile

    @model_validator(mode="after")
    def _one_mode(self) -> SegmentFile:
        from nonprehensile.model import MODE_OF

        if MODE_OF[self.combination] != self.mode:
            raise ValueError(f"mode: {self.combination} is a combination of mode {MODE_OF[self.combination]}, "
                             f"not {self.mode}")
        for i, c in enumerate(self.path.combinations):
            if MODE_OF[c] != self.mode:
                raise ValueError(f"path.combinations.{i}: {c} is not a combination of mode {self.mode}")
        return self

    def to_segment(self) -> PlanSegment:
        return PlanSegment(self.combination, self.mode, self.face, self.path.to_path(), self.samples, self.seed,
                           self.bridged)


class JumpFile(_Strict):
    """``jumps.i`` (:class:`~nonprehensile.planning.hybrid.planner.PlanJump`).  ``kind`` is the guard's
    kind (``"separation"``, ``"impact"``, ``"stick"``...); files written before it was recorded
    hold how the edge was taken (``"input"`` / ``"flow"``), read back as the guard's kind from
    the model's guard table."""

    t: _Seconds
    source: _Comb
    target: _Comb
    guard: _Str
    kind: _Kind
    impact: Annotated[bool, Strict()]
    z_before: _Row12
    z_after: _Row12
    impulse: _Row3 | None

    @model_validator(mode="after")
    def _impulse_iff_impact(self) -> JumpFile:
        if self.impact and self.impulse is None:
            raise ValueError("impulse: an impact records its impulse (got null)")
        if not self.impact and self.impulse is not None:
            raise ValueError("impulse: only an impact has an impulse (impact is false)")
        from nonprehensile.model.guards import guard_table

        row = next((r for r in guard_table(self.source) if r.name == self.guard), None)
        if isinstance(self.kind, EdgeKind):
            # an older file: the edge's kind, copied onto every jump of a bridge (a separation
            # on the way to an impact written "flow"): the guard's kind is the table's
            try:
                object.__setattr__(self, "kind", jump_kind(self.source, self.target, self.guard, self.impact))
            except ValueError as exc:
                raise ValueError(str(exc)) from None
        elif row is not None and self.kind.value != row.kind:
            raise ValueError(f"kind: {self.kind.value!r}, but {self.guard} of {self.source} is a {row.kind} guard")
        return self

    def to_jump(self) -> PlanJump:
        return PlanJump(self.t, self.source, self.target, self.guard, self.kind, self.impact,
                        np.array(self.z_before, dtype=float), np.array(self.z_after, dtype=float),
                        None if self.impulse is None else np.array(self.impulse, dtype=float))


class AttemptFile(_Strict):
    """``attempts.i`` (:class:`~nonprehensile.planning.hybrid.planner.Attempt`); candidate -1: the
    attempt failed before any candidate (or after, replaying the stitched plan)."""

    sequence: _Count
    segment: _Count
    candidate: Annotated[int, Strict(), Field(ge=-1)]
    combination: _Comb
    solved: Annotated[bool, Strict()]
    samples: _Count
    iterations: _Count = 0  # draws (files before it was recorded: 0)
    time_s: _Seconds
    reason: _Str = ""

    def to_attempt(self) -> Attempt:
        return Attempt(self.sequence, self.segment, self.candidate, self.combination, self.solved, self.samples,
                       self.time_s, self.reason, self.iterations)


class SegmentReplayFile(_Strict):
    """``replay.segments.i`` (:class:`~nonprehensile.planning.replay.SegmentReplay`)."""

    combination: _Comb
    max_object_deviation_m: _Seconds  # a distance: finite, >= 0
    max_angle_deviation_rad: _Seconds
    jump_time_error_s: _Seconds | None


def _terminations() -> tuple[str, ...]:
    from nonprehensile.hybrid.solution import Termination

    return (EMPTY_PLAN, *(t.value for t in Termination))


class ReplayFile(_Strict):
    """``replay`` (:class:`~nonprehensile.planning.replay.ReplayReport`'s JSON)."""

    ok: Annotated[bool, Strict()]
    reason: _Str | None
    jumps_match: Annotated[bool, Strict()]
    max_jump_time_error_s: _Seconds | None
    planned_jumps: list[_Str]
    simulated_jumps: list[_Str]
    segments: list[SegmentReplayFile]
    max_object_deviation_m: _Seconds
    max_angle_deviation_rad: _Seconds
    max_velocity_deviation: _Seconds
    combinations_match: Annotated[bool, Strict()]
    planned_combinations: list[_Comb]
    simulated_combinations: list[_Comb]
    n_events: _Count
    termination: _Str
    duration_s: _Seconds

    @field_validator("termination")
    @classmethod
    def _known(cls, v: str) -> str:
        known = _terminations()
        if v not in known:
            raise ValueError(f"unknown termination {v!r} (known: {', '.join(map(repr, known))})")
        return v

    def to_report(self) -> ReplayReport:
        from nonprehensile.hybrid.solution import Termination

        return ReplayReport(
            max_object_deviation_m=self.max_object_deviation_m, max_angle_deviation_rad=self.max_angle_deviation_rad,
            max_velocity_deviation=self.max_velocity_deviation, combinations_match=self.combinations_match,
            planned_combinations=tuple(self.planned_combinations),
            simulated_combinations=tuple(self.simulated_combinations), n_events=self.n_events,
            termination=None if self.termination == EMPTY_PLAN else Termination(self.termination),
            duration_s=self.duration_s, ok=self.ok, reason=self.reason, jumps_match=self.jumps_match,
            max_jump_time_error_s=self.max_jump_time_error_s, planned_jumps=tuple(self.planned_jumps),
            simulated_jumps=tuple(self.simulated_jumps),
            segments=tuple(SegmentReplay(s.combination, s.max_object_deviation_m, s.max_angle_deviation_rad,
                                         s.jump_time_error_s) for s in self.segments))


_PALM_MOTION_KEYS = ("peak_speed_m_s", "peak_angular_speed_rad_s", "peak_accel_m_s2", "peak_angular_accel_rad_s2")


class HybridPlanFile(_Strict):
    """The hybrid plan-file schema, version :data:`~nonprehensile.planning.hybrid.planner.HYBRID_SCHEMA_VERSION`."""

    format: Literal[HYBRID_FORMAT]  # type: ignore[valid-type]
    version: _Int
    status: HybridStatus
    task: _Str
    seed: _Seed
    planner: Annotated[str, BeforeValidator(plan_planner)]  # a record: any planner's name
    sequence: list[_Comb] | None
    duration_s: _Seconds
    start_z: _Row12
    params: Annotated[dict[str, Any], AfterValidator(_plan_params)]  # -> the Params, built once
    segments: list[SegmentFile]
    jumps: list[JumpFile]
    palm_motion: dict[_Str, _Num]
    sequences_tried: list[list[_Comb]]
    attempts: list[AttemptFile]
    samples: _Count
    iterations: _Count | None = None  # the attempts' draws (files before it was recorded: none)
    time_limited: Annotated[bool, Strict()] = False  # the wall-time stop ended the search
    time_s: _Seconds
    time_sequence_s: _Seconds
    time_segments_s: _Seconds
    compile_time_s: _Seconds = 0.0
    message: _Str
    replay: ReplayFile | None

    @field_validator("version")
    @classmethod
    def _version(cls, v: int) -> int:
        if v != HYBRID_SCHEMA_VERSION:
            raise ValueError(f"unknown version {v} (this program reads version {HYBRID_SCHEMA_VERSION})")
        return v

    @field_validator("palm_motion")
    @classmethod
    def _palm_keys(cls, v: dict[str, float]) -> dict[str, float]:
        if set(v) != set(_PALM_MOTION_KEYS):
            raise ValueError(f"expected the keys {', '.join(_PALM_MOTION_KEYS)} (got {', '.join(v) or 'none'})")
        return v

    @model_validator(mode="after")
    def _consistent(self) -> HybridPlanFile:
        segs, jumps = self.segments, self.jumps
        # a solved plan is its sequence, one segment per combination
        if (self.status is HybridStatus.SOLVED) != (self.sequence is not None):
            raise ValueError(f"sequence: {'null' if self.sequence is None else 'given'} but the status is "
                             f"{self.status.value} (a plan has a sequence exactly when it is solved)")
        if self.sequence is not None:
            combs = [s.combination for s in segs]
            if combs != self.sequence:
                raise ValueError(f"segments: their combinations ({' '.join(combs) or 'none'}) are not the sequence "
                                 f"({' '.join(self.sequence)})")
        # the segments follow each other in time; replay starts at start_z, the first node
        for i, s in enumerate(segs):
            t = s.path.times
            if i == 0 and abs(t[0]) > TIME_TOL:
                raise ValueError(f"segments.0.path.times.0: the plan starts at t = 0 (got {t[0]!r})")
            if i > 0 and abs(t[0] - segs[i - 1].path.times[-1]) > TIME_TOL:
                raise ValueError(f"segments.{i}.path.times.0: {t[0]!r} is not where segment {i - 1} ends "
                                 f"({segs[i - 1].path.times[-1]!r})")
        if segs:
            first = tuple(segs[0].path.object_palm[0]) + tuple(segs[0].path.palm[0])
            for i, (a, b) in enumerate(zip(self.start_z, first)):
                if abs(a - b) > 1e-9 * (1.0 + abs(b)):
                    part, j = ("object_palm", i) if i < 6 else ("palm", i - 6)
                    raise ValueError(f"start_z.{i}: {a!r} differs from the first node "
                                     f"(segments.0.path.{part}.0.{j} = {b!r})")
        end = segs[-1].path.times[-1] if segs else 0.0
        if abs(self.duration_s - end) > TIME_TOL:
            raise ValueError(f"duration_s: {self.duration_s!r} is not where the last segment ends ({end!r})")
        # the jumps chain the segments: from the first combination to the last, in time order
        for i, j in enumerate(jumps):
            if j.t > end + TIME_TOL:
                raise ValueError(f"jumps.{i}.t: {j.t!r} is after the plan's end ({end!r} s)")
            if i > 0 and j.t < jumps[i - 1].t:
                raise ValueError(f"jumps.{i}.t: {j.t!r} is before the jump before it ({jumps[i - 1].t!r})")
            want = jumps[i - 1].target if i > 0 else (segs[0].combination if segs else None)
            if want is not None and j.source != want:
                raise ValueError(f"jumps.{i}.source: {j.source} does not follow {want} "
                                 f"({'the jump before' if i else 'the first segment'})")
        if jumps and segs and jumps[-1].target != segs[-1].combination:
            raise ValueError(f"jumps.{len(jumps) - 1}.target: {jumps[-1].target} is not the last segment's "
                             f"combination ({segs[-1].combination})")
        if len(segs) > 1 and not jumps:
            raise ValueError(f"jumps: {len(segs)} segments need the jumps between them (got none)")
        total = sum(a.samples for a in self.attempts)
        if self.samples != total:
            raise ValueError(f"samples: {self.samples} is not the attempts' total ({total})")
        draws = sum(a.iterations for a in self.attempts)
        if self.iterations is not None and self.iterations != draws:
            raise ValueError(f"iterations: {self.iterations} is not the attempts' total ({draws})")
        if self.time_limited and self.status is HybridStatus.SOLVED:
            raise ValueError("time_limited: true, but the plan is solved (the wall-time stop ends only a search "
                             "it leaves unsolved)")
        return self

    def to_result(self) -> HybridPlanResult:
        result = HybridPlanResult(
            status=self.status, task=self.task, seed=self.seed, planner=self.planner,
            sequence=None if self.sequence is None else tuple(self.sequence),
            segments=tuple(s.to_segment() for s in self.segments), jumps=tuple(j.to_jump() for j in self.jumps),
            start_z=np.array(self.start_z, dtype=float), params=self.params,
            sequences_tried=tuple(tuple(s) for s in self.sequences_tried),
            attempts=tuple(a.to_attempt() for a in self.attempts), time_s=self.time_s,
            time_sequence_s=self.time_sequence_s, time_segments_s=self.time_segments_s, compile_time_s=self.compile_time_s,
            message=self.message, time_limited=self.time_limited,
            replay=None if self.replay is None else self.replay.to_report())
        # palm_motion is derived from the segments: the file's must be theirs
        for key, value in result.palm_motion().items():
            got = self.palm_motion[key]
            if not math.isclose(got, value, rel_tol=1e-9, abs_tol=1e-12):
                raise ValueError(f"palm_motion.{key}: {got!r} is not the segments' ({value!r})")
        return result


def hybrid_plan_from_json_dict(d: Any, prefix: str = "") -> HybridPlanResult:
    """Rebuild a :class:`HybridPlanResult` from :meth:`HybridPlanResult.to_json_dict`'s output,
    validated (:class:`HybridPlanFile`); a one-line ``ValueError`` naming the field otherwise.

    Examples
    --------
    >>> try:
    ...     hybrid_plan_from_json_dict({"format": "nonprehensile-hybrid-plan", "version": 2})
    ... except ValueError as exc:
    ...     print(exc)
    version: unknown version 2 (this program reads version 1)
    """
    if not isinstance(d, dict):
        raise ValueError(f"{prefix}a plan must be a JSON object (got {type(d).__name__})")
    try:
        return HybridPlanFile.model_validate(d).to_result()
    except ValidationError as exc:
        raise ValueError(format_validation_error(exc, prefix)) from None
    except RecursionError:
        raise ValueError(f"{prefix}nested too deeply") from None
    except ValueError as exc:  # a derived field that disagrees (to_result)
        raise ValueError(f"{prefix}{exc}") from None


def load_hybrid_plan(path: str | Path) -> HybridPlanResult:
    """Read and validate a multi-mode plan file (``nonprehensile plan TASK --out`` of a
    multi-mode task); every error is one ``ValueError`` line naming the file and the field."""
    return hybrid_plan_from_json_dict(read_json(path), f"{path}: ")
