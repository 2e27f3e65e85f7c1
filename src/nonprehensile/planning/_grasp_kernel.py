"""Compiled (Numba) inner loop of the grasp-mode planner.

Everything here is private: the public entry point is
:class:`nonprehensile.planning.propagators.GraspPropagator`, whose ``compiled()`` hands the
five protocol functions at the end of this module (``prepare`` … ``forces``) and the packed
arrays ``(phys, edges, ints)`` to the one planner loop (:mod:`._loop`); its Python ``step``,
``propagate`` and ``reachable_set`` call the same functions.  The functions are compiled once and cached on
disk (``cache=True``), so a fresh process pays the compilation only the first time the cache is
built.

Grasp kinematics (derivation, see also ``docs/planning.md``)
------------------------------------------------------------
In grasp (FF) the block lies flat on the palm (θ_o = 0) with its centre of mass at the constant
point ``c = (c_x, c_y) = (x_o, w_m + w_o)`` of the palm frame M, so its world orientation is
Θ = θ_m and its world position is ``p = p_m + R(Θ) c``.  A contact wrench ``(f, N, τ)`` written
in the object frame B (= palm axes) gives, by Newton–Euler about the centre of mass::

    a   = R(Θ) (f, N) / m + (0, -g)          α = τ / I_o

and differentiating ``p = p_m + R c`` twice (``d/dt R = Θ̇ J R``)::

    p̈_m = a - α J R(Θ) c + Θ̇² R(Θ) c        θ̈_m = α

which is the palm acceleration ``u`` that realises the sampled wrench.  With ``u`` held
constant over Δt the palm motion is quadratic and the block follows it rigidly, so the step is
integrated *exactly*:: Θ(t) = Θ₀ + Θ̇₀ t + α t²/2, ``p_m(t) = p_m0 + v_m0 t + u t²/2`` and
``p(t) = p_m(t) + R(Θ(t)) c``.  The contact wrench needed to keep the grasp changes along the
step (the centripetal term turns with Θ̇(t)); it is recomputed at ``n_check`` equally spaced
instants (end point included) and the extension is discarded unless, at every one of them,
both normal forces are positive and the total friction lies in the cone:

    N_A = (l_o N + w_o f - τ) / (2 l_o) > 0,  N_B = (l_o N - w_o f + τ) / (2 l_o) > 0,
    |f| < μ (N_A + N_B)

(the thesis's (5.18)/(5.28) corrected; docs/model.md).  These are exactly the FF consistency conditions of the model.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from nonprehensile.model.layout import (
    CONE_EDGES,
    F_A,
    F_B,
    GP_CX,
    GP_CY,
    GP_COEF,
    GP_DT,
    GP_G,
    GP_I,
    GP_LO,
    GP_M,
    GP_MARGIN,
    GP_MU,
    GP_WO,
    N_A,
    N_B,
    PS_TH,
    PS_THD,
    PS_X,
    PS_XD,
    PS_Y,
    PS_YD,
    UTH,
    UX,
    UY,
    W_F,
    W_N,
    W_TAU,
)

__all__: list[str] = []

# ``ints`` of the packed arrays: the instants checked per step
GI_NCHECK = 0
#: rows of the reachable-set approximation: the four cone edges at ``coef``, and zero force
REACH_ROWS = CONE_EDGES + 1
#: the cone's edges (rows of ``cone_edges``): corner A's with friction -x and +x, then B's
A_MINUS, A_PLUS, B_MINUS, B_PLUS = range(CONE_EDGES)


@njit(cache=True, fastmath=False)
def cone_edges(phys):
    """Composite wrench cone (7.1) in B: rows (f, N, τ) of the four unit edge forces."""
    mu = phys[GP_MU]
    lo = phys[GP_LO]
    wo = phys[GP_WO]
    s = mu / np.sqrt(1.0 + mu * mu)
    c = 1.0 / np.sqrt(1.0 + mu * mu)
    e = np.empty((CONE_EDGES, 3))
    # corner A = (-l_o, -w_o): torque = -l_o N + w_o f; edges 0 (f = -s) and 1 (f = +s)
    # corner B = (l_o, -w_o): torque = l_o N + w_o f; edges 2 and 3
    for k in range(CONE_EDGES):
        f = -s if k % 2 == 0 else s
        x = -lo if k < 2 else lo
        e[k, W_F] = f
        e[k, W_N] = c
        e[k, W_TAU] = x * c + wo * f
    return e


@njit(cache=True, inline="always")
def wrench_to_input(phys, state, f, n, tau, out):
    """Palm acceleration ``out = (ẍ_m, ÿ_m, θ̈_m)`` realising body wrench (f, N, τ) in grasp."""
    m = phys[GP_M]
    th = state[PS_TH]
    om = state[PS_THD]
    ct = np.cos(th)
    st = np.sin(th)
    cx = phys[GP_CX]
    cy = phys[GP_CY]
    ax = (ct * f - st * n) / m
    ay = (st * f + ct * n) / m - phys[GP_G]
    alpha = tau / phys[GP_I]
    rcx = ct * cx - st * cy
    rcy = st * cx + ct * cy
    # a - α J R c + Θ̇² R c,  J (x, y) = (-y, x)
    out[UX] = ax + alpha * rcy + om * om * rcx
    out[UY] = ay - alpha * rcx + om * om * rcy
    out[UTH] = alpha


@njit(cache=True, inline="always")  # inlined into the loop: the node's invariants hoist
def step_exact(phys, state, u, dt, n_check, out):
    """Integrate the grasp exactly over ``dt`` with palm input ``u``; return consistency.

    ``out`` receives the object's world state at ``t = dt``.  Returns True when the FF
    inequalities hold (with the relative margin ``phys[GP_MARGIN]``) at ``n_check`` instants
    in (0, dt].
    """
    m = phys[GP_M]
    g = phys[GP_G]
    mu = phys[GP_MU]
    lo = phys[GP_LO]
    wo = phys[GP_WO]
    io = phys[GP_I]
    cx = phys[GP_CX]
    cy = phys[GP_CY]
    margin = phys[GP_MARGIN]
    th0 = state[PS_TH]
    om0 = state[PS_THD]
    c0 = np.cos(th0)
    s0 = np.sin(th0)
    rcx0 = c0 * cx - s0 * cy
    rcy0 = s0 * cx + c0 * cy
    pmx = state[PS_X] - rcx0
    pmy = state[PS_Y] - rcy0
    vmx = state[PS_XD] + om0 * rcy0
    vmy = state[PS_YD] - om0 * rcx0
    alpha = u[UTH]
    tau = io * alpha
    scale = m * g
    ok = True
    for j in range(1, n_check + 1):
        t = dt * j / n_check
        th = th0 + om0 * t + 0.5 * alpha * t * t
        om = om0 + alpha * t
        ct = np.cos(th)
        st = np.sin(th)
        # object acceleration in palm axes: R^T u + α J c - Θ̇² c, then remove gravity
        ux = ct * u[UX] + st * u[UY]
        uy = -st * u[UX] + ct * u[UY]
        gx = -st * g  # R^T (0, -g)
        gy = ct * (-g)
        ab_x = ux - alpha * cy - om * om * cx
        ab_y = uy + alpha * cx - om * om * cy
        f = m * (ab_x - gx)
        n = m * (ab_y - gy)
        na = (lo * n + wo * f - tau) / (2.0 * lo)
        nb = (lo * n - wo * f + tau) / (2.0 * lo)
        eps = margin * scale
        if na <= eps or nb <= eps or abs(f) >= mu * (na + nb) - eps:
            ok = False
        if j == n_check:
            rcx = ct * cx - st * cy
            rcy = st * cx + ct * cy
            out[PS_X] = pmx + vmx * t + 0.5 * u[UX] * t * t + rcx
            out[PS_Y] = pmy + vmy * t + 0.5 * u[UY] * t * t + rcy
            out[PS_TH] = th
            out[PS_XD] = vmx + u[UX] * t - om * rcy
            out[PS_YD] = vmy + u[UY] * t + om * rcx
            out[PS_THD] = om
    return ok


@njit(cache=True)
def reachable_set(phys, edges, state, coef, dt, out):
    """Reachable-set approximation: the 4 extreme edge inputs at ``coef`` and zero force."""
    u = np.empty(3)
    tmp = np.empty(out.shape[1])
    for j in range(REACH_ROWS):
        if j < CONE_EDGES:
            f = coef * edges[j, W_F]
            nn = coef * edges[j, W_N]
            tau = coef * edges[j, W_TAU]
        else:
            f = 0.0
            nn = 0.0
            tau = 0.0
        wrench_to_input(phys, state, f, nn, tau, u)
        step_exact(phys, state, u, dt, 1, tmp)
        for i in range(out.shape[1]):
            out[j, i] = tmp[i]


# ------------------------------------------------------------------ the propagator protocol
# params = (phys, edges, ints); no scratch.  The per-candidate functions (and the physics they
# call) are inlined into the loop at Numba's level (``inline="always"``): measured, a called
# step cost the grasp loop ~15 % of its speed (the node's cos/sin and the packed values are
# then recomputed for every candidate instead of once per extension).  ``extra`` carries the sampled input's corner
# forces (f_A, N_A, f_B, N_B) in M, read off its cone coefficients.

@njit(cache=True)
def prepare(params, scratch, state):
    """Nothing to prepare per extension in grasp."""
    return True


@njit(cache=True, inline="always")
def sample(params, scratch, state, rng, u, extra):
    """Cone coefficients ``k_j ~ U(0, coef)`` (four draws), their wrench ``Σ k_j C_j`` and
    the palm acceleration realising it; ``extra`` the corner forces."""
    phys = params[0]
    edges = params[1]
    coef = phys[GP_COEF]
    k0 = coef * rng.random()
    k1 = coef * rng.random()
    k2 = coef * rng.random()
    k3 = coef * rng.random()
    e = edges
    f = k0 * e[A_MINUS, W_F] + k1 * e[A_PLUS, W_F] + k2 * e[B_MINUS, W_F] + k3 * e[B_PLUS, W_F]
    nn = k0 * e[A_MINUS, W_N] + k1 * e[A_PLUS, W_N] + k2 * e[B_MINUS, W_N] + k3 * e[B_PLUS, W_N]
    tau = k0 * e[A_MINUS, W_TAU] + k1 * e[A_PLUS, W_TAU] + k2 * e[B_MINUS, W_TAU] + k3 * e[B_PLUS, W_TAU]
    wrench_to_input(phys, state, f, nn, tau, u)
    extra[F_A] = (k1 - k0) * e[A_PLUS, W_F]
    extra[N_A] = (k0 + k1) * e[A_MINUS, W_N]
    extra[F_B] = (k3 - k2) * e[B_PLUS, W_F]
    extra[N_B] = (k2 + k3) * e[B_MINUS, W_N]
    return True


@njit(cache=True, inline="always")
def step(params, scratch, state, u, out):
    """The exact step, FF consistency checked at ``n_check`` instants."""
    phys = params[0]
    return step_exact(phys, state, u, phys[GP_DT], params[2][GI_NCHECK], out)


@njit(cache=True)
def reach(params, scratch, state, rows):
    phys, edges, ints = params
    reachable_set(phys, edges, state, phys[GP_COEF], phys[GP_DT], rows)


@njit(cache=True)
def forces(params, scratch, state, u, extra, out):
    for k in range(out.shape[0]):
        out[k] = extra[k]
