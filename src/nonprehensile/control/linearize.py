"""Linearisation of the roll dynamics (combination FN, pivot on corner A) about the balance.

The reduced state the balancing controller acts on is

    x = (θ_o, θ̇_o, x_m, y_m, θ_m, ẋ_m, ẏ_m, θ̇_m)          (:data:`REDUCED_NAMES`)

with the input u = (ẍ_m, ÿ_m, θ̈_m).  In FN corner A is fixed on the palm surface at
``x_pivot`` (palm frame), so the object's palm-frame position and velocity follow from
(θ_o, θ̇_o) by kinematics (:func:`embed`); the roll leaves one object degree of freedom.
The balanced equilibrium is the block at rest on A with its centre of mass above the pivot
on a palm at rest, level (θ_m = 0): θ_o with the COM straight above corner A, u = 0.

The matrices come from the model's one physics source,
:func:`~nonprehensile.model.dynamics.state_derivative` (the compiled derivative), by central
finite differences on the reduced state and the input; nothing here restates a formula of
the dynamics.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nonprehensile.model.dynamics import state_derivative
from nonprehensile.model.geometry import J, role_corners_body, rotation
from nonprehensile.model.layout import (
    INPUT_DIM, STATE_DIM, TH_M, TH_O, THD_M, THD_O, X_M, X_O, XD_M, XD_O, Y_M, Y_O, YD_M, YD_O,
)
from nonprehensile.model.params import Params

__all__ = ["REDUCED_NAMES", "REDUCED_DIM", "R_TH", "R_THD", "R_XM", "R_YM", "R_THM", "R_XDM",
           "R_YDM", "R_THDM", "ROLL_FACE", "balance_angle", "embed", "reduce",
           "reduced_rate", "Linearization", "linearize_roll"]

#: slots of the reduced roll state
R_TH, R_THD, R_XM, R_YM, R_THM, R_XDM, R_YDM, R_THDM = range(8)
REDUCED_DIM = 8
REDUCED_NAMES = ("th_o", "thd_o", "x_m", "y_m", "th_m", "xd_m", "yd_m", "thd_m")
#: the palm-state slots of z, in the order of the reduced state's palm slots
_PALM_SLOTS = (X_M, Y_M, TH_M, XD_M, YD_M, THD_M)
#: the face the roll of grasp-roll-8.3 is on: the corner roles stay those of the flat block
#: even past 45 degrees (the default face from θ_o would switch roles there)
ROLL_FACE = 0


def _check_params(params: object) -> None:
    if not isinstance(params, Params):
        raise ValueError(f"params: expected a Params, got {type(params).__name__}")


def _vector(name: str, v: ArrayLike, n: int) -> NDArray[np.float64]:
    try:
        a = np.asarray(v, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected {n} numbers") from None
    if a.size != n or not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: expected {n} finite numbers (got {a.size})")
    return a


def balance_angle(params: Params) -> float:
    """θ_o of the balance on corner A (COM above the pivot on a level palm).

    Examples
    --------
    >>> round(balance_angle(Params()), 6)
    0.847817
    """
    _check_params(params)
    ax, ay = _pivot_offset(params)
    # the COM, at -(ax, ay) from the pivot, turned straight up
    return math.atan2(-ax, -ay)


def _pivot_offset(params: Params) -> NDArray[np.float64]:
    # corner A's body offset from the COM (the model's corner roles on the roll face)
    return role_corners_body(params, 0.0, face=ROLL_FACE)[0]


def embed(params: Params, x: ArrayLike, x_pivot: float) -> NDArray[np.float64]:
    """The full model state z (12,) of a reduced roll state with corner A at ``x_pivot``.

    Corner A at (x_pivot, w_m) in M and at rest relative to M: q_o = a − R(θ_o) r_A and
    q̇_o = −θ̇_o J R(θ_o) r_A (kinematics of a pinned body).

    Examples
    --------
    >>> from nonprehensile.model.geometry import corner_velocities_palm, corner_gaps
    >>> p = Params()
    >>> z = embed(p, [0.3, 2.0, 0, 0, 0, 0, 0, 0], -0.0255)
    >>> bool(abs(corner_gaps(p, z, face=0)[0]) < 1e-15), bool(np.allclose(corner_velocities_palm(p, z, face=0)[0], 0))
    (True, True)
    """
    _check_params(params)
    x = _vector("x", x, REDUCED_DIM)
    r = rotation(x[R_TH]) @ _pivot_offset(params)
    z = np.zeros(STATE_DIM)
    z[X_O] = float(x_pivot) - r[0]
    z[Y_O] = params.w_m - r[1]
    z[TH_O] = x[R_TH]
    v = -x[R_THD] * (J @ r)
    z[XD_O], z[YD_O], z[THD_O] = v[0], v[1], x[R_THD]
    z[list(_PALM_SLOTS)] = x[R_XM:]
    return z


def reduce(z: ArrayLike) -> NDArray[np.float64]:
    """The reduced roll state of a full state z (drops the pinned object coordinates).

    Examples
    --------
    >>> p = Params(); x = np.arange(8.0) / 10
    >>> bool(np.allclose(reduce(embed(p, x, 0.0)), x))
    True
    """
    z = _vector("z", z, STATE_DIM)
    return np.concatenate([[z[TH_O], z[THD_O]], z[list(_PALM_SLOTS)]])


def reduced_rate(params: Params, x: ArrayLike, u: ArrayLike, x_pivot: float = 0.0) -> NDArray[np.float64]:
    """ẋ of the reduced roll state, from the model's FN derivative at the embedded state."""
    zd = state_derivative(params, embed(params, x, x_pivot), _vector("u", u, INPUT_DIM), "FN", ROLL_FACE)
    return np.concatenate([[zd[TH_O], zd[THD_O]], zd[list(_PALM_SLOTS)]])


@dataclass(frozen=True)
class Linearization:
    """ẋ ≈ A (x − x_eq) + B (u − u_eq) about an equilibrium of the roll (read-only arrays).

    ``z_eq`` is the full equilibrium state, ``x_pivot`` corner A's place on the palm.
    """

    A: NDArray[np.float64]
    B: NDArray[np.float64]
    x_eq: NDArray[np.float64]
    u_eq: NDArray[np.float64]
    z_eq: NDArray[np.float64]
    x_pivot: float

    def __post_init__(self) -> None:
        for name in ("A", "B", "x_eq", "u_eq", "z_eq"):
            a = np.array(getattr(self, name), dtype=float)
            a.setflags(write=False)
            object.__setattr__(self, name, a)


def linearize_roll(params: Params, *, x_pivot: float | None = None, palm_position: ArrayLike = (0.0, 0.0),
                   eps: float = 1e-6) -> Linearization:
    """Linearise FN about the balance by central differences of the model's derivative.

    Parameters
    ----------
    params : Params
    x_pivot : float, optional
        Corner A's x on the palm (default: its x in B, where A starts for a block centred on
        the palm).
    palm_position : (2,)
        The palm's (x_m, y_m) at the equilibrium (the dynamics do not depend on it).
    eps : float
        Difference step (state and input), > 0.

    Examples
    --------
    >>> lin = linearize_roll(Params())
    >>> lin.A.shape, lin.B.shape
    ((8, 8), (8, 3))
    >>> bool(lin.A[R_THD, R_TH] > 0)      # the balance is unstable: tilting accelerates the fall
    True
    """
    _check_params(params)
    if not (isinstance(eps, (int, float)) and math.isfinite(eps) and eps > 0):
        raise ValueError(f"eps: must be a positive finite number (got {eps!r})")
    xp = float(_pivot_offset(params)[0]) if x_pivot is None else float(x_pivot)
    if not math.isfinite(xp):
        raise ValueError(f"x_pivot: must be finite (got {x_pivot!r})")
    pos = _vector("palm_position", palm_position, 2)
    x_eq = np.zeros(REDUCED_DIM)
    x_eq[R_TH] = balance_angle(params)
    x_eq[R_XM], x_eq[R_YM] = pos
    u_eq = np.zeros(INPUT_DIM)
    A = np.empty((REDUCED_DIM, REDUCED_DIM))
    B = np.empty((REDUCED_DIM, INPUT_DIM))
    for j in range(REDUCED_DIM):
        d = np.zeros(REDUCED_DIM)
        d[j] = eps
        A[:, j] = (reduced_rate(params, x_eq + d, u_eq, xp) - reduced_rate(params, x_eq - d, u_eq, xp)) / (2 * eps)
    for j in range(INPUT_DIM):
        d = np.zeros(INPUT_DIM)
        d[j] = eps
        B[:, j] = (reduced_rate(params, x_eq, u_eq + d, xp) - reduced_rate(params, x_eq, u_eq - d, xp)) / (2 * eps)
    return Linearization(A, B, x_eq, u_eq, embed(params, x_eq, xp), xp)
