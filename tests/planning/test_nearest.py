"""The grasp planner's exact nearest-neighbour searches, called directly.

The grid (``_tree_kernel.nearest_grid``) and the k-d tree (``_tree_kernel.kd_build`` /
``kd_query``) must return exactly the node the plain scan returns (``nearest_scaled``; ties to
the lowest index).  A whole-plan comparison on one task cannot see a search that is wrong only
on rare queries, so these tests use what makes such searches fail: SPARSE point sets (a few
nodes over the 32 × 32 cells, so the nearest node is usually several rings away), queries on
and next to cell edges and corners, and exact ties across cells and within one cell.

The reference is NumPy's row sum of ``|pts − q|``: for six columns it adds them left to right
like the kernels, so distances agree to the last bit and ``argmin`` (first minimum) gives the
lowest index among ties.
"""

from __future__ import annotations

import numpy as np
import pytest

from nonprehensile.planning.search import _tree_kernel as GK
from nonprehensile.planning.search._tree_kernel import GRID_CELLS, grid_insert, nearest_grid, nearest_scaled
from nonprehensile.planning.tasks.single_mode import load_task

CELLS = GRID_CELLS


def grasp_space():
    """The grasp-8.2 planning space: weights, scaled bounds and the grid frame of the kernel."""
    problem, _ = load_task("grasp-8.2").build()
    sp = problem.space
    wn = np.asarray(sp.normalized_weights, float)
    lo, hi = np.asarray(sp.low, float), np.asarray(sp.high, float)
    # as grasp_rrt sets up its grid: the weighted (x, y) box
    g_lo = lo[:2] * wn[:2]
    g_span = np.maximum((hi[:2] - lo[:2]) * wn[:2], 1e-300)
    return wn, lo * wn, hi * wn, g_lo, g_span


@pytest.fixture(scope="module")
def space():
    return grasp_space()


def reference(pts, q):
    d = np.abs(pts - q).sum(axis=1)
    i = int(np.argmin(d))
    return i, float(d[i])


class Grid:
    """The grid of ``grasp_rrt`` over ``pts`` (inserted in index order, as the planner does)."""

    def __init__(self, pts, g_lo, g_span):
        self.pts = np.ascontiguousarray(pts, float)
        self.g_lo, self.g_span = g_lo, g_span
        n = len(pts)
        self.head = np.full(CELLS * CELLS, -1, np.int64)
        self.nxt = np.full(n, -1, np.int64)
        self.bb_lo = np.full((CELLS * CELLS, 6), np.inf)
        self.bb_hi = np.full((CELLS * CELLS, 6), -np.inf)
        for i in range(n):
            grid_insert(self.pts, i, g_lo, g_span, self.head, self.nxt, self.bb_lo, self.bb_hi)

    def nearest(self, q):
        i, d = nearest_grid(self.pts, q, self.g_lo, self.g_span, self.head, self.nxt, self.bb_lo, self.bb_hi)
        return int(i), float(d)


class KdTree:
    """The k-d tree of ``grasp_rrt`` with every point indexed (no unindexed tail)."""

    def __init__(self, pts):
        self.pts = np.ascontiguousarray(pts, float)
        n = len(pts)
        m = 4 * n // GK.LEAF_SIZE + 64  # the kernel's own node budget
        self.perm = np.empty(n, np.int64)
        self.lo_, self.hi_ = np.empty(m, np.int64), np.empty(m, np.int64)
        self.axis, self.split = np.empty(m, np.int64), np.empty(m)
        self.left, self.right = np.empty(m, np.int64), np.empty(m, np.int64)
        GK.kd_build(self.pts, n, self.perm, self.lo_, self.hi_, self.axis, self.split, self.left, self.right)
        self.st_node, self.st_rd, self.st_off = np.empty(256, np.int64), np.empty(256), np.empty((256, 6))

    def nearest(self, q):
        i, d = GK.kd_query(self.pts, self.perm, self.lo_, self.hi_, self.axis, self.split, self.left,
                           self.right, q, -1, np.inf, self.st_node, self.st_rd, self.st_off)
        return int(i), float(d)


def random_points(rng, n, slo, shi):
    return slo + (shi - slo) * rng.random((n, 6))


def edge_queries(rng, m, slo, shi, g_lo, g_span):
    """Queries whose x, y or both lie on a cell edge or within 1e-12..1e-3 cell of one."""
    h = g_span / CELLS
    q = random_points(rng, m, slo, shi)
    offsets = np.array([0.0, 1e-12, -1e-12, 1e-6, -1e-6, 1e-3, -1e-3])
    for r in range(m):
        axes = [(0,), (1,), (0, 1)][r % 3]  # x edges, y edges, corners
        for a in axes:
            edge = rng.integers(0, CELLS + 1)
            q[r, a] = g_lo[a] + edge * h[a] + offsets[rng.integers(len(offsets))] * h[a]
        q[r, :2] = np.clip(q[r, :2], slo[:2], shi[:2])  # the planner only samples inside
    return q


@pytest.mark.parametrize("spread", [1.0, 0.03, 0.0])
@pytest.mark.parametrize("n", [1, 3, 13, 40, 150, 400, 1000])
def test_grid_and_kdtree_equal_scan_on_sparse_sets(space, n, spread):
    """``spread``: the width of the non-position coordinates (θ, velocities) as a fraction of
    their range, for nodes and queries alike.  At 1.0 they dominate the metric; tree nodes
    have similar velocities (small spread), and then the grid's ring bound on (x, y) is tight
    (at 0.0 exactly), which is where a search stopping a ring early returns a wrong node."""
    wn, slo, shi, g_lo, g_span = space
    rng = np.random.default_rng([n, int(spread * 100)])
    wrong_grid = wrong_kd = trials = 0
    for _ in range(4):  # four point sets per case
        pts = random_points(rng, n, slo, shi)
        centre = random_points(rng, 1, slo, shi)[0]
        pts[:, 2:] = centre[2:] + spread * (pts[:, 2:] - centre[2:])
        grid, kd = Grid(pts, g_lo, g_span), KdTree(pts)
        queries = np.vstack([random_points(rng, 300, slo, shi), edge_queries(rng, 600, slo, shi, g_lo, g_span)])
        queries[:, 2:] = centre[2:] + spread * (queries[:, 2:] - centre[2:])
        for q in queries:
            ref = reference(pts, q)
            assert nearest_scaled(pts, n, q) == ref  # the scan itself
            wrong_grid += grid.nearest(q) != ref
            wrong_kd += kd.nearest(q) != ref
            trials += 1
    assert (wrong_grid, wrong_kd) == (0, 0), f"{wrong_grid} grid / {wrong_kd} k-d tree misses in {trials} queries"


def test_ties_go_to_the_lowest_index(space):
    wn, slo, shi, g_lo, g_span = space
    h = g_span / CELLS
    mid = 0.5 * (slo + shi)
    # Dyadic offsets keep every distance exact, so the ties below are exact.
    q = np.array([g_lo[0] + 16 * h[0], g_lo[1] + 16 * h[1], *mid[2:]])
    q = np.round(q * 2**20) / 2**20
    delta = 3 * 2.0**-5  # three cells of the (1.0-wide) grasp-8.2 grid
    right, left = q.copy(), q.copy()
    right[0] += delta
    left[0] -= delta
    far = q.copy()
    far[1] += 4 * delta
    cases = {
        # lower index in the cell the ring visits LAST (larger gx): the grid must still take it
        "across cells, lower index visited last": np.array([far, right, left]),
        "across cells, lower index visited first": np.array([far, left, right]),
        # duplicates in one cell: its list runs newest first, the tie rule must still pick 1
        "duplicates in one cell": np.array([far, right, right, right]),
        "duplicates at the query": np.array([far, q, right, q]),
    }
    for name, pts in cases.items():
        expect = reference(pts, q)
        assert expect[0] == 1, name
        assert nearest_scaled(pts, len(pts), q) == expect, name
        assert Grid(pts, g_lo, g_span).nearest(q) == expect, name
    # k-d tree ties: more points than a leaf, equal-distance pairs spread across leaves
    rng = np.random.default_rng(3)
    base = np.round(random_points(rng, 40, slo, shi) * 2**10) / 2**10
    pts = np.vstack([base, base[::-1]])  # every point twice, copies at higher indices
    kd, grid = KdTree(pts), Grid(pts, g_lo, g_span)
    for q in np.vstack([base, np.round(random_points(rng, 200, slo, shi) * 2**10) / 2**10]):
        ref = reference(pts, q)
        assert kd.nearest(q) == ref
        assert grid.nearest(q) == ref


def test_kdtree_tie_on_the_pruning_bound():
    # Fails if kd_query prunes a subtree whose bound EQUALS the best distance: a lower-index
    # tie there would be lost.
    # 13 points (> LEAF_SIZE) on the x axis, x = 6, 5, ..., -6: the root splits at x = 0
    # (index 6 goes right). The query at x = -0.5 is 0.5 from index 6 (x = 0, right side)
    # and index 7 (x = -1, left, searched first); the right subtree's bound is exactly 0.5.
    pts = np.zeros((13, 6))
    pts[:, 0] = 6.0 - np.arange(13)
    q = np.zeros(6)
    q[0] = -0.5
    assert reference(pts, q) == (6, 0.5)
    assert KdTree(pts).nearest(q) == (6, 0.5)
