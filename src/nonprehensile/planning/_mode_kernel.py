"""Compiled (Numba, ``cache=True``) planner loop of the non-grasp modes.

One contact combination (slide LL/RR, roll FN/NF, slide-roll LN/NL/RN/NR, flight NN) on one
face, with the model's own compiled contact solve (:mod:`nonprehensile.model._kernels`).

Inputs.  The contact forces of a combination are affine in the palm acceleration u at a
fixed state: ``F(u) = A u + b`` (the per-corner forces ``(f_A, N_A, f_B, N_B)``; ``A`` and
``b`` are read off four solves).  An input is drawn as the thesis does (docs/planning.md): the
*independent* force parameters of the combination — cone coefficients ``k1, k2 ~ U(0, coef)``
of a fixed corner, ``(f, N) = ((k2 − k1) sin σ, (k1 + k2) cos σ)``, the normal force
``N ~ U(0, coef)`` of a sliding corner (its friction is ``±μN``) — and a palm acceleration
``u_box`` uniform in ``center ± bounds``; ``u`` is the smallest correction of ``u_box`` that
produces the sampled forces, ``u = u_box − Pᵀ(PPᵀ)⁻¹(P u_box + b_P − F*)`` (P: the rows of A
of the parameters).  Flight has no force: ``u = u_box``.

Extension.  RK4 over Δt in ``n_sub`` substeps of the combination's compiled
``state_derivative``; the combination must pass the model's consistency test (``_consistent``
of ``model/_kernels.py``, i.e. ``contact_dynamics(...).consistent``) *and* strict margins at
the start of the step and at the end of every substep, else the extension is dropped:

* normal force of every contact corner ``N ≥ n_min``; fixed corner ``μN − |f| ≥ n_min``;
* sliding corner: slip speed in the friction's direction ``≥ v_min`` (no stick);
* free corner: gap ``≥ gap_min`` (no impact);
* one-point contact: ``π/2 − |θ_o − kπ/2| ≥ flip_min`` (no flip);
* contact corners ``≥ palm_min`` from the palm's ends.

So every guard of the combination stays strictly positive and the forward simulator, fed the
same piecewise-constant u, cannot switch combination at a step boundary.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from nonprehensile.model import _kernels as K
from nonprehensile.planning._tree_kernel import draw_sample, in_goal, nearest_weighted, weighted_l1

_SOL = K._SOL
LETTERS = K.LETTERS
NN_ID = K.NN_ID

# margins layout
M_NMIN, M_VMIN, M_GAP, M_FLIP, M_PALM = range(5)


@njit(cache=True)
def n_params(comb):
    n = 0
    for i in range(2):
        c = LETTERS[comb, i]
        if c == 1:
            n += 2
        elif c >= 2:
            n += 1
    return n


@njit(cache=True)
def check(pk, z, u, comb, face, mg, ws):
    """The model's consistency test plus the strict margins (module docstring)."""
    for i in range(12):
        if not math.isfinite(z[i]):
            return False
    K.common_into(pk, z, u, face, ws)
    if not K._consistent(ws, comb, ws):
        return False
    mu = pk[1]
    l_m = pk[5]
    ncontact = 0
    for i in range(2):
        c = LETTERS[comb, i]
        if c == 0:
            if ws[11 + i] < mg[M_GAP]:
                return False
            continue
        ncontact += 1
        f = ws[_SOL + 3 + 2 * i]
        N = ws[_SOL + 4 + 2 * i]
        if N < mg[M_NMIN]:
            return False
        if c == 1:
            if mu * N - abs(f) < mg[M_NMIN]:
                return False
        else:
            v = ws[13 + 2 * i]
            if c == 2 and -v < mg[M_VMIN]:
                return False
            if c == 3 and v < mg[M_VMIN]:
                return False
        if l_m - abs(z[0] + ws[6 + 2 * i]) < mg[M_PALM]:
            return False
    if ncontact == 1:
        if 0.5 * math.pi - abs(z[2] - face * 0.5 * math.pi) < mg[M_FLIP]:
            return False
    return True


@njit(cache=True)
def forces_at(pk, z, u, comb, face, ws, out):
    """Per-corner forces (f_A, N_A, f_B, N_B) of the combination at (z, u); False if singular."""
    K.common_into(pk, z, u, face, ws)
    if not K.solve(comb, ws):
        return False
    for k in range(4):
        out[k] = ws[_SOL + 3 + k]
    return True


@njit(cache=True)
def force_map(pk, z, comb, face, ws, A, b):
    """F(u) = A u + b at state z (A (4, 3), b (4,)); False if singular."""
    u = np.zeros(3)
    tmp = np.empty(4)
    if not forces_at(pk, z, u, comb, face, ws, b):
        return False
    for j in range(3):
        u[:] = 0.0
        u[j] = 1.0
        if not forces_at(pk, z, u, comb, face, ws, tmp):
            return False
        for k in range(4):
            A[k, j] = tmp[k] - b[k]
    return True


@njit(cache=True)
def param_targets(comb, mu, p, rows, tgt):
    """Force-parameter vector p (n,) -> constrained rows of F and their target values."""
    s = math.sin(math.atan(mu))
    c = math.cos(math.atan(mu))
    n = 0
    k = 0
    for i in range(2):
        letter = LETTERS[comb, i]
        if letter == 1:
            k1, k2 = p[k], p[k + 1]
            rows[n] = 2 * i
            tgt[n] = (k2 - k1) * s
            rows[n + 1] = 2 * i + 1
            tgt[n + 1] = (k1 + k2) * c
            n += 2
            k += 2
        elif letter >= 2:
            rows[n] = 2 * i + 1
            tgt[n] = p[k]
            n += 1
            k += 1
    return n


@njit(cache=True)
def input_for(A, b, ub, rows, tgt, n, u):
    """Smallest correction of ub giving F[rows] = tgt; False when degenerate."""
    for j in range(3):
        u[j] = ub[j]
    if n == 0:
        return True
    M = np.zeros((n, n))
    e = np.empty(n)
    for r in range(n):
        acc = b[rows[r]] - tgt[r]
        for j in range(3):
            acc += A[rows[r], j] * ub[j]
        e[r] = acc
        for q in range(n):
            s = 0.0
            for j in range(3):
                s += A[rows[r], j] * A[rows[q], j]
            M[r, q] = s
    # Gauss elimination with partial pivoting (n <= 3)
    big = 0.0
    for r in range(n):
        big = max(big, abs(M[r, r]))
    if big == 0.0:
        return False
    for k in range(n):
        p = k
        for r in range(k + 1, n):
            if abs(M[r, k]) > abs(M[p, k]):
                p = r
        if abs(M[p, k]) <= 1e-12 * big:
            return False
        if p != k:
            for c in range(n):
                t = M[k, c]
                M[k, c] = M[p, c]
                M[p, c] = t
            t = e[k]
            e[k] = e[p]
            e[p] = t
        for r in range(k + 1, n):
            f = M[r, k] / M[k, k]
            for c in range(k, n):
                M[r, c] -= f * M[k, c]
            e[r] -= f * e[k]
    y = np.empty(n)
    for k in range(n - 1, -1, -1):
        acc = e[k]
        for c in range(k + 1, n):
            acc -= M[k, c] * y[c]
        y[k] = acc / M[k, k]
    for r in range(n):
        for j in range(3):
            u[j] -= A[rows[r], j] * y[r]
    return True


@njit(cache=True)
def step(pk, z, u, comb, face, dt, n_sub, mg, ws, out, do_check):
    """RK4 over dt in n_sub substeps; checked at the start and after every substep."""
    if do_check and not check(pk, z, u, comb, face, mg, ws):
        return False
    h = dt / n_sub
    k1 = np.empty(12)
    k2 = np.empty(12)
    k3 = np.empty(12)
    k4 = np.empty(12)
    y = np.empty(12)
    for i in range(12):
        out[i] = z[i]
    for _ in range(n_sub):
        K.derivative_into(pk, out, u, comb, face, k1, ws)
        for i in range(12):
            y[i] = out[i] + 0.5 * h * k1[i]
        K.derivative_into(pk, y, u, comb, face, k2, ws)
        for i in range(12):
            y[i] = out[i] + 0.5 * h * k2[i]
        K.derivative_into(pk, y, u, comb, face, k3, ws)
        for i in range(12):
            y[i] = out[i] + h * k3[i]
        K.derivative_into(pk, y, u, comb, face, k4, ws)
        for i in range(12):
            out[i] = out[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        if do_check:
            if not check(pk, out, u, comb, face, mg, ws):
                return False
        else:
            for i in range(12):
                if not math.isfinite(out[i]):
                    return False
    return True


@njit(cache=True)
def sample_input(pk, z, comb, face, A, b, center, bounds, coef, rng, p, rows, tgt, ub, u):
    for j in range(3):
        ub[j] = center[j] + bounds[j] * (2.0 * rng.random() - 1.0)
    npar = n_params(comb)
    for k in range(npar):
        p[k] = coef * rng.random()
    n = param_targets(comb, pk[1], p, rows, tgt)
    return input_for(A, b, ub, rows, tgt, n, u)


@njit(cache=True)
def reach_inputs(comb, mu, A, b, center, bounds, coef, us):
    """Inputs of the reachable-set approximation R(z): force parameters at their extremes
    (each at 0 / coef, the others at coef/2) with u_box = centre, and the box's six axis
    extremes with the forces at coef/2; plus the centre.  Returns the count."""
    npar = n_params(comb)
    p = np.full(4, 0.5 * coef)
    rows = np.empty(4, np.int64)
    tgt = np.empty(4)
    ub = np.empty(3)
    u = np.empty(3)
    cnt = 0
    for k in range(-1, npar):
        for side in range(2):
            if k < 0 and side == 1:
                continue
            for q in range(4):
                p[q] = 0.5 * coef
            if k >= 0:
                p[k] = coef if side == 1 else 0.0
            n = param_targets(comb, mu, p, rows, tgt)
            if input_for(A, b, center, rows, tgt, n, u):
                us[cnt] = u
                cnt += 1
    for q in range(4):
        p[q] = 0.5 * coef
    n = param_targets(comb, mu, p, rows, tgt)
    for j in range(3):
        for side in range(2):
            for q in range(3):
                ub[q] = center[q]
            ub[j] += bounds[j] if side == 1 else -bounds[j]
            if input_for(A, b, ub, rows, tgt, n, u):
                us[cnt] = u
                cnt += 1
    return cnt


@njit(cache=True)
def _reach(pk, z, comb, face, dt, n_sub, mg, ws, center, bounds, coef, A, b, us, out):
    """R(z) states (planning part) into out (R, 6); rows beyond the count are NaN."""
    out[:] = np.nan
    if not force_map(pk, z, comb, face, ws, A, b):
        return
    cnt = reach_inputs(comb, pk[1], A, b, center, bounds, coef, us)
    zn = np.empty(12)
    for r in range(cnt):
        if step(pk, z, us[r], comb, face, dt, n_sub, mg, ws, zn, False):
            for i in range(6):
                out[r, i] = zn[i]


R_MAX = 15


@njit(cache=True)
def reachable_set(pk, z, comb, face, dt, n_sub, mg, center, bounds, coef):
    ws = K.make_ws()
    A = np.zeros((4, 3))
    b = np.zeros(4)
    us = np.zeros((R_MAX, 3))
    out = np.empty((R_MAX, 6))
    _reach(pk, z, comb, face, dt, n_sub, mg, ws, center, bounds, coef, A, b, us, out)
    return out


@njit(cache=True)
def mode_rrt(pk, comb, face, dt, n_sub, mg, center, bounds, coef, n_inputs, bias, wn, lo, hi,
             goal, tol, max_iterations, rg, rng, Z, parent, inputs, forces):
    """RRT / RG-RRT in one non-grasp combination.  Z (cap, 12) row 0 = start; fills Z, parent,
    inputs (the u of the step into each node), forces (at the step's start).  Returns
    (n_nodes, iterations, goal_index, rg_rejections, inconsistent)."""
    cap = Z.shape[0]
    ws = K.make_ws()
    A = np.zeros((4, 3))
    b = np.zeros(4)
    us = np.zeros((R_MAX, 3))
    reach = np.empty((cap if rg else 1, R_MAX, 6))
    S = np.empty((cap, 6))
    for i in range(6):
        S[0, i] = Z[0, i]
    parent[0] = -1
    n = 1
    if in_goal(S[0], goal, tol):
        return n, 0, 0, 0, 0
    if rg:
        _reach(pk, Z[0], comb, face, dt, n_sub, mg, ws, center, bounds, coef, A, b, us, reach[0])
    goal_near = 0
    goal_d = weighted_l1(S[0], goal, wn)
    q = np.empty(6)
    p = np.empty(4)
    rows = np.empty(4, np.int64)
    tgt = np.empty(4)
    ub = np.empty(3)
    u = np.empty(3)
    zn = np.empty(12)
    best_z = np.empty(12)
    best_u = np.empty(3)
    it = 0
    rejected = 0
    inconsistent = 0
    while n < cap and it < max_iterations:
        it += 1
        if draw_sample(q, rng, bias, goal, lo, hi):
            near = goal_near
            dnear = goal_d
        else:
            near, dnear = nearest_weighted(S, n, q, wn)
        if rg:
            closer = False
            for r in range(R_MAX):
                if math.isfinite(reach[near, r, 0]) and weighted_l1(reach[near, r], q, wn) < dnear:
                    closer = True
                    break
            if not closer:
                rejected += 1
                continue
        zc = Z[near]
        if not force_map(pk, zc, comb, face, ws, A, b):
            inconsistent += n_inputs
            continue
        bd = np.inf
        for k in range(n_inputs):
            if not sample_input(pk, zc, comb, face, A, b, center, bounds, coef, rng, p, rows, tgt, ub, u):
                inconsistent += 1
                continue
            if not step(pk, zc, u, comb, face, dt, n_sub, mg, ws, zn, True):
                inconsistent += 1
                continue
            inside = True
            for i in range(6):
                if zn[i] < lo[i] or zn[i] > hi[i]:
                    inside = False
            if not inside:
                inconsistent += 1
                continue
            d = weighted_l1(zn, q, wn)
            if d < bd:
                bd = d
                best_z[:] = zn
                best_u[:] = u
        if bd == np.inf:
            continue
        Z[n] = best_z
        inputs[n] = best_u
        parent[n] = near
        K.common_into(pk, zc, best_u, face, ws)
        K.solve(comb, ws)
        for k in range(4):
            forces[n, k] = ws[_SOL + 3 + k]
        for i in range(6):
            S[n, i] = best_z[i]
        if rg:
            _reach(pk, best_z, comb, face, dt, n_sub, mg, ws, center, bounds, coef, A, b, us, reach[n])
        dg = weighted_l1(S[n], goal, wn)
        if dg < goal_d:
            goal_d = dg
            goal_near = n
        n += 1
        if in_goal(S[n - 1], goal, tol):
            return n, it, n - 1, rejected, inconsistent
    return n, it, -1, rejected, inconsistent
