"""Propagators: the dynamics of one contact mode, and nothing else.

A propagator samples admissible inputs at tree nodes and integrates the model's true dynamics
over one step Δt with the palm acceleration held constant.  An extension is valid only when
the mode's combination stays consistent throughout the step (checked at substeps); nothing
ever changes mode silently.  Both classes implement the
:class:`~nonprehensile.planning.search.interface.Propagator` protocol: their Python ``step``,
``sample_inputs``, ``propagate`` and ``reachable_set`` call the very compiled functions that
:meth:`compiled` hands the planner's loop, so there is one implementation of each.

* :class:`GraspPropagator` (FF): samples contact wrenches ``w = Σ k_j C_j`` in the composite
  wrench cone (7.1), ``k_j ~ U(0, coef)`` (Appendix C ``RandomInput``), maps each to the palm
  acceleration that realises it by rigid-body kinematics and integrates the step exactly (the
  derivation is in :mod:`nonprehensile.model.grasp_flow` and ``docs/planning.md``).
  Python methods accept batches (…, 6) and loop over them in the compiled functions.
* :class:`ModelPropagator` (slide, roll, slide-roll, free flight): samples the combination's
  contact forces in its admissible set (in the cone for a fixed corner, on its edge for a
  sliding one, none in flight; docs/planning.md) and the palm acceleration producing them,
  integrates the compiled ``state_derivative`` with RK4 substeps and keeps the step only if
  the model's consistency test and strict margins hold at every substep
  (:mod:`nonprehensile.planning.palm._mode_kernel`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nonprehensile import checks
from nonprehensile.model.grasp_flow import grasp_flow_params
from nonprehensile.model.layout import (
    F_A,
    F_B,
    FORCES_SIZE,
    GF_SIZE,
    INPUT_DIM,
    N_A,
    N_B,
    OBJECT,
    STATE_DIM,
    TH_M,
    TH_O,
    THD_M,
    THD_O,
    X_M,
    X_O,
    XD_M,
    XD_O,
    Y_M,
    Y_O,
    YD_M,
    YD_O,
)
from nonprehensile.planning.palm import _grasp_kernel as _k
from nonprehensile.planning.palm import _mode_kernel as _mk
from nonprehensile.planning.palm._margin_kernel import margin_params, step_margin
from nonprehensile.planning.palm.layout import (
    GP_COEF,
    GP_DT,
    GP_LIMITS,
    GP_MARGIN,
    GP_MU,
    GP_SIZE,
    PL_SIZE,
    PM_LIMITS,
    PM_SIZE,
    W_F,
    W_N,
    W_TAU,
)
from nonprehensile.planning.palm.limits import PalmLimits
from nonprehensile.planning.search.interface import CompiledPropagator
from nonprehensile.planning.search.layout import PLAN_DIM, PS_TH, PS_THD, PS_X, PS_XD, PS_Y, PS_YD

__all__ = ["MODE_COMBINATIONS", "object_world_state", "GraspPropagator", "ModelPropagator", "make_propagator",
           "margin_arguments"]

#: contact mode -> combination planned in it
MODE_COMBINATIONS: dict[str, str] = {
    "grasp": "FF",
    "slide": "LL",
    "roll": "FN",
    "slide-roll": "LN",
    "free-flight": "NN",
}


def object_world_state(z: NDArray[np.float64]) -> NDArray[np.float64]:
    """Object pose/velocity in W (…, 6) from model state(s) z (…, 12)."""
    z = np.asarray(z, dtype=float)
    ct, st = np.cos(z[..., TH_M]), np.sin(z[..., TH_M])
    x, y = z[..., X_O], z[..., Y_O]
    vx, vy = z[..., XD_O], z[..., YD_O]
    om = z[..., THD_M]
    px = x * ct - y * st
    py = x * st + y * ct
    out = np.empty(z.shape[:-1] + (PLAN_DIM,))
    out[..., PS_X] = z[..., X_M] + px
    out[..., PS_Y] = z[..., Y_M] + py
    out[..., PS_TH] = z[..., TH_M] + z[..., TH_O]
    out[..., PS_XD] = z[..., XD_M] + (vx * ct - vy * st) - om * py
    out[..., PS_YD] = z[..., YD_M] + (vx * st + vy * ct) + om * px
    out[..., PS_THD] = om + z[..., THD_O]
    return out


# ------------------------------------------------------------ checks of constructor arguments

def _check_params(params: Any) -> None:
    from nonprehensile.model import Params

    if not isinstance(params, Params):
        raise ValueError(f"params: expected a nonprehensile.model.Params, got {type(params).__name__}")


def _limits(prop: Any) -> None:
    # None: no limits; stored as the object so that ``packed()`` has one source
    if prop.limits is None:
        object.__setattr__(prop, "limits", PalmLimits.none())
    elif not isinstance(prop.limits, PalmLimits):
        raise ValueError(f"limits: expected a PalmLimits or None, got {type(prop.limits).__name__}")


def _rot(th: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    return np.cos(th), np.sin(th)


def _margins(comb: str, params: Any) -> NDArray[np.float64]:
    # the robustness cost's margin is on the true μ and weight (the plan's cost, not its margins)
    return _frozen(margin_params(comb, params.mu, params.m * params.g))


def _frozen(a: NDArray[Any]) -> NDArray[Any]:
    a.setflags(write=False)
    return a


def _rows(a: NDArray[np.float64], dim: int) -> NDArray[np.float64]:
    return np.ascontiguousarray(np.reshape(a, (-1, dim)), dtype=float)


@dataclass(frozen=True)
class GraspPropagator:
    """Dynamic-grasp (FF) propagator; planning state = object pose/velocity in W.

    Parameters
    ----------
    params : nonprehensile.model.Params
    dt : float
        Input holding time Δt (s), default 0.01.
    coef : float
        Upper bound of the cone coefficients ``k_j ~ U(0, coef)`` (N), default 0.3.
    n_inputs : int
        Inputs sampled per extension (best of N), default 10.
    x_on_palm : float
        Position x_o of the block's centre on the palm (constant in grasp), default 0.
    n_check : int
        Instants per step at which the FF inequalities are re-checked, default 4.
    margin : float
        Safety margin on the inequalities, relative to m g, default 1e-6 (a task's
        ``margins.normal_floor``).
    friction_margin : float
        Fraction of μ kept in reserve, in [0, 1): the grasp's cone is planned with
        μ (1 − friction_margin), default 0 (a task's ``margins.friction``).
    limits : PalmLimits, optional
        The palm's limits every step keeps (default none).
    """

    params: Any
    dt: float = 0.01
    coef: float = 0.3
    n_inputs: int = 10
    x_on_palm: float = 0.0
    n_check: int = 4
    margin: float = 1e-6
    friction_margin: float = 0.0
    limits: Any = None
    combination: str = field(default="FF", init=False)
    mode: str = field(default="grasp", init=False)

    def __post_init__(self) -> None:
        _check_params(self.params)
        checks.number("dt", self.dt, low=0.0)
        checks.number("coef", self.coef, low=0.0)
        checks.integer("n_inputs", self.n_inputs, 1, 10**6)
        checks.number("x_on_palm", self.x_on_palm)
        grasp_flow_params(self.params, self.x_on_palm)  # raises if the block is not on the palm
        checks.integer("n_check", self.n_check, 1, 10**6)
        checks.number("margin", self.margin, low=0.0, strict=False)
        checks.fraction("friction_margin", self.friction_margin)
        _limits(self)

    @cached_property
    def phys(self) -> NDArray[np.float64]:
        """Packed parameter vector of the compiled kernel (layout ``GP_*``), built once."""
        # the model's grasp-flow vector (GF_*), then the planner's margin, Δt and coef
        v = np.empty(GP_SIZE)
        v[:GF_SIZE] = grasp_flow_params(self.params, self.x_on_palm)
        v[GP_MU] *= 1.0 - self.friction_margin  # μ enters a rigid grasp only through its cone
        v[GP_MARGIN], v[GP_DT], v[GP_COEF] = self.margin, self.dt, self.coef
        v[GP_LIMITS:GP_LIMITS + PL_SIZE] = self.limits.packed()
        return _frozen(v)

    @cached_property
    def _packed(self) -> tuple[NDArray[Any], ...]:
        # (phys, cone edges, (n_check,)): the compiled functions' params, built once
        return (self.phys, _frozen(np.asarray(_k.cone_edges(self.phys))),
                _frozen(np.array([self.n_check], dtype=np.int64)))

    def compiled(self) -> CompiledPropagator:
        """The grasp's compiled functions and packed arrays for the planner's loop."""
        return CompiledPropagator(_k.prepare, _k.sample, _k.step, _k.reach, _k.forces, params=self._packed,
                                  scratch=(), state_dim=PLAN_DIM, input_dim=INPUT_DIM, forces_dim=FORCES_SIZE,
                                  reach_rows=_k.REACH_ROWS, margin=step_margin,
                                  margin_params=_margins(self.combination, self.params))

    @property
    def c(self) -> NDArray[np.float64]:
        """Block centre in M."""
        return np.array([self.x_on_palm, self.params.w_m + self.params.shape.rest_height(0)])

    def cone(self) -> NDArray[np.float64]:
        """Composite wrench cone (4, 3): rows (f, N, τ) in B of the unit edge forces."""
        return np.array(self._packed[1])

    # --- the planner's view ----------------------------------------------------------------
    def initial_node(self, problem: Any) -> NDArray[np.float64]:
        """The root node: the object's world state (the problem's planning start)."""
        return problem.start

    def path_states(self, nodes: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(object world states, model states z) of nodes (K, 6)."""
        return np.array(nodes, dtype=float), self.full_state(nodes)

    # --- kinematics -------------------------------------------------------------------------
    def full_state(self, s: NDArray[np.float64]) -> NDArray[np.float64]:
        """Model state(s) z (…, 12) for object world state(s) ``s`` (…, 6) in grasp."""
        s = np.asarray(s, dtype=float)
        th, om = s[..., PS_TH], s[..., PS_THD]
        ct, st = _rot(th)
        cx, cy = self.c
        rcx, rcy = ct * cx - st * cy, st * cx + ct * cy
        z = np.zeros(s.shape[:-1] + (STATE_DIM,))
        z[..., X_O], z[..., Y_O] = cx, cy
        z[..., X_M] = s[..., PS_X] - rcx
        z[..., Y_M] = s[..., PS_Y] - rcy
        z[..., TH_M] = th
        z[..., XD_M] = s[..., PS_XD] + om * rcy
        z[..., YD_M] = s[..., PS_YD] - om * rcx
        z[..., THD_M] = om
        return z

    def planning_state(self, z: NDArray[np.float64]) -> NDArray[np.float64]:
        """Object world state(s) (…, 6) from model state(s) z (…, 12)."""
        return object_world_state(z)

    # --- inputs and steps (the compiled functions) -------------------------------------------
    def sample_coefficients(self, rng: np.random.Generator, shape: tuple[int, ...]) -> NDArray[np.float64]:
        """Cone coefficients ``k ~ U(0, coef)``, shape ``shape + (4,)`` (the draws of one
        input are the four coefficients, in order)."""
        return self.coef * rng.random(shape + (4,))

    def wrench_to_input(self, s: NDArray[np.float64], wrench: NDArray[np.float64]) -> NDArray[np.float64]:
        """Palm acceleration (…, 3) realising body wrench(es) (f, N, τ) at object state(s) s."""
        s = np.asarray(s, dtype=float)
        w = np.asarray(wrench, dtype=float)
        shape = np.broadcast_shapes(s.shape[:-1], w.shape[:-1])
        ss = _rows(np.broadcast_to(s, shape + (PLAN_DIM,)), PLAN_DIM)
        ww = _rows(np.broadcast_to(w, shape + (3,)), 3)
        out = np.empty((ss.shape[0], INPUT_DIM))
        for i in range(ss.shape[0]):
            _k.wrench_to_input(self.phys, ss[i], ww[i, W_F], ww[i, W_N], ww[i, W_TAU], out[i])
        return out.reshape(shape + (INPUT_DIM,))

    def sample_inputs(self, s: NDArray[np.float64], rng: np.random.Generator, n: int) -> NDArray[np.float64]:
        """``n`` palm accelerations at object state ``s`` (the planner's draws, in its order)."""
        return self._sample(np.asarray(s, dtype=float), rng, n)[0]

    def _sample(self, s: NDArray[np.float64], rng: np.random.Generator, n: int):
        us = np.empty((n, INPUT_DIM))
        cf = np.empty((n, FORCES_SIZE))
        for i in range(n):
            _k.sample(self._packed, (), s, rng, us[i], cf[i])
        return us, cf

    def step(self, s: NDArray[np.float64], u: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """Exact step of object state(s) ``s`` under palm input(s) ``u``; (new, consistent)."""
        s = np.asarray(s, dtype=float)
        u = np.asarray(u, dtype=float)
        shape = np.broadcast_shapes(s.shape[:-1], u.shape[:-1])
        ss = _rows(np.broadcast_to(s, shape + (PLAN_DIM,)), PLAN_DIM)
        uu = _rows(np.broadcast_to(u, shape + (INPUT_DIM,)), INPUT_DIM)
        new = np.empty_like(ss)
        ok = np.empty(ss.shape[0], dtype=bool)
        for i in range(ss.shape[0]):
            ok[i] = _k.step(self._packed, (), ss[i], uu[i], new[i])
        return new.reshape(shape + (PLAN_DIM,)), (ok.reshape(shape) if shape else np.bool_(ok[0]))

    def propagate(self, states: NDArray[np.float64], rng: np.random.Generator, n: int | None = None):
        """Sample ``n`` admissible inputs at each of ``states`` (B, 6) and step them.

        Returns
        -------
        new_states : (B, n, 6)
        inputs : (B, n, 3) palm accelerations
        wrenches : (B, n, 3) body wrenches (f, N, τ): the resultant of the corner forces
        valid : (B, n) bool, FF consistent throughout the step
        """
        states = np.atleast_2d(np.asarray(states, dtype=float))
        n = self.n_inputs if n is None else n
        p = self.params
        B = states.shape[0]
        us = np.empty((B, n, INPUT_DIM))
        cf = np.empty((B, n, FORCES_SIZE))
        for b in range(B):
            us[b], cf[b] = self._sample(states[b], rng, n)
        (ax, _), (bx, _) = p.shape.face_corners(0)
        h = p.shape.rest_height(0)  # the corners are (ax, -h), (bx, -h): torque x N + h f
        wrenches = np.stack([cf[..., F_A] + cf[..., F_B], cf[..., N_A] + cf[..., N_B],
                             ax * cf[..., N_A] + h * cf[..., F_A] + bx * cf[..., N_B]
                             + h * cf[..., F_B]], axis=-1)
        new, ok = self.step(np.broadcast_to(states[:, None, :], (B, n, PLAN_DIM)), us)
        return new, us, wrenches, ok

    def reachable_set(self, s: NDArray[np.float64]) -> NDArray[np.float64]:
        """Section 7.3.5: states after one step under the 4 extreme inputs and zero force."""
        out = np.empty((_k.REACH_ROWS, PLAN_DIM))
        _k.reach(self._packed, (), np.ascontiguousarray(s, dtype=float), out)
        return out


@dataclass(frozen=True)
class ModelPropagator:
    """Propagator of a non-grasp mode; planning state = object pose/velocity in M (z[:6]).

    Inputs are drawn as in the thesis (docs/planning.md): the combination's independent contact
    force parameters — cone coefficients ``k ~ U(0, coef)`` of a fixed corner, the normal
    force ``N ~ U(0, coef)`` of a sliding corner (friction ``±μN`` on the cone edge), none in
    flight — plus a palm acceleration ``u_box`` uniform in ``accel_center ± accel_bounds``;
    the palm acceleration used is the smallest correction of ``u_box`` that produces the
    sampled forces (they are affine in u).  Each step integrates the combination's compiled
    ``state_derivative`` with RK4 (``n_sub`` substeps) and is kept only if the model's
    consistency test and strict margins hold at the start and after every substep
    (:mod:`nonprehensile.planning.palm._mode_kernel`).

    Parameters
    ----------
    params : nonprehensile.model.Params
    combination : str
        The combination kept throughout (e.g. "LL", "FN", "LN", "NN").
    dt : float
        Holding time (s).
    n_inputs : int
        Inputs sampled per extension.
    accel_bounds, accel_center : tuple of 3 floats
        Box of ``u_box`` (m/s², m/s², rad/s²).
    n_sub : int
        RK4 substeps per step.
    coef : float
        Upper bound of the force parameters (N).
    face : int
        Face index k (corner roles) kept throughout, e.g. past ``θ_o = π/4`` in a roll.
    n_min, v_min, gap_min, flip_min, palm_min : float
        Strict margins: normal force and cone margin (N), slip speed (m/s), free-corner gap
        (m), distance to the next face landing (rad), distance to the palm's ends (m).
    lift_off : bool
        A free corner below ``gap_min`` passes while it moves away from the palm (the start of
        a segment entered as a contact breaks: its corner starts at zero gap).
    friction_margin : float
        Fraction of μ a fixed corner keeps in reserve, in [0, 1): its forces are sampled in,
        and checked against, the cone of μ (1 − friction_margin); sliding corners slide with
        μ.  Default 0 (a task's ``margins.friction``).
    limits : PalmLimits, optional
        The palm's limits every checked instant keeps (default none).
    """

    params: Any
    combination: str
    dt: float = 0.01
    n_inputs: int = 10
    accel_bounds: tuple[float, float, float] = (10.0, 10.0, 100.0)
    accel_center: tuple[float, float, float] = (0.0, 0.0, 0.0)
    n_sub: int = 4
    coef: float = 0.3
    face: int = 0
    n_min: float = 5e-3
    v_min: float = 2e-3
    gap_min: float = 2e-4
    flip_min: float = 0.02
    palm_min: float = 1e-3
    lift_off: bool = False
    friction_margin: float = 0.0
    limits: Any = None

    def __post_init__(self) -> None:
        from nonprehensile.model import COMBINATIONS

        _check_params(self.params)
        if not isinstance(self.combination, str) or self.combination not in COMBINATIONS:
            raise ValueError(f"combination: expected one of {', '.join(COMBINATIONS)}, got {self.combination!r}")
        checks.number("dt", self.dt, low=0.0)
        checks.integer("n_inputs", self.n_inputs, 1, 10**6)
        checks.vector("accel_bounds", self.accel_bounds, 3, positive=True)
        checks.vector("accel_center", self.accel_center, 3)
        checks.integer("n_sub", self.n_sub, 1, 10**6)
        checks.number("coef", self.coef, low=0.0)
        checks.face("face", self.face)
        for name in ("n_min", "v_min", "gap_min", "flip_min", "palm_min"):
            checks.number(name, getattr(self, name), low=0.0, strict=False)
        checks.flag("lift_off", self.lift_off)
        checks.fraction("friction_margin", self.friction_margin)
        _limits(self)

    @property
    def mode(self) -> str:
        from nonprehensile.model import MODE_OF

        return str(MODE_OF[self.combination])

    @property
    def comb_id(self) -> int:
        from nonprehensile.model import COMBINATIONS

        return COMBINATIONS.index(self.combination)

    @property
    def pk(self) -> NDArray[np.float64]:
        """The packed model parameters (read-only; built once, on the Params)."""
        return self.params.packed_array

    @cached_property
    def margins(self) -> NDArray[np.float64]:
        """The strict margins (layout ``PM_*``), read-only."""
        v = np.empty(PM_SIZE)
        v[:PM_LIMITS] = (self.n_min, self.v_min, self.gap_min, self.flip_min, self.palm_min, float(self.lift_off),
                         1.0 - self.friction_margin)
        v[PM_LIMITS:PM_LIMITS + PL_SIZE] = self.limits.packed()
        return _frozen(v)

    @cached_property
    def _packed(self) -> tuple[NDArray[Any], ...]:
        # (pk, margins, input box, (combination, face, n_sub), (dt, coef)), built once
        box = _frozen(np.array([self.accel_center, self.accel_bounds], dtype=float))
        ints = _frozen(np.array([self.comb_id, int(self.face), int(self.n_sub)], dtype=np.int64))
        reals = _frozen(np.array([self.dt, self.coef], dtype=float))
        return (self.pk, self.margins, box, ints, reals)

    def compiled(self) -> CompiledPropagator:
        """The mode's compiled functions, packed arrays and fresh scratch for the planner's loop."""
        return CompiledPropagator(_mk.prepare, _mk.sample, _mk.step_checked, _mk.reach, _mk.forces,
                                  params=self._packed, scratch=_mk.make_scratch(), state_dim=STATE_DIM,
                                  input_dim=INPUT_DIM, forces_dim=FORCES_SIZE, reach_rows=_mk.R_MAX,
                                  count_out_of_bounds=True, margin=step_margin,
                                  margin_params=_margins(self.combination, self.params))

    # --- the planner's view ----------------------------------------------------------------
    def initial_node(self, problem: Any) -> NDArray[np.float64]:
        """The root node: the full model state at the start."""
        return problem.start_z

    def path_states(self, nodes: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(object world states, model states z) of nodes (K, 12)."""
        z = np.array(nodes, dtype=float)
        return object_world_state(z), z

    def planning_state(self, z: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.asarray(z, dtype=float)[..., OBJECT]

    def consistent(self, z: NDArray[np.float64], u: NDArray[np.float64]) -> bool:
        """Model consistency test plus the strict margins at (z, u)."""
        return bool(_mk.check(self.pk, np.asarray(z, dtype=float), np.asarray(u, dtype=float),
                              self.comb_id, int(self.face), self.margins, _mk.make_scratch()[0]))

    def step(self, z: NDArray[np.float64], u: NDArray[np.float64]) -> tuple[NDArray[np.float64], bool]:
        """RK4 over Δt (``n_sub`` substeps of the compiled ``state_derivative``); (z_new, ok)."""
        out = np.empty(STATE_DIM)
        ok = _mk.step_checked(self._packed, _mk.make_scratch(), np.ascontiguousarray(z, dtype=float),
                              np.ascontiguousarray(u, dtype=float), out)
        return out, bool(ok)

    def sample_inputs(self, z: NDArray[np.float64], rng: np.random.Generator, n: int) -> NDArray[np.float64]:
        """``n`` palm accelerations at state z (rows; NaN where the force map is degenerate)."""
        z = np.ascontiguousarray(z, dtype=float)
        out = np.full((n, INPUT_DIM), np.nan)
        scratch = _mk.make_scratch()
        if not _mk.prepare(self._packed, scratch, z):
            return out
        u = np.empty(INPUT_DIM)
        extra = np.empty(FORCES_SIZE)
        for i in range(n):
            if _mk.sample(self._packed, scratch, z, rng, u, extra):
                out[i] = u
        return out

    def propagate(self, states: NDArray[np.float64], rng: np.random.Generator, n: int | None = None):
        """Sample ``n`` inputs at each full state (B, 12) and step; see GraspPropagator."""
        states = np.atleast_2d(np.asarray(states, dtype=float))
        n = self.n_inputs if n is None else n
        new = np.empty((states.shape[0], n, STATE_DIM))
        us = np.empty((states.shape[0], n, INPUT_DIM))
        ok = np.zeros((states.shape[0], n), dtype=bool)
        for b in range(states.shape[0]):
            us[b] = self.sample_inputs(states[b], rng, n)
            for i in range(n):
                new[b, i], ok[b, i] = self.step(states[b], us[b, i])
        return new, us, None, ok

    def reachable_set(self, z: NDArray[np.float64]) -> NDArray[np.float64]:
        """Approximate reachable set (R, 6) in planning coordinates (NaN rows: unused)."""
        out = np.empty((_mk.R_MAX, PLAN_DIM))
        _mk.reach(self._packed, _mk.make_scratch(), np.ascontiguousarray(z, dtype=float), out)
        return out

    def contact_forces(self, z: NDArray[np.float64], u: NDArray[np.float64]) -> NDArray[np.float64]:
        """(f_A, N_A, f_B, N_B) from the model at (z, u)."""
        from nonprehensile.model import contact_dynamics

        sol = contact_dynamics(self.params, z, u, self.combination, face=self.face)
        fa = sol.forces.get("A", (0.0, 0.0))
        fb = sol.forces.get("B", (0.0, 0.0))
        return np.array([fa[0], fa[1], fb[0], fb[1]], dtype=float)


def margin_arguments(mode: str, params: Any, margins: Any, limits: Any) -> dict[str, Any]:
    """The propagator arguments of a task's ``margins`` and ``palm_limits`` for ``mode``.

    The normal-force floor never goes below the propagators' own strict margins (``margin``
    1e-6 m g in grasp, ``n_min`` 5 mN otherwise), which :meth:`Margins.none` keeps.
    """
    if mode == "grasp":
        floor = max(margins.normal_floor, GraspPropagator.margin)
        return {"margin": floor, "friction_margin": margins.friction, "limits": limits}
    floor = max(margins.floor_newtons(params), ModelPropagator.n_min)
    return {"n_min": floor, "friction_margin": margins.friction, "limits": limits}


def make_propagator(mode: str, params: Any, **kwargs: Any):
    """Propagator for a mode name (``grasp``, ``slide``, ``roll``, ``slide-roll``, ``free-flight``)."""
    if not isinstance(mode, str) or mode not in MODE_COMBINATIONS:
        raise ValueError(f"mode: unknown mode {mode!r} (expected one of {', '.join(MODE_COMBINATIONS)})")
    if mode == "grasp":
        return GraspPropagator(params, **kwargs)
    comb = kwargs.pop("combination", None) or MODE_COMBINATIONS[mode]
    return ModelPropagator(params, comb, **kwargs)
