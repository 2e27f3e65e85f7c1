"""Scenario files: an initial state, a piecewise-constant palm acceleration, a horizon.

A scenario is YAML validated by pydantic (unknown keys refused, every error one line naming
the field)::

    name: tip-over
    description: ...
    params: {}                        # overrides of Params (thesis defaults otherwise)
    initial:
      object: {rest_on: flat, x: 0.0} # flat | A | B (tilted by theta on that corner) | free
      palm: {x: 0, y: 0, theta: 0, vx: 0, vy: 0, omega: 0}
    inputs:                           # palm acceleration (xdd_m, ydd_m, thdd_m) in W,
      times: [0.0, 0.05, 0.2]         # each row held from its time to the next
      values: [[4.0, 0, 0], [5.0, 0, 0], [0, 0, 0]]
    duration: 1.0
    expect: {first_event: [FF, FN], final_combination: FF}   # checked by the tests

Built-in scenarios ship with the package (``nonprehensile/data/scenarios``) and are copied
in ``examples/scenarios/``.
"""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from nonprehensile.files import format_validation_error, read_yaml
from nonprehensile.hybrid import PiecewiseConstantInput
from nonprehensile.model.dynamics import COMBINATIONS
from nonprehensile.model.params import Params
from nonprehensile.model.state import make_state

__all__ = ["STATE_COMPONENTS", "StateSpec", "Scenario", "load_scenario", "builtin_scenarios", "scenario_state"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


def _finite(v: float, what: str = "value") -> float:
    if not math.isfinite(v):
        raise ValueError(f"must be finite (got {v})")
    return v


STATE_COMPONENTS = ("x", "y", "theta", "vx", "vy", "omega")


class StateSpec(_Strict):
    """A planar pose and velocity: x, y [m], theta [rad], vx, vy [m/s], omega [rad/s].

    The one vocabulary of the project's files (scenarios here, planning tasks too).
    """

    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0
    vx: float = 0.0
    vy: float = 0.0
    omega: float = 0.0

    @field_validator("*")
    @classmethod
    def _fin(cls, v: float) -> float:
        return _finite(v)

    def array(self) -> np.ndarray:
        return np.array([getattr(self, c) for c in STATE_COMPONENTS], dtype=float)


class ObjectInit(_Strict):
    """The object's initial pose and velocity relative to the palm frame M."""

    rest_on: Literal["flat", "A", "B", "free"] = "flat"
    x: float = 0.0  # COM x in M (flat/free), or the pivot corner's x (A/B)
    y: float | None = None  # only for "free": COM y in M
    theta: float = 0.0  # tilt (A/B) or orientation (free)
    vx: float = 0.0
    vy: float = 0.0
    omega: float = 0.0

    @field_validator("x", "theta", "vx", "vy", "omega")
    @classmethod
    def _fin(cls, v: float) -> float:
        return _finite(v)

    @model_validator(mode="after")
    def _check(self) -> "ObjectInit":
        if self.rest_on == "free" and self.y is None:
            raise ValueError("y: required when rest_on is 'free'")
        if self.rest_on in ("A", "B") and not 0.0 < abs(self.theta) < math.pi / 2:
            raise ValueError(f"theta: a tilt on a corner must be in (0, pi/2) in magnitude (got {self.theta})")
        return self


class Initial(_Strict):
    object: ObjectInit = Field(default_factory=ObjectInit)
    palm: StateSpec = Field(default_factory=StateSpec)


class Inputs(_Strict):
    times: list[float]
    values: list[tuple[float, float, float]]

    @model_validator(mode="after")
    def _check(self) -> "Inputs":
        if not self.times:
            raise ValueError("times: at least one entry")
        if len(self.times) != len(self.values):
            raise ValueError(f"values: {len(self.values)} rows for {len(self.times)} times")
        if any(not math.isfinite(v) for row in self.values for v in row) or \
                any(not math.isfinite(t) for t in self.times):
            raise ValueError("values: must be finite")
        if any(b <= a for a, b in zip(self.times, self.times[1:])):
            raise ValueError("times: must be strictly increasing")
        return self


class Expect(_Strict):
    first_event: tuple[str, str] | None = None
    final_combination: str | None = None
    visits: list[str] = Field(default_factory=list)

    @field_validator("final_combination")
    @classmethod
    def _comb(cls, v: str | None) -> str | None:
        if v is not None and v not in COMBINATIONS:
            raise ValueError(f"unknown combination {v!r}")
        return v


class Scenario(_Strict):
    """A validated scenario (see the module docstring for the file format)."""

    name: str
    description: str = ""
    params: dict[str, Any] = Field(default_factory=dict)
    initial: Initial = Field(default_factory=Initial)
    inputs: Inputs
    duration: float
    expect: Expect = Field(default_factory=Expect)

    @field_validator("duration")
    @classmethod
    def _dur(cls, v: float) -> float:
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"must be > 0 (got {v})")
        return v

    @model_validator(mode="after")
    def _params(self) -> "Scenario":
        try:
            Params.from_mapping(self.params)
        except ValueError as exc:
            raise ValueError(f"params.{exc}") from None
        return self

    @property
    def model_params(self) -> Params:
        return Params.from_mapping(self.params)

    @property
    def palm_input(self) -> PiecewiseConstantInput:
        return PiecewiseConstantInput(self.inputs.times, np.asarray(self.inputs.values, dtype=float))

    def initial_state(self) -> np.ndarray:
        return scenario_state(self.model_params, self.initial)


def scenario_state(params: Params, init: Initial) -> np.ndarray:
    """The 12-vector z of an :class:`Initial` block.

    A tilt on corner A (or B) places that corner on the palm surface at ``x`` and the COM at
    corner + R(θ)·(COM from the corner).

    Examples
    --------
    >>> z = scenario_state(Params(), Initial(object=ObjectInit(rest_on="A", theta=0.2)))
    >>> round(float(z[1] - Params().w_m), 6)   # w_o cos θ + l_o sin θ above the surface
    0.027118
    """
    o, pm = init.object, init.palm
    q_m, qd_m = (pm.x, pm.y, pm.theta), (pm.vx, pm.vy, pm.omega)
    if o.rest_on == "flat":
        q_o = (o.x, params.w_m + params.w_o, 0.0)
    elif o.rest_on == "free":
        q_o = (o.x, float(o.y), o.theta)  # type: ignore[arg-type]
    else:
        corner = np.array([-params.l_o if o.rest_on == "A" else params.l_o, -params.w_o])
        c, s = math.cos(o.theta), math.sin(o.theta)
        com = np.array([o.x, params.w_m]) - np.array([[c, -s], [s, c]]) @ corner
        q_o = (float(com[0]), float(com[1]), o.theta)
    return make_state(q_o, (o.vx, o.vy, o.omega), q_m, qd_m)


def _builtin_dir() -> Path:
    return Path(str(resources.files("nonprehensile") / "data" / "scenarios"))


def builtin_scenarios() -> dict[str, Path]:
    """Built-in scenario names and their files."""
    return {p.stem: p for p in sorted(_builtin_dir().glob("*.yaml"))}


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Load a built-in scenario by name, or a YAML file by path.

    Raises ``ValueError`` with one line naming what is wrong (unknown name, unreadable or
    malformed file, invalid field).
    """
    builtins = builtin_scenarios()
    path = Path(name_or_path)
    if str(name_or_path) in builtins:
        path = builtins[str(name_or_path)]
    elif not path.is_file():
        raise ValueError(f"scenario: unknown scenario {str(name_or_path)!r} "
                         f"(built-ins: {', '.join(builtins)}; or give a YAML file)")
    data = read_yaml(path)
    if not isinstance(data, dict):
        raise ValueError(f"scenario: {path.name} must hold a mapping of fields")
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:
        raise ValueError(format_validation_error(exc)) from None
