"""The flat grasp's flow in closed form: the block held rigidly on a palm that accelerates.

In grasp (combination FF) the block lies flat on the palm (θ_o = 0) with its centre of mass
at the constant point ``c = (c_x, c_y) = (x_o, w_m + h)`` of the palm frame M (``h`` the
COM's rest height on face 0), so its
world orientation is Θ = θ_m and its world position ``p = p_m + R(Θ) c``.  Under a constant
palm acceleration ``u = (p̈_m, θ̈_m)`` the palm's motion is quadratic in time and the block
follows it rigidly, so the flow is exact::

    Θ(t) = Θ₀ + Θ̇₀ t + θ̈_m t²/2,   p_m(t) = p_m0 + v_m0 t + p̈_m t²/2,   p(t) = p_m(t) + R(Θ(t)) c

The contact wrench ``(f, N, τ)`` (in B = palm axes, about the COM) that holds the grasp at an
instant follows by Newton–Euler from the block's acceleration ``R(Θ)ᵀ p̈_m + θ̈_m J c − Θ̇² c``
in M (gravity removed), ``τ = I_o θ̈_m``; the corner normals from the wrench balance about the
COM (the thesis's (5.18)/(5.28) with erratum 1 corrected), with face 0's corners A = (a_x, −h)
and B = (b_x, −h) in B (the object's shape; a rectangle's are ``(∓l_o, −w_o)``)::

    N_A = (b_x N + h f − τ) / (b_x − a_x),   N_B = (−a_x N − h f + τ) / (b_x − a_x)

and the grasp holds while ``N_A``, ``N_B`` and the total cone margin ``μ (N_A + N_B) − |f|``
stay above a floor — the FF inequalities of the model's consistency test
(:func:`nonprehensile.model._kernels.margins_into`), whose floor is ``-tolerance``; a planner
passes a positive safety margin instead.  Inversely, :func:`wrench_to_input_into` gives the
palm acceleration that makes the contacts apply a chosen wrench.

States here are the block's world state ``(x, y, θ, ẋ, ẏ, θ̇)`` (layout ``BW_*``); the packed
parameters are the ``GF_*`` vector of :func:`grasp_flow_params`.  The compiled functions are
the one implementation (``inline="always"``, so that a caller's loop hoists what depends on
the start state only); :func:`grasp_flow` and :func:`grasp_input` are their typed Python API,
and ``tests/model/test_grasp_flow.py`` checks them against the model's general contact solve
and an ODE integration of its derivative.

Examples
--------
A block at rest on a level palm that accelerates up at 1 m/s²: after 0.1 s it has risen
5 mm, and each corner carries half of ``m (g + 1)``.

>>> from nonprehensile.model import Params
>>> p = Params()
>>> r = grasp_flow(p, [0.0, p.w_m + p.shape.rest_height(0), 0.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0], 0.1, n_check=2)
>>> round(float(r.state[BW_Y] - (p.w_m + p.shape.rest_height(0))), 12), bool(r.consistent)
(0.005, True)
>>> bool(abs(r.normals[0, 0] - 0.5 * p.m * (p.g + 1.0)) < 1e-12)
True
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from ._kernels import cached_njit
from numpy.typing import NDArray

from nonprehensile import checks

from .layout import (
    BODY_DIM, BW_TH, BW_THD, BW_X, BW_XD, BW_Y, BW_YD, GF_AX, GF_BX, GF_CX, GF_CY, GF_G, GF_H, GF_I,
    GF_M, GF_MU, GF_SIZE, INPUT_DIM, UTH, UX, UY,
)

__all__ = [
    "GRASP_CONE_EDGES", "grasp_flow_params", "cone_edges", "body_wrench", "ff_normals",
    "ff_holds", "wrench_to_input_into", "palm_of_block", "flow_into", "flow_forces_into", "GraspFlow",
    "grasp_flow", "grasp_input",
]

#: Edges of the grasp's composite wrench cone (7.1): corner A's two friction edges, then B's.
GRASP_CONE_EDGES = 4
# components of a body wrench (f, N, τ) in B, as rows of ``cone_edges``
_WF, _WN, _WT = range(3)


# ------------------------------------------------------------------------ compiled functions

@cached_njit
def cone_edges(gp):
    """Composite wrench cone (7.1) of the flat grasp, in B: rows ``(f, N, τ)`` of the four
    unit edge forces (corner A's edges with friction −x and +x, then corner B's)."""
    mu = gp[GF_MU]
    ax = gp[GF_AX]
    bx = gp[GF_BX]
    h = gp[GF_H]
    s = mu / np.sqrt(1.0 + mu * mu)
    c = 1.0 / np.sqrt(1.0 + mu * mu)
    e = np.empty((GRASP_CONE_EDGES, 3))
    # corner A = (a_x, -h): torque = a_x N + h f; edges 0 (f = -s) and 1 (f = +s)
    # corner B = (b_x, -h): torque = b_x N + h f; edges 2 and 3
    for k in range(GRASP_CONE_EDGES):
        f = -s if k % 2 == 0 else s
        x = ax if k < 2 else bx
        e[k, _WF] = f
        e[k, _WN] = c
        e[k, _WT] = x * c + h * f
    return e


@cached_njit(inline="always")
def body_wrench(m, g, cx, cy, ct, st, om, ux, uy, alpha):
    """Contact force ``(f, N)`` in B holding a block of mass ``m`` with its COM at ``(cx, cy)``
    in M, the palm at angle Θ (``ct = cos Θ``, ``st = sin Θ``) turning at ``om``, under palm
    acceleration ``(ux, uy, alpha)`` and gravity ``g`` (the torque is ``I_o alpha``).  Scalars,
    so that a caller's loop reads its parameters once."""
    # the block's acceleration in palm axes: R^T u + α J c - Θ̇² c, then remove gravity
    bx = ct * ux + st * uy
    by = -st * ux + ct * uy
    gx = -st * g  # R^T (0, -g)
    gy = ct * (-g)
    ab_x = bx - alpha * cy - om * om * cx
    ab_y = by + alpha * cx - om * om * cy
    return m * (ab_x - gx), m * (ab_y - gy)


@cached_njit(inline="always")
def ff_normals(ax, bx, h, f, n, tau):
    """Corner normal forces ``(N_A, N_B)`` of the flat grasp (corners ``(ax, -h)`` and
    ``(bx, -h)`` in B) carrying body wrench (f, N, τ)."""
    span = bx - ax
    return (bx * n + h * f - tau) / span, (-ax * n - h * f + tau) / span


@cached_njit(inline="always")
def ff_holds(mu, f, na, nb, floor):
    """The FF inequalities above ``floor``: ``N_A > floor``, ``N_B > floor`` and
    ``|f| < μ (N_A + N_B) − floor``.  Fails only on a value shown to be at or below its
    floor (NaN passes, as in the model's consistency test)."""
    return not (na <= floor or nb <= floor or abs(f) >= mu * (na + nb) - floor)


@cached_njit(inline="always")
def wrench_to_input_into(gp, s, f, n, tau, out):
    """Palm acceleration ``out = (ẍ_m, ÿ_m, θ̈_m)`` that makes the grasp's contacts apply the
    body wrench (f, N, τ) to the block at world state ``s``::

        p̈_m = a − α J R(Θ) c + Θ̇² R(Θ) c,   θ̈_m = α,   a = R(Θ) (f, N) / m + (0, −g),  α = τ / I_o
    """
    m = gp[GF_M]
    th = s[BW_TH]
    om = s[BW_THD]
    ct = np.cos(th)
    st = np.sin(th)
    cx = gp[GF_CX]
    cy = gp[GF_CY]
    ax = (ct * f - st * n) / m
    ay = (st * f + ct * n) / m - gp[GF_G]
    alpha = tau / gp[GF_I]
    rcx = ct * cx - st * cy
    rcy = st * cx + ct * cy
    # a - α J R c + Θ̇² R c,  J (x, y) = (-y, x)
    out[UX] = ax + alpha * rcy + om * om * rcx
    out[UY] = ay - alpha * rcx + om * om * rcy
    out[UTH] = alpha


@cached_njit(inline="always")
def palm_of_block(gp, s):
    """The palm's origin and its velocity ``(x_m, y_m, ẋ_m, ẏ_m)`` in W under the grasped
    block at world state ``s`` (the palm's angle and angular velocity are the block's)::

        p_m = p_o − R(Θ) c,   ṗ_m = ṗ_o + Θ̇ J' R(Θ) c,   J' (x, y) = (y, −x)
    """
    ct = np.cos(s[BW_TH])
    st = np.sin(s[BW_TH])
    rcx = ct * gp[GF_CX] - st * gp[GF_CY]
    rcy = st * gp[GF_CX] + ct * gp[GF_CY]
    om = s[BW_THD]
    return s[BW_X] - rcx, s[BW_Y] - rcy, s[BW_XD] + om * rcy, s[BW_YD] - om * rcx


@cached_njit(inline="always")
def flow_into(gp, s, u, h, n_check, floor, out):
    """The block's world state after ``h`` under palm acceleration ``u`` into ``out``, and
    whether the grasp holds (:func:`ff_holds` above ``floor``) at the ``n_check`` instants
    ``h j / n_check``, ``j = 1 … n_check`` (the end included)."""
    m = gp[GF_M]
    g = gp[GF_G]
    mu = gp[GF_MU]
    ax = gp[GF_AX]
    bx = gp[GF_BX]
    rest = gp[GF_H]
    io = gp[GF_I]
    cx = gp[GF_CX]
    cy = gp[GF_CY]
    th0 = s[BW_TH]
    om0 = s[BW_THD]
    # the palm's origin and its velocity at the start
    pmx, pmy, vmx, vmy = palm_of_block(gp, s)
    alpha = u[UTH]
    tau = io * alpha
    ok = True
    for j in range(1, n_check + 1):
        t = h * j / n_check
        th = th0 + om0 * t + 0.5 * alpha * t * t
        om = om0 + alpha * t
        ct = np.cos(th)
        st = np.sin(th)
        f, n = body_wrench(m, g, cx, cy, ct, st, om, u[UX], u[UY], alpha)
        na, nb = ff_normals(ax, bx, rest, f, n, tau)
        if not ff_holds(mu, f, na, nb, floor):
            ok = False
        if j == n_check:
            rcx = ct * cx - st * cy
            rcy = st * cx + ct * cy
            out[BW_X] = pmx + vmx * t + 0.5 * u[UX] * t * t + rcx
            out[BW_Y] = pmy + vmy * t + 0.5 * u[UY] * t * t + rcy
            out[BW_TH] = th
            out[BW_XD] = vmx + u[UX] * t - om * rcy
            out[BW_YD] = vmy + u[UY] * t + om * rcx
            out[BW_THD] = om
    return ok


@cached_njit
def flow_forces_into(gp, s, u, h, n_check, wrenches, normals):
    """The holding wrench ``(f, N, τ)`` and corner normals ``(N_A, N_B)`` at the instants of
    :func:`flow_into` into rows of ``wrenches`` (n_check, 3) and ``normals`` (n_check, 2)."""
    th0 = s[BW_TH]
    om0 = s[BW_THD]
    alpha = u[UTH]
    tau = gp[GF_I] * alpha
    for j in range(1, n_check + 1):
        t = h * j / n_check
        th = th0 + om0 * t + 0.5 * alpha * t * t
        om = om0 + alpha * t
        f, n = body_wrench(gp[GF_M], gp[GF_G], gp[GF_CX], gp[GF_CY], np.cos(th), np.sin(th), om,
                           u[UX], u[UY], alpha)
        na, nb = ff_normals(gp[GF_AX], gp[GF_BX], gp[GF_H], f, n, tau)
        wrenches[j - 1, _WF] = f
        wrenches[j - 1, _WN] = n
        wrenches[j - 1, _WT] = tau
        normals[j - 1, 0] = na
        normals[j - 1, 1] = nb


@cached_njit
def _flow(gp, s, u, h, n_check, floor, out):
    # a called (not inlined) entry point for the Python API
    return flow_into(gp, s, u, h, n_check, floor, out)


@cached_njit
def _input(gp, s, f, n, tau, out):
    wrench_to_input_into(gp, s, f, n, tau, out)


# ------------------------------------------------------------------------------ Python API

def _check_params(params: Any) -> None:
    from .params import Params

    if not isinstance(params, Params):
        raise ValueError(f"params: expected a nonprehensile.model.Params, got {type(params).__name__}")


def grasp_flow_params(params: Any, x_on_palm: float = 0.0) -> NDArray[np.float64]:
    """The packed vector (layout ``GF_*``, read-only) of the grasp with the block's centre at
    ``x_on_palm`` on the palm.

    Examples
    --------
    >>> from nonprehensile.model import Params
    >>> from nonprehensile.model.layout import GF_CY
    >>> p = Params()
    >>> bool(grasp_flow_params(p)[GF_CY] == p.w_m + p.shape.rest_height(0))
    True
    """
    _check_params(params)
    x = checks.number("x_on_palm", x_on_palm)
    shape = params.shape
    (ax, _), (bx, _) = shape.face_corners(0)
    h = shape.rest_height(0)
    if x + ax < -params.l_m or x + bx > params.l_m:
        raise ValueError(f"x_on_palm: the block must lie on the palm (its flat face's corners within "
                         f"±l_m = {params.l_m:g} of the palm's centre, got {x:g})")
    v = np.empty(GF_SIZE)
    v[GF_M], v[GF_G], v[GF_MU], v[GF_AX], v[GF_BX] = params.m, params.g, params.mu, ax, bx
    v[GF_H], v[GF_I], v[GF_CX], v[GF_CY] = h, shape.inertia, x, params.w_m + h
    v.setflags(write=False)
    return v


@dataclass(frozen=True)
class GraspFlow:
    """The grasp's flow over one interval (arrays read-only).

    Attributes
    ----------
    state : ndarray (6,)
        The block's world state ``(x, y, θ, ẋ, ẏ, θ̇)`` at the end.
    times : ndarray (n_check,)
        The instants checked, ``h j / n_check``.
    wrenches : ndarray (n_check, 3)
        The holding contact wrench ``(f, N, τ)`` in B at each instant.
    normals : ndarray (n_check, 2)
        The corner normal forces ``(N_A, N_B)`` at each instant.
    consistent : bool
        Whether the FF inequalities hold above the floor at every instant.
    """

    state: NDArray[np.float64]
    times: NDArray[np.float64]
    wrenches: NDArray[np.float64]
    normals: NDArray[np.float64]
    consistent: bool


def grasp_flow(params: Any, state: Any, u: Any, h: float, *, x_on_palm: float = 0.0,
               n_check: int = 1, floor: float = 0.0) -> GraspFlow:
    """The block's world state after ``h`` seconds of palm acceleration ``u`` in a flat grasp,
    with the holding wrench and the FF inequalities at ``n_check`` instants.

    Parameters
    ----------
    params : nonprehensile.model.Params
    state : 6 numbers
        The block's world state ``(x, y, θ, ẋ, ẏ, θ̇)`` at the start (θ is the palm's angle).
    u : 3 numbers
        The palm's acceleration ``(ẍ_m, ÿ_m, θ̈_m)`` in W, held over the interval.
    h : float
        The interval (s), ``>= 0``.
    x_on_palm : float
        The block's centre on the palm (``x_o``).
    n_check : int
        Instants ``h j / n_check`` (``j = 1 … n_check``) at which the grasp is checked.
    floor : float
        ``N_A``, ``N_B`` and ``μ (N_A + N_B) − |f|`` must exceed it (N): 0 for the strict
        inequalities, a positive margin for robustness.

    Returns
    -------
    GraspFlow
    """
    gp = grasp_flow_params(params, x_on_palm)
    s = np.ascontiguousarray(checks.vector("state", state, BODY_DIM))
    uu = np.ascontiguousarray(checks.vector("u", u, INPUT_DIM))
    hh = checks.number("h", h, low=0.0, strict=False)
    checks.integer("n_check", n_check, 1, 10**6)
    fl = checks.number("floor", floor)
    out = np.empty(BODY_DIM)
    ok = bool(_flow(gp, s, uu, hh, int(n_check), fl, out))
    wrenches = np.empty((n_check, 3))
    normals = np.empty((n_check, 2))
    flow_forces_into(gp, s, uu, hh, int(n_check), wrenches, normals)
    times = hh * np.arange(1, n_check + 1) / n_check
    for a in (out, times, wrenches, normals):
        a.setflags(write=False)
    return GraspFlow(out, times, wrenches, normals, ok)


def grasp_input(params: Any, state: Any, wrench: Any, *, x_on_palm: float = 0.0) -> NDArray[np.float64]:
    """The palm acceleration ``(ẍ_m, ÿ_m, θ̈_m)`` at which the grasp's contacts apply body
    wrench ``(f, N, τ)`` (in B, about the COM) to the block at world state ``state``.

    Examples
    --------
    Holding the block's weight and nothing else keeps the palm still:

    >>> from nonprehensile.model import Params
    >>> p = Params()
    >>> s = [0.0, p.w_m + p.shape.rest_height(0), 0.0, 0.0, 0.0, 0.0]
    >>> bool(np.allclose(grasp_input(p, s, [0.0, p.m * p.g, 0.0]), 0.0, atol=1e-15))
    True
    """
    gp = grasp_flow_params(params, x_on_palm)
    s = np.ascontiguousarray(checks.vector("state", state, BODY_DIM))
    w = np.ascontiguousarray(checks.vector("wrench", wrench, 3))
    out = np.empty(INPUT_DIM)
    _input(gp, s, w[_WF], w[_WN], w[_WT], out)
    out.setflags(write=False)
    return out
