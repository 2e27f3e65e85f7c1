"""Compiled helpers shared by the planners' inner loops (Numba, ``cache=True``).

The weighted L1 metric of Appendix C, the goal box and the state bounds, the three exact
nearest-neighbour searches (scan, grid, k-d tree) of the one tree loop (:mod:`._loop`), and
:func:`select_node`, the node choice of the built-in strategies (RRT and RG-RRT,
:class:`~nonprehensile.planning.search.interface.Strategy`).  Every function takes the planning
dimension from its arrays (6 for the palm, 2 for a pendulum); the hot six-dimensional case is
written out where it pays.
"""

from __future__ import annotations

import math

import numpy as np

from nonprehensile.model._kernels import cached_njit
from nonprehensile.planning.search.layout import PLAN_DIM, PS_X, PS_Y

__all__ = ["draw_sample", "weighted_l1", "in_goal", "in_bounds", "nearest_scaled", "scan_scaled", "nearest_weighted", "nearest_grid",
           "grid_insert", "kd_build", "kd_query", "GRID_CELLS", "LEAF_SIZE", "TAIL_MIN", "TAIL_FACTOR",
           "select_node", "SELECT_NEAREST", "SELECT_REACHABLE"]

#: :func:`select_node`'s variants: the nearest node as it is (RRT), or only where its reachable
#: set comes closer to the sample (RG-RRT).
SELECT_NEAREST, SELECT_REACHABLE = 0, 1


@cached_njit
def draw_sample(q, rng, bias, goal, lo, hi):
    """Fill ``q`` with the goal (probability ``bias``) or a uniform state in [lo, hi].

    Returns whether the goal was drawn. One draw for the bias, then one per coordinate.
    """
    if rng.random() < bias:
        for i in range(lo.shape[0]):
            q[i] = goal[i]
        return True
    for i in range(lo.shape[0]):
        q[i] = lo[i] + (hi[i] - lo[i]) * rng.random()
    return False


@cached_njit
def weighted_l1(a, b, wn):
    """Σ wnᵢ |aᵢ − bᵢ| over the planning coordinates (the first ``len(wn)`` of a and b)."""
    d = 0.0
    if wn.shape[0] == PLAN_DIM:  # a constant trip count: unrolled (the palm's hot case)
        for i in range(PLAN_DIM):
            d += wn[i] * abs(a[i] - b[i])
        return d
    for i in range(wn.shape[0]):
        d += wn[i] * abs(a[i] - b[i])
    return d


@cached_njit
def select_node(variant, rng, q, near, dnear, n, reach, wn):
    """The node the sample ``q`` extends: ``near`` (its nearest node, at ``dnear``) or -1 (rejected).

    ``SELECT_REACHABLE`` (RG-RRT, Algorithm 2 line 5): ``near`` only if a state of its
    reachable-set approximation ``reach[near]`` (rows; a NaN row is unused) is closer to ``q``
    than ``near`` itself.  ``SELECT_NEAREST`` (RRT): ``near``.  Neither draws from ``rng`` nor
    reads ``n`` (a strategy's ``select`` may: the same signature serves all).
    """
    if variant == SELECT_REACHABLE:
        for j in range(reach.shape[1]):
            if math.isfinite(reach[near, j, 0]) and weighted_l1(reach[near, j], q, wn) < dnear:
                return near
        return -1
    return near


@cached_njit
def in_goal(s, goal, tol):
    """Whether |sᵢ − goalᵢ| ≤ tolᵢ for every coordinate (the goal box)."""
    for i in range(tol.shape[0]):
        if abs(s[i] - goal[i]) > tol[i]:
            return False
    return True


@cached_njit
def in_bounds(s, lo, hi):
    """Whether the planning coordinates of ``s`` lie in [lo, hi]."""
    if lo.shape[0] == PLAN_DIM:
        for i in range(PLAN_DIM):
            if s[i] < lo[i] or s[i] > hi[i]:
                return False
        return True
    for i in range(lo.shape[0]):
        if s[i] < lo[i] or s[i] > hi[i]:
            return False
    return True


@cached_njit
def scan_scaled(pts, start, n, q, best, bd):
    """Continue a nearest-neighbour search over ``pts[start:n]`` from ``(best, bd)``, in L1 with
    coordinates already scaled by the weights; ties go to the lowest index.

    Returns ``(index, distance)``.  The one scan of every method: the plain scan is it from
    0, the k-d tree finishes with it over the rows not yet in the tree.
    """
    if pts.shape[1] != PLAN_DIM:
        for i in range(start, n):
            d = 0.0
            for c in range(pts.shape[1]):
                d += abs(pts[i, c] - q[c])
            if d < bd or (d == bd and i < best):
                bd = d
                best = i
        return best, bd
    q0, q1, q2, q3, q4, q5 = q[0], q[1], q[2], q[3], q[4], q[5]  # the palm's 6-D state, unrolled
    for i in range(start, n):
        d = (abs(pts[i, 0] - q0) + abs(pts[i, 1] - q1) + abs(pts[i, 2] - q2)
             + abs(pts[i, 3] - q3) + abs(pts[i, 4] - q4) + abs(pts[i, 5] - q5))
        if d < bd or (d == bd and i < best):
            bd = d
            best = i
    return best, bd


@cached_njit
def nearest_scaled(pts, n, q):
    """Nearest of ``pts[:n]`` to ``q`` in L1, coordinates already scaled by the weights.

    Ties go to the lowest index. Returns ``(index, distance)``.
    """
    return scan_scaled(pts, 0, n, q, 0, np.inf)


@cached_njit
def nearest_weighted(nodes, n, q, wn):
    """Nearest of ``nodes[:n]`` to ``q`` in the weighted L1 metric; ties to the lowest index."""
    best = 0
    bd = np.inf
    for j in range(n):
        d = 0.0
        for i in range(wn.shape[0]):
            d += wn[i] * abs(nodes[j, i] - q[i])
        if d < bd:
            bd = d
            best = j
    return best, bd


# ---------------------------------------------------------------------------------------------
# Exact nearest neighbour by a grid over the two position coordinates.
#
# The metric is dominated by the positions (weight 1 over the workspace extent against 1/6
# over the velocity range), so nodes are bucketed by their weighted (x, y) in a
# GRID_CELLS × GRID_CELLS grid (linked lists: ``head`` per cell, ``nxt`` per node), and each
# cell keeps the 6-D bounding box of its nodes (``bb_lo``, ``bb_hi``). A query visits rings of
# cells of growing Chebyshev radius around its own cell, skips every cell whose bounding box
# is already farther (in L1) than the best node so far, and stops once the next ring cannot
# hold a closer node. It returns the same node as the plain scan (ties to the lowest index).
# Measured (benchmarks/bench_planner.py, grasp-8.2 trees, one core) against the scan: RRT
# 1.3× faster at 10^4 nodes, 4.2× at 5·10^4; RG-RRT 1.4× and 4.7×. Without the boxes (pruning
# on (x, y) alone) the gain at 5·10^4 was 2.2–2.9×; 24, 32, 48 or 64 cells per axis differ by
# less than the machine's noise.

GRID_CELLS = 32


@cached_njit
def grid_cell(v, lo, span, cells):
    c = int((v - lo) / span * cells)
    if c < 0:
        return 0
    if c >= cells:
        return cells - 1
    return c


@cached_njit
def grid_insert(pts, i, g_lo, g_span, head, nxt, bb_lo, bb_hi):
    """Add node ``i`` (scaled coordinates ``pts[i]``) to its cell and the cell's box."""
    cells = GRID_CELLS
    k = (grid_cell(pts[i, PS_X], g_lo[PS_X], g_span[PS_X], cells) * cells
         + grid_cell(pts[i, PS_Y], g_lo[PS_Y], g_span[PS_Y], cells))
    nxt[i] = head[k]
    head[k] = i
    for c in range(pts.shape[1]):
        if pts[i, c] < bb_lo[k, c]:
            bb_lo[k, c] = pts[i, c]
        if pts[i, c] > bb_hi[k, c]:
            bb_hi[k, c] = pts[i, c]


@cached_njit
def nearest_grid(pts, q, g_lo, g_span, head, nxt, bb_lo, bb_hi):
    """Exact L1 nearest neighbour of ``q`` (scaled coordinates) among the gridded nodes."""
    cells = GRID_CELLS
    dim = pts.shape[1]
    h = min(g_span[PS_X], g_span[PS_Y]) / cells
    cx = grid_cell(q[PS_X], g_lo[PS_X], g_span[PS_X], cells)
    cy = grid_cell(q[PS_Y], g_lo[PS_Y], g_span[PS_Y], cells)
    best = -1
    bd = np.inf
    for ring in range(cells):
        if best >= 0 and bd <= (ring - 1) * h:
            break  # every node in this ring or beyond is ≥ (ring − 1)·h away in x or y
        x0, x1, y0, y1 = cx - ring, cx + ring, cy - ring, cy + ring
        for gx in range(max(x0, 0), min(x1, cells - 1) + 1):
            step = 1 if (gx == x0 or gx == x1) else y1 - y0  # interior columns: two cells
            gy = y0
            while gy <= y1:
                if 0 <= gy < cells:
                    k = gx * cells + gy
                    i = head[k]
                    if i >= 0:
                        lb = 0.0  # L1 distance from q to the cell's bounding box
                        for c in range(dim):
                            if q[c] < bb_lo[k, c]:
                                lb += bb_lo[k, c] - q[c]
                            elif q[c] > bb_hi[k, c]:
                                lb += q[c] - bb_hi[k, c]
                        if lb <= bd:
                            while i >= 0:
                                if dim == PLAN_DIM:
                                    d = (abs(pts[i, 0] - q[0]) + abs(pts[i, 1] - q[1]) + abs(pts[i, 2] - q[2])
                                         + abs(pts[i, 3] - q[3]) + abs(pts[i, 4] - q[4]) + abs(pts[i, 5] - q[5]))
                                else:
                                    d = 0.0
                                    for c in range(dim):
                                        d += abs(pts[i, c] - q[c])
                                if d < bd or (d == bd and i < best):
                                    bd = d
                                    best = i
                                i = nxt[i]
                gy += step
    return best, bd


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


@cached_njit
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


@cached_njit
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
