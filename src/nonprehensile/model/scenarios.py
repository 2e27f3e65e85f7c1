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
      times: [0.0, 0.05, 0.2]         # from 0 on, each row held from its time to the next
      values: [[4.0, 0, 0], [5.0, 0, 0], [0, 0, 0]]
    duration: 1.0
    expect: {first_event: [FF, FN], final_combination: FF}   # checked by the tests

Validation beyond types: every number finite (no ``true``, no word; ``1e4`` is a number),
no ``null`` (a file cut off after ``duration:`` is an error, not a default), caps on sizes
(:data:`MAX_PALM_ACCEL` per input component, :data:`MAX_DURATION`, :data:`MAX_INPUT_ROWS`,
:data:`STATE_LIMITS`), ``params`` as in :class:`~nonprehensile.model.Params` (the block fits
the palm), and an initial state that means what ``rest_on`` says: the corners it puts on
the palm lie within the palm's length and do not move along its normal, no corner is below
the palm surface (a tilt the wrong way, a free block too low), e.g.
``initial.object.x: corner A is at x = 0.9745 m, beyond the palm's end (|x| <= 0.1 m), but
rest_on flat has it on the palm``.

Built-in scenarios ship with the package (``nonprehensile/data/scenarios``) and are copied
in ``examples/scenarios/``.
"""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, ValidationError, field_validator, model_validator

from nonprehensile.files import (DescriptionText, NameText, bounded, format_validation_error, read_yaml,
                               refuse_nulls)
from nonprehensile.model.dynamics import COMBINATIONS, CORNERS, corner_state
from nonprehensile.model.geometry import corner_positions_palm, face_index, role_corners_body
from nonprehensile.model.params import Params
from nonprehensile.model.state import TH_O, make_state

if TYPE_CHECKING:  # the simulator's core (scipy) is imported only when an input is made
    from nonprehensile.hybrid import PiecewiseConstantInput

__all__ = ["STATE_COMPONENTS", "STATE_LIMITS", "MAX_PALM_ACCEL", "MAX_DURATION", "MAX_INPUT_ROWS",
           "CONTACT_GAP_TOL", "CONTACT_VEL_TOL", "StateSpec", "Scenario", "load_scenario",
           "builtin_scenarios", "scenario_state", "contact_claim_problem"]

#: Largest magnitude accepted for each state component of a file (positions [m], angles
#: [rad], speeds [m/s], angular speeds [rad/s]): far beyond any palm, far below overflow.
STATE_LIMITS = {"x": 1e3, "y": 1e3, "theta": 1e3, "vx": 1e3, "vy": 1e3, "omega": 1e4}
#: Largest |palm acceleration| component of a scenario [m/s^2 or rad/s^2] (1000 g).  Without
#: a cap an input of 1e308 overflows the integrator's initial-step estimate (ZeroDivisionError).
MAX_PALM_ACCEL = 1e4
#: Longest scenario horizon [s].
MAX_DURATION = 1e3
#: Most rows of a scenario's piecewise-constant input.
MAX_INPUT_ROWS = 100_000
#: A corner claimed in contact must lie this close to the palm surface [m] ...
CONTACT_GAP_TOL = 1e-6
#: ... and move along the normal (and, when fixed, along the palm) slower than this [m/s].
CONTACT_VEL_TOL = 1e-6


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    @model_validator(mode="before")
    @classmethod
    def _no_nulls(cls, data: Any) -> Any:
        return refuse_nulls(data)


STATE_COMPONENTS = ("x", "y", "theta", "vx", "vy", "omega")


def _limit(c: str) -> Any:
    return bounded(-STATE_LIMITS[c], STATE_LIMITS[c])


class StateSpec(_Strict):
    """A planar pose and velocity: x, y [m], theta [rad], vx, vy [m/s], omega [rad/s].

    The one vocabulary of the project's files (scenarios here, planning tasks too).  Each
    component is a finite number within :data:`STATE_LIMITS`.
    """

    x: _limit("x") = 0.0
    y: _limit("y") = 0.0
    theta: _limit("theta") = 0.0
    vx: _limit("vx") = 0.0
    vy: _limit("vy") = 0.0
    omega: _limit("omega") = 0.0

    def array(self) -> np.ndarray:
        return np.array([getattr(self, c) for c in STATE_COMPONENTS], dtype=float)


class ObjectInit(_Strict):
    """The object's initial pose and velocity relative to the palm frame M."""

    rest_on: Literal["flat", "A", "B", "free"] = "flat"
    x: _limit("x") = 0.0  # COM x in M (flat/free), or the pivot corner's x (A/B)
    y: _limit("y") | None = None  # only for "free": COM y in M
    theta: _limit("theta") = 0.0  # tilt (A/B) or orientation (free)
    vx: _limit("vx") = 0.0
    vy: _limit("vy") = 0.0
    omega: _limit("omega") = 0.0

    @model_validator(mode="after")
    def _check(self) -> "ObjectInit":
        if self.rest_on == "free" and self.y is None:
            raise ValueError("y: required when rest_on is 'free'")
        if self.rest_on != "free" and self.y is not None:
            raise ValueError(f"y: only for rest_on 'free' (rest_on {self.rest_on} puts the block on the palm)")
        if self.rest_on == "flat" and self.theta != 0.0:
            raise ValueError("theta: a flat block has theta = 0 (use rest_on A or B for a tilt)")
        if self.rest_on in ("A", "B") and not 0.0 < abs(self.theta) < math.pi / 2:
            raise ValueError(f"theta: a tilt on a corner must be in (0, pi/2) in magnitude (got {self.theta})")
        return self


class Initial(_Strict):
    object: ObjectInit = Field(default_factory=ObjectInit)
    palm: StateSpec = Field(default_factory=StateSpec)


class Inputs(_Strict):
    """Palm acceleration rows ``(xdd_m, ydd_m, thdd_m)`` in W, each held from its time."""

    times: list[bounded(0.0, MAX_DURATION)] = Field(max_length=MAX_INPUT_ROWS)
    values: list[tuple[bounded(-MAX_PALM_ACCEL, MAX_PALM_ACCEL), bounded(-MAX_PALM_ACCEL, MAX_PALM_ACCEL),
                       bounded(-MAX_PALM_ACCEL, MAX_PALM_ACCEL)]] = Field(max_length=MAX_INPUT_ROWS)

    @model_validator(mode="after")
    def _check(self) -> "Inputs":
        if not self.times:
            raise ValueError("times: at least one entry")
        if self.times[0] != 0:  # the run starts at 0: no acceleration is made up before the first row
            raise ValueError(f"times: must start at 0, where the run starts (got times[0] = {self.times[0]:g}; "
                             f"give the palm's acceleration from 0 on, e.g. a first row [0, 0, 0] at 0)")
        if len(self.times) != len(self.values):
            raise ValueError(f"values: {len(self.values)} rows for {len(self.times)} times")
        for k, (a, b) in enumerate(zip(self.times, self.times[1:])):
            if b <= a:
                raise ValueError(f"times: must be strictly increasing (times[{k + 1}] = {b:g} <= {a:g})")
        return self


def _combination(v: Any) -> str:
    if not isinstance(v, str) or v not in COMBINATIONS:
        raise ValueError(f"unknown combination {v!r} (known: {', '.join(COMBINATIONS)})")
    return v


class Expect(_Strict):
    first_event: tuple[str, str] | None = None
    final_combination: str | None = None
    visits: list[str] = Field(default_factory=list, max_length=len(COMBINATIONS))

    @field_validator("final_combination")
    @classmethod
    def _comb(cls, v: str | None) -> str | None:
        return v if v is None else _combination(v)

    @field_validator("first_event")
    @classmethod
    def _pair(cls, v: tuple[str, str] | None) -> tuple[str, str] | None:
        return v if v is None else (_combination(v[0]), _combination(v[1]))

    @field_validator("visits")
    @classmethod
    def _visits(cls, v: list[str]) -> list[str]:
        return [_combination(c) for c in v]


class Scenario(_Strict):
    """A validated scenario (see the module docstring for the file format).

    Besides types and ranges it checks that the initial state means what it says: the
    corners that ``rest_on`` puts on the palm lie within the palm's length and do not move
    along its normal, and no corner is below the palm surface (see :func:`contact_claim_problem`).
    """

    name: NameText
    description: DescriptionText = ""
    params: dict[str, Any] = Field(default_factory=dict)
    initial: Initial = Field(default_factory=Initial)
    inputs: Inputs
    duration: bounded(0.0, MAX_DURATION, low_open=True)
    expect: Expect = Field(default_factory=Expect)

    _physical: Any = PrivateAttr(default=None)  # the one Params (``model_params``)
    _input: Any = PrivateAttr(default=None)  # ``palm_input``, made on first use

    @model_validator(mode="after")
    def _params(self) -> "Scenario":
        try:
            p = Params.from_mapping(self.params)
        except ValueError as exc:
            raise ValueError(f"params.{exc}") from None
        problem = _initial_problem(p, self.initial)
        if problem:
            raise ValueError(problem)
        self._physical = p
        return self

    @property
    def model_params(self) -> Params:
        """The scenario's validated, frozen Params, built once at validation (the same object
        on every access)."""
        if self._physical is None:  # made without validation (``model_construct``)
            self._physical = Params.from_mapping(self.params)
        return self._physical

    @property
    def palm_input(self) -> PiecewiseConstantInput:
        """The palm acceleration as a :class:`~nonprehensile.hybrid.PiecewiseConstantInput`
        (made once; its arrays are read-only)."""
        if self._input is None:
            from nonprehensile.hybrid import PiecewiseConstantInput

            self._input = PiecewiseConstantInput(self.inputs.times, np.asarray(self.inputs.values, dtype=float))
        return self._input

    def initial_state(self) -> np.ndarray:
        return scenario_state(self.model_params, self.initial)


def contact_claim_problem(params: Params, z: np.ndarray, claim: str, who: str,
                          face: int | None = None) -> tuple[str, str] | None:
    """What contradicts a claim about the role corners at ``z``, or None.

    ``claim`` holds one letter per role corner (A, B): ``F`` fixed, ``L``/``R`` sliding left
    or right, ``C`` in contact (fixed or sliding), ``N`` not in contact; ``who`` names the
    claim in the message (e.g. ``"combination FN"``).  A corner in contact must lie on the
    palm surface (within :data:`CONTACT_GAP_TOL`), within the palm's length, with no normal
    velocity (within :data:`CONTACT_VEL_TOL`), no slip if fixed and no slip against its
    direction if sliding; a corner not in contact must not be below the surface, nor touch
    it moving into it.  Returns ``(what, message)`` with ``what`` one of ``"gap"``,
    ``"along"``, ``"normal"``, ``"slip"`` (the caller names the field).

    Examples
    --------
    >>> from nonprehensile.model.state import flat_rest_state
    >>> p = Params(); z = flat_rest_state(p)
    >>> contact_claim_problem(p, z, "FF", "combination FF") is None
    True
    >>> z[1] += 0.003
    >>> contact_claim_problem(p, z, "FN", "combination FN")[1]
    'corner A is 0.003 m above the palm surface, but combination FN has it in contact'
    """
    face = face_index(params, float(z[TH_O])) if face is None else face
    cs = corner_state(params, z, face)
    along = corner_positions_palm(params, z, face)[:, 0]
    for i, c in enumerate(CORNERS):
        letter = claim[i]
        gap, slip, vn = cs[f"gap_{c}"], cs[f"slip_vel_{c}"], cs[f"normal_vel_{c}"]
        if letter == "N":
            if gap < -CONTACT_GAP_TOL:
                return "gap", f"corner {c} is {-gap:.3g} m below the palm surface, but {who} has it off the palm"
            if gap <= CONTACT_GAP_TOL and abs(along[i]) > params.l_m:
                # the model's surface is a line: a corner on it beyond the palm's end would
                # be taken as touching the palm
                return "along", (f"corner {c} is at x = {along[i]:.4g} m on the palm surface's line, beyond "
                                 f"the palm's end (|x| <= {params.l_m:g} m)")
            if gap <= CONTACT_GAP_TOL and vn < -CONTACT_VEL_TOL:
                return "normal", (f"corner {c} touches the palm moving into it at {-vn:.3g} m/s, but {who} "
                                  "has it off the palm")
            continue
        if gap > CONTACT_GAP_TOL:
            return "gap", f"corner {c} is {gap:.3g} m above the palm surface, but {who} has it in contact"
        if gap < -CONTACT_GAP_TOL:
            return "gap", f"corner {c} is {-gap:.3g} m below the palm surface, but {who} has it in contact"
        if abs(along[i]) > params.l_m:
            return "along", (f"corner {c} is at x = {along[i]:.4g} m, beyond the palm's end "
                             f"(|x| <= {params.l_m:g} m), but {who} has it on the palm")
        if abs(vn) > CONTACT_VEL_TOL:
            return "normal", f"corner {c} moves at {vn:.3g} m/s normal to the palm, but {who} has it in contact"
        if letter == "F" and abs(slip) > CONTACT_VEL_TOL:
            return "slip", f"corner {c} slips at {slip:.3g} m/s along the palm, but {who} has it fixed"
        if letter == "L" and slip > CONTACT_VEL_TOL:
            return "slip", f"corner {c} slips right (at {slip:.3g} m/s), but {who} has it sliding left"
        if letter == "R" and slip < -CONTACT_VEL_TOL:
            return "slip", f"corner {c} slips left (at {slip:.3g} m/s), but {who} has it sliding right"
    return None


def _initial_problem(params: Params, init: Initial) -> str:
    """One line naming the ``initial.object`` field that contradicts ``rest_on``, or ''."""
    o = init.object
    if o.rest_on in ("A", "B"):
        # tilted on face 0's corner as far as the next face lands at most (a quarter turn for a
        # rectangle, ObjectInit's own bound; less for a polygon of more sides)
        sign = 1 if o.rest_on == "A" else -1
        ext = params.shape.exterior_angle(0, sign)
        if sign * o.theta >= ext:
            return (f"initial.object.theta: a tilt on corner {o.rest_on} must be less than the exterior angle "
                    f"{ext:.6g} rad in magnitude (where the next face lands; got {o.theta})")
    z = scenario_state(params, init)
    face = face_index(params, o.theta)
    if o.rest_on == "flat":
        claim = "CC"
    elif o.rest_on == "free":
        claim = "NN"
    else:
        # The pivot is face 0's corner A or B (the shape's); which role it plays depends on
        # the face nearest the palm.  Not a role corner at all: the block is tilted the wrong
        # way and a role corner is below the surface ("NN" says so).
        pivot = params.shape.face_corners(0)[0 if o.rest_on == "A" else 1]
        roles = role_corners_body(params, o.theta, face)
        claim = "CN" if np.allclose(roles[0], pivot) else "NC" if np.allclose(roles[1], pivot) else "NN"
    found = contact_claim_problem(params, z, claim, f"rest_on {o.rest_on}", face)
    if found is None:
        return ""
    what, message = found
    field = {"gap": "y" if o.rest_on == "free" else "theta", "along": "x",
             "normal": "vy" if o.vy != 0.0 or o.rest_on == "free" else "omega", "slip": "vx"}[what]
    return f"initial.object.{field}: {message}"


def scenario_state(params: Params, init: Initial) -> np.ndarray:
    """The 12-vector z of an :class:`Initial` block.

    A tilt on corner A (or B) places that corner on the palm surface at ``x`` and the COM at
    corner + R(θ)·(COM from the corner).

    Examples
    --------
    >>> z = scenario_state(Params(), Initial(object=ObjectInit(rest_on="A", theta=0.2)))
    >>> round(float(z[1] - Params().w_m), 6)   # a rectangle's w_o cos θ + l_o sin θ above it
    0.027118
    """
    o, pm = init.object, init.palm
    q_m, qd_m = (pm.x, pm.y, pm.theta), (pm.vx, pm.vy, pm.omega)
    if o.rest_on == "flat":
        q_o = (o.x, params.w_m + params.shape.rest_height(0), params.shape.rest_angle(0))
    elif o.rest_on == "free":
        q_o = (o.x, float(o.y), o.theta)  # type: ignore[arg-type]
    else:
        corner = params.shape.face_corners(0)[0 if o.rest_on == "A" else 1]
        c, s = math.cos(o.theta), math.sin(o.theta)
        com = np.array([o.x, params.w_m]) - np.array([[c, -s], [s, c]]) @ corner
        q_o = (float(com[0]), float(com[1]), o.theta)
    return make_state(q_o, (o.vx, o.vy, o.omega), q_m, qd_m)


def _builtin_dir() -> Path:
    return Path(str(resources.files("nonprehensile") / "data" / "scenarios"))


def builtin_scenarios() -> dict[str, Path]:
    """Built-in scenario names and their files."""
    return {p.stem: p for p in sorted(_builtin_dir().glob("*.yaml"))}


def _exists(path: Path) -> bool:
    try:
        return path.exists()
    except (OSError, ValueError):  # a NUL byte or an over-long name: not a file of ours
        return False


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Load a built-in scenario by name, or a YAML file by path.

    Raises ``ValueError`` with one line naming what is wrong (unknown name, unreadable or
    malformed file, invalid field).
    """
    if not isinstance(name_or_path, (str, Path)):
        raise ValueError(f"scenario: expected a built-in name or a YAML path (got {type(name_or_path).__name__})")
    if not str(name_or_path).strip():
        raise ValueError("scenario: expected a built-in name or a YAML path, got an empty name")
    builtins = builtin_scenarios()
    path = Path(name_or_path)
    if str(name_or_path) in builtins:
        path = builtins[str(name_or_path)]
    elif not _exists(path):
        raise ValueError(f"scenario: unknown scenario {str(name_or_path)!r} "
                         f"(built-ins: {', '.join(builtins)}; or give a YAML file)")
    data = read_yaml(path)  # a directory or unreadable file: one line naming it
    if not isinstance(data, dict):
        raise ValueError(f"scenario: {path.name} must hold a mapping of fields")
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:
        raise ValueError(format_validation_error(exc)) from None
