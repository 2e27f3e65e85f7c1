"""Compiled (Numba) inner loop of the grasp-mode planner.

Everything here is private: the public entry point is
:class:`nonprehensile.planning.palm.propagators.GraspPropagator`, whose ``compiled()`` hands the
five protocol functions at the end of this module (``prepare`` … ``forces``) and the packed
arrays ``(phys, edges, ints)`` to the one planner loop (:mod:`._loop`); its Python ``step``,
``propagate`` and ``reachable_set`` call the same functions.  The functions are compiled once and cached on
disk (``cache=True``), so a fresh process pays the compilation only the first time the cache is
built.

The physics is the model's: the closed-form rigid-grasp flow, the holding wrench, the corner
normals, the FF inequalities, the composite wrench cone and the wrench → palm-acceleration map
are :mod:`nonprehensile.model.grasp_flow` (derivation there and in ``docs/planning.md``).  What
is the planner's here is the sampling of contact wrenches in the cone, the safety margin of the
FF test (``GP_MARGIN``, relative to m g: the floor that :func:`~nonprehensile.model.grasp_flow.
ff_holds` is given) and the number of instants checked per step.  The packed vector ``phys``
(``GP_*``) starts with the model's grasp-flow vector (``GF_*``), so it is handed to the model's
functions as it is; the planning state is the block's world state, in the model's ``BW_*``
order.
"""

from __future__ import annotations

import numpy as np

import nonprehensile.model.grasp_flow as _gf
from nonprehensile.model._kernels import cached_njit
from nonprehensile.model.layout import (
    BW_TH,
    BW_THD,
    BW_X,
    BW_XD,
    BW_Y,
    BW_YD,
    F_A,
    F_B,
    GF_AX,
    GF_BX,
    GF_CX,
    GF_CY,
    GF_G,
    GF_H,
    GF_I,
    GF_M,
    GF_MU,
    GF_SIZE,
    INPUT_DIM,
    N_A,
    N_B,
    UTH,
    UX,
    UY,
)
from nonprehensile.planning.palm._palm_limits import palm_within
from nonprehensile.planning.palm.layout import (
    CONE_EDGES,
    GP_AX,
    GP_BX,
    GP_COEF,
    GP_CX,
    GP_CY,
    GP_DT,
    GP_G,
    GP_H,
    GP_I,
    GP_LIMITS,
    GP_M,
    GP_MARGIN,
    GP_MU,
    W_F,
    W_N,
    W_TAU,
)
from nonprehensile.planning.search.layout import PS_TH, PS_THD, PS_X, PS_XD, PS_Y, PS_YD

# the model's functions read ``phys`` and the planning state in their own layouts
if ((GP_M, GP_G, GP_MU, GP_AX, GP_BX, GP_H, GP_I, GP_CX, GP_CY)
        != (GF_M, GF_G, GF_MU, GF_AX, GF_BX, GF_H, GF_I, GF_CX, GF_CY)
        or GP_MARGIN < GF_SIZE or (PS_X, PS_Y, PS_TH, PS_XD, PS_YD, PS_THD) != (BW_X, BW_Y, BW_TH, BW_XD, BW_YD, BW_THD)
        or CONE_EDGES != _gf.GRASP_CONE_EDGES):
    raise ImportError("planning._grasp_kernel: the GP_* / PS_* layouts no longer extend the model's GF_* / BW_*")

__all__: list[str] = []

# ``ints`` of the packed arrays: the instants checked per step
GI_NCHECK = 0
#: rows of the reachable-set approximation: the four cone edges at ``coef``, and zero force
REACH_ROWS = CONE_EDGES + 1
#: the cone's edges (rows of ``cone_edges``): corner A's with friction -x and +x, then B's
A_MINUS, A_PLUS, B_MINUS, B_PLUS = range(CONE_EDGES)


def cone_edges(phys):
    """Composite wrench cone (7.1) in B: rows (f, N, τ) of the four unit edge forces (the
    model's :func:`nonprehensile.model.grasp_flow.cone_edges`)."""
    return _gf.cone_edges(phys)


@cached_njit(inline="always")
def wrench_to_input(phys, state, f, n, tau, out):
    """Palm acceleration ``out = (ẍ_m, ÿ_m, θ̈_m)`` realising body wrench (f, N, τ) in grasp."""
    _gf.wrench_to_input_into(phys, state, f, n, tau, out)


@cached_njit(inline="always")  # inlined into the loop: the node's invariants hoist
def step_exact(phys, state, u, dt, n_check, out):
    """The model's exact grasp flow over ``dt`` with palm input ``u``; return consistency.

    ``out`` receives the object's world state at ``t = dt``.  Returns True when the FF
    inequalities hold with the safety margin ``phys[GP_MARGIN]`` (relative to m g) at
    ``n_check`` instants in (0, dt] and the palm stays within its limits (``GP_LIMITS``).
    """
    floor = phys[GP_MARGIN] * (phys[GP_M] * phys[GP_G])
    if not _gf.flow_into(phys, state, u, dt, n_check, floor, out):
        return False
    # the palm's limits at the step's end (its start was the previous step's end): under a
    # constant acceleration the palm's velocity is affine in t, so its norm peaks at an end
    x, y, vx, vy = _gf.palm_of_block(phys, out)
    return palm_within(phys, GP_LIMITS, x, y, out[BW_TH], vx, vy, out[BW_THD], u[UX], u[UY], u[UTH])


@cached_njit
def reachable_set(phys, edges, state, coef, dt, out):
    """Reachable-set approximation: the 4 extreme edge inputs at ``coef`` and zero force."""
    u = np.empty(INPUT_DIM)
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

@cached_njit
def prepare(params, scratch, state):
    """Nothing to prepare per extension in grasp."""
    return True


@cached_njit(inline="always")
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


@cached_njit(inline="always")
def step(params, scratch, state, u, out):
    """The exact step, FF consistency checked at ``n_check`` instants."""
    phys = params[0]
    return step_exact(phys, state, u, phys[GP_DT], params[2][GI_NCHECK], out)


@cached_njit
def reach(params, scratch, state, rows):
    phys, edges, ints = params
    reachable_set(phys, edges, state, phys[GP_COEF], phys[GP_DT], rows)


@cached_njit
def forces(params, scratch, state, u, extra, out):
    for k in range(out.shape[0]):
        out[k] = extra[k]
