"""Compiled helpers shared by the planners' inner loops (Numba, ``cache=True``).

The weighted L1 metric of Appendix C, the goal box and the state bounds, and exact
brute-force nearest neighbours — one copy for the grasp loop (``_grasp_kernel``) and the
other modes' loop (``_mode_kernel``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["weighted_l1", "in_goal", "in_bounds", "nearest_scaled", "nearest_weighted"]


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
