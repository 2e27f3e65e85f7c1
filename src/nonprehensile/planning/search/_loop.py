"""The one compiled tree loop (Algorithm 2), shared by every propagator and every strategy.

:func:`_grow` is written once, here, in terms of five functions a propagator provides
(:class:`~nonprehensile.planning.search.interface.CompiledPropagator`)::

    prepare(params, scratch, node) -> bool              once per extension (False: every input fails)
    sample(params, scratch, node, rng, u, extra) -> bool  one admissible input (False: degenerate)
    step(params, scratch, node, u, out) -> bool         one step Δt (False: inconsistent)
    reach(params, scratch, node, rows)                  R(node) in planning coordinates (NaN: unused)
    forces(params, scratch, node, u, extra, out)        what to record for the chosen edge

one a strategy provides (:class:`~nonprehensile.planning.search.interface.Strategy`)::

    select(variant, rng, q, near, dnear, n, reach, wn) -> int   the node the sample extends (-1: rejected)

(RRT and RG-RRT share one, :func:`~nonprehensile.planning.search._tree_kernel.select_node`, told apart
by ``variant``, so both run the same compiled copy), and of the goal test
:func:`nonprehensile.planning.search.goals.goal_test`.  :func:`specialise` makes
one compiled copy of the loop per propagator and select — the same code object with the six names bound
to those functions — under a name derived from the functions, their source files
and :func:`nonprehensile.model._kernels.source_digest` (every source file of ``model/``,
``hybrid/`` and ``planning/``), so Numba's disk cache keeps every copy apart (a dispatcher
passed as an argument would be recompiled in every process; a closure is not cached at all)
and a change in any code the loop reaches (the model's kernels, the grasp flow, the goal test,
the tree kernels) compiles a new copy instead of loading a stale one: Numba itself checks only
this file.  The planner's own state
(counters, the goal sample's nearest node, the nearest-neighbour index) lives in arrays the
caller owns, so the loop runs in chunks of iterations and resumes exactly where it stopped:
that is how a time budget or a caller's condition is checked between chunks, and how a signal
(Ctrl-C, SIGTERM) is handled within ~50 ms (the chunk under way) instead of when the whole
search returns, without any change to the random draws.
"""

from __future__ import annotations

import hashlib
import inspect
import math
import types
from typing import Any

import numpy as np
from numba import njit

from nonprehensile.model._kernels import source_digest
from nonprehensile.planning.search import goals as _goals
from nonprehensile.planning.search._tree_kernel import (
    GRID_CELLS,
    LEAF_SIZE,
    TAIL_FACTOR,
    TAIL_MIN,
    draw_sample,
    grid_insert,
    in_bounds,
    kd_build,
    kd_query,
    nearest_grid,
    nearest_scaled,
    scan_scaled,
    weighted_l1,
)

__all__ = ["NN_SCAN", "NN_KDTREE", "NN_GRID", "specialise", "bind", "make_index", "COUNTERS", "CONFIG"]

#: Nearest-neighbour methods (all exact, ties to the lowest index: the same node).
NN_SCAN, NN_KDTREE, NN_GRID = 0, 1, 2

# ``config`` (int64): the run's settings (CF_REACH: the strategy wants R(node) of every node;
# CF_VARIANT: passed to its select as is)
CF_INPUTS, CF_REACH, CF_NN, CF_MAX_IT, CF_COUNT_OOB, CF_HAS_TARGET, CF_STOP_AT_GOAL, CF_VARIANT = range(8)
CONFIG = 8
# ``counters`` (int64): the run's state between chunks
C_N, C_IT, C_GOAL, C_REJECTED, C_INCONSISTENT, C_GOAL_NEAR, C_INDEXED, C_STARTED = range(8)
COUNTERS = 8
# ``space`` (3, P): rows of normalised weights, low and high bounds
SP_WN, SP_LO, SP_HI = range(3)
# ``reals`` (float64): goal bias, then the goal sample's nearest distance (state)
R_BIAS, R_GOAL_D = range(2)
REALS = 2

# index arrays of the nearest-neighbour structures (make_index)
(I_PTS, I_PERM, I_KD_LO, I_KD_HI, I_KD_AXIS, I_KD_SPLIT, I_KD_LEFT, I_KD_RIGHT, I_ST_NODE, I_ST_RD,
 I_ST_OFF, I_G_LO, I_G_SPAN, I_HEAD, I_NXT, I_BB_LO, I_BB_HI) = range(17)


def make_index(cap: int, dim: int, method: int) -> tuple[np.ndarray, ...]:
    """Arrays of the nearest-neighbour index for a tree of ``cap`` nodes (only the chosen
    method's are full size)."""
    kd = method == NN_KDTREE
    n_tree = 4 * cap // LEAF_SIZE + 64 if kd else 1
    grid = method == NN_GRID
    k_cells = GRID_CELLS * GRID_CELLS if grid else 1
    return (np.empty((cap, dim)), np.empty(cap if kd else 1, np.int64), np.empty(n_tree, np.int64),
            np.empty(n_tree, np.int64), np.empty(n_tree, np.int64), np.empty(n_tree),
            np.empty(n_tree, np.int64), np.empty(n_tree, np.int64), np.empty(256, np.int64), np.empty(256),
            np.empty((256, dim)), np.empty(2), np.empty(2), np.full(k_cells, -1, np.int64),
            np.full(cap if grid else 1, -1, np.int64), np.full((k_cells, dim), np.inf),
            np.full((k_cells, dim), -np.inf))


# The propagator's and the strategy's functions; bound per copy by :func:`specialise` (never
# called as None).
_prepare: Any = None
_sample: Any = None
_step: Any = None
_reach: Any = None
_forces: Any = None
_select: Any = None


def _grow(params, scratch, config, counters, reals, space, target, goal, rng, nodes, parent, inputs,
          forces, reach, index, it_stop):
    """Grow the tree until the goal, the cap (``nodes.shape[0]``), the iteration cap or
    ``it_stop`` iterations; returns nothing (the state is in ``counters`` / ``reals``)."""
    cap = nodes.shape[0]
    wn = space[SP_WN]
    lo = space[SP_LO]
    hi = space[SP_HI]
    dim = wn.shape[0]
    n_inputs = config[CF_INPUTS]
    use_reach = config[CF_REACH] != 0
    variant = config[CF_VARIANT]
    nn = config[CF_NN]
    count_oob = config[CF_COUNT_OOB] != 0
    has_target = config[CF_HAS_TARGET] != 0
    stop_at_goal = config[CF_STOP_AT_GOAL] != 0
    max_it = config[CF_MAX_IT]
    bias = reals[R_BIAS]
    # the index's arrays bound once (not re-extracted from the tuple in the hot loop)
    (pts, perm, kd_lo, kd_hi, kd_axis, kd_split, kd_left, kd_right, st_node, st_rd, st_off, g_lo, g_span,
     head, nxt, bb_lo, bb_hi) = index
    if counters[C_STARTED] == 0:
        counters[C_STARTED] = 1
        counters[C_N] = 1
        parent[0] = -1
        for k in range(dim):
            pts[0, k] = nodes[0, k] * wn[k]
        if nn == NN_GRID:
            for k in range(2):
                g_lo[k] = lo[k] * wn[k]
                g_span[k] = max((hi[k] - lo[k]) * wn[k], 1e-300)
            grid_insert(pts, 0, g_lo, g_span, head, nxt, bb_lo, bb_hi)
        counters[C_GOAL_NEAR] = 0
        reals[R_GOAL_D] = weighted_l1(nodes[0], target, wn) if has_target else math.inf
        if use_reach:
            _reach(params, scratch, nodes[0], reach[0])
        if stop_at_goal and _goals.goal_test(goal, nodes[0], inputs[0]):
            counters[C_GOAL] = 0
            return
    n = counters[C_N]
    it = counters[C_IT]
    rejected = counters[C_REJECTED]
    inconsistent = counters[C_INCONSISTENT]
    goal_near = counters[C_GOAL_NEAR]
    goal_d = reals[R_GOAL_D]
    n_indexed = counters[C_INDEXED]
    q = np.empty(dim)
    qs = np.empty(dim)
    d_state = nodes.shape[1]
    cand = np.empty(d_state)
    best_state = np.empty(d_state)
    u = np.empty(inputs.shape[1])
    best_u = np.empty(inputs.shape[1])
    extra = np.empty(max(forces.shape[1], 4))
    best_extra = np.empty(extra.shape[0])
    goal_idx = -1
    while n < cap and it < max_it and it < it_stop:
        # 1. sample + nearest + the strategy's choice (RG-RRT: the RG test): Algorithm 2, lines 2-5
        it += 1
        if has_target:
            is_goal = draw_sample(q, rng, bias, target, lo, hi)
        else:  # no goal state to bias towards: no bias draw either
            is_goal = False
            for i in range(dim):
                q[i] = lo[i] + (hi[i] - lo[i]) * rng.random()
        for i in range(dim):
            qs[i] = q[i] * wn[i]
        if is_goal:
            near = goal_near
            dnear = goal_d
        elif nn == NN_KDTREE:
            near = -1
            dnear = np.inf
            if n_indexed > 0:
                near, dnear = kd_query(pts, perm, kd_lo, kd_hi, kd_axis,
                                       kd_split, kd_left, kd_right, qs, near, dnear,
                                       st_node, st_rd, st_off)
            near, dnear = scan_scaled(pts, n_indexed, n, qs, near, dnear)  # rows not yet in the tree
        elif nn == NN_GRID:
            near, dnear = nearest_grid(pts, qs, g_lo, g_span, head, nxt, bb_lo,
                                       bb_hi)
        else:
            near, dnear = nearest_scaled(pts, n, qs)
        near = _select(variant, rng, q, near, dnear, n, reach, wn)
        if near < 0:
            rejected += 1
            continue
        # 2. best of n_inputs admissible inputs (Algorithm 3)
        zc = nodes[near]
        if not _prepare(params, scratch, zc):
            inconsistent += n_inputs
            continue
        best_d = np.inf
        for r in range(n_inputs):
            if not _sample(params, scratch, zc, rng, u, extra):
                inconsistent += 1
                continue
            if not _step(params, scratch, zc, u, cand):
                inconsistent += 1
                continue
            if not in_bounds(cand, lo, hi):
                if count_oob:
                    inconsistent += 1
                continue
            d = weighted_l1(cand, q, wn)
            if d < best_d:
                best_d = d
                for i in range(d_state):
                    best_state[i] = cand[i]
                for i in range(u.shape[0]):
                    best_u[i] = u[i]
                for i in range(extra.shape[0]):
                    best_extra[i] = extra[i]
        if best_d == np.inf:
            continue
        for i in range(d_state):
            nodes[n, i] = best_state[i]
        for i in range(dim):
            pts[n, i] = best_state[i] * wn[i]
        if nn == NN_GRID:
            grid_insert(pts, n, g_lo, g_span, head, nxt, bb_lo, bb_hi)
        for i in range(u.shape[0]):
            inputs[n, i] = best_u[i]
        _forces(params, scratch, zc, best_u, best_extra, forces[n])
        parent[n] = near
        if has_target:
            dg = weighted_l1(best_state, target, wn)
            if dg < goal_d:
                goal_d = dg
                goal_near = n
        if use_reach:
            _reach(params, scratch, nodes[n], reach[n])
        n += 1
        if nn == NN_KDTREE and n - n_indexed > max(TAIL_MIN, TAIL_FACTOR * np.sqrt(n)):
            kd_build(pts, n, perm, kd_lo, kd_hi, kd_axis, kd_split,
                     kd_left, kd_right)
            n_indexed = n
        if stop_at_goal and _goals.goal_test(goal, nodes[n - 1], inputs[n - 1]):
            goal_idx = n - 1
            break
    counters[C_N] = n
    counters[C_IT] = it
    counters[C_GOAL] = goal_idx
    counters[C_REJECTED] = rejected
    counters[C_INCONSISTENT] = inconsistent
    counters[C_GOAL_NEAR] = goal_near
    counters[C_INDEXED] = n_indexed
    reals[R_GOAL_D] = goal_d


_COPIES: dict[tuple[Any, ...], Any] = {}


def _source_digest(fn: Any) -> str:
    # Numba invalidates the loop's cache on this file only: name each copy after its functions'
    # source files too (a propagator outside the package) and the package's digest (below)
    py = getattr(fn, "py_func", fn)
    try:
        path = inspect.getsourcefile(py)
        with open(path, "rb") as fh:  # noqa: PTH123 - a module's own source
            text = fh.read()
    except (OSError, TypeError):
        text = b""
    return f"{py.__module__}.{py.__qualname__}:{hashlib.sha1(text).hexdigest()}"


def specialise(prepare: Any, sample: Any, step: Any, reach: Any, forces: Any, select: Any, cache: bool = True) -> Any:
    """The compiled loop with these five propagator functions and this strategy's ``select``
    (one copy per set, kept).

    ``cache=False`` for functions that live outside an importable module's file (a test's,
    an interactive session's): the copy is then compiled once per process.
    """
    return bind(_grow, {"_prepare": prepare, "_sample": sample, "_step": step, "_reach": reach, "_forces": forces,
                        "_select": select}, cache)


def bind(template: Any, functions: dict[str, Any], cache: bool = True) -> Any:
    """A compiled copy of the loop ``template`` with its module-level function names bound to
    ``functions`` (name -> compiled function), kept per set; named after the functions' source
    files and the package's digest, so Numba's disk cache keeps every copy apart (see the
    module docstring).  Every compiled loop (this module's, the SST loop's) is made here."""
    key = (template, *functions.items(), cache)
    found = _COPIES.get(key)
    if found is not None:
        return found
    parts = [_source_digest(f) for f in functions.values()] + [source_digest()]  # the name's prefix is the template's
    digest = hashlib.sha1("|".join(parts).encode()).hexdigest()[:16]
    name = f"{template.__name__.lstrip('_')}_{digest}"
    glb = dict(template.__globals__)
    glb.update(functions)
    fn = types.FunctionType(template.__code__, glb, name, template.__defaults__, template.__closure__)
    fn.__qualname__ = name
    fn.__module__ = template.__module__
    fn.__doc__ = template.__doc__
    copy = njit(cache=cache)(fn)
    _COPIES[key] = copy
    return copy
