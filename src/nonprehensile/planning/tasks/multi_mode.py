"""Multi-mode planning tasks: a start and a goal that name their modes, YAML validated with pydantic.

A multi-mode task (``kind: multi-mode``) says where the block starts (a combination, its state
and the palm's), where it must end (one or several combinations or mode names, a goal state and
a tolerance box in the goal mode's planning frame), and how each mode is planned (the settings
of a single-mode task: workspace, caps, input box...).  Optional ``via`` regions name where an
input-taken transition should happen (the thesis's "desired transition position", §8.3);
``through`` names modes (or combinations) every planned sequence must pass through (a toss must
fly: without it, a goal holding the start's combination, e.g. grasp to grasp, is refused as
``goal.modes``, since its first sequence would be no mode change, a single-mode task's plan); a
``budget`` caps the whole search in counts (samples and draws, per segment in ``modes`` and per
task), with an optional wall-time stop outside them.

States are in each mode's planning frame (``docs/planning.md``): the object in W in grasp, the
object relative to the palm otherwise; a grasp start also fixes the palm (the block lies flat at
``x_on_palm``).  Errors are one line naming the field, as for single-mode tasks.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import Field, PrivateAttr, field_validator, model_validator

from nonprehensile.files import DescriptionText, NameText, bounded, counted, read_yaml
from nonprehensile.model.scenarios import MAX_PALM_ACCEL, STATE_LIMITS, StateSpec, contact_claim_problem
from nonprehensile.planning import registry
from nonprehensile.planning.cost import CostSpec
from nonprehensile.planning.palm.limits import DEFAULT_MARGINS, DEFAULT_PALM_LIMITS, Margins, PalmLimits
from nonprehensile.planning.palm.result import MODE_NAMES
from nonprehensile.planning.search.goals import DEFAULT_TOLERANCE
from nonprehensile.planning.search.state_space import DEFAULT_GOAL_BIAS, DEFAULT_WEIGHTS
from nonprehensile.planning.tasks.single_mode import MAX_SAMPLES, Workspace, _Strict, check_dt, validated

__all__ = ["ModeSettings", "HybridStart", "HybridGoal", "ViaRegion", "Budget", "HybridTask", "load_hybrid_task",
           "hybrid_task_from_mapping", "builtin_hybrid_task_names", "is_hybrid_mapping", "resolve_combinations",
           "DEFAULT_MODE_SETTINGS", "ITERATIONS_PER_SAMPLE", "MAX_DRAWS"]

_Accel = bounded(-MAX_PALM_ACCEL, MAX_PALM_ACCEL)
_AccelBound = bounded(0.0, MAX_PALM_ACCEL, low_open=True)
_Weight = bounded(0.0, 1e6)
_Tol = bounded(0.0, 1e3, low_open=True)
_Tol6 = tuple[_Tol, _Tol, _Tol, _Tol, _Tol, _Tol]
#: the most draws a budget may name
MAX_DRAWS = 2_000_000_000
#: a segment attempt's draws when its mode names none: this many per tree node of its cap
ITERATIONS_PER_SAMPLE = 10


class ModeSettings(_Strict):
    """How one mode is planned: the fields of a single-mode task (``tasks.Task``) that are not
    its start or goal."""

    workspace: Workspace = Workspace()
    max_samples: counted(1, MAX_SAMPLES) = 20_000
    #: draws (random samples, RG rejections included) of one segment attempt; None:
    #: ITERATIONS_PER_SAMPLE x max_samples.  A count, not seconds: the same on any machine.
    max_iterations: counted(1, MAX_DRAWS) | None = None
    dt: bounded(0.0, 1.0, low_open=True) = 0.01
    weights: tuple[_Weight, _Weight, _Weight, _Weight, _Weight, _Weight] = DEFAULT_WEIGHTS
    goal_bias: bounded(0.0, 0.99) = DEFAULT_GOAL_BIAS
    num_inputs: counted(1, 1000) = 10
    coef: bounded(0.0, 1e3, low_open=True) = 0.3
    tolerance: _Tol6 = DEFAULT_TOLERANCE
    accel_bounds: tuple[_AccelBound, _AccelBound, _AccelBound] = (10.0, 10.0, 100.0)
    accel_center: tuple[_Accel, _Accel, _Accel] = (0.0, 0.0, 0.0)
    n_check: counted(1, 100) = 4

    @field_validator("dt")
    @classmethod
    def _dt(cls, v: float) -> float:
        return check_dt(v)


#: the settings a mode gets when the task does not name it: a workspace of the palm-relative
#: states near the palm for the modes planned in M, the thesis's defaults otherwise
DEFAULT_MODE_SETTINGS: dict[str, dict[str, Any]] = {
    "grasp": {"workspace": {"x": (-0.4, 0.4), "y": (-0.4, 0.4), "v_max": 0.5, "omega_max": 2 * math.pi}},
    "roll": {"workspace": {"x": (-0.1, 0.1), "y": (0.0, 0.08), "theta": (-1.6, 1.6), "v_max": 0.5,
                           "omega_max": 8.0}},
    "slide": {"workspace": {"x": (-0.1, 0.1), "y": (0.0, 0.08), "theta": (-0.5, 0.5), "v_max": 0.5,
                            "omega_max": 8.0}},
    "slide-roll": {"workspace": {"x": (-0.1, 0.1), "y": (0.0, 0.08), "theta": (-1.6, 1.6), "v_max": 0.5,
                                 "omega_max": 8.0}},
    "free-flight": {"workspace": {"x": (-0.1, 0.1), "y": (0.0, 0.3), "theta": (-math.pi, math.pi), "v_max": 1.5,
                                  "omega_max": 8.0}},
}


def resolve_combinations(field: str, names: Any) -> tuple[str, ...]:
    """Combinations named by ``names`` (a combination, a mode name, or a list of them), in
    the model's order; a one-line ``ValueError`` naming ``field`` for anything else.

    Examples
    --------
    >>> resolve_combinations("goal.modes", ["roll", "FF"])
    ('FF', 'FN', 'NF')
    """
    from nonprehensile.model import COMBINATIONS, MODE_OF

    lead = f"{field}: " if field else ""  # a pydantic validator's message: the path names the field
    items = [names] if isinstance(names, str) else list(names) if isinstance(names, (list, tuple)) else None
    if not items:
        raise ValueError(f"{lead}expected a mode name, a combination or a list of them (got {names!r})")
    chosen: set[str] = set()
    for n in items:
        if n in COMBINATIONS:
            chosen.add(n)
        elif n in MODE_NAMES:
            chosen.update(c for c in COMBINATIONS if MODE_OF[c] == n)
        else:
            raise ValueError(f"{lead}unknown mode or combination {n!r} (modes: {', '.join(MODE_NAMES)}; "
                             f"combinations: {', '.join(COMBINATIONS)})")
    return tuple(c for c in COMBINATIONS if c in chosen)


class HybridStart(_Strict):
    """The start: one combination, the object's state in its mode's frame, the palm's state (W)."""

    combination: str = "FF"
    state: StateSpec = StateSpec()
    palm: StateSpec = StateSpec()
    x_on_palm: bounded(-STATE_LIMITS["x"], STATE_LIMITS["x"]) = 0.0

    @field_validator("combination")
    @classmethod
    def _one(cls, v: str) -> str:
        from nonprehensile.model import COMBINATIONS

        if v not in COMBINATIONS:
            raise ValueError(f"unknown combination {v!r} (known: {', '.join(COMBINATIONS)})")
        return v


class HybridGoal(_Strict):
    """The goal: combinations (or mode names), a state in that mode's frame, a tolerance box."""

    modes: tuple[str, ...] | str = "FF"
    state: StateSpec = StateSpec()
    tolerance: _Tol6 = DEFAULT_TOLERANCE

    @field_validator("modes")
    @classmethod
    def _known(cls, v: Any) -> tuple[str, ...]:
        combs = resolve_combinations("", v)
        from nonprehensile.model import MODE_OF

        if len({MODE_OF[c] for c in combs}) > 1:
            raise ValueError("the goal's combinations must share one mode (its state is in that mode's frame)")
        return combs


class ViaRegion(_Strict):
    """Where an input-taken transition ``source -> target`` should happen: a box in the source
    mode's planning frame (its centre is the first candidate)."""

    edge: str
    state: StateSpec = StateSpec()
    tolerance: _Tol6 = DEFAULT_TOLERANCE

    @field_validator("edge")
    @classmethod
    def _edge(cls, v: str) -> str:
        parts = v.replace(" ", "").split("->")
        if len(parts) != 2:
            raise ValueError(f"expected 'SOURCE->TARGET' (got {v!r})")
        for p in parts:
            resolve_combinations("", p)
        return "->".join(parts)


class Budget(_Strict):
    """Caps on the whole search: samples (tree nodes) and draws (random samples, RG
    rejections included) over every segment tried, sequences, and transition candidates per
    transition — counts, so the same seed gives the same plan on any machine; and ``time_s``,
    an optional outer wall-time stop (none by default): a result it ends says so
    (``HybridPlanResult.time_limited``), and depends on the machine's speed."""

    max_samples: counted(1, 50_000_000) = 500_000
    max_iterations: counted(1, MAX_DRAWS) = 4_000_000
    time_s: bounded(0.0, 86_400.0, low_open=True) | None = None
    max_sequences: counted(1, 10_000) = 20
    candidates: counted(1, 1_000) = 4


class HybridTask(_Strict):
    """A multi-mode planning task (module docstring)."""

    kind: Literal["multi-mode"] = "multi-mode"
    name: NameText = "task"
    description: DescriptionText = ""
    params: dict[str, Any] = Field(default_factory=dict)  # numbers, and polygon (a mapping)
    start: HybridStart = HybridStart()
    goal: HybridGoal = HybridGoal()
    via: tuple[ViaRegion, ...] = ()
    through: tuple[str, ...] = ()
    modes: dict[str, ModeSettings] = Field(default_factory=dict)
    mode_weights: dict[str, bounded(0.0, 1e6)] = Field(default_factory=dict)
    budget: Budget = Budget()
    #: a planner of the registry that runs in every segment (``registry.names(multi_mode=True)``)
    planner: str = registry.DEFAULT_PLANNER
    margins: Margins = DEFAULT_MARGINS
    palm_limits: PalmLimits = DEFAULT_PALM_LIMITS
    cost: CostSpec = CostSpec()  # the objective the task's plans are scored by (planning/cost.py)

    _physical: Any = PrivateAttr(default=None)

    @field_validator("modes", mode="before")
    @classmethod
    def _mode_names(cls, v: Any) -> Any:
        if isinstance(v, Mapping):
            for k in v:
                if k not in MODE_NAMES:
                    raise ValueError(f"unknown mode {k!r} (modes: {', '.join(MODE_NAMES)})")
            # a mode the file names starts from its defaults too
            return {k: {**DEFAULT_MODE_SETTINGS.get(k, {}), **(dict(s) if isinstance(s, Mapping) else {})}
                    if isinstance(s, Mapping) else s for k, s in v.items()}
        return v

    @field_validator("planner", mode="before")
    @classmethod
    def _planner(cls, v: Any) -> Any:
        # read from the registry when the task is: a planner registered later is one
        ok = registry.names(multi_mode=True)
        if not isinstance(v, str) or v not in ok:
            raise ValueError(registry.expected(ok))
        return v

    @field_validator("through")
    @classmethod
    def _through(cls, v: tuple[str, ...]) -> tuple[str, ...]:
        for name in v:
            resolve_combinations("", name)
        return v

    @field_validator("mode_weights")
    @classmethod
    def _weight_names(cls, v: dict[str, float]) -> dict[str, float]:
        for k in v:
            if k not in MODE_NAMES:
                raise ValueError(f"unknown mode {k!r} (modes: {', '.join(MODE_NAMES)})")
        return v

    @model_validator(mode="wrap")
    @classmethod
    def _with_params(cls, data: Any, handler: Any) -> HybridTask:
        from nonprehensile.model import Params

        physical = None
        if isinstance(data, Mapping) and isinstance(data.get("params"), Mapping):
            try:
                physical = Params.from_mapping(data["params"])
            except ValueError as exc:
                msg = str(exc)
                raise ValueError(msg if msg.startswith("params: ") else f"params.{msg}") from None
        task = handler(data)
        task._physical = physical if physical is not None else Params.from_mapping(task.params)
        problem = task._physical_problem()
        if problem:
            raise ValueError(problem)
        return task

    # ------------------------------------------------------------------------------------
    @property
    def physical_params(self) -> Any:
        """The task's one validated, frozen :class:`~nonprehensile.model.Params`."""
        if self._physical is None:
            from nonprehensile.model import Params

            self._physical = Params.from_mapping(self.params)
        return self._physical

    def settings(self, mode: str) -> ModeSettings:
        """The planner settings of ``mode`` (the task's, else :data:`DEFAULT_MODE_SETTINGS`)."""
        if mode in self.modes:
            return self.modes[mode]
        return ModeSettings.model_validate(DEFAULT_MODE_SETTINGS.get(mode, {}))

    def admits(self, sequence: tuple[str, ...]) -> bool:
        """Whether a mode sequence passes through every entry of ``through``."""
        return all(any(c in resolve_combinations("through", name) for c in sequence) for name in self.through)

    def via_region(self, source: str, target: str) -> ViaRegion | None:
        return next((v for v in self.via if v.edge == f"{source}->{target}"), None)

    def start_z(self) -> np.ndarray:
        """The full model state (12,) at the start."""
        from nonprehensile.model import MODE_OF

        if MODE_OF[self.start.combination] == "grasp":
            from nonprehensile.planning.palm.propagators import GraspPropagator

            return GraspPropagator(self.physical_params, x_on_palm=self.start.x_on_palm).full_state(
                self.start.state.array())
        return np.concatenate([self.start.state.array(), self.start.palm.array()])

    def _physical_problem(self) -> str:
        from nonprehensile.model import MODE_OF, flat_rest_state
        from nonprehensile.planning.tasks.shapes import contact_face

        p = self.physical_params
        comb = self.start.combination
        if comb in self.goal.modes and self.admits((comb,)):
            # the mode graph's cheapest sequence would be the start's combination alone: a
            # single-mode plan, tried first and, where it fails, followed by every cycle back
            return (f"goal.modes: {', '.join(self.goal.modes)} holds the start's combination {comb} and `through` "
                    f"names no other mode, so the first sequence would be no mode change: plan it as a single-mode "
                    f"task (no kind: multi-mode; mode: {MODE_OF[comb]}), or name the modes the block must pass "
                    f"through (through: [...], as toss-catch's through: [free-flight])")
        names = {"gap": "y", "along": "x", "normal": "vy", "slip": "vx"}
        if MODE_OF[comb] == "grasp":
            found = contact_claim_problem(p, flat_rest_state(p, self.start.x_on_palm), "FF", "the grasp", face=0)
            if found:
                return f"start.x_on_palm: {found[1]}"
        else:
            z = self.start_z()
            found = contact_claim_problem(p, z, comb, f"combination {comb}", face=contact_face(p, z, comb))
            if found:
                return f"start.state.{names[found[0]]}: {found[1]}"
        lo, hi = self.settings(MODE_OF[comb]).workspace.bounds()
        for which, (s, mode) in {"start.state": (self.start.state, MODE_OF[comb]),
                                 "goal.state": (self.goal.state, MODE_OF[self.goal.modes[0]])}.items():
            lo, hi = self.settings(mode).workspace.bounds()
            a = s.array()
            for i, c in enumerate(("x", "y", "theta", "vx", "vy", "omega")):
                if not lo[i] <= a[i] <= hi[i]:
                    return (f"{which}.{c}: outside the {mode} workspace ({a[i]:g} not in "
                            f"[{lo[i]:g}, {hi[i]:g}])")
        return ""

    def to_yaml_dict(self) -> dict[str, Any]:
        # the palm limits' own dump keeps an inf ("no limit"), which the task's writes as null;
        # an unset optional budget (None: its default) is left out, as a task file leaves it
        return {**self.model_dump(mode="json", exclude_none=True),
                "palm_limits": self.palm_limits.model_dump(mode="json")}


def is_hybrid_mapping(data: Any) -> bool:
    """Whether a task file's mapping is a multi-mode task (``kind: multi-mode``)."""
    return isinstance(data, Mapping) and data.get("kind") == "multi-mode"


def hybrid_task_from_mapping(data: Any, source: str = "task") -> HybridTask:
    """Validate a mapping as a :class:`HybridTask`; raise a one-line ``ValueError``."""
    return validated(HybridTask, dict(data) if isinstance(data, Mapping) else data, source)


def _builtin_files() -> dict[str, Path]:
    d = Path(str(resources.files("nonprehensile") / "data" / "multi-mode-tasks"))
    return {p.stem: p for p in sorted(d.glob("*.yaml"), key=lambda p: p.stem)}


def builtin_hybrid_task_names() -> list[str]:
    """Names of the built-in multi-mode tasks, sorted.

    Examples
    --------
    >>> "grasp-roll-8.3" in builtin_hybrid_task_names()
    True
    """
    return list(_builtin_files())


def load_hybrid_task(name_or_path: str | Path) -> HybridTask:
    """A built-in multi-mode task by name, or a YAML file; a one-line ``ValueError`` otherwise."""
    key = str(name_or_path)
    files = _builtin_files()
    if key in files:
        return hybrid_task_from_mapping(read_yaml(files[key]), key)
    path = Path(key)
    if not path.exists():
        raise ValueError(f"unknown multi-mode task {key!r} (built-in: {', '.join(files)}; or a YAML file)")
    data = read_yaml(path)
    if isinstance(data, dict) and "name" not in data:
        data["name"] = path.stem
    return hybrid_task_from_mapping(data, str(path))
