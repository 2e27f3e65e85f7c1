"""Plan results: status, counters and the planned path (schema in ``docs/planning.md``)."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from numpy.typing import NDArray
from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    Strict,
    ValidationError,
    field_validator,
    model_validator,
)

from nonprehensile.files import format_validation_error, read_json

__all__ = ["PlanStatus", "PlanPath", "PlanTree", "PlanResult", "SegmentSteps", "PlanFile", "SCHEMA_VERSION",
           "load_plan", "frozen_array", "MODE_NAMES", "plan_planner", "palm_motion"]

SCHEMA_VERSION = 1


def frozen_array(a: Any, dtype: Any = np.float64) -> NDArray[Any]:
    """``a`` as a read-only array that nobody else can write through.

    An array that owns its data is frozen in place (no copy); a view, a list or an array
    of another dtype is copied first, so that a writable base elsewhere cannot change it.

    Examples
    --------
    >>> a = frozen_array([1.0, 2.0])
    >>> a.flags.writeable
    False
    >>> try:
    ...     a[0] = 5.0
    ... except ValueError as exc:
    ...     print(exc)
    assignment destination is read-only
    """
    arr = np.asarray(a, dtype=dtype)
    if arr.base is not None or not arr.flags.owndata:
        arr = arr.copy()
    arr.setflags(write=False)
    return arr


class PlanStatus(enum.Enum):
    """Outcome of a planning query; truthy only when the goal region was reached."""

    SOLVED = "solved"
    APPROXIMATE = "approximate"  # sample cap reached; path to the closest node
    FAILED = "failed"  # no extension was ever possible (multi-mode: every sequence tried failed)
    BUDGET = "budget"  # multi-mode: the budget (samples or seconds) ran out first
    NO_SEQUENCE = "no-sequence"  # multi-mode: no mode sequence from the start to the goal

    def __bool__(self) -> bool:
        return self is PlanStatus.SOLVED


@dataclass(frozen=True)
class PlanPath:
    """The planned trajectory: K steps, K + 1 nodes.

    ``times`` (K+1,), ``object_world`` (K+1, 6) object pose/velocity in W,
    ``object_palm`` (K+1, 6) object pose/velocity relative to M (z[:6]), ``palm`` (K+1, 6)
    palm pose/velocity in W (z[6:]), ``palm_accel`` (K, 3) the inputs (ẍ_m, ÿ_m, θ̈_m) held
    over each step, ``contact_forces`` (K, 4) (f_A, N_A, f_B, N_B) in M at each step's start,
    ``combinations`` (K,) the combination held over each step.  Every array is read-only.
    """

    times: NDArray[np.float64]
    object_world: NDArray[np.float64]
    object_palm: NDArray[np.float64]
    palm: NDArray[np.float64]
    palm_accel: NDArray[np.float64]
    contact_forces: NDArray[np.float64]
    combinations: tuple[str, ...]
    _z: Any = field(init=False, default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ("times", "object_world", "object_palm", "palm", "palm_accel", "contact_forces"):
            object.__setattr__(self, name, frozen_array(getattr(self, name)))
        object.__setattr__(self, "combinations", tuple(self.combinations))

    @property
    def n_steps(self) -> int:
        return int(self.palm_accel.shape[0])

    def steps(self, a: int, b: int) -> PlanPath:
        """Steps ``a .. b-1`` of this path (nodes ``a .. b``), a path of its own."""
        nodes, steps = slice(a, b + 1), slice(a, b)
        return PlanPath(self.times[nodes], self.object_world[nodes], self.object_palm[nodes], self.palm[nodes],
                        self.palm_accel[steps], self.contact_forces[steps], self.combinations[a:b])

    @property
    def z(self) -> NDArray[np.float64]:
        """Full model states (K+1, 12), read-only (made on first use)."""
        if self._z is None:
            object.__setattr__(self, "_z", frozen_array(np.hstack([self.object_palm, self.palm])))
        return self._z

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "times": self.times.tolist(),
            "object_world": self.object_world.tolist(),
            "object_palm": self.object_palm.tolist(),
            "palm": self.palm.tolist(),
            "palm_accel": self.palm_accel.tolist(),
            "contact_forces": self.contact_forces.tolist(),
            "combinations": list(self.combinations),
        }

    @classmethod
    def from_json_dict(cls, d: Any) -> PlanPath:
        """Rebuild from :meth:`to_json_dict`'s output, validated (:class:`PlanPathFile`)."""
        try:
            return PlanPathFile.model_validate(d).to_path()
        except ValidationError as exc:
            raise ValueError(format_validation_error(exc, "path.")) from None


@dataclass(frozen=True)
class PlanTree:
    """The search tree: planning states (n, 6) and parent indices (n,), root parent -1
    (read-only arrays)."""

    states: NDArray[np.float64]
    parent: NDArray[np.int64]

    def __post_init__(self) -> None:
        object.__setattr__(self, "states", frozen_array(self.states))
        object.__setattr__(self, "parent", frozen_array(self.parent, np.int64))

    def to_json_dict(self) -> dict[str, Any]:
        return {"states": self.states.tolist(), "parent": self.parent.tolist()}

    @classmethod
    def from_json_dict(cls, d: Any) -> PlanTree:
        """Rebuild from :meth:`to_json_dict`'s output, validated (:class:`PlanTreeFile`)."""
        try:
            return PlanTreeFile.model_validate(d).to_tree()
        except ValidationError as exc:
            raise ValueError(format_validation_error(exc, "tree.")) from None


class SegmentSteps:
    """The steps of a plan made of ``segments`` (each with a :class:`PlanPath`), as one input
    profile: read by the multi-mode record and by the :class:`~nonprehensile.planning.plan.Plan`."""

    segments: tuple[Any, ...]

    @property
    def duration(self) -> float:
        """The plan's last node time (0 for a plan without a segment)."""
        return float(self.segments[-1].path.times[-1]) if self.segments else 0.0

    @property
    def step_times(self) -> NDArray[np.float64]:
        """Start times of every step of every segment, in order (read-only)."""
        return frozen_array(np.concatenate([s.path.times[:-1] for s in self.segments])
                            if self.segments else np.zeros(0))

    @property
    def palm_accel(self) -> NDArray[np.float64]:
        """The palm accelerations held over each step (read-only, (K, 3))."""
        return frozen_array(np.vstack([s.path.palm_accel for s in self.segments])
                            if self.segments else np.zeros((0, 3)))


@dataclass(frozen=True)
class PlanResult:
    """Result of :meth:`nonprehensile.planning.palm.rrt.RRTPlanner.solve`.

    ``bool(result.status)`` is True when solved.  ``samples`` is the tree size, ``iterations``
    the random samples drawn (RG-rejected ones included), ``goal_distance`` the metric
    distance from the path's last node to the goal state (0 < it when unsolved).
    ``time_s`` is the planning time alone; ``compile_time_s`` the time spent before it
    compiling the planner's kernel or loading it from Numba's cache (0 when it was already
    loaded in this process).  ``params`` is the :class:`~nonprehensile.model.Params` the plan
    was made with (given as a mapping, it is validated and built once); the JSON holds its
    fields.  Every array (here, in ``path`` and in ``tree``) is read-only.
    """

    status: PlanStatus
    planner: str
    mode: str
    seed: int | None
    samples: int
    iterations: int
    time_s: float
    goal_distance: float
    dt: float
    goal: NDArray[np.float64]
    tolerance: NDArray[np.float64]
    start_z: NDArray[np.float64]
    path: PlanPath
    task: str | None = None
    params: Any = None
    stats: dict[str, int] = field(default_factory=dict)
    tree: PlanTree | None = field(default=None, compare=False, repr=False)
    compile_time_s: float = 0.0
    settings: Any = field(default=None, compare=False, repr=False)  # the task's (plan.PlanSettings)
    anytime: Any = field(default=None, compare=False, repr=False)  # an anytime planner's (search.sst.AnytimeCurve)

    def __post_init__(self) -> None:
        from nonprehensile.model import Params

        # The plan's one Params: the planner hands over the task's object; a mapping (the
        # values of a plan file) is validated and built here, once.
        p = self.params
        if p is None:
            p = Params()
        elif not isinstance(p, Params):
            p = Params.from_mapping(p)
        object.__setattr__(self, "params", p)
        object.__setattr__(self, "status", PlanStatus(self.status))  # "solved" -> PlanStatus.SOLVED
        for name in ("goal", "tolerance", "start_z"):
            object.__setattr__(self, name, frozen_array(getattr(self, name)))

    @property
    def solved(self) -> bool:
        return bool(self.status)

    @property
    def distinct_combinations(self) -> list[str]:
        out: list[str] = []
        for c in self.path.combinations:
            if c not in out:
                out.append(c)
        return out

    def summary(self) -> dict[str, Any]:
        """Short JSON-able summary (what ``nonprehensile plan --json`` prints)."""
        return {
            "solved": self.solved, "status": self.status.value, "planner": self.planner,
            "task": self.task, "mode": self.mode, "seed": self.seed, "samples": self.samples,
            "iterations": self.iterations, "time_s": self.time_s,
            "compile_time_s": self.compile_time_s,
            "goal_distance": self.goal_distance, "combinations": self.distinct_combinations,
            "path_length": self.path.n_steps, "duration_s": self.path.n_steps * self.dt,
        }

    def to_json_dict(self, include_tree: bool = False) -> dict[str, Any]:
        d = {
            "schema_version": SCHEMA_VERSION,
            "status": self.status.value, "planner": self.planner, "mode": self.mode,
            "task": self.task, "seed": self.seed, "samples": self.samples,
            "iterations": self.iterations, "time_s": self.time_s,
            "compile_time_s": self.compile_time_s,
            "goal_distance": self.goal_distance, "dt": self.dt,
            "goal": self.goal.tolist(), "tolerance": self.tolerance.tolist(),
            "start_z": self.start_z.tolist(), "params": self.params.to_dict(),
            "stats": dict(self.stats), "path": self.path.to_json_dict(),
        }
        if include_tree and self.tree is not None:
            d["tree"] = self.tree.to_json_dict()
        return d

    @classmethod
    def from_json_dict(cls, d: Any) -> PlanResult:
        """Rebuild a result from :meth:`to_json_dict`'s output, validated by the plan-file
        schema (:class:`PlanFile`); errors are one line starting with the field."""
        return _validated(d).to_result()


# ------------------------------------------------------------------------- plan files
#
# One schema for plan files (``load_plan``) and ``PlanResult.from_json_dict``: every number
# finite, shapes consistent with the K steps, combinations known and of the plan's mode, and
# ``params`` a mapping that builds a valid ``Params``.

_Num = Annotated[float, Strict(), Field(allow_inf_nan=False)]
_Count = Annotated[int, Strict(), Field(ge=0)]
_Row3 = tuple[_Num, _Num, _Num]
_Row4 = tuple[_Num, _Num, _Num, _Num]
_Row6 = tuple[_Num, _Num, _Num, _Num, _Num, _Num]
_Row12 = tuple[_Num, _Num, _Num, _Num, _Num, _Num, _Num, _Num, _Num, _Num, _Num, _Num]
from nonprehensile.model.constants import MODES as _MODEL_MODES  # noqa: E402

#: Mode names of tasks and plans: the model's own (``nonprehensile.model.MODES``), one vocabulary.
MODE_NAMES = tuple(_MODEL_MODES)


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


def _plan_params(v: Any) -> Any:
    # The plan's Params, validated and built once here; the result keeps this object.
    from nonprehensile.model import Params

    for k, x in v.items():  # a plan records every value: null is not "the default"
        if x is None:
            raise ValueError(f"{k}: must be a number (got null)")
    return Params.from_mapping(v)  # one line naming the parameter, e.g. "m: must be > 0"


def plan_planner(v: Any) -> str:
    # The name of the planner that made the plan: a record, not a choice.  A plan made by a
    # planner registered in another process (a user's own) is read, replayed and executed here
    # like any other, so any planner name is taken (what the registry's names are: one word).
    if not isinstance(v, str) or not v or not v.isprintable() or " " in v:
        raise ValueError(f"expected a planner's name (one word), got {v!r}")
    return v


class PlanPathFile(_Strict):
    """``path`` of a plan file (see :class:`PlanPath`)."""

    times: list[_Num]
    object_world: list[_Row6]
    object_palm: list[_Row6]
    palm: list[_Row6]
    palm_accel: list[_Row3]
    contact_forces: list[_Row4]
    combinations: list[Annotated[str, Strict()]]

    @model_validator(mode="after")
    def _shapes(self) -> PlanPathFile:
        from nonprehensile.model import COMBINATIONS

        k = len(self.combinations)
        for name, want in (("times", k + 1), ("object_world", k + 1), ("object_palm", k + 1),
                           ("palm", k + 1), ("palm_accel", k), ("contact_forces", k)):
            got = len(getattr(self, name))
            if got != want:
                raise ValueError(f"{name}: expected {want} rows for {k} combinations (one per step), got {got}")
        from nonprehensile.model.scenarios import MAX_PALM_ACCEL

        for k, row in enumerate(self.palm_accel):  # the scenario files' cap on a palm input
            for j, v in enumerate(row):
                if abs(v) > MAX_PALM_ACCEL:
                    raise ValueError(f"palm_accel.{k}.{j}: must be within ±{MAX_PALM_ACCEL:g} (got {v!r})")
        for i, c in enumerate(self.combinations):
            if c not in COMBINATIONS:
                raise ValueError(f"combinations.{i}: unknown combination {c!r} (known: {', '.join(COMBINATIONS)})")
        return self

    def to_path(self) -> PlanPath:
        return PlanPath(times=np.array(self.times, dtype=float),
                        object_world=np.array(self.object_world, dtype=float).reshape(-1, 6),
                        object_palm=np.array(self.object_palm, dtype=float).reshape(-1, 6),
                        palm=np.array(self.palm, dtype=float).reshape(-1, 6),
                        palm_accel=np.array(self.palm_accel, dtype=float).reshape(-1, 3),
                        contact_forces=np.array(self.contact_forces, dtype=float).reshape(-1, 4),
                        combinations=tuple(self.combinations))


class PlanTreeFile(_Strict):
    """``tree`` of a plan file (see :class:`PlanTree`)."""

    states: list[_Row6]
    parent: list[Annotated[int, Strict()]]

    @model_validator(mode="after")
    def _topology(self) -> PlanTreeFile:
        if len(self.parent) != len(self.states):
            raise ValueError(f"parent: expected {len(self.states)} entries (one per state), got {len(self.parent)}")
        for i, p in enumerate(self.parent):
            if (i == 0 and p != -1) or (i > 0 and not 0 <= p < i):
                raise ValueError(f"parent.{i}: must be {'-1 (the root)' if i == 0 else f'an earlier node (0..{i - 1})'}, got {p}")
        return self

    def to_tree(self) -> PlanTree:
        return PlanTree(np.array(self.states, dtype=float).reshape(-1, 6), np.array(self.parent, dtype=np.int64))


class PlanFile(_Strict):
    """The plan-file schema (``docs/planning.md``), version :data:`SCHEMA_VERSION`."""

    schema_version: Annotated[int, Strict()]
    status: PlanStatus
    planner: Annotated[str, BeforeValidator(plan_planner)]
    mode: Literal[MODE_NAMES]
    task: Annotated[str, Strict()] | None = None
    seed: Annotated[int, Strict(), Field(ge=0, lt=2**63)] | None = None
    samples: Annotated[int, Strict(), Field(ge=1)]
    iterations: _Count
    time_s: Annotated[_Num, Field(ge=0)]
    compile_time_s: Annotated[_Num, Field(ge=0)] = 0.0
    goal_distance: Annotated[_Num, Field(ge=0)]
    dt: Annotated[_Num, Field(gt=0, le=1.0)]
    goal: _Row6
    tolerance: _Row6
    start_z: _Row12
    params: Annotated[dict[str, Any], AfterValidator(_plan_params)]  # -> the Params
    stats: dict[str, _Count] = {}
    path: PlanPathFile
    tree: PlanTreeFile | None = None

    @field_validator("schema_version")
    @classmethod
    def _version(cls, v: int) -> int:
        if v != SCHEMA_VERSION:
            raise ValueError(f"expected {SCHEMA_VERSION}, got {v}")
        return v

    @field_validator("tolerance")
    @classmethod
    def _positive(cls, v: tuple[float, ...]) -> tuple[float, ...]:
        if min(v) <= 0:
            raise ValueError("every component must be > 0")
        return v

    @model_validator(mode="after")
    def _consistent(self) -> PlanFile:
        from nonprehensile.model import MODE_OF

        mode = self.mode
        for i, c in enumerate(self.path.combinations):
            if MODE_OF[c] != mode:
                raise ValueError(f"path.combinations.{i}: {c} is not a combination of mode {self.mode}")
        # node k is at k dt: the replay holds input k over [k dt, (k + 1) dt)
        for k, t in enumerate(self.path.times):
            if abs(t - k * self.dt) > 1e-9 * (1.0 + k * self.dt):
                raise ValueError(f"path.times.{k}: expected k dt = {k * self.dt:.9g} s (dt = {self.dt:g}), got {t:.9g}")
        # the path starts where the plan says it starts (replay simulates from start_z)
        first = tuple(self.path.object_palm[0]) + tuple(self.path.palm[0])
        for i, (a, b) in enumerate(zip(self.start_z, first)):
            if abs(a - b) > 1e-9 * (1.0 + abs(b)):
                part, j = ("path.object_palm.0", i) if i < 6 else ("path.palm.0", i - 6)
                raise ValueError(f"start_z.{i}: {a!r} differs from the path's first node ({part}.{j} = {b!r})")
        if self.tree is not None and len(self.tree.states) != self.samples:
            raise ValueError(f"tree.states: expected {self.samples} rows (samples), got {len(self.tree.states)}")
        return self

    def to_result(self) -> PlanResult:
        return PlanResult(status=self.status, planner=self.planner, mode=self.mode,
                          seed=self.seed, samples=self.samples, iterations=self.iterations,
                          time_s=self.time_s, goal_distance=self.goal_distance, dt=self.dt,
                          goal=np.array(self.goal, dtype=float), tolerance=np.array(self.tolerance, dtype=float),
                          start_z=np.array(self.start_z, dtype=float), path=self.path.to_path(),
                          task=self.task, params=self.params,
                          stats=dict(self.stats), tree=self.tree.to_tree() if self.tree is not None else None,
                          compile_time_s=self.compile_time_s)


def _validated(d: Any, prefix: str = "") -> PlanFile:
    if not isinstance(d, dict):
        raise ValueError(f"{prefix}a plan must be a JSON object (got {type(d).__name__})")
    try:
        return PlanFile.model_validate(d)
    except ValidationError as exc:
        raise ValueError(format_validation_error(exc, prefix)) from None
    except RecursionError:
        raise ValueError(f"{prefix}nested too deeply") from None


def load_plan(path: str | Path) -> PlanResult:
    """Read and validate a plan file written by ``nonprehensile plan --out`` (or
    ``PlanResult.to_json_dict``).

    Every error is one ``ValueError`` line naming the file and the field, e.g.
    ``plan.json: dt: Input should be greater than 0``.

    Examples
    --------
    >>> import json, tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "plan.json"
    >>> _ = f.write_text(json.dumps({"schema_version": 1, "params": [1, 2]}))
    >>> try:
    ...     load_plan(f)
    ... except ValueError as exc:
    ...     print(str(exc).split(": ", 1)[1])
    status: Field required
    """
    data = read_json(path)
    return _validated(data, f"{path}: ").to_result()


def palm_motion(paths: Any, palm_accel: Any) -> dict[str, float]:
    """Peak palm speed (m/s), angular speed (rad/s), acceleration (m/s²) and angular
    acceleration (rad/s²) over ``paths`` (:class:`PlanPath` s, in order) and their inputs
    ``palm_accel`` (rows ẍ_m, ÿ_m, θ̈_m): what an arm must be able to follow (0 for no path)."""
    from nonprehensile.model.layout import PALM, THD_M, XD_M, YD_M

    if not len(paths):
        return {"peak_speed_m_s": 0.0, "peak_angular_speed_rad_s": 0.0, "peak_accel_m_s2": 0.0,
                "peak_angular_accel_rad_s2": 0.0}
    palm = np.vstack([p.palm for p in paths])
    u = np.asarray(palm_accel, dtype=float).reshape(-1, 3)
    z = np.zeros((palm.shape[0], 12))  # the palm's slots of the model state, named by the layout
    z[:, PALM] = palm
    return {"peak_speed_m_s": float(np.hypot(z[:, XD_M], z[:, YD_M]).max()),
            "peak_angular_speed_rad_s": float(np.abs(z[:, THD_M]).max()),
            "peak_accel_m_s2": float(np.hypot(u[:, 0], u[:, 1]).max()) if u.size else 0.0,
            "peak_angular_accel_rad_s2": float(np.abs(u[:, 2]).max()) if u.size else 0.0}
