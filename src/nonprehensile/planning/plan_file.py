"""Plan files: a :class:`~nonprehensile.planning.plan.Plan` written and read back (schema in
``docs/planning.md``).

:func:`plan_to_json_dict` writes version :data:`PLAN_SCHEMA_VERSION` of format
:data:`PLAN_FORMAT`, one format for single- and multi-mode plans.  :func:`load_plan` reads it,
and the two formats before it: a single-mode plan file (``schema_version`` 1, no ``format``) and
a multi-mode one (``"format": "nonprehensile-hybrid-plan"``, version 1); those carry no task
settings (the plan's ``settings`` is None).  Every error is one ``ValueError`` line naming the
file and the field.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import AfterValidator, Field, Strict, ValidationError, field_validator, model_validator

from nonprehensile.files import format_validation_error, read_json
from nonprehensile.planning.cost import CostSpec, plan_cost
from nonprehensile.planning.hybrid.result import HYBRID_FORMAT
from nonprehensile.planning.hybrid.result_file import (
    AttemptFile,
    HybridPathFile,
    JumpFile,
    ReplayFile,
    hybrid_plan_from_json_dict,
)
from nonprehensile.planning.palm.limits import Margins, PalmLimits
from nonprehensile.planning.palm.result import (
    MODE_NAMES,
    PlanResult,
    PlanStatus,
    PlanTreeFile,
    _Count,
    _Num,
    _plan_params,
    _Row6,
    _Row12,
    _Strict,
)
from nonprehensile.planning.plan import LEVELS, Diagnostics, ModeBox, Plan, PlanSettings, Segment, as_plan
from nonprehensile.planning.tasks.single_mode import Workspace

__all__ = ["PLAN_FORMAT", "PLAN_SCHEMA_VERSION", "PlanFileV2", "plan_to_json_dict", "plan_from_json_dict",
           "load_plan", "save_plan"]

PLAN_FORMAT = "nonprehensile-plan"
#: 2: the first version of the one format (1 was each kind's own, still read)
PLAN_SCHEMA_VERSION = 2

_Str = Annotated[str, Strict()]
_Seconds = Annotated[_Num, Field(ge=0)]
_Seed = Annotated[int, Strict(), Field(ge=0, lt=2**63)]
_Row3 = tuple[_Num, _Num, _Num]


def _combination(v: str) -> str:
    from nonprehensile.model import COMBINATIONS

    if v not in COMBINATIONS:
        raise ValueError(f"unknown combination {v!r} (known: {', '.join(COMBINATIONS)})")
    return v


_Comb = Annotated[str, Strict(), AfterValidator(_combination)]


class ModeBoxFile(_Strict):
    """``settings.modes.MODE`` (:class:`~nonprehensile.planning.plan.ModeBox`)."""

    workspace: Workspace
    accel_center: _Row3
    accel_bounds: _Row3


class SettingsFile(_Strict):
    """``settings`` (:class:`~nonprehensile.planning.plan.PlanSettings`)."""

    margins: Margins
    palm_limits: PalmLimits
    modes: dict[Literal[MODE_NAMES], ModeBoxFile]  # type: ignore[valid-type]
    cost: CostSpec = CostSpec()  # absent from files written before costs

    @field_validator("palm_limits", mode="before")
    @classmethod
    def _inf(cls, v: Any) -> Any:
        # ".inf" (what the writer puts for no limit) back to infinity
        return {k: float("inf") if x == ".inf" else x for k, x in v.items()} if isinstance(v, dict) else v

    def to_settings(self) -> PlanSettings:
        return PlanSettings(self.margins, self.palm_limits,
                            tuple((m, ModeBox(b.workspace, b.accel_center, b.accel_bounds))
                                  for m, b in self.modes.items()), self.cost)


class SegmentFileV2(_Strict):
    """``segments.i`` (:class:`~nonprehensile.planning.plan.Segment`); ``combination`` is ``""``
    only for a segment without a step (a single-mode search that never left its start)."""

    combination: _Comb | Literal[""]
    mode: Literal[MODE_NAMES]  # type: ignore[valid-type]
    face: Annotated[int, Strict(), Field(ge=-1000, le=1000)]
    dt: Annotated[_Num, Field(ge=0, le=1.0)]
    samples: _Count
    iterations: _Count
    seed: _Seed | None
    bridged: Annotated[bool, Strict()]
    stats: dict[_Str, _Count] = {}
    path: HybridPathFile
    tree: PlanTreeFile | None = None

    @model_validator(mode="after")
    def _one_mode(self) -> SegmentFileV2:
        from nonprehensile.model import MODE_OF

        if self.combination == "":
            if self.path.combinations:
                raise ValueError("combination: empty, but the path has steps")
        elif MODE_OF[self.combination] != self.mode:
            raise ValueError(f"mode: {self.combination} is a combination of mode {MODE_OF[self.combination]}, "
                             f"not {self.mode}")
        for i, c in enumerate(self.path.combinations):
            if MODE_OF[c] != self.mode:
                raise ValueError(f"path.combinations.{i}: {c} is not a combination of mode {self.mode}")
        if self.tree is not None and len(self.tree.states) != self.samples:
            raise ValueError(f"tree.states: expected {self.samples} rows (samples), got {len(self.tree.states)}")
        return self

    def to_segment(self) -> Segment:
        return Segment(self.combination, self.mode, self.face, self.path.to_path(), self.dt, self.samples,
                       self.iterations, self.seed, self.bridged, tuple(self.stats.items()),
                       None if self.tree is None else self.tree.to_tree())


def _array(v: Any) -> Any:
    return None if v is None else np.array(v, dtype=float)


class AnytimeFile(_Strict):
    """``diagnostics.anytime`` (:class:`~nonprehensile.planning.search.sst.AnytimeCurve`): rows
    in the order found, the cost falling."""

    iterations: list[_Count]
    time_s: list[_Seconds]
    cost: list[_Seconds]

    @model_validator(mode="after")
    def _rows(self) -> AnytimeFile:
        if not len(self.iterations) == len(self.time_s) == len(self.cost):
            raise ValueError(f"iterations, time_s and cost: expected as many values each (got {len(self.iterations)}, "
                             f"{len(self.time_s)}, {len(self.cost)})")
        if any(b <= a for a, b in zip(self.iterations, self.iterations[1:], strict=False)):
            raise ValueError("iterations: must increase")
        if any(b >= a for a, b in zip(self.cost, self.cost[1:], strict=False)):
            raise ValueError("cost: must decrease (the best cost each time it improved)")
        return self

    def to_curve(self) -> Any:
        from nonprehensile.planning.search.sst import AnytimeCurve

        return AnytimeCurve(np.array(self.iterations, dtype=np.int64), np.array(self.time_s, dtype=float),
                            np.array(self.cost, dtype=float))


class DiagnosticsFile(_Strict):
    """``diagnostics`` (:class:`~nonprehensile.planning.plan.Diagnostics`)."""

    samples: _Count
    iterations: _Count
    time_s: _Seconds
    compile_time_s: _Seconds = 0.0
    goal: _Row6 | None = None
    tolerance: _Row6 | None = None
    goal_distance: _Seconds | None = None
    message: _Str = ""
    time_limited: Annotated[bool, Strict()] = False
    sequences_tried: list[list[_Comb]] = []
    attempts: list[AttemptFile] = []
    time_sequence_s: _Seconds = 0.0
    time_segments_s: _Seconds = 0.0
    anytime: AnytimeFile | None = None

    def to_diagnostics(self) -> Diagnostics:
        return Diagnostics(self.samples, self.iterations, self.time_s, self.compile_time_s, _array(self.goal),
                           _array(self.tolerance), self.goal_distance, self.message, self.time_limited,
                           tuple(tuple(s) for s in self.sequences_tried),
                           tuple(a.to_attempt() for a in self.attempts), self.time_sequence_s, self.time_segments_s,
                           None if self.anytime is None else self.anytime.to_curve())


class PlanFileV2(_Strict):
    """The plan-file schema, version :data:`PLAN_SCHEMA_VERSION`."""

    format: Literal[PLAN_FORMAT]  # type: ignore[valid-type]
    version: Annotated[int, Strict()]
    level: Literal[LEVELS]  # type: ignore[valid-type]
    status: PlanStatus
    planner: _Str
    task: _Str | None
    seed: _Seed | None
    params: Annotated[dict[str, Any], AfterValidator(_plan_params)]
    settings: SettingsFile | None
    start_z: _Row12
    sequence: list[_Comb] | None
    segments: list[SegmentFileV2]
    jumps: list[JumpFile]
    diagnostics: DiagnosticsFile
    replay: ReplayFile | None
    # the plan's cost report (planning/cost.py): derived from the plan, recomputed when needed
    cost: dict[_Str, float | _Str] | None = None

    @field_validator("version")
    @classmethod
    def _version(cls, v: int) -> int:
        if v != PLAN_SCHEMA_VERSION:
            raise ValueError(f"unknown version {v} (this program reads version {PLAN_SCHEMA_VERSION})")
        return v

    @model_validator(mode="after")
    def _consistent(self) -> PlanFileV2:
        if self.level == "single-mode" and (len(self.segments) != 1 or self.jumps):
            raise ValueError(f"segments: a single-mode plan is one segment and no jump "
                             f"(got {len(self.segments)} and {len(self.jumps)})")
        if self.segments:
            first = tuple(self.segments[0].path.object_palm[0]) + tuple(self.segments[0].path.palm[0])
            for i, (a, b) in enumerate(zip(self.start_z, first, strict=True)):
                if abs(a - b) > 1e-9 * (1.0 + abs(b)):
                    raise ValueError(f"start_z.{i}: {a!r} differs from the first segment's first node ({b!r})")
        for i in range(1, len(self.segments)):
            t0, t1 = self.segments[i].path.times[0], self.segments[i - 1].path.times[-1]
            if abs(t0 - t1) > 1e-9:
                raise ValueError(f"segments.{i}.path.times.0: {t0!r}, but segment {i - 1} ends at {t1!r}")
        return self

    def to_plan(self) -> Plan:
        return Plan(self.status, self.planner, self.task, self.seed, self.params,
                    None if self.settings is None else self.settings.to_settings(), np.array(self.start_z, dtype=float),
                    tuple(s.to_segment() for s in self.segments), tuple(j.to_jump() for j in self.jumps),
                    self.diagnostics.to_diagnostics(), self.level,
                    None if self.sequence is None else tuple(self.sequence),
                    None if self.replay is None else self.replay.to_report())


def _no_inf(d: Any) -> Any:
    # JSON has no infinity: a limit that is none is written as the task files write it, ".inf"
    if isinstance(d, dict):
        return {k: _no_inf(v) for k, v in d.items()}
    return ".inf" if isinstance(d, float) and d == float("inf") else d


def _settings_json(s: PlanSettings) -> dict[str, Any]:
    return {"margins": s.margins.model_dump(), "palm_limits": _no_inf(s.palm_limits.model_dump()),
            "modes": {m: {"workspace": b.workspace.model_dump(), "accel_center": list(b.accel_center),
                          "accel_bounds": list(b.accel_bounds)} for m, b in s.modes},
            "cost": s.cost.model_dump()}


def plan_to_json_dict(plan: Plan, include_tree: bool = False) -> dict[str, Any]:
    """The JSON of ``plan`` (version :data:`PLAN_SCHEMA_VERSION`); trees only when asked."""
    d = plan.diagnostics

    def seg(s: Segment) -> dict[str, Any]:
        out = {"combination": s.combination, "mode": s.mode, "face": s.face, "dt": s.dt, "samples": s.samples,
               "iterations": s.iterations, "seed": s.seed, "bridged": s.bridged, "stats": dict(s.stats),
               "path": s.path.to_json_dict()}
        if include_tree and s.tree is not None:
            out["tree"] = s.tree.to_json_dict()
        return out

    return {
        "format": PLAN_FORMAT, "version": PLAN_SCHEMA_VERSION, "level": plan.level,
        "status": plan.status.value, "planner": plan.planner, "task": plan.task, "seed": plan.seed,
        "params": plan.params.to_dict(), "settings": None if plan.settings is None else _settings_json(plan.settings),
        "start_z": plan.start_z.tolist(), "sequence": None if plan.sequence is None else list(plan.sequence),
        "segments": [seg(s) for s in plan.segments], "jumps": [j.to_json_dict() for j in plan.jumps],
        "diagnostics": {"samples": d.samples, "iterations": d.iterations, "time_s": d.time_s,
                        "compile_time_s": d.compile_time_s, "goal": None if d.goal is None else d.goal.tolist(),
                        "tolerance": None if d.tolerance is None else d.tolerance.tolist(),
                        "goal_distance": d.goal_distance, "message": d.message, "time_limited": d.time_limited,
                        "sequences_tried": [list(s) for s in d.sequences_tried],
                        "attempts": [a.to_json_dict() for a in d.attempts],
                        "time_sequence_s": d.time_sequence_s, "time_segments_s": d.time_segments_s,
                        **({"anytime": d.anytime.to_json_dict()} if d.anytime is not None else {})},
        "replay": None if plan.replay is None else plan.replay.to_json_dict(),
        "cost": plan_cost(plan).to_json_dict() if plan.step_times.size else None,
    }


def plan_from_json_dict(data: Any, prefix: str = "") -> Plan:
    """A :class:`Plan` from the JSON of any plan-file version (module docstring)."""
    if not isinstance(data, dict):
        raise ValueError(f"{prefix}a plan must be a JSON object (got {type(data).__name__})")
    fmt = data.get("format")
    if fmt is None:  # version 1 of a single-mode plan
        try:
            return as_plan(PlanResult.from_json_dict(data))
        except ValueError as exc:
            raise ValueError(f"{prefix}{exc}") from None
    if fmt == HYBRID_FORMAT:  # version 1 of a multi-mode plan
        return as_plan(hybrid_plan_from_json_dict(data, prefix))
    if fmt != PLAN_FORMAT:
        raise ValueError(f"{prefix}format: unknown plan format {fmt!r} (expected {PLAN_FORMAT!r}; older files: "
                         f"{HYBRID_FORMAT!r}, or a single-mode plan without one)")
    try:
        return PlanFileV2.model_validate(data).to_plan()
    except ValidationError as exc:
        raise ValueError(format_validation_error(exc, prefix)) from None
    except RecursionError:
        raise ValueError(f"{prefix}nested too deeply") from None


def load_plan(path: str | os.PathLike[str]) -> Plan:
    """Read and validate a plan file of any version (module docstring).

    Examples
    --------
    >>> import json, tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "plan.json"
    >>> _ = f.write_text(json.dumps({"format": "gcode"}))
    >>> try:
    ...     load_plan(f)
    ... except ValueError as exc:
    ...     print(str(exc).split(": ", 1)[1].split(" (")[0])
    format: unknown plan format 'gcode'
    """
    return plan_from_json_dict(read_json(Path(path)), f"{path}: ")


def save_plan(plan: Plan, path: str | os.PathLike[str], include_tree: bool = False) -> None:
    """Write ``plan`` to ``path`` (version :data:`PLAN_SCHEMA_VERSION`)."""
    import json

    Path(path).write_text(json.dumps(plan_to_json_dict(plan, include_tree)) + "\n")
