"""Propagators: the dynamics of one contact mode, and nothing else.

A propagator samples admissible inputs at tree nodes and integrates the model's true dynamics
over one step Δt with the palm acceleration held constant.  An extension is valid only when
the mode's combination stays consistent throughout the step (checked at substeps); nothing
ever changes mode silently.

* :class:`GraspPropagator` (FF): samples contact wrenches ``w = Σ k_j C_j`` in the composite
  wrench cone (7.1), ``k_j ~ U(0, coef)`` (Appendix C ``RandomInput``), maps each to the palm
  acceleration that realises it by rigid-body kinematics and integrates the step exactly (the
  derivation is in :mod:`nonprehensile.planning._grasp_kernel` and ``docs/planning.md``).
  Vectorised over a batch of nodes; the planner uses the compiled kernel with the same
  formulas.
* :class:`ModelPropagator` (slide, roll, slide-roll, free flight): samples the combination's
  contact forces in its admissible set (in the cone for a fixed corner, on its edge for a
  sliding one, none in flight; docs/planning.md) and the palm acceleration producing them,
  integrates the compiled ``state_derivative`` with RK4 substeps and keeps the step only if
  the model's consistency test and strict margins hold at every substep
  (:mod:`nonprehensile.planning._mode_kernel`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nonprehensile.planning import _grasp_kernel as _k
from nonprehensile.planning import _mode_kernel as _mk

__all__ = ["MODE_COMBINATIONS", "object_world_state", "GraspPropagator", "ModelPropagator", "make_propagator"]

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
    ct, st = np.cos(z[..., 8]), np.sin(z[..., 8])
    x, y = z[..., 0], z[..., 1]
    vx, vy = z[..., 3], z[..., 4]
    om = z[..., 11]
    px = x * ct - y * st
    py = x * st + y * ct
    out = np.empty(z.shape[:-1] + (6,))
    out[..., 0] = z[..., 6] + px
    out[..., 1] = z[..., 7] + py
    out[..., 2] = z[..., 8] + z[..., 2]
    out[..., 3] = z[..., 9] + (vx * ct - vy * st) - om * py
    out[..., 4] = z[..., 10] + (vx * st + vy * ct) + om * px
    out[..., 5] = om + z[..., 5]
    return out


# ------------------------------------------------------------ checks of constructor arguments

def _check_params(params: Any) -> None:
    from nonprehensile.model import Params

    if not isinstance(params, Params):
        raise ValueError(f"params: expected a nonprehensile.model.Params, got {type(params).__name__}")


def _number(name: str, v: Any, low: float | None = None, strict: bool = True) -> None:
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name}: expected a number, got {v!r}")
    if not np.isfinite(v):
        raise ValueError(f"{name}: must be finite (got {v})")
    if low is not None and (v <= low if strict else v < low):
        raise ValueError(f"{name}: must be {'>' if strict else '>='} {low:g} (got {v})")


def _count(name: str, v: Any, low: int = 1, high: int = 10**6) -> None:
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)) or not low <= v <= high:
        raise ValueError(f"{name}: expected an integer in [{low}, {high:,}], got {v!r}")


def _triple(name: str, v: Any, positive: bool) -> None:
    try:
        a = np.asarray(v, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected 3 numbers") from None
    if isinstance(v, (str, bytes)) or a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: expected 3 finite numbers, got {v!r}")
    if positive and np.any(a <= 0):
        raise ValueError(f"{name}: every component must be > 0 (got {v!r})")


def _rot(th: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    return np.cos(th), np.sin(th)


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
        Safety margin on the inequalities, relative to m g, default 1e-6.
    """

    params: Any
    dt: float = 0.01
    coef: float = 0.3
    n_inputs: int = 10
    x_on_palm: float = 0.0
    n_check: int = 4
    margin: float = 1e-6
    combination: str = field(default="FF", init=False)
    mode: str = field(default="grasp", init=False)

    def __post_init__(self) -> None:
        _check_params(self.params)
        _number("dt", self.dt, 0.0)
        _number("coef", self.coef, 0.0)
        _count("n_inputs", self.n_inputs)
        _number("x_on_palm", self.x_on_palm)
        if abs(self.x_on_palm) + self.params.l_o > self.params.l_m:
            raise ValueError(f"x_on_palm: the block must lie on the palm (|x_on_palm| + l_o <= l_m = "
                             f"{self.params.l_m:g}, got {self.x_on_palm:g})")
        _count("n_check", self.n_check)
        _number("margin", self.margin, 0.0, strict=False)

    @property
    def phys(self) -> NDArray[np.float64]:
        """Packed parameter vector of the compiled kernel."""
        p = self.params
        return np.array([p.m, p.g, p.mu, p.l_o, p.w_o, p.I_o, self.x_on_palm, p.w_m + p.w_o,
                         self.margin, 0.0])

    @property
    def c(self) -> NDArray[np.float64]:
        """Block centre in M."""
        return np.array([self.x_on_palm, self.params.w_m + self.params.w_o])

    def cone(self) -> NDArray[np.float64]:
        """Composite wrench cone (4, 3): rows (f, N, τ) in B of the unit edge forces."""
        return np.asarray(_k.cone_edges(self.phys))

    # --- kinematics -------------------------------------------------------------------------
    def full_state(self, s: NDArray[np.float64]) -> NDArray[np.float64]:
        """Model state(s) z (…, 12) for object world state(s) ``s`` (…, 6) in grasp."""
        s = np.asarray(s, dtype=float)
        th, om = s[..., 2], s[..., 5]
        ct, st = _rot(th)
        cx, cy = self.c
        rcx, rcy = ct * cx - st * cy, st * cx + ct * cy
        z = np.zeros(s.shape[:-1] + (12,))
        z[..., 0], z[..., 1] = cx, cy
        z[..., 6] = s[..., 0] - rcx
        z[..., 7] = s[..., 1] - rcy
        z[..., 8] = th
        z[..., 9] = s[..., 3] + om * rcy
        z[..., 10] = s[..., 4] - om * rcx
        z[..., 11] = om
        return z

    def planning_state(self, z: NDArray[np.float64]) -> NDArray[np.float64]:
        """Object world state(s) (…, 6) from model state(s) z (…, 12)."""
        return object_world_state(z)

    # --- inputs -----------------------------------------------------------------------------
    def sample_coefficients(self, rng: np.random.Generator, shape: tuple[int, ...]) -> NDArray[np.float64]:
        """Cone coefficients ``k ~ U(0, coef)``, shape ``shape + (4,)``."""
        return self.coef * rng.random(shape + (4,))

    def wrench_to_input(self, s: NDArray[np.float64], wrench: NDArray[np.float64]) -> NDArray[np.float64]:
        """Palm acceleration (…, 3) realising body wrench(es) (f, N, τ) at object state(s) s."""
        p = self.params
        s = np.asarray(s, dtype=float)
        w = np.asarray(wrench, dtype=float)
        ct, st = _rot(s[..., 2])
        om = s[..., 5]
        cx, cy = self.c
        ax = (ct * w[..., 0] - st * w[..., 1]) / p.m
        ay = (st * w[..., 0] + ct * w[..., 1]) / p.m - p.g
        alpha = w[..., 2] / p.I_o
        rcx, rcy = ct * cx - st * cy, st * cx + ct * cy
        return np.stack([ax + alpha * rcy + om**2 * rcx, ay - alpha * rcx + om**2 * rcy,
                         np.broadcast_to(alpha, ax.shape)], axis=-1)

    def step(self, s: NDArray[np.float64], u: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """Exact step of object state(s) ``s`` under palm input(s) ``u``; (new, consistent)."""
        p = self.params
        s = np.asarray(s, dtype=float)
        u = np.asarray(u, dtype=float)
        cx, cy = self.c
        th0, om0 = s[..., 2], s[..., 5]
        c0, s0 = _rot(th0)
        rcx0, rcy0 = c0 * cx - s0 * cy, s0 * cx + c0 * cy
        pmx, pmy = s[..., 0] - rcx0, s[..., 1] - rcy0
        vmx, vmy = s[..., 3] + om0 * rcy0, s[..., 4] - om0 * rcx0
        alpha = u[..., 2]
        tau = p.I_o * alpha
        ok = np.ones(np.broadcast_shapes(s.shape[:-1], u.shape[:-1]), dtype=bool)
        eps = self.margin * p.m * p.g
        for j in range(1, self.n_check + 1):
            t = self.dt * j / self.n_check
            th = th0 + om0 * t + 0.5 * alpha * t * t
            om = om0 + alpha * t
            ct, st = _rot(th)
            ux = ct * u[..., 0] + st * u[..., 1]
            uy = -st * u[..., 0] + ct * u[..., 1]
            f = p.m * (ux - alpha * cy - om * om * cx + st * p.g)
            n = p.m * (uy + alpha * cx - om * om * cy + ct * p.g)
            na = (p.l_o * n + p.w_o * f - tau) / (2 * p.l_o)
            nb = (p.l_o * n - p.w_o * f + tau) / (2 * p.l_o)
            ok &= (na > eps) & (nb > eps) & (np.abs(f) < p.mu * (na + nb) - eps)
        rcx, rcy = ct * cx - st * cy, st * cx + ct * cy
        new = np.stack([pmx + vmx * t + 0.5 * u[..., 0] * t * t + rcx,
                        pmy + vmy * t + 0.5 * u[..., 1] * t * t + rcy,
                        th, vmx + u[..., 0] * t - om * rcy, vmy + u[..., 1] * t + om * rcx, om],
                       axis=-1)
        return new, ok

    def propagate(self, states: NDArray[np.float64], rng: np.random.Generator, n: int | None = None):
        """Sample ``n`` admissible inputs at each of ``states`` (B, 6) and step them.

        Returns
        -------
        new_states : (B, n, 6)
        inputs : (B, n, 3) palm accelerations
        wrenches : (B, n, 3) body wrenches (f, N, τ)
        valid : (B, n) bool, FF consistent throughout the step
        """
        states = np.atleast_2d(np.asarray(states, dtype=float))
        n = self.n_inputs if n is None else n
        k = self.sample_coefficients(rng, (states.shape[0], n))
        wrenches = k @ self.cone()
        s = np.broadcast_to(states[:, None, :], wrenches.shape[:-1] + (6,))
        u = self.wrench_to_input(s, wrenches)
        new, ok = self.step(s, u)
        return new, u, wrenches, ok

    def reachable_set(self, s: NDArray[np.float64]) -> NDArray[np.float64]:
        """Section 7.3.5: states after one step under the 4 extreme inputs and zero force."""
        w = np.vstack([self.coef * self.cone(), np.zeros(3)])
        s = np.asarray(s, dtype=float)
        u = self.wrench_to_input(np.broadcast_to(s, (5, 6)), w)
        dt_check = self.n_check
        object.__setattr__(self, "n_check", 1)
        try:
            new, _ = self.step(np.broadcast_to(s, (5, 6)), u)
        finally:
            object.__setattr__(self, "n_check", dt_check)
        return new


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
    (:mod:`nonprehensile.planning._mode_kernel`).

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

    def __post_init__(self) -> None:
        from nonprehensile.model import COMBINATIONS

        _check_params(self.params)
        if not isinstance(self.combination, str) or self.combination not in COMBINATIONS:
            raise ValueError(f"combination: expected one of {', '.join(COMBINATIONS)}, got {self.combination!r}")
        _number("dt", self.dt, 0.0)
        _count("n_inputs", self.n_inputs)
        _triple("accel_bounds", self.accel_bounds, positive=True)
        _triple("accel_center", self.accel_center, positive=False)
        _count("n_sub", self.n_sub)
        _number("coef", self.coef, 0.0)
        if isinstance(self.face, (bool, np.bool_)) or not isinstance(self.face, (int, np.integer)):
            raise ValueError(f"face: expected an integer face index, got {self.face!r}")
        for name in ("n_min", "v_min", "gap_min", "flip_min", "palm_min"):
            _number(name, getattr(self, name), 0.0, strict=False)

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
        return np.asarray(self.params.packed, dtype=float)

    @property
    def margins(self) -> NDArray[np.float64]:
        return np.array([self.n_min, self.v_min, self.gap_min, self.flip_min, self.palm_min])

    def planning_state(self, z: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.asarray(z, dtype=float)[..., :6]

    def _args(self):
        return (np.asarray(self.accel_center, dtype=float), np.asarray(self.accel_bounds, dtype=float),
                float(self.coef))

    def consistent(self, z: NDArray[np.float64], u: NDArray[np.float64]) -> bool:
        """Model consistency test plus the strict margins at (z, u)."""
        from nonprehensile.model import _kernels as K

        return bool(_mk.check(self.pk, np.asarray(z, dtype=float), np.asarray(u, dtype=float),
                              self.comb_id, int(self.face), self.margins, K.make_ws()))

    def step(self, z: NDArray[np.float64], u: NDArray[np.float64]) -> tuple[NDArray[np.float64], bool]:
        """RK4 over Δt (``n_sub`` substeps of the compiled ``state_derivative``); (z_new, ok)."""
        from nonprehensile.model import _kernels as K

        out = np.empty(12)
        ok = _mk.step(self.pk, np.asarray(z, dtype=float), np.asarray(u, dtype=float), self.comb_id,
                      int(self.face), float(self.dt), int(self.n_sub), self.margins, K.make_ws(), out, True)
        return out, bool(ok)

    def sample_inputs(self, z: NDArray[np.float64], rng: np.random.Generator, n: int) -> NDArray[np.float64]:
        """``n`` palm accelerations at state z (rows; NaN where the force map is degenerate)."""
        from nonprehensile.model import _kernels as K

        z = np.asarray(z, dtype=float)
        A, b = np.zeros((4, 3)), np.zeros(4)
        out = np.full((n, 3), np.nan)
        ws = K.make_ws()
        if not _mk.force_map(self.pk, z, self.comb_id, int(self.face), ws, A, b):
            return out
        c, bd, coef = self._args()
        p, rows, tgt, ub, u = np.empty(4), np.empty(4, np.int64), np.empty(4), np.empty(3), np.empty(3)
        for i in range(n):
            if _mk.sample_input(self.pk, z, self.comb_id, int(self.face), A, b, c, bd, coef, rng, p, rows,
                                tgt, ub, u):
                out[i] = u
        return out

    def propagate(self, states: NDArray[np.float64], rng: np.random.Generator, n: int | None = None):
        """Sample ``n`` inputs at each full state (B, 12) and step; see GraspPropagator."""
        states = np.atleast_2d(np.asarray(states, dtype=float))
        n = self.n_inputs if n is None else n
        new = np.empty((states.shape[0], n, 12))
        us = np.empty((states.shape[0], n, 3))
        ok = np.zeros((states.shape[0], n), dtype=bool)
        for b in range(states.shape[0]):
            us[b] = self.sample_inputs(states[b], rng, n)
            for i in range(n):
                new[b, i], ok[b, i] = self.step(states[b], us[b, i])
        return new, us, None, ok

    def reachable_set(self, z: NDArray[np.float64]) -> NDArray[np.float64]:
        """Approximate reachable set (R, 6) in planning coordinates (NaN rows: unused)."""
        c, bd, coef = self._args()
        return np.asarray(_mk.reachable_set(self.pk, np.asarray(z, dtype=float), self.comb_id, int(self.face),
                                            float(self.dt), int(self.n_sub), self.margins, c, bd, coef))

    def contact_forces(self, z: NDArray[np.float64], u: NDArray[np.float64]) -> NDArray[np.float64]:
        """(f_A, N_A, f_B, N_B) from the model at (z, u)."""
        from nonprehensile.model import contact_dynamics

        sol = contact_dynamics(self.params, z, u, self.combination, face=self.face)
        fa = sol.forces.get("A", (0.0, 0.0))
        fb = sol.forces.get("B", (0.0, 0.0))
        return np.array([fa[0], fa[1], fb[0], fb[1]], dtype=float)


def make_propagator(mode: str, params: Any, **kwargs: Any):
    """Propagator for a mode name (``grasp``, ``slide``, ``roll``, ``slide-roll``, ``free-flight``)."""
    if not isinstance(mode, str) or mode not in MODE_COMBINATIONS:
        raise ValueError(f"mode: unknown mode {mode!r} (expected one of {', '.join(MODE_COMBINATIONS)})")
    if mode == "grasp":
        return GraspPropagator(params, **kwargs)
    comb = kwargs.pop("combination", None) or MODE_COMBINATIONS[mode]
    return ModelPropagator(params, comb, **kwargs)
