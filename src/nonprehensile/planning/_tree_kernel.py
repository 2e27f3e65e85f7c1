"""Compiled helpers shared by the planners' inner loops (Numba, ``cache=True``).

The weighted L1 metric of Appendix C, the goal box and the state bounds, and exact
brute-force nearest neighbours — one copy for the grasp loop (``_grasp_kernel``) and the
other modes' loop (``_mode_kernel``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["weighted_l1", "in_goal", "in_bounds", "nearest_scaled", "nearest_weighted", "nearest_grid",
           "grid_insert", "GRID_CELLS"]


@njit(cache=True)
def weighted_l1(a, b, wn):
    """Σ wnᵢ |aᵢ − bᵢ| over the six planning coordinates."""
    d = 0.0
    for i in range(6):
        d += wn[i] * abs(a[i] - b[i])
    return d


@njit(cache=True)
def in_goal(s, goal, tol):
    """Whether |sᵢ − goalᵢ| ≤ tolᵢ for every coordinate (the goal box)."""
    for i in range(6):
        if abs(s[i] - goal[i]) > tol[i]:
            return False
    return True


@njit(cache=True)
def in_bounds(s, lo, hi):
    for i in range(6):
        if s[i] < lo[i] or s[i] > hi[i]:
            return False
    return True


@njit(cache=True)
def nearest_scaled(pts, n, q):
    """Nearest of ``pts[:n]`` to ``q`` in L1, coordinates already scaled by the weights.

    Ties go to the lowest index. Returns ``(index, distance)``.
    """
    best = 0
    bd = np.inf
    q0, q1, q2, q3, q4, q5 = q[0], q[1], q[2], q[3], q[4], q[5]
    for i in range(n):
        d = (abs(pts[i, 0] - q0) + abs(pts[i, 1] - q1) + abs(pts[i, 2] - q2)
             + abs(pts[i, 3] - q3) + abs(pts[i, 4] - q4) + abs(pts[i, 5] - q5))
        if d < bd:
            bd = d
            best = i
    return best, bd


@njit(cache=True)
def nearest_weighted(nodes, n, q, wn):
    """Nearest of ``nodes[:n]`` to ``q`` in the weighted L1 metric; ties to the lowest index."""
    best = 0
    bd = np.inf
    for j in range(n):
        d = 0.0
        for i in range(6):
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
# GRID_CELLS × GRID_CELLS grid (linked lists: ``head`` per cell, ``nxt`` per node). A query
# visits rings of cells of growing Chebyshev radius around its own cell, skips every cell
# whose L1 distance to the query in (x, y) alone is already worse than the best so far, and
# stops once the next ring cannot hold a closer node. Measured against the plain scan on
# grasp-8.2 trees with uniform queries (the RRT's worst case, far from the tree): 1.6× faster
# at 10^4 nodes, 2.2× at 5·10^4; it returns the same node (ties to the lowest index).

GRID_CELLS = 48


@njit(cache=True)
def grid_cell(v, lo, span, cells):
    c = int((v - lo) / span * cells)
    if c < 0:
        return 0
    if c >= cells:
        return cells - 1
    return c


@njit(cache=True)
def grid_insert(pts, i, g_lo, g_span, head, nxt):
    """Add node ``i`` (scaled coordinates ``pts[i]``) to its cell."""
    cells = GRID_CELLS
    k = grid_cell(pts[i, 0], g_lo[0], g_span[0], cells) * cells + grid_cell(pts[i, 1], g_lo[1], g_span[1], cells)
    nxt[i] = head[k]
    head[k] = i


@njit(cache=True)
def _axis_gap(q, lo_edge, width, index, cells):
    # Distance from q to the cell's interval; the border cells extend to infinity, as
    # points beyond the grid are clamped into them.
    below = lo_edge - q if index > 0 else 0.0
    above = q - (lo_edge + width) if index < cells - 1 else 0.0
    return max(0.0, below, above)


@njit(cache=True)
def nearest_grid(pts, q, g_lo, g_span, head, nxt):
    """Exact L1 nearest neighbour of ``q`` (scaled coordinates) among the gridded nodes."""
    cells = GRID_CELLS
    hx = g_span[0] / cells
    hy = g_span[1] / cells
    h = min(hx, hy)
    cx = grid_cell(q[0], g_lo[0], g_span[0], cells)
    cy = grid_cell(q[1], g_lo[1], g_span[1], cells)
    best = -1
    bd = np.inf
    for ring in range(cells):
        if best >= 0 and bd <= (ring - 1) * h:
            break  # every node in this ring or beyond is ≥ (ring − 1)·h away in x or y
        x0, x1, y0, y1 = cx - ring, cx + ring, cy - ring, cy + ring
        for gx in range(max(x0, 0), min(x1, cells - 1) + 1):
            step = 1 if (gx == x0 or gx == x1) else y1 - y0  # interior columns: two cells
            dx = _axis_gap(q[0], g_lo[0] + gx * hx, hx, gx, cells)
            gy = y0
            while gy <= y1:
                if 0 <= gy < cells:
                    i = head[gx * cells + gy]
                    if i >= 0 and dx + _axis_gap(q[1], g_lo[1] + gy * hy, hy, gy, cells) <= bd:
                        while i >= 0:
                            d = (abs(pts[i, 0] - q[0]) + abs(pts[i, 1] - q[1]) + abs(pts[i, 2] - q[2])
                                 + abs(pts[i, 3] - q[3]) + abs(pts[i, 4] - q[4]) + abs(pts[i, 5] - q[5]))
                            if d < bd or (d == bd and i < best):
                                bd = d
                                best = i
                            i = nxt[i]
                gy += step
    return best, bd
