"""Time-varying LQR along a planned segment of one contact combination.

A non-grasp segment of a plan (a roll about a pinned corner, FN / NF, or a slide of the flat
block, LL / RR) leaves the object one degree of freedom relative to the palm; with the
palm's six that makes a reduced state of eight,

    pivot (FN: corner A pinned, NF: corner B):  x = (θ_o, θ̇_o, x_m, y_m, θ_m, ẋ_m, ẏ_m, θ̇_m)
    slide (LL, RR: both corners on the palm):   x = (x_o, ẋ_o, x_m, y_m, θ_m, ẋ_m, ẏ_m, θ̇_m)

(:class:`SegmentCoordinates`: ``reduce`` drops the dependent object coordinates, ``embed``
restores them by the contact's kinematics).  Along the planned path the model's derivative
(:func:`~nonprehensile.model.dynamics.state_derivative` of the segment's combination, the one
physics source) is linearised by central differences, ``A(t)``, ``B(t)``, and the Riccati
differential equation

    −Ṡ = AᵀS + SA − S B R⁻¹ Bᵀ S + Q,     S(T) = S_f

is integrated backward with :func:`scipy.integrate.solve_ivp`.  The controller
(:class:`TVLQR`) applies ``u = u_plan(t) − K(t) (x − x_plan(t))``, ``K = R⁻¹BᵀS``, clipped
to ``u_max`` and kept inside the combination's consistent set
(:func:`~.controllers.keep_consistent`, with μ reduced by ``mu_margin`` and a normal-force
floor).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.integrate
from numpy.typing import ArrayLike, NDArray

from nonprehensile.model.dynamics import contact_dynamics, state_derivative
from nonprehensile.model.geometry import J, role_corners_body, rotation
from nonprehensile.model.layout import (
    INPUT_DIM, STATE_DIM, TH_O, THD_O, THD_M, TH_M, X_M, X_O, XD_M, XD_O, Y_M, Y_O, YD_M, YD_O,
)
from nonprehensile.model.params import Params

from ._timing import _step_index
from .input_search import nearest_passing

__all__ = ["PIVOT_COMBINATIONS", "SLIDE_COMBINATIONS", "SegmentCoordinates", "TVLQR", "riccati_backward",
           "linearize_along", "project_consistent", "DEFAULT_SEGMENT_Q", "DEFAULT_SEGMENT_R", "DEFAULT_SLIDE_Q", "supported"]

#: combinations with one corner pinned and the other free: the pinned corner's index
PIVOT_COMBINATIONS = {"FN": 0, "NF": 1}
#: combinations of the flat block sliding on both corners
SLIDE_COMBINATIONS = ("LL", "RR")
_PALM = (X_M, Y_M, TH_M, XD_M, YD_M, THD_M)
#: reduced slots holding positions and the velocity slot of each (for Hermite interpolation)
_POS, _VEL = (0, 2, 3, 4), (1, 5, 6, 7)
_DIM = 8

#: Bryson weights of a roll segment on (θ_o, θ̇_o, palm pose, palm velocity) and the input
DEFAULT_SEGMENT_Q = (1 / 0.02 ** 2, 1 / 0.5 ** 2, 1 / 0.1 ** 2, 1 / 0.1 ** 2, 1 / 0.3 ** 2,
                     1 / 0.5 ** 2, 1 / 0.5 ** 2, 1 / 3.0 ** 2)
DEFAULT_SEGMENT_R = (1 / 5.0 ** 2, 1 / 5.0 ** 2, 1 / 50.0 ** 2)
#: a slide: millimetres along the palm matter (x_o, ẋ_o), the palm less
DEFAULT_SLIDE_Q = (1 / 0.002 ** 2, 1 / 0.02 ** 2, 1 / 0.05 ** 2, 1 / 0.05 ** 2, 1 / 0.3 ** 2,
                   1 / 0.5 ** 2, 1 / 0.5 ** 2, 1 / 5.0 ** 2)


def supported(combination: str) -> bool:
    """Whether :class:`SegmentCoordinates` has a reduction for ``combination``.

    Examples
    --------
    >>> supported("FN"), supported("LL"), supported("FF")
    (True, True, False)
    """
    return combination in PIVOT_COMBINATIONS or combination in SLIDE_COMBINATIONS


def _frozen(a: ArrayLike, name: str, shape: tuple[int, ...] | None = None) -> NDArray[np.float64]:
    try:
        out = np.array(a, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected an array of numbers") from None
    if (shape is not None and out.shape != shape) or not np.all(np.isfinite(out)):
        raise ValueError(f"{name}: expected finite numbers of shape {shape}, got {out.shape}")
    out.setflags(write=False)
    return out


@dataclass(frozen=True)
class SegmentCoordinates:
    """The reduced state of one combination: ``reduce(z)``, ``embed(x)``, ``rate(x, u)``.

    ``anchor`` is the full state the contact's constant coordinates come from: for a pivot
    the pinned corner's place on the palm (its x in M, where it is at ``anchor``), for a
    slide the block's height and angle on the palm.

    Examples
    --------
    >>> from nonprehensile.model.state import flat_rest_state
    >>> p = Params(); z = flat_rest_state(p)
    >>> c = SegmentCoordinates(p, "FN", 0, z)
    >>> x = c.reduce(z); bool(np.allclose(c.embed(x), z))
    True
    """

    params: Params
    combination: str
    face: int
    anchor: NDArray[np.float64]

    def __post_init__(self) -> None:
        if not isinstance(self.params, Params):
            raise ValueError(f"params: expected a Params, got {type(self.params).__name__}")
        if not supported(self.combination):
            raise ValueError(f"combination: no reduced coordinates for {self.combination!r} "
                             f"(pivots {sorted(PIVOT_COMBINATIONS)}, slides {list(SLIDE_COMBINATIONS)})")
        if self.face not in (0, 1, 2, 3):
            raise ValueError(f"face: must be 0..3 (got {self.face!r})")
        a = _frozen(self.anchor, "anchor", (STATE_DIM,))
        object.__setattr__(self, "anchor", a)
        if self.is_pivot:
            r = rotation(a[TH_O]) @ self._offset()
            object.__setattr__(self, "_x_pivot", float(a[X_O] + r[0]))

    @property
    def is_pivot(self) -> bool:
        return self.combination in PIVOT_COMBINATIONS

    @property
    def object_slots(self) -> tuple[int, int]:
        """The full-state slots of the object's free coordinate and its rate."""
        return (TH_O, THD_O) if self.is_pivot else (X_O, XD_O)

    def _offset(self) -> NDArray[np.float64]:
        return role_corners_body(self.params, 0.0, face=self.face)[PIVOT_COMBINATIONS[self.combination]]

    def reduce(self, z: ArrayLike) -> NDArray[np.float64]:
        """x (8,) of a full state z (12,)."""
        z = np.asarray(z, dtype=float)
        i, j = self.object_slots
        return np.concatenate([[z[i], z[j]], z[list(_PALM)]])

    def embed(self, x: ArrayLike) -> NDArray[np.float64]:
        """The full state of x: the pinned corner at rest at its place on the palm surface, or the
        block on the palm at the anchor's height and angle, without normal or angular rate."""
        x = np.asarray(x, dtype=float)
        z = np.zeros(STATE_DIM)
        if self.is_pivot:
            r = rotation(x[0]) @ self._offset()
            z[X_O] = self._x_pivot - r[0]  # type: ignore[attr-defined]
            z[Y_O] = self.params.w_m - r[1]
            z[TH_O] = x[0]
            v = -x[1] * (J @ r)
            z[XD_O], z[YD_O], z[THD_O] = v[0], v[1], x[1]
        else:
            z[Y_O], z[TH_O] = self.anchor[Y_O], self.anchor[TH_O]
            z[X_O], z[XD_O] = x[0], x[1]
        z[list(_PALM)] = x[2:]
        return z

    def rate(self, x: ArrayLike, u: ArrayLike) -> NDArray[np.float64]:
        """ẋ from the model's derivative of the combination at ``embed(x)``."""
        zd = state_derivative(self.params, self.embed(x), np.asarray(u, dtype=float), self.combination, self.face)
        i, j = self.object_slots
        return np.concatenate([[zd[i], zd[j]], zd[list(_PALM)]])

    def error(self, x: ArrayLike, x_ref: ArrayLike) -> NDArray[np.float64]:
        """x − x_ref with the angles taken to the nearest turn."""
        d = np.asarray(x, dtype=float) - np.asarray(x_ref, dtype=float)
        for k in ((0, 4) if self.is_pivot else (4,)):
            d[k] = math.remainder(d[k], 2 * math.pi)
        return d


def linearize_along(coords: SegmentCoordinates, x_nodes: ArrayLike, u_nodes: ArrayLike,
                    eps: float = 1e-6) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """A (N, 8, 8) and B (N, 8, 3) by central differences of ``coords.rate`` at each node.

    Examples
    --------
    >>> from nonprehensile.model.state import flat_rest_state
    >>> p = Params(); c = SegmentCoordinates(p, "FN", 0, flat_rest_state(p))
    >>> A, B = linearize_along(c, [c.reduce(flat_rest_state(p))], [[0.0, 0.0, 0.0]])
    >>> A.shape, B.shape
    ((1, 8, 8), (1, 8, 3))
    """
    X = np.asarray(x_nodes, dtype=float).reshape(-1, _DIM)
    U = np.asarray(u_nodes, dtype=float).reshape(-1, INPUT_DIM)
    if X.shape[0] != U.shape[0]:
        raise ValueError(f"u_nodes: expected one input per node ({X.shape[0]}), got {U.shape[0]}")
    A = np.empty((X.shape[0], _DIM, _DIM))
    B = np.empty((X.shape[0], _DIM, INPUT_DIM))
    for n, (x, u) in enumerate(zip(X, U)):
        for j in range(_DIM):
            d = np.zeros(_DIM)
            d[j] = eps
            A[n, :, j] = (coords.rate(x + d, u) - coords.rate(x - d, u)) / (2 * eps)
        for j in range(INPUT_DIM):
            d = np.zeros(INPUT_DIM)
            d[j] = eps
            B[n, :, j] = (coords.rate(x, u + d) - coords.rate(x, u - d)) / (2 * eps)
    return A, B


def riccati_backward(times: ArrayLike, A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike,
                     S_final: ArrayLike, *, rtol: float = 1e-8, atol: float = 1e-8) -> NDArray[np.float64]:
    """S at ``times`` (N, n, n) of −Ṡ = AᵀS + SA − SBR⁻¹BᵀS + Q, S(times[-1]) = S_final, with A(t),
    B(t) linear between the nodes (``A`` (N, n, n), ``B`` (N, n, m)); :func:`scipy.integrate.solve_ivp`
    (LSODA, the closed loop's fast poles make it stiff) in reversed time.

    Examples
    --------
    A double integrator over a long horizon: S(0) tends to the algebraic Riccati solution.

    >>> import scipy.linalg
    >>> A = np.array([[0.0, 1.0], [0.0, 0.0]]); B = np.array([[0.0], [1.0]])
    >>> t = np.linspace(0.0, 20.0, 3)
    >>> S = riccati_backward(t, [A] * 3, [B] * 3, np.eye(2), [[1.0]], np.zeros((2, 2)))
    >>> bool(np.allclose(S[0], scipy.linalg.solve_continuous_are(A, B, np.eye(2), [[1.0]]), atol=1e-6))
    True
    """
    t = np.asarray(times, dtype=float).reshape(-1)
    if t.size < 2 or np.any(np.diff(t) <= 0):
        raise ValueError("times: need at least two strictly increasing times")
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    n, m = B.shape[1], B.shape[2]
    if A.shape != (t.size, n, n) or B.shape[0] != t.size:
        raise ValueError(f"A: expected shape {(t.size, n, n)} with B {(t.size, n, m)}, got {A.shape}, {B.shape}")
    Q = np.asarray(Q, dtype=float)
    Rinv = np.linalg.inv(np.asarray(R, dtype=float))
    Sf = np.asarray(S_final, dtype=float)
    if Q.shape != (n, n) or Sf.shape != (n, n) or Rinv.shape != (m, m):
        raise ValueError(f"Q: Q and S_final must be ({n}, {n}) and R ({m}, {m})")
    T = t[-1]

    def at(tau: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        s = T - tau
        k = int(min(max(np.searchsorted(t, s, side="right") - 1, 0), t.size - 2))
        w = (s - t[k]) / (t[k + 1] - t[k])
        return (1 - w) * A[k] + w * A[k + 1], (1 - w) * B[k] + w * B[k + 1]

    def rhs(tau: float, y: NDArray[np.float64]) -> NDArray[np.float64]:
        S = y.reshape(n, n)
        Ak, Bk = at(tau)
        SB = S @ Bk
        dS = Ak.T @ S + S @ Ak - SB @ Rinv @ SB.T + Q
        return (0.5 * (dS + dS.T)).reshape(-1)

    taus = T - t[::-1]
    sol = scipy.integrate.solve_ivp(rhs, (0.0, T - t[0]), Sf.reshape(-1), method="LSODA", t_eval=taus,
                                    rtol=rtol, atol=atol)
    if not sol.success:
        raise ValueError(f"S_final: the Riccati integration failed ({sol.message})")
    S = sol.y.T.reshape(-1, n, n)[::-1]
    return 0.5 * (S + np.transpose(S, (0, 2, 1)))


def _hermite(times: NDArray[np.float64], X: NDArray[np.float64], t: float) -> NDArray[np.float64]:
    t = min(max(t, times[0]), times[-1])
    k = int(min(max(np.searchsorted(times, t, side="right") - 1, 0), times.size - 2))
    h = times[k + 1] - times[k]
    s = (t - times[k]) / h
    x0, x1 = X[k], X[k + 1]
    out = (1 - s) * x0 + s * x1
    p, v = list(_POS), list(_VEL)
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    out[p] = h00 * x0[p] + h10 * h * x0[v] + h01 * x1[p] + h11 * h * x1[v]
    return out


@dataclass(frozen=True)
class TVLQR:
    """``u = u_ref(t) − K(t) (x − x_ref(t))`` along a reference of one combination.

    Build it with :meth:`design`.  ``times`` (N+1,), ``x_ref`` (N+1, 8) the reference's reduced
    states, ``u_ref`` (N, 3) its inputs held over each step, ``K`` (N+1, 3, 8) the gains and
    ``S`` (N+1, 8, 8) the Riccati solution at the reference's times.  The input is clipped to
    ``u_max``, then kept consistent (μ reduced by ``mu_margin``, normal forces at least
    ``normal_floor`` times the weight): with ``project``, the nearest input that is
    (:func:`project_consistent`), else (or where that fails) the nearest on the segment from
    ``u_ref`` to it.

    Examples
    --------
    Holding the balance: a constant reference at the balance gives the balance LQR's gains.

    >>> from nonprehensile.control.controllers import BalanceLQR
    >>> p = Params(); b = BalanceLQR.design(p)
    >>> c = TVLQR.design(p, "FN", 0, [0.0, 0.5, 1.0], [b.z_eq] * 3, [[0.0] * 3] * 2, S_final=None)
    >>> bool(np.allclose(c.K[0], b.K, rtol=1e-4, atol=1e-3))
    True
    """

    coords: SegmentCoordinates
    times: NDArray[np.float64]
    x_ref: NDArray[np.float64]
    u_ref: NDArray[np.float64]
    K: NDArray[np.float64]
    S: NDArray[np.float64]
    u_max: NDArray[np.float64] = field(default_factory=lambda: np.array([20.0, 20.0, 200.0]))
    mu_margin: float = 0.3
    normal_floor: float = 0.0
    project: bool = True

    def __post_init__(self) -> None:
        t = _frozen(self.times, "times")
        if t.ndim != 1 or t.size < 2 or np.any(np.diff(t) <= 0):
            raise ValueError("times: need at least two strictly increasing times")
        n = t.size
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "x_ref", _frozen(self.x_ref, "x_ref", (n, _DIM)))
        object.__setattr__(self, "u_ref", _frozen(self.u_ref, "u_ref", (n - 1, INPUT_DIM)))
        object.__setattr__(self, "K", _frozen(self.K, "K", (n, INPUT_DIM, _DIM)))
        object.__setattr__(self, "S", _frozen(self.S, "S", (n, _DIM, _DIM)))
        um = _frozen(np.broadcast_to(np.asarray(self.u_max, dtype=float), (3,)), "u_max", (3,))
        if np.any(um <= 0):
            raise ValueError("u_max: must be > 0")
        object.__setattr__(self, "u_max", um)
        if not (isinstance(self.mu_margin, (int, float)) and 0.0 <= self.mu_margin < 1.0):
            raise ValueError(f"mu_margin: must be in [0, 1) (got {self.mu_margin!r})")
        if not (isinstance(self.normal_floor, (int, float)) and 0.0 <= self.normal_floor < 1.0):
            raise ValueError(f"normal_floor: must be in [0, 1) (got {self.normal_floor!r})")
        p = self.coords.params
        # the consistency tests, from the full friction margin down to none: the feedback is kept
        # inside the strictest one the planned input itself passes
        checks = tuple(p if f == 0 else Params(**{**p.model_dump(), "mu": p.mu * (1.0 - f)})
                       for f in (self.mu_margin, 0.5 * self.mu_margin, 0.0))
        object.__setattr__(self, "_checks", checks)
        object.__setattr__(self, "_n_floor", float(self.normal_floor) * p.m * p.g)

    @classmethod
    def design(cls, params: Params, combination: str, face: int, times: ArrayLike, z_ref: ArrayLike,
               u_ref: ArrayLike, *, Q: ArrayLike | None = None, R: ArrayLike | None = None,
               S_final: ArrayLike | None = None, stride: int = 1, u_max: ArrayLike = (20.0, 20.0, 200.0),
               mu_margin: float = 0.3, normal_floor: float = 0.0, project: bool = True) -> TVLQR:
        """Linearise along the reference (full states ``z_ref`` (N+1, 12) at ``times``, inputs
        ``u_ref`` (N, 3)) at every ``stride``-th node and the last, and integrate the Riccati
        equation backward from ``S_final`` (default: the algebraic Riccati solution at the
        reference's end, the cost-to-go of holding it for ever).

        ``Q`` (8, 8) / ``R`` (3, 3) default to :data:`DEFAULT_SEGMENT_Q` (a pivot) or
        :data:`DEFAULT_SLIDE_Q` (a slide) and :data:`DEFAULT_SEGMENT_R`, on the diagonal.
        """
        from .lqr import lqr

        t = np.asarray(times, dtype=float).reshape(-1)
        Z = np.asarray(z_ref, dtype=float)
        U = np.asarray(u_ref, dtype=float)
        if Z.shape != (t.size, STATE_DIM):
            raise ValueError(f"z_ref: expected shape {(t.size, STATE_DIM)}, got {Z.shape}")
        if U.shape != (t.size - 1, INPUT_DIM):
            raise ValueError(f"u_ref: expected shape {(t.size - 1, INPUT_DIM)}, got {U.shape}")
        if isinstance(stride, bool) or not isinstance(stride, int) or stride < 1:
            raise ValueError(f"stride: must be an integer >= 1 (got {stride!r})")
        coords = SegmentCoordinates(params, combination, int(face), Z[0])
        X = np.array([coords.reduce(z) for z in Z])
        Qm = np.diag(DEFAULT_SEGMENT_Q if coords.is_pivot else DEFAULT_SLIDE_Q) if Q is None else np.asarray(Q, float)
        Rm = np.diag(DEFAULT_SEGMENT_R) if R is None else np.asarray(R, float)
        nodes = sorted(set(range(0, t.size, stride)) | {t.size - 1})
        Un = np.vstack([U, U[-1:]])  # the last node takes the last step's input
        A, B = linearize_along(coords, X[nodes], Un[nodes])
        if S_final is None:
            Sf = lqr(A[-1], B[-1], Qm, Rm).S
        else:
            Sf = np.asarray(S_final, dtype=float)
        Sn = riccati_backward(t[nodes], A, B, Qm, Rm, Sf)
        # gains at every reference time: S and B linear between the linearisation nodes
        S = np.empty((t.size, _DIM, _DIM))
        K = np.empty((t.size, INPUT_DIM, _DIM))
        tn = t[nodes]
        Rinv = np.linalg.inv(Rm)
        for i, ti in enumerate(t):
            k = int(min(max(np.searchsorted(tn, ti, side="right") - 1, 0), max(tn.size - 2, 0)))
            w = 0.0 if tn.size == 1 else (ti - tn[k]) / (tn[k + 1] - tn[k])
            S[i] = (1 - w) * Sn[k] + w * Sn[min(k + 1, tn.size - 1)]
            Bi = (1 - w) * B[k] + w * B[min(k + 1, tn.size - 1)]
            K[i] = Rinv @ Bi.T @ S[i]
        return cls(coords, t, X, U, K, S, np.asarray(u_max, dtype=float), mu_margin, normal_floor, bool(project))

    @property
    def start(self) -> float:
        return float(self.times[0])

    @property
    def end(self) -> float:
        return float(self.times[-1])

    def reference(self, t: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(x_ref, u_ref) at ``t`` (Hermite positions from the node velocities; the input held)."""
        k = _step_index(self.times, t)
        return _hermite(self.times, self.x_ref, t), self.u_ref[k].copy()

    def gain(self, t: float) -> NDArray[np.float64]:
        """K (3, 8) at ``t`` (linear between the reference's times, held outside)."""
        t = min(max(t, self.start), self.end)
        k = int(min(max(np.searchsorted(self.times, t, side="right") - 1, 0), self.times.size - 2))
        w = (t - self.times[k]) / (self.times[k + 1] - self.times[k])
        return (1 - w) * self.K[k] + w * self.K[k + 1]

    def __call__(self, t: float, estimate: NDArray[np.float64]) -> NDArray[np.float64]:
        z = np.asarray(estimate, dtype=float)
        x_ref, u0 = self.reference(t)
        dx = self.coords.error(self.coords.reduce(z), x_ref)
        u = np.clip(u0 - self.gain(t) @ dx, -self.u_max, self.u_max)
        comb, face = self.coords.combination, self.coords.face
        strict = self._checks[0]  # type: ignore[attr-defined]
        # the normal-force floor, never above what the planned input itself gives here
        floor = self._n_floor  # type: ignore[attr-defined]
        if floor > 0:
            floor = max(0.0, min(floor, _min_normal(contact_dynamics(strict, z, u0, comb, face))))
        if _check_ok(strict, z, u, comb, face, floor):
            return u
        # the nearest input (in the input weights' metric) that meets the margins: the
        # combination's inequality margins are affine in u at a fixed state (the contact solve
        # is linear in u), so this is a small quadratic programme
        up = None if not self.project else project_consistent(
            strict, z, u, comb, face, floor, self.u_max, scale=1.0 / np.sqrt(DEFAULT_SEGMENT_R))
        if up is not None:
            return up
        for check in self._checks:  # type: ignore[attr-defined]
            sol = contact_dynamics(check, z, u0, comb, face)
            if sol.consistent:
                return _keep(check, z, u0, u, comb, face, min(floor, _min_normal(sol)))
        # the planned input itself fails at the estimate (e.g. the slip direction at a slide's
        # onset, where the estimated sliding speed is noise): play it, without feedback
        return u0


def project_consistent(params: Params, z: ArrayLike, u_wanted: ArrayLike, combination: str, face: int,
                       normal_floor: float = 0.0, u_max: ArrayLike = (20.0, 20.0, 200.0),
                       scale: ArrayLike = (1.0, 1.0, 1.0)) -> NDArray[np.float64] | None:
    """The input nearest ``u_wanted`` (distance weighted by ``scale``) whose combination margins
    at ``z`` are all >= 0 and whose normal forces are >= ``normal_floor`` (N), within ``u_max``;
    ``None`` if the model's margins at the result fail (those no input changes, a gap or a slip
    speed, are not the input's to meet and are not tested).

    The margins are taken affine in u (exact for the normal forces and the gap accelerations;
    a friction cone's |f| is linear on either side of f = 0) from unit differences at
    ``u_wanted``, and the quadratic programme is solved by SLSQP: the nearest input of that
    affine model, which a cone's kink between ``u_wanted`` and the result may make a few per
    cent farther than the true nearest.

    Examples
    --------
    A flat block at rest pushed at 8 m/s² would tip; the nearest input that keeps the grasp also
    lifts the palm (more normal force), so it is nearer the push than cutting the push alone
    (to g l_o / w_o = 4.34 m/s²).

    >>> from nonprehensile.model.state import flat_rest_state
    >>> p = Params(); z = flat_rest_state(p)
    >>> u = project_consistent(p, z, (8.0, 0.0, 0.0), "FF", 0)
    >>> contact_dynamics(p, z, u, "FF", 0).consistent, bool(np.linalg.norm(u - (8.0, 0.0, 0.0)) < 8.0 - 4.344)
    (True, True)
    """
    import scipy.optimize

    z = np.asarray(z, dtype=float)
    uw = np.asarray(u_wanted, dtype=float)
    um = np.asarray(u_max, dtype=float)
    sc = np.asarray(scale, dtype=float)
    sol = contact_dynamics(params, z, uw, combination, face)
    if not sol.geometric or sol.singular:
        return None
    keys = list(sol.margins)
    m0 = np.array([sol.margins[k] for k in keys])
    G = np.empty((len(keys), INPUT_DIM))
    for j in range(INPUT_DIM):
        d = np.zeros(INPUT_DIM)
        d[j] = 1.0
        mj = contact_dynamics(params, z, uw + d, combination, face).margins
        G[:, j] = [mj[k] - m0[i] for i, k in enumerate(keys)]
    # a small surplus over each bound, so that the affine model's round-off stays inside; the
    # margins no input changes (a gap, a slip speed) are left to the model's test at the end
    low = np.array([normal_floor if k.startswith("N_") else 0.0 for k in keys]) + 1e-6
    moves = np.abs(G).max(axis=1) > 1e-12
    keys = [k for k, mv in zip(keys, moves) if mv]
    m0, G, low = m0[moves], G[moves], low[moves]
    cons = {"type": "ineq", "fun": lambda v: m0 + G @ (v * sc) - low, "jac": lambda v: G * sc}
    res = scipy.optimize.minimize(lambda v: float(v @ v), np.zeros(INPUT_DIM), jac=lambda v: 2 * v,
                                  constraints=[cons], method="SLSQP",
                                  bounds=[((-um[j] - uw[j]) / sc[j], (um[j] - uw[j]) / sc[j]) for j in range(INPUT_DIM)],
                                  options={"maxiter": 50, "ftol": 1e-12})
    u = np.clip(uw + res.x * sc, -um, um)
    # the model's margins at the result (the input-dependent ones: an estimate may put a
    # touching corner a round-off inside the palm, which no input changes)
    got = contact_dynamics(params, z, u, combination, face).margins
    ok = all(got[k] >= lo - 1e-6 - 0.01 * normal_floor for k, lo in zip(keys, low))
    return u if ok else None


def _min_normal(sol: object) -> float:
    n = [v for k, v in sol.margins.items() if k.startswith("N_")]  # type: ignore[attr-defined]
    return min(n) if n else math.inf


def _check_ok(params: Params, z: NDArray[np.float64], u: NDArray[np.float64], combination: str, face: int,
              n_floor: float) -> bool:
    sol = contact_dynamics(params, z, u, combination, face)
    return sol.consistent and (n_floor <= 0 or _min_normal(sol) >= n_floor)


def _keep(params: Params, z: NDArray[np.float64], u_base: NDArray[np.float64], u_wanted: NDArray[np.float64],
          combination: str, face: int, n_floor: float, iterations: int = 10) -> NDArray[np.float64]:
    """:func:`~.controllers.keep_consistent` with a normal-force floor: the input on the segment
    from ``u_base`` (which passes) to ``u_wanted`` nearest ``u_wanted`` that keeps the
    combination consistent with normal forces of at least ``n_floor``."""
    def ok(u: NDArray[np.float64]) -> bool:
        return _check_ok(params, z, u, combination, face, n_floor)

    return nearest_passing(ok, u_base, u_wanted, iterations)
