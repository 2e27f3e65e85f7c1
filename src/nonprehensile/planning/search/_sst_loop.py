"""The compiled SST loop (Stable Sparse RRT; Li, Littlefield & Bekris, IJRR 2016): anytime,
asymptotically near-optimal, for any propagator.

:func:`_grow_sst` uses the propagator's ``prepare``, ``sample``, ``step`` and ``forces`` (as the
tree loop of :mod:`._loop`) and its ``margin`` (the step's smallest contact margin, for the
robustness cost; :func:`._cost_kernel.no_margin` for a system without contacts), and
:func:`._cost_kernel.step_terms` for an edge's cost.  Each iteration:

1. draw a sample ``q`` (the goal's target with probability ``bias``);
2. *best near*: of the active nodes within ``δ_BN`` of ``q`` the one with the least
   cost-to-come, or the nearest active node when none is that near;
3. extend it by one step Δt with the best of ``inputs`` admissible inputs (the one ending
   closest to ``q``; one input: a random control, as in the paper);
4. a new state in the goal ends a solution: kept when its cost beats the best so far (the old
   best is released and pruned);
5. otherwise its nearest *witness* ``w`` (a state the tree has kept a representative near):
   a new witness when none lies within ``δ_s``; the new node is kept only when it beats the
   cost of ``w``'s representative, which it replaces (that one turns inactive);
6. an inactive leaf is freed, and its parent after it while the parent becomes one (pruning).

Freed slots are reused (a stack), so the tree stays as large as its live nodes; the active
nodes are exactly the witnesses' representatives, kept in witness order beside the witnesses
(``rpts``, ``rcost``) so both nearest searches are one contiguous scan each: O(witnesses) a
query, measured faster than keeping a grid up to date under removals at the sizes SST keeps
(``benchmarks/bench_sst.py``).  The loop's state lives in arrays the caller owns and it runs in
chunks that resume exactly (as the tree loop); the best cost is recorded each time it improves
(iteration, cost): the anytime curve.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from nonprehensile.model._kernels import cached_njit
from nonprehensile.planning.search import _loop
from nonprehensile.planning.search import goals as _goals
from nonprehensile.planning.search._cost_kernel import TERMS, step_terms
from nonprehensile.planning.search._tree_kernel import (
    GRID_CELLS,
    draw_sample,
    grid_cell,
    grid_insert,
    in_bounds,
    nearest_grid,
    weighted_l1,
)
from nonprehensile.planning.search.layout import PS_X, PS_Y

__all__ = ["specialise_sst", "CONFIG", "COUNTERS", "REALS", "FREE", "ACTIVE", "INACTIVE", "GOAL"]

# node status
FREE, ACTIVE, INACTIVE, GOAL = 0, 1, 2, 3
# ``config`` (int64)
CF_INPUTS, CF_MAX_IT, CF_COUNT_OOB, CF_HAS_TARGET, CF_STEPS = range(5)
CONFIG = 5
# ``counters`` (int64): fresh slots used, iterations, the best goal node (-1), samples whose
# extension failed, inconsistent inputs, witnesses, free-stack top, started, anytime entries,
# live nodes, whether the arrays ran out, nodes pruned, steps tried
(C_FRESH, C_IT, C_BEST, C_DEAD_END, C_INCONSISTENT, C_WIT, C_FREE_TOP, C_STARTED, C_HIST, C_LIVE, C_FULL,
 C_PRUNED, C_PROPAGATIONS) = range(13)
COUNTERS = 13
# ``reals`` (float64): goal bias, δ_BN, δ_s, Δt, the objective's weights of the four terms,
# the best cost (state)
R_BIAS, R_DBN, R_DS, R_DT, R_OBJ, R_BEST = 0, 1, 2, 3, 4, 8
REALS = 9
# ``space`` rows: as the tree loop's
SP_WN, SP_LO, SP_HI = _loop.SP_WN, _loop.SP_LO, _loop.SP_HI

@cached_njit
def best_near(wit, rpts, rcost, q, dbn, ds, g_lo, g_span, head, nxt, bb_lo, bb_hi):
    """The witness whose representative SST extends for sample ``q`` (scaled coordinates):
    of the representatives within ``dbn`` of ``q`` the one of least cost, else the nearest
    (ties: the lowest witness index).

    The witnesses are in a grid over (x, y) (:func:`~._tree_kernel.grid_insert`); a
    representative lies within ``ds`` of its witness, so a cell or a ring of cells is searched
    only while it may hold one within ``max(dbn, nearest so far)``: the same answer as a scan
    of every representative (``tests/planning/test_sst.py``).
    """
    cells = GRID_CELLS
    dim = wit.shape[1]
    h = min(g_span[PS_X], g_span[PS_Y]) / cells
    cx = grid_cell(q[PS_X], g_lo[PS_X], g_span[PS_X], cells)
    cy = grid_cell(q[PS_Y], g_lo[PS_Y], g_span[PS_Y], cells)
    pick = -1
    pick_c = math.inf
    near = -1
    near_d = math.inf
    for ring in range(cells):
        reach = max(dbn, near_d)
        if near >= 0 and (ring - 1) * h - ds > reach:
            break  # every witness here or beyond is > (ring − 1)·h away, its representative > reach
        x0, x1, y0, y1 = cx - ring, cx + ring, cy - ring, cy + ring
        for gx in range(max(x0, 0), min(x1, cells - 1) + 1):
            step = 1 if (gx == x0 or gx == x1) else y1 - y0
            gy = y0
            while gy <= y1:
                if 0 <= gy < cells:
                    k = gx * cells + gy
                    i = head[k]
                    if i >= 0:
                        lb = 0.0
                        for c in range(dim):
                            if q[c] < bb_lo[k, c]:
                                lb += bb_lo[k, c] - q[c]
                            elif q[c] > bb_hi[k, c]:
                                lb += q[c] - bb_hi[k, c]
                        if lb - ds <= max(dbn, near_d):
                            while i >= 0:
                                d = 0.0
                                for c in range(dim):
                                    d += abs(rpts[i, c] - q[c])
                                if d < near_d or (d == near_d and i < near):
                                    near_d = d
                                    near = i
                                if d <= dbn and (rcost[i] < pick_c or (rcost[i] == pick_c and i < pick)):
                                    pick_c = rcost[i]
                                    pick = i
                                i = nxt[i]
                gy += step
    return pick if pick >= 0 else near


_prepare: Any = None
_sample: Any = None
_step: Any = None
_forces: Any = None
_margin: Any = None


def _grow_sst(params, scratch, mparams, config, counters, reals, space, uw, target, goal, rng, nodes, parent,
              inputs, forces, cost, status, children, free, wit, wrep, rpts, rcost, grid, hist_it, hist_cost,
              it_stop):
    """Run SST iterations until ``it_stop``, the iteration cap or the arrays' end (module
    docstring); the state is in the arrays.  An iteration starts only when the arrays can
    take its extension (``C_FULL`` set otherwise, before any draw): the caller enlarges them
    and resumes, and the run is the same as with large arrays from the start."""
    cap = nodes.shape[0]
    wcap = wit.shape[0]
    wn = space[SP_WN]
    lo = space[SP_LO]
    hi = space[SP_HI]
    dim = wn.shape[0]
    d_state = nodes.shape[1]
    n_u = inputs.shape[1]
    n_inputs = config[CF_INPUTS]
    n_steps = config[CF_STEPS]
    count_oob = config[CF_COUNT_OOB] != 0
    has_target = config[CF_HAS_TARGET] != 0
    max_it = config[CF_MAX_IT]
    bias = reals[R_BIAS]
    dbn = reals[R_DBN]
    ds = reals[R_DS]
    dt = reals[R_DT]
    obj = reals[R_OBJ:R_OBJ + TERMS]
    g_lo, g_span, head, nxt, bb_lo, bb_hi = grid
    if counters[C_STARTED] == 0:
        counters[C_STARTED] = 1
        counters[C_FRESH] = 1
        counters[C_LIVE] = 1
        counters[C_BEST] = -1
        parent[0] = -1
        cost[0] = 0.0
        status[0] = ACTIVE
        children[0] = 0
        for k in range(dim):
            wit[0, k] = nodes[0, k] * wn[k]
            rpts[0, k] = wit[0, k]
        wrep[0] = 0
        rcost[0] = 0.0
        counters[C_WIT] = 1
        for k in range(2):
            g_lo[k] = lo[k] * wn[k]
            g_span[k] = max((hi[k] - lo[k]) * wn[k], 1e-300)
        grid_insert(wit, 0, g_lo, g_span, head, nxt, bb_lo, bb_hi)
        reals[R_BEST] = math.inf
    counters[C_FULL] = 0
    it = counters[C_IT]
    n_wit = counters[C_WIT]
    q = np.empty(dim)
    qs = np.empty(dim)
    cs = np.empty(dim)
    cand = np.empty(d_state)
    u = np.empty(n_u)
    extra = np.empty(max(forces.shape[1], 4))
    best_extra = np.empty(extra.shape[0])
    terms = np.empty(TERMS)
    # the extension's steps, before they are kept: states, inputs, records, costs
    ch_state = np.empty((n_steps, d_state))
    ch_u = np.empty((n_steps, n_u))
    ch_rec = np.empty((n_steps, forces.shape[1]))
    ch_cost = np.empty(n_steps)
    while it < max_it and it < it_stop:
        if cap - counters[C_FRESH] + counters[C_FREE_TOP] < n_steps or n_wit >= wcap:
            counters[C_FULL] = 1
            break
        it += 1
        if has_target:
            draw_sample(q, rng, bias, target, lo, hi)
        else:
            for i in range(dim):
                q[i] = lo[i] + (hi[i] - lo[i]) * rng.random()
        for i in range(dim):
            qs[i] = q[i] * wn[i]
        # 2. best near: the least cost within δ_BN, else the nearest
        pick = best_near(wit, rpts, rcost, qs, dbn, ds, g_lo, g_span, head, nxt, bb_lo, bb_hi)
        sel = wrep[pick]
        # 3. the extension: k steps of Δt (k drawn in [1, n_steps]), each the best of
        # n_inputs inputs towards q; it ends early at a step no input survives, or in the goal
        k_steps = 1 + int(rng.random() * n_steps) if n_steps > 1 else 1
        m = 0
        in_goal = False
        c_run = cost[sel]
        u_prev_row = sel
        for _ in range(k_steps):
            zc = nodes[sel] if m == 0 else ch_state[m - 1]
            if not _prepare(params, scratch, zc):
                counters[C_INCONSISTENT] += n_inputs
                break
            best_d = math.inf
            counters[C_PROPAGATIONS] += n_inputs
            for _ in range(n_inputs):
                if not _sample(params, scratch, zc, rng, u, extra):
                    counters[C_INCONSISTENT] += 1
                    continue
                if not _step(params, scratch, zc, u, cand):
                    counters[C_INCONSISTENT] += 1
                    continue
                if not in_bounds(cand, lo, hi):
                    if count_oob:
                        counters[C_INCONSISTENT] += 1
                    continue
                d = weighted_l1(cand, q, wn) if n_inputs > 1 else 0.0
                if d < best_d:
                    best_d = d
                    for i in range(d_state):
                        ch_state[m, i] = cand[i]
                    for i in range(n_u):
                        ch_u[m, i] = u[i]
                    for i in range(extra.shape[0]):
                        best_extra[i] = extra[i]
            if best_d == math.inf:
                break
            _forces(params, scratch, zc, ch_u[m], best_extra, ch_rec[m])
            s = _margin(mparams, zc, ch_u[m], ch_rec[m])
            if m > 0:
                step_terms(dt, ch_u[m], ch_u[m - 1], dt, uw, s, terms)
            else:  # the first step's jerk is against the input into sel (none at the root)
                step_terms(dt, ch_u[m], inputs[u_prev_row], dt if parent[sel] >= 0 else 0.0, uw, s, terms)
            for k in range(TERMS):
                c_run += obj[k] * terms[k]
            ch_cost[m] = c_run
            m += 1
            if _goals.goal_test(goal, ch_state[m - 1], ch_u[m - 1]):
                in_goal = True
                break
        if m == 0:
            counters[C_DEAD_END] += 1
            continue
        c_new = ch_cost[m - 1]
        # 4. a solution / 5. its witness
        w = -1
        wd = math.inf
        if in_goal:
            if c_new >= reals[R_BEST]:
                continue
        else:
            for k in range(dim):
                cs[k] = ch_state[m - 1, k] * wn[k]
            w, wd = nearest_grid(wit, cs, g_lo, g_span, head, nxt, bb_lo, bb_hi)
            if wd > ds:
                w = -1  # a new witness (below), with the new node its representative
            elif c_new >= rcost[w]:
                continue
        # keep the extension's m nodes (freed slots first, then fresh ones): a chain from sel
        up = sel
        n = -1
        for j in range(m):
            if counters[C_FREE_TOP] > 0:
                counters[C_FREE_TOP] -= 1
                n = free[counters[C_FREE_TOP]]
            else:
                n = counters[C_FRESH]
                counters[C_FRESH] += 1
            for i in range(d_state):
                nodes[n, i] = ch_state[j, i]
            for i in range(n_u):
                inputs[n, i] = ch_u[j, i]
            for i in range(ch_rec.shape[1]):
                forces[n, i] = ch_rec[j, i]
            parent[n] = up
            cost[n] = ch_cost[j]
            children[n] = 0
            children[up] += 1
            status[n] = INACTIVE  # an inner node of the extension: never selected
            up = n
        counters[C_LIVE] += m
        old = -1
        if in_goal:
            status[n] = GOAL
            old = counters[C_BEST]
            counters[C_BEST] = n
            reals[R_BEST] = c_new
            h = counters[C_HIST]
            if h < hist_it.shape[0]:
                hist_it[h] = it
                hist_cost[h] = c_new
                counters[C_HIST] = h + 1
            if old >= 0:
                status[old] = INACTIVE
        else:
            status[n] = ACTIVE
            if w < 0:
                w = n_wit
                n_wit += 1
                for k in range(dim):
                    wit[w, k] = cs[k]
                grid_insert(wit, w, g_lo, g_span, head, nxt, bb_lo, bb_hi)
            else:
                old = wrep[w]
                status[old] = INACTIVE
            wrep[w] = n
            rcost[w] = c_new
            for k in range(dim):
                rpts[w, k] = cs[k]
        # 6. prune: free inactive leaves up the tree
        while old >= 0 and status[old] == INACTIVE and children[old] == 0:
            up = parent[old]
            status[old] = FREE
            free[counters[C_FREE_TOP]] = old
            counters[C_FREE_TOP] += 1
            counters[C_LIVE] -= 1
            counters[C_PRUNED] += 1
            children[up] -= 1
            old = up
    counters[C_IT] = it
    counters[C_WIT] = n_wit


def specialise_sst(prepare: Any, sample: Any, step: Any, forces: Any, margin: Any, cache: bool = True) -> Any:
    """The compiled SST loop with these propagator functions (one copy per set, kept)."""
    return _loop.bind(_grow_sst, {"_prepare": prepare, "_sample": sample, "_step": step, "_forces": forces,
                                  "_margin": margin}, cache)
