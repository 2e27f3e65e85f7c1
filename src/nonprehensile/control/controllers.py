"""Controllers of the palm: one interface, ``controller(t, estimate) -> palm acceleration``.

Every controller is an immutable object; ``estimate`` is the controller's view of the full
model state z (12,), and the returned (3,) array is the palm acceleration (ẍ_m, ÿ_m, θ̈_m)
in W, held by the executor over one control period.

* :class:`FeedForward` — the plan's palm inputs, nothing else (open loop).
* :class:`GraspTracking` — the plan's inputs plus PD on the object's world pose error; the
  correction is scaled back (:func:`keep_consistent`) until the grasp FF stays consistent.
* :class:`BalanceLQR` — LQR about the balance on corner A (:mod:`.linearize`, :mod:`.lqr`);
  its input is scaled back until the roll FN stays consistent.
* :class:`PlanController` — one controller per segment of a hybrid plan, switched at the
  planned jump times, and a tail controller after the plan's end.

The consistency test is the model's (:func:`~nonprehensile.model.dynamics.contact_dynamics`
``.consistent``), run with a friction coefficient reduced by ``mu_margin`` so that feedback
does not use the friction an error in μ may take away.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nonprehensile.model.dynamics import contact_dynamics, state_derivative
from nonprehensile.model.geometry import J, object_pose_world, object_velocity_world, rotation
from nonprehensile.model.layout import INPUT_DIM, QD_M, Q_M, STATE_DIM, TH_M, TH_O, THD_M, THD_O, X_O, XD_O, Y_O
from nonprehensile.model.params import Params

from ._timing import TIME_SLACK_S, _step_index, _within
from .input_search import nearest_passing
from .linearize import R_TH, R_THD, R_THDM, R_THM, R_XM, REDUCED_DIM, ROLL_FACE, linearize_roll, reduce
from .lqr import lqr

if TYPE_CHECKING:  # the planned path's type only: control reads plans, planning knows no control
    from nonprehensile.planning.palm.result import PlanPath

__all__ = ["Controller", "keep_consistent", "FeedForward", "GraspTracking", "BalanceLQR",
           "PlanController", "plan_controller", "DEFAULT_BALANCE_Q", "DEFAULT_BALANCE_R",
           "DEFAULT_PALM_ERROR_MAX", "LevelAndHold", "BalanceTail", "Segment", "plan_segments", "TrackThenHold",
           "SlideTracking", "DEFAULT_SLIDE_FORCES", "REST_BALANCE_Q", "REST_PALM_ERROR_MAX", "REST_LEAN",
           "DEFAULT_REST_OFFSET"]

#: LQR weights of the balance, Bryson's rule (1 / acceptable deviation²) on
#: (θ_o, θ̇_o, x_m, y_m, θ_m, ẋ_m, ẏ_m, θ̇_m) and on (ẍ_m, ÿ_m, θ̈_m)
DEFAULT_BALANCE_Q = (1 / 0.02 ** 2, 1 / 0.5 ** 2, 1 / 0.1 ** 2, 1 / 0.1 ** 2, 1 / 0.3 ** 2,
                     1 / 0.5 ** 2, 1 / 0.5 ** 2, 1 / 3.0 ** 2)
DEFAULT_BALANCE_R = (1 / 5.0 ** 2, 1 / 5.0 ** 2, 1 / 50.0 ** 2)


#: saturation of the palm's error (x_m, y_m, θ_m, ẋ_m, ẏ_m, θ̇_m) the balance LQR acts on
DEFAULT_PALM_ERROR_MAX = (0.05, 0.05, 0.2, 0.3, 0.3, 1.0)

#: the balance that brings the palm to rest (``plan_controller(balance_from="transition")``):
#: Bryson weights with x_m within 5 cm and ẋ_m within 0.2 m/s (the defaults' 0.1 m, 0.5 m/s let
#: the palm creep at 0.08 m/s for seconds), the palm's position and speed errors saturated at
#: 0.3 m and 0.5 m/s (0.05 m, 0.3 m/s: a constant creep back), and the tail's outer loop that
#: leans the block to stop the palm twice as strong as the default (1.0 ẋ_m + 0.6 Δx_m)
REST_BALANCE_Q = (1 / 0.02 ** 2, 1 / 0.5 ** 2, 1 / 0.05 ** 2, 1 / 0.1 ** 2, 1 / 0.3 ** 2,
                  1 / 0.2 ** 2, 1 / 0.5 ** 2, 1 / 3.0 ** 2)
REST_PALM_ERROR_MAX = (0.3, 0.3, 0.2, 0.5, 0.5, 1.0)
REST_LEAN = (1.0, 0.6, 0.4)
#: where the palm comes to rest, from its position at the roll's start (m, in W)
DEFAULT_REST_OFFSET = (-0.17, 0.0)
_PALM_ERR = slice(R_XM, REDUCED_DIM)


def _to_world_tilt(dx: NDArray[np.float64]) -> NDArray[np.float64]:
    w = dx.copy()
    w[R_TH] += dx[R_THM]
    w[R_THD] += dx[R_THDM]
    return w


def _from_world_tilt(w: NDArray[np.float64]) -> NDArray[np.float64]:
    dx = w.copy()
    dx[R_TH] -= w[R_THM]
    dx[R_THD] -= w[R_THDM]
    return dx


class Controller(Protocol):
    """``controller(t, estimate) -> (3,) palm acceleration``."""

    def __call__(self, t: float, estimate: NDArray[np.float64]) -> NDArray[np.float64]: ...


def _check_params(params: object, name: str = "params") -> None:
    if not isinstance(params, Params):
        raise ValueError(f"{name}: expected a Params, got {type(params).__name__}")


def _frozen(a: ArrayLike, name: str, shape: tuple[int, ...]) -> NDArray[np.float64]:
    try:
        out = np.array(a, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected numbers of shape {shape}") from None
    if out.shape != shape or not np.all(np.isfinite(out)):
        raise ValueError(f"{name}: expected finite numbers of shape {shape}, got shape {out.shape}")
    out.setflags(write=False)
    return out


def _margin_params(params: Params, mu_margin: float) -> Params:
    return params if mu_margin == 0 else Params(**{**params.model_dump(), "mu": params.mu * (1.0 - mu_margin)})


def _check_margin(mu_margin: float) -> float:
    if not (isinstance(mu_margin, (int, float)) and 0.0 <= mu_margin < 1.0):
        raise ValueError(f"mu_margin: must be in [0, 1) (got {mu_margin!r})")
    return float(mu_margin)


def keep_consistent(params: Params, z: ArrayLike, u_base: ArrayLike, u_wanted: ArrayLike, combination: str,
                    face: int, iterations: int = 12) -> NDArray[np.float64]:
    """The input on the segment from ``u_base`` to ``u_wanted`` nearest ``u_wanted`` that keeps
    ``combination`` consistent at ``z`` (bisection on the segment's parameter).

    When ``u_wanted`` is consistent it is returned; when ``u_base`` is not, ``u_base`` is
    returned (feedback never makes a consistent input inconsistent, nor fixes an
    inconsistent one).

    Examples
    --------
    A flat block at rest: pushing at 8 m/s² would tip it, so the push is cut to the largest
    that keeps the grasp (g l_o / w_o = 4.34 m/s², to the bisection's resolution).

    >>> from nonprehensile.model.state import flat_rest_state
    >>> p = Params(); z = flat_rest_state(p)
    >>> u = keep_consistent(p, z, (0, 0, 0), (8.0, 0, 0), "FF", 0)
    >>> bool(4.3 < u[0] <= 4.344)
    True
    """
    u_base = np.asarray(u_base, dtype=float)
    u_wanted = np.asarray(u_wanted, dtype=float)

    def ok(u: NDArray[np.float64]) -> bool:
        return contact_dynamics(params, z, u, combination, face).consistent

    if ok(u_wanted):
        return u_wanted
    if not ok(u_base):
        return u_base
    return nearest_passing(ok, u_base, u_wanted, iterations)


def _nearest_consistent(params: Params, z: NDArray[np.float64], u_base: NDArray[np.float64],
                        u_wanted: NDArray[np.float64], combination: str, face: int,
                        u_max: NDArray[np.float64], normal_floor: float) -> NDArray[np.float64]:
    """:func:`keep_consistent` from ``u_base`` to ``u_wanted``; where the base itself fails (a
    world with less friction than planned), the nearest input that keeps the combination
    consistent with normal forces of at least ``normal_floor`` (N)
    (:func:`~.tvlqr.project_consistent`), or the base if there is none."""
    from .tvlqr import DEFAULT_SEGMENT_R, project_consistent

    if contact_dynamics(params, z, u_wanted, combination, face).consistent:
        return u_wanted
    if contact_dynamics(params, z, u_base, combination, face).consistent:
        return keep_consistent(params, z, u_base, u_wanted, combination, face)
    up = project_consistent(params, z, u_wanted, combination, face, normal_floor, u_max,
                            scale=1.0 / np.sqrt(DEFAULT_SEGMENT_R))
    return up if up is not None else np.asarray(u_base, dtype=float)


@dataclass(frozen=True)
class FeedForward:
    """The plan's palm input held over each planned step (zero outside ``times``).

    Examples
    --------
    >>> ff = FeedForward([0.0, 0.1, 0.2], [[1, 0, 0], [2, 0, 0]])
    >>> ff(0.15, np.zeros(12)).tolist(), ff(0.3, np.zeros(12)).tolist()
    ([2.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    """

    times: NDArray[np.float64]
    u_ff: NDArray[np.float64]

    def __post_init__(self) -> None:
        t = np.asarray(self.times, dtype=float).reshape(-1)
        if t.size < 2 or np.any(np.diff(t) <= 0):
            raise ValueError("times: need at least two strictly increasing times")
        object.__setattr__(self, "times", _frozen(t, "times", t.shape))
        object.__setattr__(self, "u_ff", _frozen(self.u_ff, "u_ff", (t.size - 1, INPUT_DIM)))

    def __call__(self, t: float, estimate: NDArray[np.float64]) -> NDArray[np.float64]:
        if not _within(self.times, t):
            return np.zeros(INPUT_DIM)
        return self.u_ff[_step_index(self.times, t)].copy()


@dataclass(frozen=True)
class GraspTracking:
    """Feedforward of the plan's inputs + PD on the object's world pose error, in the grasp.

    ``times`` (K+1,), ``reference`` (K+1, 6) the planned object pose and velocity in W
    (``PlanPath.object_world``), ``u_ff`` (K, 3) the planned inputs.  The PD asks for an
    object acceleration ``kp e + kd ė``; in a rigid grasp the object's angular acceleration
    is the palm's and its COM's acceleration is the palm's plus θ̈_m J R(θ_m) q_o, so that
    lever term is taken off the translation.  The corrected input is scaled back towards
    the feedforward until FF is consistent (with μ reduced by ``mu_margin``).
    """

    params: Params
    times: NDArray[np.float64]
    reference: NDArray[np.float64]
    u_ff: NDArray[np.float64]
    kp: NDArray[np.float64] = field(default_factory=lambda: np.array([100.0, 100.0, 100.0]))
    kd: NDArray[np.float64] = field(default_factory=lambda: np.array([20.0, 20.0, 20.0]))
    face: int = 0
    mu_margin: float = 0.3

    def __post_init__(self) -> None:
        _check_params(self.params)
        t = np.asarray(self.times, dtype=float).reshape(-1)
        if t.size < 2 or np.any(np.diff(t) <= 0):
            raise ValueError("times: need at least two strictly increasing times")
        object.__setattr__(self, "times", _frozen(t, "times", t.shape))
        object.__setattr__(self, "reference", _frozen(self.reference, "reference", (t.size, 6)))
        object.__setattr__(self, "u_ff", _frozen(self.u_ff, "u_ff", (t.size - 1, INPUT_DIM)))
        for name in ("kp", "kd"):
            g = _frozen(np.broadcast_to(np.asarray(getattr(self, name), dtype=float), (3,)), name, (3,))
            if np.any(g < 0):
                raise ValueError(f"{name}: gains must be >= 0")
            object.__setattr__(self, name, g)
        object.__setattr__(self, "mu_margin", _check_margin(self.mu_margin))
        object.__setattr__(self, "_check", _margin_params(self.params, self.mu_margin))

    def reference_at(self, t: float) -> NDArray[np.float64]:
        """Planned object pose and velocity in W at ``t``: cubic Hermite positions (from the
        nodes' poses and velocities), linear velocities."""
        t = min(max(t, self.times[0]), self.times[-1])
        k = _step_index(self.times, t)
        h = self.times[k + 1] - self.times[k]
        s = (t - self.times[k]) / h
        p0, p1 = self.reference[k, :3], self.reference[k + 1, :3]
        v0, v1 = self.reference[k, 3:], self.reference[k + 1, 3:]
        h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
        return np.concatenate([h00 * p0 + h10 * h * v0 + h01 * p1 + h11 * h * v1, (1 - s) * v0 + s * v1])

    def __call__(self, t: float, estimate: NDArray[np.float64]) -> NDArray[np.float64]:
        z = np.asarray(estimate, dtype=float)
        u0 = self.u_ff[_step_index(self.times, t)] if _within(self.times, t) else np.zeros(INPUT_DIM)
        ref = self.reference_at(t)
        e = ref[:3] - object_pose_world(z)
        ed = ref[3:] - object_velocity_world(z)
        a = self.kp * e + self.kd * ed
        corr = a.copy()
        corr[:2] -= a[2] * (J @ rotation(z[TH_M]) @ np.array([z[X_O], z[Y_O]]))
        base = u0
        if not contact_dynamics(self._check, z, u0, "FF", self.face).consistent:  # type: ignore[attr-defined]
            # the plan's own input would not hold the grasp here (the world's μ may be lower
            # than planned): start from the grasp's safest input instead, a purely normal
            # contact wrench (the middle of the composite cone) of the block's weight
            from nonprehensile.model.grasp_flow import grasp_input

            body = np.concatenate([object_pose_world(z), object_velocity_world(z)])
            base = np.array(grasp_input(self.params, body, [0.0, self.params.m * self.params.g, 0.0],
                                        x_on_palm=float(z[X_O])))
        return keep_consistent(self._check, z, base, u0 + corr, "FF", self.face)  # type: ignore[attr-defined]


@dataclass(frozen=True)
class BalanceLQR:
    """LQR about the balance on corner A: ``u = −K (x − x_eq)`` on the reduced roll state.

    Build it with :meth:`design`.  The input is clipped to ``u_max`` per axis, then scaled
    back towards zero until FN is consistent (with μ reduced by ``mu_margin``).

    Examples
    --------
    >>> c = BalanceLQR.design(Params())
    >>> c.K.shape, bool(np.all(c.closed_loop_eigenvalues.real < 0))
    ((3, 8), True)
    >>> bool(np.allclose(c(0.0, c.z_eq), 0.0))          # at the balance: no input
    True
    """

    params: Params
    K: NDArray[np.float64]
    x_eq: NDArray[np.float64]
    z_eq: NDArray[np.float64]
    closed_loop_eigenvalues: NDArray[np.complex128]
    u_max: NDArray[np.float64] = field(default_factory=lambda: np.array([10.0, 10.0, 50.0]))
    mu_margin: float = 0.3
    palm_error_max: NDArray[np.float64] = field(default_factory=lambda: np.array(DEFAULT_PALM_ERROR_MAX))
    tilt_error_max: float = math.inf

    def __post_init__(self) -> None:
        _check_params(self.params)
        pe = _frozen(self.palm_error_max, "palm_error_max", (6,))
        if np.any(pe <= 0):
            raise ValueError("palm_error_max: must be > 0")
        object.__setattr__(self, "palm_error_max", pe)
        if isinstance(self.tilt_error_max, bool) or not isinstance(self.tilt_error_max, (int, float)) or not self.tilt_error_max > 0:
            raise ValueError(f"tilt_error_max: must be > 0 (got {self.tilt_error_max!r})")
        object.__setattr__(self, "K", _frozen(self.K, "K", (INPUT_DIM, REDUCED_DIM)))
        object.__setattr__(self, "x_eq", _frozen(self.x_eq, "x_eq", (REDUCED_DIM,)))
        object.__setattr__(self, "z_eq", _frozen(self.z_eq, "z_eq", (STATE_DIM,)))
        e = np.array(self.closed_loop_eigenvalues, dtype=complex)
        e.setflags(write=False)
        object.__setattr__(self, "closed_loop_eigenvalues", e)
        um = _frozen(np.broadcast_to(np.asarray(self.u_max, dtype=float), (3,)), "u_max", (3,))
        if np.any(um <= 0):
            raise ValueError("u_max: must be > 0")
        object.__setattr__(self, "u_max", um)
        object.__setattr__(self, "mu_margin", _check_margin(self.mu_margin))
        object.__setattr__(self, "_check", _margin_params(self.params, self.mu_margin))

    @classmethod
    def design(cls, params: Params, *, Q: ArrayLike | None = None, R: ArrayLike | None = None,
               palm_position: ArrayLike = (0.0, 0.0), x_pivot: float | None = None,
               u_max: ArrayLike = (10.0, 10.0, 50.0), mu_margin: float = 0.3,
               palm_error_max: ArrayLike = DEFAULT_PALM_ERROR_MAX, tilt_error_max: float = math.inf) -> BalanceLQR:
        """Linearise at the balance (palm level at rest at ``palm_position``) and solve the LQR.

        ``Q`` (8, 8) and ``R`` (3, 3) default to :data:`DEFAULT_BALANCE_Q` / ``_R`` on the diagonal.
        """
        _check_params(params)
        lin = linearize_roll(params, x_pivot=x_pivot, palm_position=palm_position)
        Qm = np.diag(DEFAULT_BALANCE_Q) if Q is None else Q
        Rm = np.diag(DEFAULT_BALANCE_R) if R is None else R
        g = lqr(lin.A, lin.B, Qm, Rm)
        return cls(params, g.K, lin.x_eq, lin.z_eq, g.E, np.asarray(u_max, dtype=float), mu_margin,
                   np.asarray(palm_error_max, dtype=float), tilt_error_max)

    def __call__(self, t: float, estimate: NDArray[np.float64]) -> NDArray[np.float64]:
        z = np.asarray(estimate, dtype=float)
        dx = reduce(z) - self.x_eq
        for k in (R_TH, R_THM):  # angles: the nearest turn
            dx[k] = math.remainder(dx[k], 2 * math.pi)
        # In world-tilt coordinates (φ = θ_o + θ_m, φ̇) the palm's error is saturated, so that
        # a far-off palm (a plan ends with it tilted and turning) brings the palm back at a
        # bounded pace while the block's own tilt, never clipped, is balanced first.
        w = _to_world_tilt(dx)
        w[_PALM_ERR] = np.clip(w[_PALM_ERR], -self.palm_error_max, self.palm_error_max)
        w[R_TH] = min(max(w[R_TH], -self.tilt_error_max), self.tilt_error_max)
        u = np.clip(-self.K @ _from_world_tilt(w), -self.u_max, self.u_max)
        return keep_consistent(self._check, z, np.zeros(INPUT_DIM), u, "FN", ROLL_FACE)  # type: ignore[attr-defined]


def _theta_accel_affine(params: Params, z: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
    """θ̈_o = a + b·u in FN at z, from the model's derivative (the FN solve is linear in u, so
    unit differences are exact up to round-off)."""
    a = float(state_derivative(params, z, np.zeros(INPUT_DIM), "FN", ROLL_FACE)[THD_O])
    b = np.array([state_derivative(params, z, e, "FN", ROLL_FACE)[THD_O] - a for e in np.eye(INPUT_DIM)])
    return a, b


@dataclass(frozen=True)
class LevelAndHold:
    """Holds the block at the palm-frame balance θ_o* while bringing the palm to rest, level.

    A plan may end with the block balanced *relative to the palm* on a palm that is tilted
    and turning (``grasp-roll-8.3``'s plans end 0.4–1.6 rad from the world balance), far
    outside the LQR's linear range.  This controller makes θ̈_o follow
    ``−kp (θ_o − θ_o*) − kd θ̇_o`` exactly (θ̈_o is affine in u; :func:`_theta_accel_affine`)
    and spends the input's other two directions on a PD that brings the palm to
    ``palm_target`` (x, y, 0) at rest: the minimum-norm change of the palm's PD input that
    meets the block's requirement.  Once the palm is level and at rest the palm-frame
    balance is the world balance, and :class:`BalanceTail` hands over to the LQR.
    """

    params: Params
    theta_target: float
    palm_target: NDArray[np.float64]
    kp: float = 400.0
    kd: float = 40.0
    palm_kp: NDArray[np.float64] = field(default_factory=lambda: np.array([4.0, 4.0, 200.0]))
    palm_kd: NDArray[np.float64] = field(default_factory=lambda: np.array([4.0, 4.0, 30.0]))
    u_max: NDArray[np.float64] = field(default_factory=lambda: np.array([10.0, 10.0, 50.0]))
    mu_margin: float = 0.3
    tilt_room: float = 0.3
    #: the outer loop that brings the palm's x to rest at its target: the block's world tilt
    #: target is offset by ``lean_kv ẋ_m + lean_kx (x_m − x_target)``, at most ``lean_max`` (rad)
    lean_kv: float = 0.0
    lean_kx: float = 0.0
    lean_max: float = 0.1
    #: where even the block's own requirement would slip (less friction than planned), the
    #: nearest input that holds the pivot with at least this normal force (fraction of the
    #: weight) is used; 0: the block's requirement is played as it is
    normal_floor: float = 0.0

    def __post_init__(self) -> None:
        _check_params(self.params)
        object.__setattr__(self, "palm_target", _frozen(self.palm_target, "palm_target", (2,)))
        for name in ("palm_kp", "palm_kd", "u_max"):
            object.__setattr__(self, name, _frozen(np.broadcast_to(np.asarray(getattr(self, name), dtype=float), (3,)), name, (3,)))
        object.__setattr__(self, "mu_margin", _check_margin(self.mu_margin))
        object.__setattr__(self, "_check", _margin_params(self.params, self.mu_margin))

    def __call__(self, t: float, estimate: NDArray[np.float64]) -> NDArray[np.float64]:
        z = np.asarray(estimate, dtype=float)
        a, b = _theta_accel_affine(self.params, z)
        target = np.array([self.palm_target[0], self.palm_target[1], 0.0])
        u_palm = -self.palm_kp * (z[Q_M] - target) - self.palm_kd * z[QD_M]
        # the block's target: the world balance (θ_o = θ_o* − θ_m) as far as ``tilt_room`` from
        # the palm-frame balance allows (on a steep palm the world balance would need more
        # friction than the pivot has), so that as the palm levels the two become one
        lean = self.lean_kv * z[QD_M][0] + self.lean_kx * (z[Q_M][0] - self.palm_target[0])
        # only on a nearly level palm (before that, the levelling takes the block's room)
        lean = min(max(lean, -self.lean_max), self.lean_max) if abs(z[TH_M]) < 0.5 * self.tilt_room else 0.0
        target = self.theta_target + lean + min(max(-z[TH_M], -self.tilt_room), self.tilt_room)
        want = -self.kp * math.remainder(z[TH_O] - target, 2 * math.pi) - self.kd * (z[THD_O] + (z[THD_M] if abs(z[TH_M]) < self.tilt_room else 0.0))
        bb = float(b @ b)
        u_block = b * (want - a) / bb  # the block's requirement alone (minimum norm)
        u = u_palm + b * (want - a - float(b @ u_palm)) / bb
        u = np.clip(u, -self.u_max, self.u_max)
        base = np.clip(u_block, -self.u_max, self.u_max)
        if self.normal_floor <= 0:
            return keep_consistent(self._check, z, base, u, "FN", ROLL_FACE)  # type: ignore[attr-defined]
        return _nearest_consistent(self._check, z, base, u, "FN", ROLL_FACE, self.u_max,  # type: ignore[attr-defined]
                                   self.normal_floor * self.params.m * self.params.g)


@dataclass(frozen=True)
class BalanceTail:
    """After a roll plan: :class:`LevelAndHold` until the palm is level and at rest and the
    block near the balance, then :class:`BalanceLQR` (chosen from the state alone)."""

    level: LevelAndHold
    lqr: BalanceLQR
    switch: tuple[float, float, float] = (0.1, 0.1, 0.5)  # |φ − φ*|, |θ_m|, |θ̇_m| below which the LQR acts

    def uses_lqr(self, estimate: NDArray[np.float64]) -> bool:
        z = np.asarray(estimate, dtype=float)
        tilt = math.remainder(z[TH_O] + z[TH_M] - self.lqr.x_eq[R_TH], 2 * math.pi)
        return abs(tilt) < self.switch[0] and abs(z[TH_M]) < self.switch[1] and abs(z[THD_M]) < self.switch[2]

    def __call__(self, t: float, estimate: NDArray[np.float64]) -> NDArray[np.float64]:
        return self.lqr(t, estimate) if self.uses_lqr(estimate) else self.level(t, estimate)


@dataclass(frozen=True)
class PlanController:
    """One controller per segment, switched at the planned segment boundaries (the jumps).

    ``starts`` (S,) the segments' start times, ``end`` the plan's end; ``controllers`` and
    ``combinations`` / ``faces`` per segment; ``tail`` runs after ``end``.
    """

    starts: tuple[float, ...]
    end: float
    controllers: tuple[Controller, ...]
    combinations: tuple[str, ...]
    faces: tuple[int, ...]
    tail: Controller
    tail_combination: str
    #: when the tail takes over (default ``end``): a plan ending in FN hands over to the balance
    #: at its last segment's start (``plan_controller(balance_from="transition")``)
    tail_start: float | None = None

    def __post_init__(self) -> None:
        if self.tail_start is None:
            object.__setattr__(self, "tail_start", float(self.end))
        elif not (math.isfinite(self.tail_start) and self.starts and self.starts[0] <= self.tail_start <= self.end):
            raise ValueError(f"tail_start: must lie between the first segment's start and end (got {self.tail_start!r})")
        n = len(self.starts)
        if n == 0 or not (len(self.controllers) == len(self.combinations) == len(self.faces) == n):
            raise ValueError("controllers: one controller, combination and face per segment")
        if any(b <= a for a, b in zip(self.starts, tuple(self.starts[1:]) + (self.end,))):
            raise ValueError("starts: segment start times must increase and precede end")
        for name in ("starts", "controllers", "combinations", "faces"):
            object.__setattr__(self, name, tuple(getattr(self, name)))

    def segment_at(self, t: float) -> int:
        """Index of the segment holding at ``t`` (``len(starts)`` after the end: the tail)."""
        if t >= self.tail_start - TIME_SLACK_S:  # type: ignore[operator]
            return len(self.starts)
        return max(int(np.searchsorted(np.asarray(self.starts), t + TIME_SLACK_S, side="right")) - 1, 0)

    def combination_at(self, t: float) -> tuple[str, int]:
        """The planned combination and face at ``t`` (the tail's after the end)."""
        k = self.segment_at(t)
        if k == len(self.starts):
            return self.tail_combination, self.faces[-1]
        return self.combinations[k], self.faces[k]

    def __call__(self, t: float, estimate: NDArray[np.float64]) -> NDArray[np.float64]:
        k = self.segment_at(t)
        c = self.tail if k == len(self.starts) else self.controllers[k]
        return np.asarray(c(t, estimate), dtype=float)


def _zero(t: float, estimate: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.zeros(INPUT_DIM)


@dataclass(frozen=True)
class Segment:
    """One combination of a plan: its ``combination``, ``face`` and planned ``path`` (a PlanPath)."""

    combination: str
    face: int
    path: PlanPath


def plan_segments(plan: object) -> tuple[Segment, ...]:
    """The segments a plan is controlled by: each of the plan's segments, cut where its
    planned combination changes (a single-mode plan's one segment may hold several); the face
    is the segment's, then the block's angle at each cut.  A bridged segment is not cut: its
    tail is the simulator's way to the jump, followed by the segment's own controller.

    Examples
    --------
    >>> plan_segments(object())
    Traceback (most recent call last):
    ...
    ValueError: plan: expected a Plan (got object); read plan files with planning.plan_file.load_plan
    """
    from nonprehensile.model.geometry import face_index
    from nonprehensile.planning.plan import as_plan

    p = as_plan(plan)
    if not p.segments or p.segments[0].path.n_steps == 0:
        raise ValueError("plan: the plan has no step to control (an empty plan)")
    out = []
    for s in p.segments:
        combos = [str(c) for c in s.path.combinations]
        if s.bridged:
            out.append(Segment(str(s.combination), int(s.face), s.path))
            continue
        cuts = [0] + [k for k in range(1, len(combos)) if combos[k] != combos[k - 1]] + [len(combos)]
        if len(cuts) == 2:  # one combination throughout: the path itself
            out.append(Segment(str(s.combination), int(s.face), s.path))
            continue
        for a, b in zip(cuts[:-1], cuts[1:]):
            # step k of the path holds over [times[k], times[k+1]) in combination combos[k]
            face = int(s.face) if a == 0 else face_index(p.params, float(s.path.z[a][TH_O]))
            out.append(Segment(combos[a], face, s.path.steps(a, b)))
    return tuple(out)


#: a slide's contact-force targets (fractions of the weight): the corner the friction's moment
#: unloads a little above the planners' 5 % floor (room for contact dynamics the rigid model
#: lacks: on MuJoCo's soft contact the block hops at 5 %), the other with room for the sliding
#: speed's uncertainty (docs/control.md, "Slide targets on both plants")
DEFAULT_SLIDE_FORCES = (0.08, 0.18)


@dataclass(frozen=True)
class SlideTracking:
    """A slide (LL, RR) held by its contact forces: the block's planned motion along the palm
    is tracked, and the two normal forces are set, with the palm's three inputs.

    At a fixed state the slide's outputs — the block's acceleration along the palm ``ẍ_o``
    and the corners' normal forces — are affine in the palm's input (the contact solve is
    linear in u), so three targets give one input: ``ẍ_o`` = the plan's (the model's at the
    reference state under the planned input) ``− kp e − kd ė`` on the estimated place and
    speed along the palm (``kp = ω²``, ``kd = 2ω``), and the normal forces held at
    ``forces`` × m g: the corner the friction's moment unloads (the one with the smaller
    planned normal force) at the first, the other at the second.  The solve is the model's
    (:func:`~nonprehensile.model.dynamics.contact_dynamics` at the estimate, unit
    differences in u), the input clipped to ``u_max``.

    Why not the plan's palm inputs plus feedback: a flat slide with μ w_o / l_o > 1 needs
    the palm to turn ever faster (its angular acceleration balances the friction's moment),
    and on a turning palm the normal force carries a Coriolis part, 2 m θ̇_m ẋ_o: at 8 rad/s
    each 10 mm/s of error in the sliding speed moves it by about 3 % of the weight, and the
    1 mm camera leaves the speed uncertain by ~10 mm/s.  Plans keep a corner at the planners'
    5 % floor, and feedback on the palm's normal and angular inputs moves the normal forces
    by several times that; here they are targets, so feedback on the slide's speed goes
    through the input direction that does not load the corners, and the loaded corner keeps
    room for the speed's error.  The palm's normal and angular motion then follow from the
    targets, not from the plan.

    Build it with :meth:`design`.

    Examples
    --------
    >>> from nonprehensile.planning.registry import plan as rrt_plan
    >>> plan = rrt_plan("slide-5cm", seed=0)
    >>> c = SlideTracking.design(plan.path, plan.params)
    >>> c.low_corner, c.combination
    ('B', 'LL')
    """

    params: Params
    combination: str
    face: int
    times: NDArray[np.float64]
    x_ref: NDArray[np.float64]
    u_ref: NDArray[np.float64]
    anchor: NDArray[np.float64]
    low_corner: str
    forces: tuple[float, float] = DEFAULT_SLIDE_FORCES
    omega: float = 20.0
    u_max: NDArray[np.float64] = field(default_factory=lambda: np.array([25.0, 25.0, 250.0]))

    def __post_init__(self) -> None:
        from .tvlqr import SLIDE_COMBINATIONS, SegmentCoordinates

        _check_params(self.params)
        if self.combination not in SLIDE_COMBINATIONS:
            raise ValueError(f"combination: a slide is one of {', '.join(SLIDE_COMBINATIONS)} (got {self.combination!r})")
        t = np.asarray(self.times, dtype=float).reshape(-1)
        if t.size < 2 or np.any(np.diff(t) <= 0):
            raise ValueError("times: need at least two strictly increasing times")
        object.__setattr__(self, "times", _frozen(t, "times", t.shape))
        object.__setattr__(self, "x_ref", _frozen(self.x_ref, "x_ref", (t.size, 8)))
        object.__setattr__(self, "u_ref", _frozen(self.u_ref, "u_ref", (t.size - 1, INPUT_DIM)))
        object.__setattr__(self, "anchor", _frozen(self.anchor, "anchor", (STATE_DIM,)))
        object.__setattr__(self, "u_max", _frozen(np.broadcast_to(np.asarray(self.u_max, float), (3,)), "u_max", (3,)))
        if self.low_corner not in ("A", "B"):
            raise ValueError(f"low_corner: 'A' or 'B' (got {self.low_corner!r})")
        f = tuple(float(v) for v in self.forces)
        if len(f) != 2 or not all(0.0 < v < 1.0 for v in f):
            raise ValueError(f"forces: two fractions of the weight in (0, 1) (got {self.forces!r})")
        object.__setattr__(self, "forces", f)
        if isinstance(self.omega, bool) or not isinstance(self.omega, (int, float)) or not 0 < self.omega < 1e3:
            raise ValueError(f"omega: must be in (0, 1000) rad/s (got {self.omega!r})")
        object.__setattr__(self, "_coords", SegmentCoordinates(self.params, self.combination, int(self.face), self.anchor))
        w = self.params.m * self.params.g
        hi = "B" if self.low_corner == "A" else "A"
        object.__setattr__(self, "_targets", {f"N_{self.low_corner}": f[0] * w, f"N_{hi}": f[1] * w})

    @classmethod
    def design(cls, path: PlanPath, params: Params | None = None, *, combination: str | None = None,
               face: int | None = None, **kwargs: object) -> SlideTracking:
        """From a planned slide (a PlanPath or a segment's path: ``times``, ``z``, ``palm_accel``)."""
        from nonprehensile.model.geometry import face_index

        from .tvlqr import SegmentCoordinates

        z = np.asarray(path.z, dtype=float)
        u = np.asarray(path.palm_accel, dtype=float)
        p = params if params is not None else getattr(path, "params", None) or Params()
        comb = combination if combination is not None else str(path.combinations[0])
        fc = int(face) if face is not None else face_index(p, float(z[0][TH_O]))
        coords = SegmentCoordinates(p, comb, fc, z[0])
        # the corner the friction's moment unloads: the smaller planned normal force
        sols = [contact_dynamics(p, zk, uk, comb, fc).margins for zk, uk in zip(z[:-1], u)]
        low = "A" if np.median([m["N_A"] for m in sols]) < np.median([m["N_B"] for m in sols]) else "B"
        return cls(p, comb, fc, np.asarray(path.times, dtype=float), np.array([coords.reduce(zk) for zk in z]), u,
                   z[0], low, **kwargs)  # type: ignore[arg-type]

    @property
    def start(self) -> float:
        return float(self.times[0])

    @property
    def end(self) -> float:
        return float(self.times[-1])

    def _outputs(self, z: NDArray[np.float64], u: NDArray[np.float64]) -> NDArray[np.float64]:
        sol = contact_dynamics(self.params, z, u, self.combination, self.face)
        t = self._targets  # type: ignore[attr-defined]
        return np.array([sol.qdd_o[0]] + [sol.margins[k] for k in t])

    def __call__(self, t: float, estimate: NDArray[np.float64]) -> NDArray[np.float64]:
        from .tvlqr import _hermite

        z = np.asarray(estimate, dtype=float)
        k = _step_index(self.times, t)
        x_ref, u0 = _hermite(self.times, self.x_ref, t), self.u_ref[k]
        a_plan = contact_dynamics(self.params, self._coords.embed(x_ref), u0, self.combination, self.face).qdd_o[0]  # type: ignore[attr-defined]
        kp, kd = self.omega ** 2, 2.0 * self.omega
        a_want = a_plan - kp * (z[X_O] - x_ref[0]) - kd * (z[XD_O] - x_ref[1])
        target = np.array([a_want, *self._targets.values()])  # type: ignore[attr-defined]
        y0 = self._outputs(z, u0)
        G = np.column_stack([self._outputs(z, u0 + e) - y0 for e in np.eye(INPUT_DIM)])
        if not (np.all(np.isfinite(G)) and np.all(np.isfinite(y0))):
            return u0.copy()
        try:
            du = np.linalg.solve(G, target - y0)
        except np.linalg.LinAlgError:
            return u0.copy()
        return np.clip(u0 + du, -self.u_max, self.u_max)


@dataclass(frozen=True)
class TrackThenHold:
    """A time-varying controller until ``switch_time``, then a time-invariant one (the switch is
    on time alone, so it cannot chatter)."""

    track: Controller
    hold: Controller
    switch_time: float

    def __call__(self, t: float, estimate: NDArray[np.float64]) -> NDArray[np.float64]:
        return self.track(t, estimate) if t < self.switch_time else self.hold(t, estimate)


def plan_controller(plan: object, params: Params | None = None, *, feedback: bool = True,
                    grasp_kp: ArrayLike = 100.0, grasp_kd: ArrayLike = 20.0,
                    balance: BalanceLQR | None = None, mu_margin: float = 0.3,
                    segment_feedback: bool = True, slide_normal_floor: float = 0.1,
                    lean: tuple[float, float, float] | None = None, project: bool = True,
                    tail_normal_floor: float = 0.2, pivot_normal_floor: float = 0.2,
                    tail_u_max: ArrayLike = (25.0, 25.0, 250.0), slide_control: str = "forces",
                    slide_forces: tuple[float, float] = DEFAULT_SLIDE_FORCES, slide_omega: float = 20.0,
                    balance_from: str = "transition", rest_offset: ArrayLike = DEFAULT_REST_OFFSET) -> PlanController:
    """The controller of a :class:`~nonprehensile.planning.plan.Plan` (or a planner's result,
    read as one).

    With ``feedback``: grasp segments track with :class:`GraspTracking`; roll (FN, NF) and
    slide (LL, RR) segments with a :class:`~.tvlqr.TVLQR` along the planned path (with
    ``segment_feedback``; otherwise their feedforward), a roll that ends the plan from the
    balance LQR's cost-to-go; other segments play their feedforward; a plan ending in FN is
    followed by :class:`BalanceTail` about the balance with the palm level at rest where the
    plan leaves it.  Without: every segment plays its feedforward and the palm coasts after
    the end (u = 0), as an open-loop replay.

    ``slide_control``: ``"forces"`` holds slide segments with :class:`SlideTracking` (their
    normal forces at ``slide_forces`` of the weight, the place along the palm tracked at
    ``slide_omega``), ``"tvlqr"`` with the TVLQR along the planned palm motion.

    ``tail_u_max`` bounds the levelling tail's input: by default the planners' palm acceleration
    limits (25 m/s², 250 rad/s²); the roll plans leave the palm at −1.1 to −1.6 rad turning at
    −3.5 to −5.4 rad/s, and levelling it within (10, 10, 50) lost the block ~0.1 s into the tail.

    ``balance_from`` (a plan ending in FN, with feedback): ``"transition"`` (default) hands
    over to the balance tail when the plan's last segment (the roll) starts, ``"end"`` at the
    plan's end (the roll tracked by its TVLQR first).  Why: a roll plan's goal is the block's
    pose on the palm only; grasp-roll-8.3 seed 0 ends with the palm 9 mm inside the arm's reach
    moving outward at 1.1 m/s, which no controller within the palm's 25 m/s² can stop inside
    it.  From the transition the tail rolls the block up itself and brings the palm to rest at
    the transition's palm position moved by ``rest_offset`` (m, in W: by default 0.17 m
    against +x, where the roll-up's own excursion goes, ~0.35 m out and back), with the
    stronger palm-stopping weights of :data:`REST_BALANCE_Q` (docs/control.md, "A balance a
    robot can hold").
    """
    from .tvlqr import TVLQR, supported

    if slide_control not in ("forces", "tvlqr"):
        raise ValueError(f"slide_control: 'forces' or 'tvlqr' (got {slide_control!r})")
    if balance_from not in ("transition", "end"):
        raise ValueError(f"balance_from: 'transition' or 'end' (got {balance_from!r})")
    offset = np.asarray(rest_offset, dtype=float).reshape(-1)
    if offset.shape != (2,) or not np.all(np.isfinite(offset)) or np.any(np.abs(offset) > 1.0):
        raise ValueError(f"rest_offset: two finite numbers within ±1 m (got {rest_offset!r})")
    from nonprehensile.planning.plan import as_plan

    plan = as_plan(plan)
    segments = plan_segments(plan)
    params = plan.params if params is None else params
    _check_params(params)
    last = segments[-1]
    b: BalanceLQR | None = None
    # the balance takes over at the roll's start: only where something precedes the roll
    early = feedback and last.combination == "FN" and balance_from == "transition" and len(segments) > 1
    if feedback and last.combination == "FN":
        if early:
            pos = np.asarray(last.path.palm)[0, :2] + offset
            b = balance if balance is not None else BalanceLQR.design(
                params, palm_position=pos, mu_margin=mu_margin, Q=np.diag(REST_BALANCE_Q),
                palm_error_max=REST_PALM_ERROR_MAX)
            lean = REST_LEAN if lean is None else lean
        else:
            pos = np.asarray(last.path.palm)[-1, :2]
            b = balance if balance is not None else BalanceLQR.design(params, palm_position=pos, mu_margin=mu_margin)
    lean = (0.5, 0.3, 0.4) if lean is None else lean
    ctrls: list[Controller] = []
    for i, s in enumerate(segments):
        p = s.path
        if early and i == len(segments) - 1:
            ctrls.append(FeedForward(p.times, p.palm_accel))  # never runs: the tail has it
        elif feedback and s.combination == "FF":
            ctrls.append(GraspTracking(params, p.times, p.object_world, p.palm_accel, grasp_kp, grasp_kd,
                                       s.face, mu_margin))
        elif feedback and segment_feedback and slide_control == "forces" and s.combination in ("LL", "RR") \
                and len(p.times) >= 2:
            ctrls.append(SlideTracking.design(p, params, combination=s.combination, face=s.face,
                                              forces=slide_forces, omega=slide_omega))
        elif feedback and segment_feedback and supported(s.combination) and len(p.times) >= 2:
            S_final = None
            if i == len(segments) - 1 and b is not None:
                lin = linearize_roll(params, palm_position=b.x_eq[R_XM:R_XM + 2])
                S_final = lqr(lin.A, lin.B, np.diag(DEFAULT_BALANCE_Q), np.diag(DEFAULT_BALANCE_R)).S
            # a pivot: the friction margin and a normal-force floor (a pivot pressed by a few
            # millinewtons chatters between contact states); a slide: the floor only (its friction
            # is on the cone's edge by definition, a reduced μ would change its dynamics)
            pivot = s.combination in ("FN", "NF")
            ctrls.append(TVLQR.design(params, s.combination, s.face, p.times, p.z, p.palm_accel,
                                      S_final=S_final, mu_margin=mu_margin if pivot else 0.0,
                                      normal_floor=pivot_normal_floor if pivot else slide_normal_floor,
                                      project=project))
        else:
            ctrls.append(FeedForward(p.times, p.palm_accel))
    tail: Controller = _zero
    if b is not None:
        tail = BalanceTail(LevelAndHold(params, float(b.x_eq[R_TH]), b.x_eq[R_XM:R_XM + 2], mu_margin=mu_margin,
                                        lean_kv=lean[0], lean_kx=lean[1], lean_max=lean[2],
                                        normal_floor=tail_normal_floor, u_max=np.asarray(tail_u_max, dtype=float)), b)
    return PlanController(tuple(float(s.path.times[0]) for s in segments), float(last.path.times[-1]),
                          tuple(ctrls), tuple(s.combination for s in segments),
                          tuple(int(s.face) for s in segments), tail, last.combination,
                          float(last.path.times[0]) if early else None)
