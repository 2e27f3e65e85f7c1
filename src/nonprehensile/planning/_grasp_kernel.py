"""Compiled (Numba) inner loop of the grasp-mode planner.

Everything here is private: the public entry points are
:class:`nonprehensile.planning.propagators.GraspPropagator` and
:class:`nonprehensile.planning.rrt.RRTPlanner`.  The functions are compiled once and cached on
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

from nonprehensile.planning._tree_kernel import (
    GRID_CELLS,
    draw_sample,
    grid_insert,
    in_bounds,
    in_goal,
    nearest_grid,
    nearest_scaled,
    weighted_l1,
)

#: Nearest-neighbour methods of :func:`grasp_rrt` (all exact, same node returned).
NN_SCAN, NN_KDTREE, NN_GRID = 0, 1, 2


__all__: list[str] = []

# Layout of the ``phys`` vector passed to the kernels.
# 0 m, 1 g, 2 mu, 3 l_o, 4 w_o, 5 I_o, 6 c_x, 7 c_y, 8 margin (relative), 9 theta_o
PHYS_SIZE = 10


@njit(cache=True, fastmath=False)
def cone_edges(phys):
    """Composite wrench cone (7.1) in B: rows (f, N, τ) of the four unit edge forces."""
    mu = phys[2]
    lo = phys[3]
    wo = phys[4]
    s = mu / np.sqrt(1.0 + mu * mu)
    c = 1.0 / np.sqrt(1.0 + mu * mu)
    e = np.empty((4, 3))
    # corner A = (-l_o, -w_o): torque = -l_o N + w_o f
    e[0, 0] = -s
    e[0, 1] = c
    e[0, 2] = -lo * c + wo * (-s)
    e[1, 0] = s
    e[1, 1] = c
    e[1, 2] = -lo * c + wo * s
    # corner B = (l_o, -w_o): torque = l_o N + w_o f
    e[2, 0] = -s
    e[2, 1] = c
    e[2, 2] = lo * c + wo * (-s)
    e[3, 0] = s
    e[3, 1] = c
    e[3, 2] = lo * c + wo * s
    return e


@njit(cache=True)
def wrench_to_input(phys, state, f, n, tau, out):
    """Palm acceleration ``out = (ẍ_m, ÿ_m, θ̈_m)`` realising body wrench (f, N, τ) in grasp."""
    m = phys[0]
    th = state[2]
    om = state[5]
    ct = np.cos(th)
    st = np.sin(th)
    cx = phys[6]
    cy = phys[7]
    ax = (ct * f - st * n) / m
    ay = (st * f + ct * n) / m - phys[1]
    alpha = tau / phys[5]
    rcx = ct * cx - st * cy
    rcy = st * cx + ct * cy
    # a - α J R c + Θ̇² R c,  J (x, y) = (-y, x)
    out[0] = ax + alpha * rcy + om * om * rcx
    out[1] = ay - alpha * rcx + om * om * rcy
    out[2] = alpha


@njit(cache=True)
def step_exact(phys, state, u, dt, n_check, out):
    """Integrate the grasp exactly over ``dt`` with palm input ``u``; return consistency.

    ``out`` receives the object's world state at ``t = dt``.  Returns True when the FF
    inequalities hold (with the relative margin ``phys[8]``) at ``n_check`` instants in
    (0, dt].
    """
    m = phys[0]
    g = phys[1]
    mu = phys[2]
    lo = phys[3]
    wo = phys[4]
    io = phys[5]
    cx = phys[6]
    cy = phys[7]
    margin = phys[8]
    th0 = state[2]
    om0 = state[5]
    c0 = np.cos(th0)
    s0 = np.sin(th0)
    rcx0 = c0 * cx - s0 * cy
    rcy0 = s0 * cx + c0 * cy
    pmx = state[0] - rcx0
    pmy = state[1] - rcy0
    vmx = state[3] + om0 * rcy0
    vmy = state[4] - om0 * rcx0
    alpha = u[2]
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
        ux = ct * u[0] + st * u[1]
        uy = -st * u[0] + ct * u[1]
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
            out[0] = pmx + vmx * t + 0.5 * u[0] * t * t + rcx
            out[1] = pmy + vmy * t + 0.5 * u[1] * t * t + rcy
            out[2] = th
            out[3] = vmx + u[0] * t - om * rcy
            out[4] = vmy + u[1] * t + om * rcx
            out[5] = om
    return ok


# ---------------------------------------------------------------------------------------------
# Nearest neighbours, exact, in the weighted L1 metric (coordinates pre-scaled by the weights).
#
# A balanced, bucketed k-d tree over the first ``n_indexed`` points, rebuilt when the
# un-indexed tail of recently added points exceeds ``max(TAIL_MIN, TAIL_FACTOR * sqrt(n))``;
# a query searches the tree (branch and bound with the incremental L1 distance to the cell)
# and the tail by brute force.  An incremental point k-d tree degenerates on RRT insertion
# order (chains of nearby nodes), so it is not used.

LEAF_SIZE = 12
TAIL_MIN = 256
TAIL_FACTOR = 25.0


@njit(cache=True)
def kd_build(pts, n, perm, kd_lo, kd_hi, kd_axis, kd_split, kd_left, kd_right):
    """Build the tree over points ``0..n-1``; return the number of tree nodes."""
    for i in range(n):
        perm[i] = i
    stack = np.empty((128, 2), np.int64)
    ids = np.empty(128, np.int64)
    top = 0
    stack[0, 0] = 0
    stack[0, 1] = n
    ids[0] = 0
    n_nodes = 1
    dim = pts.shape[1]
    while top >= 0:
        start = stack[top, 0]
        end = stack[top, 1]
        node = ids[top]
        top -= 1
        kd_lo[node] = start
        kd_hi[node] = end
        if end - start <= LEAF_SIZE:
            kd_left[node] = -1
            kd_right[node] = -1
            continue
        best_a = 0
        best_spread = -1.0
        for a in range(dim):
            mn = np.inf
            mx = -np.inf
            for k in range(start, end):
                v = pts[perm[k], a]
                if v < mn:
                    mn = v
                if v > mx:
                    mx = v
            if mx - mn > best_spread:
                best_spread = mx - mn
                best_a = a
        seg = perm[start:end].copy()
        vals = np.empty(end - start)
        for k in range(end - start):
            vals[k] = pts[seg[k], best_a]
        order = np.argsort(vals, kind="mergesort")
        for k in range(end - start):
            perm[start + k] = seg[order[k]]
        mid = (start + end) // 2
        kd_axis[node] = best_a
        kd_split[node] = pts[perm[mid], best_a]
        left = n_nodes
        right = n_nodes + 1
        n_nodes += 2
        kd_left[node] = left
        kd_right[node] = right
        top += 1
        stack[top, 0] = start
        stack[top, 1] = mid
        ids[top] = left
        top += 1
        stack[top, 0] = mid
        stack[top, 1] = end
        ids[top] = right
    return n_nodes


@njit(cache=True)
def kd_query(pts, perm, kd_lo, kd_hi, kd_axis, kd_split, kd_left, kd_right, q, best, bd,
             st_node, st_rd, st_off):
    """Improve ``(best, bd)`` with the nearest indexed point to ``q``; return the pair."""
    dim = pts.shape[1]
    top = 0
    st_node[0] = 0
    st_rd[0] = 0.0
    for k in range(dim):
        st_off[0, k] = 0.0
    off = np.empty(dim)
    while top >= 0:
        node = st_node[top]
        rd = st_rd[top]
        for k in range(dim):
            off[k] = st_off[top, k]
        top -= 1
        if rd > bd:  # a bound equal to the best may still hold a lower-index tie
            continue
        while kd_left[node] >= 0:
            a = kd_axis[node]
            diff = q[a] - kd_split[node]
            if diff < 0.0:
                near = kd_left[node]
                far = kd_right[node]
                diff = -diff
            else:
                near = kd_right[node]
                far = kd_left[node]
            rd_far = rd - off[a] + diff
            if rd_far <= bd:
                top += 1
                st_node[top] = far
                st_rd[top] = rd_far
                for k in range(dim):
                    st_off[top, k] = off[k]
                st_off[top, a] = diff
            node = near
        for k in range(kd_lo[node], kd_hi[node]):
            i = perm[k]
            d = 0.0
            for c in range(dim):
                d += abs(pts[i, c] - q[c])
            if d < bd or (d == bd and i < best):
                bd = d
                best = i
    return best, bd


@njit(cache=True)
def reachable_set(phys, edges, state, coef, dt, out):
    """Reachable-set approximation: the 4 extreme edge inputs at ``coef`` and zero force."""
    u = np.empty(3)
    tmp = np.empty(6)
    for j in range(5):
        if j < 4:
            f = coef * edges[j, 0]
            nn = coef * edges[j, 1]
            tau = coef * edges[j, 2]
        else:
            f = 0.0
            nn = 0.0
            tau = 0.0
        wrench_to_input(phys, state, f, nn, tau, u)
        step_exact(phys, state, u, dt, 1, tmp)
        for i in range(6):
            out[j, i] = tmp[i]


@njit(cache=True)
def grasp_rrt(phys, dt, n_check, coef, n_inputs, bias, wn, lo, hi, goal, tol, max_samples,
              max_iterations, rg, nn_method, rng, nodes, parent, inputs, corner_forces, reach):
    """Run RRT (``rg`` False) or RG-RRT (``rg`` True) in grasp; return counters.

    Arrays ``nodes`` (cap, 6), ``parent`` (cap,), ``inputs`` (cap, 3), ``corner_forces``
    (cap, 4) and ``reach`` (cap, 5, 6) (only used with ``rg``) are preallocated by the caller;
    row 0 of ``nodes`` holds the start.  Nearest neighbours: exact, weighted L1, by an
    incremental k-d tree (``use_kdtree``) or brute force.  Returns ``(n_nodes, iterations,
    goal_index, rg_rejections, inconsistent)`` with ``goal_index = -1`` when unsolved.
    """
    cap = nodes.shape[0]
    edges = cone_edges(phys)
    pts = np.empty((cap, 6))
    n_tree_max = 4 * cap // LEAF_SIZE + 64
    perm = np.empty(cap, np.int64)
    kd_lo = np.empty(n_tree_max, np.int64)
    kd_hi = np.empty(n_tree_max, np.int64)
    kd_axis = np.empty(n_tree_max, np.int64)
    kd_split = np.empty(n_tree_max)
    kd_left = np.empty(n_tree_max, np.int64)
    kd_right = np.empty(n_tree_max, np.int64)
    st_node = np.empty(256, np.int64)
    st_rd = np.empty(256)
    st_off = np.empty((256, 6))
    n_indexed = 0
    use_kdtree = nn_method == NN_KDTREE
    for k in range(6):
        pts[0, k] = nodes[0, k] * wn[k]
    g_lo = np.empty(2)
    g_span = np.empty(2)
    for k in range(2):
        g_lo[k] = lo[k] * wn[k]
        g_span[k] = max((hi[k] - lo[k]) * wn[k], 1e-300)
    k_cells = GRID_CELLS * GRID_CELLS
    head = np.full(k_cells, -1, np.int64)
    nxt = np.full(cap if nn_method == NN_GRID else 1, -1, np.int64)
    bb_lo = np.full((k_cells, 6), np.inf)
    bb_hi = np.full((k_cells, 6), -np.inf)
    if nn_method == NN_GRID:
        grid_insert(pts, 0, g_lo, g_span, head, nxt, bb_lo, bb_hi)
    # the goal sample (drawn with probability ``bias``) needs no search: track its nearest
    goal_near = 0
    goal_d = weighted_l1(nodes[0], goal, wn)
    n = 1
    parent[0] = -1
    reach_row = np.empty((5, 6))
    if rg:
        reachable_set(phys, edges, nodes[0], coef, dt, reach_row)
        reach[0] = reach_row
    if in_goal(nodes[0], goal, tol):
        return n, 0, 0, 0, 0
    q = np.empty(6)
    qs = np.empty(6)
    u = np.empty(3)
    cand = np.empty(6)
    best_state = np.empty(6)
    best_u = np.empty(3)
    best_cf = np.empty(4)
    kk = np.empty(4)
    it = 0
    rejected = 0
    inconsistent = 0
    while n < max_samples and it < max_iterations:
        # 1. sample + nearest (+ RG test): Algorithm 2, lines 2-5
        it += 1
        is_goal = draw_sample(q, rng, bias, goal, lo, hi)
        for i in range(6):
            qs[i] = q[i] * wn[i]
        if is_goal:
            near = goal_near
            dnear = goal_d
        elif use_kdtree:
            near = -1
            dnear = np.inf
            if n_indexed > 0:
                near, dnear = kd_query(pts, perm, kd_lo, kd_hi, kd_axis, kd_split, kd_left,
                                       kd_right, qs, near, dnear, st_node, st_rd, st_off)
            for i in range(n_indexed, n):
                d = 0.0
                for c in range(6):
                    d += abs(pts[i, c] - qs[c])
                if d < dnear or (d == dnear and i < near):
                    dnear = d
                    near = i
        elif nn_method == NN_GRID:
            near, dnear = nearest_grid(pts, qs, g_lo, g_span, head, nxt, bb_lo, bb_hi)
        else:
            near, dnear = nearest_scaled(pts, n, qs)
        if rg:
            accepted = False
            for j in range(5):
                if weighted_l1(reach[near, j], q, wn) < dnear:
                    accepted = True
                    break
            if not accepted:
                rejected += 1
                continue
        # 2. best of n_inputs admissible inputs (Algorithm 3)
        best_d = np.inf
        found = False
        for r in range(n_inputs):
            f = 0.0
            nn = 0.0
            tau = 0.0
            for j in range(4):
                kk[j] = coef * rng.random()
                f += kk[j] * edges[j, 0]
                nn += kk[j] * edges[j, 1]
                tau += kk[j] * edges[j, 2]
            wrench_to_input(phys, nodes[near], f, nn, tau, u)
            if not step_exact(phys, nodes[near], u, dt, n_check, cand):
                inconsistent += 1
                continue
            if not in_bounds(cand, lo, hi):
                continue
            d = weighted_l1(cand, q, wn)
            if d < best_d:
                best_d = d
                found = True
                for i in range(6):
                    best_state[i] = cand[i]
                for i in range(3):
                    best_u[i] = u[i]
                best_cf[0] = (kk[1] - kk[0]) * edges[1, 0]
                best_cf[1] = (kk[0] + kk[1]) * edges[0, 1]
                best_cf[2] = (kk[3] - kk[2]) * edges[3, 0]
                best_cf[3] = (kk[2] + kk[3]) * edges[2, 1]
        if not found:
            continue
        for i in range(6):
            nodes[n, i] = best_state[i]
            pts[n, i] = best_state[i] * wn[i]
        if nn_method == NN_GRID:
            grid_insert(pts, n, g_lo, g_span, head, nxt, bb_lo, bb_hi)
        for i in range(3):
            inputs[n, i] = best_u[i]
        for i in range(4):
            corner_forces[n, i] = best_cf[i]
        parent[n] = near
        dg = weighted_l1(best_state, goal, wn)
        if dg < goal_d:
            goal_d = dg
            goal_near = n
        if rg:
            reachable_set(phys, edges, nodes[n], coef, dt, reach_row)
            reach[n] = reach_row
        n += 1
        if use_kdtree and n - n_indexed > max(TAIL_MIN, TAIL_FACTOR * np.sqrt(n)):
            kd_build(pts, n, perm, kd_lo, kd_hi, kd_axis, kd_split, kd_left, kd_right)
            n_indexed = n
        if in_goal(best_state, goal, tol):
            return n, it, n - 1, rejected, inconsistent
    return n, it, -1, rejected, inconsistent
