"""Planning tasks: YAML files validated with pydantic; the built-in tasks are package YAML files.

Every user input of Appendix C's script is a field, with the thesis's default:
``start``/``goal`` (pos_i, vel_i, pos_g, vel_g), ``max_samples`` (threshold = 10 000), ``dt``
(delta_t = 0.01), ``weights`` (weight = 1, 1, 1/2, 1/6, 1/6, 1/6), ``goal_bias`` (bias = 0.3),
``num_inputs`` (num_inputs = 10), ``coef`` (coef = 0.3), ``tolerance`` (r = 0.05 m, 0.05 m,
10°, 0.1 m/s, 0.1 m/s, 10°/s); plus ``workspace`` (wspace_bounds, not printed in the seed:
0.5 m × 0.5 m, velocity bounds our choice), the physical ``params`` (passed to
``model.Params``) and the mode.  States are (x, y, theta, vx, vy, omega): the object in W for
grasp, the object relative to the palm (z[:6]) for every other mode, whose palm start is
``palm_start`` (in W).

Errors are one line naming the field, e.g. ``goal.x: outside the workspace (0.7 > 0.25)``.
Every number is finite and capped (``max_samples`` <= :data:`MAX_SAMPLES`, accelerations
<= 1e4, state components within ``model.scenarios.STATE_LIMITS``); ``null`` is never "the
default" (a file cut off after ``combination:`` is an error); and the task must make
physical sense (see :class:`Task`), e.g. ``combination: FN is a roll combination, not one of
mode slide (LL, RR)`` or ``start.y: corner A is 0.003 m above the palm surface, but
combination FN has it in contact``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, ValidationError, field_validator, model_validator

from nonprehensile.files import (
    DescriptionText,
    NameText,
    bounded,
    counted,
    format_validation_error,
    read_yaml,
    refuse_nulls,
)
from nonprehensile.model.scenarios import (
    MAX_PALM_ACCEL,
    STATE_COMPONENTS,
    STATE_LIMITS,
    StateSpec,
    contact_claim_problem,
)
from nonprehensile.planning.cost import CostSpec
from nonprehensile.planning.palm.limits import DEFAULT_MARGINS, DEFAULT_PALM_LIMITS, Margins, PalmLimits
from nonprehensile.planning.palm.propagators import MODE_COMBINATIONS
from nonprehensile.planning.palm.result import MODE_NAMES
from nonprehensile.planning.search.problem import DEFAULT_TOLERANCE, GoalRegion, PlanningProblem
from nonprehensile.planning.search.state_space import DEFAULT_GOAL_BIAS, DEFAULT_WEIGHTS

__all__ = ["StateSpec", "Workspace", "Task", "builtin_task_names", "builtin_task_data", "load_task",
           "task_from_mapping", "write_builtin_yaml", "MAX_SAMPLES"]

#: Largest ``max_samples`` of a task (the tree's arrays are sized by it).
MAX_SAMPLES = 5_000_000
#: the shortest step a plan may hold an input for (s): the executing controller's period (1 kHz);
#: a shorter one is not executable, and far shorter ones make no progress (1e-300: not one extension)
MIN_DT = 1e-3


def check_dt(v: float) -> float:
    """``dt`` (already checked in ``(0, 1]``) of at least :data:`MIN_DT`."""
    if v < MIN_DT:
        raise ValueError(f"must be >= {MIN_DT:g} s, the period of the controller that executes plans (1 kHz): "
                         f"an input held for less is not executable (got {v:g})")
    return v


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    @model_validator(mode="before")
    @classmethod
    def _no_nulls(cls, data: Any) -> Any:
        return refuse_nulls(data)


def _interval(c: str) -> Any:
    lim = STATE_LIMITS[c]
    return tuple[bounded(-lim, lim), bounded(-lim, lim)]


class Workspace(_Strict):
    """Bounds of the planning state (Appendix C ``wspace_bounds``)."""

    x: _interval("x") = (-0.25, 0.25)
    y: _interval("y") = (-0.25, 0.25)
    theta: _interval("theta") = (-math.pi, math.pi)
    v_max: bounded(0.0, STATE_LIMITS["vx"], low_open=True) = 0.3
    omega_max: bounded(0.0, STATE_LIMITS["omega"], low_open=True) = math.pi

    @model_validator(mode="after")
    def _ordered(self) -> Workspace:
        for name in ("x", "y", "theta"):
            lo, hi = getattr(self, name)
            if hi <= lo:
                raise ValueError(f"{name}: needs low < high (got [{lo}, {hi}])")
        return self

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        lo = np.array([self.x[0], self.y[0], self.theta[0], -self.v_max, -self.v_max, -self.omega_max])
        hi = np.array([self.x[1], self.y[1], self.theta[1], self.v_max, self.v_max, self.omega_max])
        return lo, hi


_Accel = bounded(-MAX_PALM_ACCEL, MAX_PALM_ACCEL)
_AccelBound = bounded(0.0, MAX_PALM_ACCEL, low_open=True)
_Weight = bounded(0.0, 1e6)
_Tol = bounded(0.0, 1e3, low_open=True)


class Task(_Strict):
    """A planning task (see the module docstring and ``docs/planning.md``).

    Beyond types and ranges the task must make physical sense: ``combination`` belongs to
    ``mode`` (omitted: the mode's planned combination, ``FF`` for grasp), the block lies
    within the palm's length (``x_on_palm``, and every corner in contact), and for the
    non-grasp modes the start and the goal (states of that combination, object relative to
    the palm) have the combination's contacts: corners in contact on the palm surface
    within 1e-6 m and not moving along its normal, fixed corners not slipping, sliding
    corners not slipping the other way, corners out of contact not below the surface.
    """

    name: NameText = "task"
    description: DescriptionText = ""
    mode: Literal[MODE_NAMES] = "grasp"  # the model's modes (planning.result.MODE_NAMES)
    combination: str | None = None
    params: dict[str, Any] = Field(default_factory=dict)  # numbers, and polygon (a mapping)
    start: StateSpec = StateSpec()
    goal: StateSpec = StateSpec(x=-0.2, y=0.1, theta=-math.pi / 12)
    palm_start: StateSpec = StateSpec()
    x_on_palm: bounded(-STATE_LIMITS["x"], STATE_LIMITS["x"]) = 0.0
    max_samples: counted(1, MAX_SAMPLES) = 10_000
    dt: bounded(0.0, 1.0, low_open=True) = 0.01
    weights: tuple[_Weight, _Weight, _Weight, _Weight, _Weight, _Weight] = DEFAULT_WEIGHTS
    goal_bias: bounded(0.0, 1.0) = DEFAULT_GOAL_BIAS
    num_inputs: counted(1, 1000) = 10
    coef: bounded(0.0, 1e3, low_open=True) = 0.3
    tolerance: tuple[_Tol, _Tol, _Tol, _Tol, _Tol, _Tol] = DEFAULT_TOLERANCE
    workspace: Workspace = Workspace()
    accel_bounds: tuple[_AccelBound, _AccelBound, _AccelBound] = (10.0, 10.0, 100.0)
    accel_center: tuple[_Accel, _Accel, _Accel] = (0.0, 0.0, 0.0)
    n_check: counted(1, 100) = 4
    margins: Margins = DEFAULT_MARGINS
    palm_limits: PalmLimits = DEFAULT_PALM_LIMITS
    cost: CostSpec = CostSpec()  # the objective the task's plans are scored by (planning/cost.py)

    _physical: Any = PrivateAttr(default=None)  # the one Params (``physical_params``)

    @model_validator(mode="before")
    @classmethod
    def _default_combination(cls, data: Any) -> Any:
        # An omitted combination is the mode's planned one, stored explicitly so that a
        # task file written back states it (and a null, e.g. a file cut off after
        # ``combination:``, is refused by the null check rather than meaning the default).
        if isinstance(data, dict) and "combination" not in data:
            mode = data.get("mode", "grasp")
            if isinstance(mode, str) and mode in MODE_COMBINATIONS:
                data = {**data, "combination": MODE_COMBINATIONS[mode]}
        return data

    @field_validator("dt")
    @classmethod
    def _dt(cls, v: float) -> float:
        return check_dt(v)

    @field_validator("goal_bias")
    @classmethod
    def _bias(cls, v: float) -> float:
        if not v < 1.0:
            raise ValueError(f"must be < 1 (got {v:g})")
        return v

    @field_validator("weights")
    @classmethod
    def _weights(cls, v: tuple[float, ...]) -> tuple[float, ...]:
        if not any(w > 0 for w in v):
            raise ValueError("must not be all zero")
        return v

    @field_validator("params", mode="before")
    @classmethod
    def _params(cls, v: Any) -> Any:
        # The values were checked (and the Params built) by ``_with_params`` before the
        # fields; what reaches here unchecked is a non-mapping.
        if not isinstance(v, Mapping):
            raise ValueError(f"expected a mapping (got {type(v).__name__})")
        return v

    @model_validator(mode="after")
    def _inside(self) -> Task:
        lo, hi = self.workspace.bounds()
        for which in ("start", "goal"):
            s = getattr(self, which).array()
            for i, c in enumerate(STATE_COMPONENTS):
                if s[i] < lo[i]:
                    raise ValueError(f"{which}.{c}: outside the workspace ({s[i]:g} < {lo[i]:g})")
                if s[i] > hi[i]:
                    raise ValueError(f"{which}.{c}: outside the workspace ({s[i]:g} > {hi[i]:g})")
        from nonprehensile.model import COMBINATIONS, MODE_OF

        comb = self.combination
        if comb not in MODE_OF:
            raise ValueError(f"combination: unknown combination {comb!r} (known: {', '.join(COMBINATIONS)})")
        if MODE_OF[comb] != self.mode:
            own = [c for c in COMBINATIONS if MODE_OF[c] == self.mode]
            raise ValueError(f"combination: {comb} is a {MODE_OF[comb]} combination, not one of mode "
                             f"{self.mode} ({', '.join(own)})")
        return self  # the physics checks need the Params: ``_with_params`` runs them

    @model_validator(mode="wrap")
    @classmethod
    def _with_params(cls, data: Any, handler: Any) -> Task:
        # Defined after ``_inside`` so that it wraps it: the field and workspace checks come first.
        # The one Params of this task is built here, once, from the file's values, and kept
        # on the task (``physical_params``): everything downstream (the physics checks, the
        # propagator, the plan, the replay) uses this object.
        from nonprehensile.model import Params

        physical = None
        if isinstance(data, Mapping) and isinstance(data.get("params"), Mapping):
            given = data["params"]
            try:
                physical = Params.from_mapping(given)
            except ValueError as exc:  # "m: must be > 0" -> "params.m: must be > 0"
                msg = str(exc)
                raise ValueError(msg if msg.startswith("params: ") else f"params.{msg}") from None
            # the given keys' canonical values (to_dict: numbers as floats, the polygon as a plain
            # dict, a copy of the Params' own read-only spec)
            canonical = physical.to_dict()
            data = {**data, "params": {k: canonical.get(k) for k in given}}
        task = handler(data)
        task._physical = physical if physical is not None else Params.from_mapping(task.params)
        problem = task._physical_problem()
        if problem:
            raise ValueError(problem)
        return task

    def _physical_problem(self) -> str:
        """One line naming the field whose value contradicts the physics, or ''."""
        from nonprehensile.model import flat_rest_state
        from nonprehensile.planning.tasks.shapes import contact_face

        p = self.physical_params
        # The grasped block lies flat at x_on_palm: both corners on the palm.
        found = contact_claim_problem(p, flat_rest_state(p, self.x_on_palm), "FF", "the grasp", face=0)
        if found:
            return f"x_on_palm: {found[1]}"
        if self.mode == "grasp":
            return ""  # start and goal are in W; the palm follows from them
        # the propagator's face, the goal's too: the start's contact face (tasks/shapes.py)
        face = contact_face(p, np.concatenate([self.start.array(), self.palm_start.array()]), str(self.combination))
        names = {"gap": "y", "along": "x", "normal": "vy", "slip": "vx"}
        for which in ("start", "goal"):
            z = np.concatenate([getattr(self, which).array(), self.palm_start.array()])
            found = contact_claim_problem(p, z, self.combination, f"combination {self.combination}", face=face)
            if found:
                return f"{which}.{names[found[0]]}: {found[1]}"
        return ""

    # ------------------------------------------------------------------------------------
    @property
    def physical_params(self) -> Any:
        """The task's validated, frozen :class:`~nonprehensile.model.Params`, built once when
        the task was validated (the same object on every access)."""
        if self._physical is None:  # made without validation (``model_construct``)
            from nonprehensile.model import Params

            self._physical = Params.from_mapping(self.params)
        return self._physical

    def start_z(self) -> np.ndarray:
        """Full 12-D model state at the start."""
        if self.mode == "grasp":
            from nonprehensile.planning.palm.propagators import GraspPropagator

            return GraspPropagator(self.physical_params, x_on_palm=self.x_on_palm).full_state(self.start.array())
        return np.concatenate([self.start.array(), self.palm_start.array()])

    def build(self) -> tuple[PlanningProblem, Any]:
        """(PlanningProblem, propagator) for this task, both on :attr:`physical_params`."""
        from nonprehensile.planning.tasks.mode_system import mode_system
        from nonprehensile.planning.tasks.shapes import contact_face

        p = self.physical_params
        grasp = self.mode == "grasp"
        space, prop = mode_system(self.mode, self, p, self.margins, self.palm_limits, combination=self.combination,
                                  face=0 if grasp else contact_face(p, self.start_z(), str(self.combination)),
                                  x_on_palm=self.x_on_palm)
        # in grasp the palm is under the grasped block
        start_z = prop.full_state(self.start.array()) if grasp else self.start_z()
        problem = PlanningProblem(space, self.start.array(), GoalRegion(self.goal.array(), np.array(self.tolerance)),
                                  start_z)
        return problem, prop

    def to_yaml_dict(self) -> dict[str, Any]:
        # the palm limits' own dump keeps an inf ("no limit"), which the task's writes as null
        return {**self.model_dump(mode="json"), "palm_limits": self.palm_limits.model_dump(mode="json")}


def _err(exc: ValidationError) -> str:
    return format_validation_error(exc)


def validated(model: type[BaseModel], data: Any, source: str) -> Any:
    """``model(**data)`` for a task file's mapping, or a one-line ``ValueError`` naming the field
    (single-mode and multi-mode tasks alike)."""
    if not isinstance(data, dict):
        raise ValueError(f"{source}: a task file must be a YAML mapping")
    try:
        return model(**data)
    except ValidationError as exc:
        raise ValueError(_err(exc)) from None
    except TypeError as exc:
        raise ValueError(f"{source}: {str(exc).splitlines()[0]}") from None


def task_from_mapping(data: Any, source: str = "task") -> Task:
    """Validate a mapping as a :class:`Task`; raise a one-line ``ValueError``."""
    return validated(Task, data, source)


def _builtin_dir() -> Path:
    return Path(str(resources.files("nonprehensile") / "data" / "tasks"))


def _builtin_files() -> dict[str, Path]:
    return {p.stem: p for p in sorted(_builtin_dir().glob("*.yaml"), key=lambda p: p.stem)}


def builtin_task_data(name: str) -> dict[str, Any]:
    """The mapping of a built-in task as its package file holds it (a fresh copy, to edit).

    Built-in tasks are YAML files shipped with the package (``nonprehensile/data/tasks``,
    copied in ``examples/tasks/``); their computed numbers (states with a corner on the palm
    surface, the balance angle) are written with every digit.

    Examples
    --------
    >>> builtin_task_data("grasp-8.2")["goal"]["x"]
    -0.3
    """
    files = _builtin_files()
    if name not in files:
        raise ValueError(f"unknown task {name!r} (built-in tasks: {', '.join(files)})")
    return read_yaml(files[name])


def builtin_task_names() -> list[str]:
    """Names of the built-in tasks, sorted.

    Examples
    --------
    >>> builtin_task_names()[:2]
    ['flight-catch', 'grasp-8.1']
    """
    return list(_builtin_files())


def load_task(name_or_path: str | Path) -> Task:
    """A built-in task by name, or a YAML task file; raises a one-line ``ValueError``."""
    if not isinstance(name_or_path, (str, Path)):
        raise ValueError(f"task: expected a built-in name or a YAML path (got {type(name_or_path).__name__})")
    key = str(name_or_path)
    if not key.strip():
        raise ValueError("task: expected a built-in name or a YAML path, got an empty name")
    builtins = _builtin_files()
    if key in builtins:
        return task_from_mapping(read_yaml(builtins[key]), key)
    path = Path(key)
    try:
        exists = path.exists()
    except (OSError, ValueError):  # a NUL byte or an over-long name
        exists = False
    if not (path.suffix in (".yaml", ".yml") or exists):
        raise ValueError(f"unknown task {key!r} (built-in tasks: {', '.join(builtins)}; or a YAML file)")
    if not exists:
        raise ValueError(f"{path}: no such task file")
    data = read_yaml(path)
    if isinstance(data, dict) and "name" not in data:
        data["name"] = path.stem
    return task_from_mapping(data, str(path))


def write_builtin_yaml(directory: str | Path) -> list[Path]:
    """Copy every built-in task file to ``directory/<name>.yaml`` (what ``examples/tasks/``
    holds)."""
    out = []
    for name, src in _builtin_files().items():
        p = Path(directory) / f"{name}.yaml"
        p.write_bytes(src.read_bytes())
        out.append(p)
    return out
