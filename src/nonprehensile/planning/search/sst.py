"""SST, the anytime, asymptotically near-optimal planner, for any propagator (OMPL's ``SST``;
Li, Littlefield & Bekris, "Asymptotically optimal sampling-based kinodynamic planning", IJRR
2016).

:class:`SSTSearch` is to SST what :class:`~nonprehensile.planning.search.interface.TreeSearch`
is to RRT: the same state space, propagator, goal and termination, and one compiled loop
(:mod:`._sst_loop`).  It minimises a cost that is a weighted sum of the four additive terms of
:mod:`nonprehensile.planning.cost` (duration, effort, jerk, robustness; the weights select the
objective) and keeps improving until its budget: ``max_samples`` samples drawn (or the
termination's time or condition).  Since the loop is deterministic and a budget only cuts it,
the run with budget ``B`` is the first ``B`` iterations of any longer run: the anytime curve
(:class:`AnytimeCurve`, the best cost each time it improves) gives the result at every smaller
budget.

Examples
--------
>>> SSTSettings().steps, SSTSettings(selection_radius=0.2).selection_radius
(20, 0.2)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nonprehensile import checks
from nonprehensile.planning.search import _sst_loop as _sl
from nonprehensile.planning.search._cost_kernel import TERMS, no_margin
from nonprehensile.planning.search._tree_kernel import GRID_CELLS
from nonprehensile.planning.search.goals import Goal
from nonprehensile.planning.search.interface import (
    MAX_SAMPLES,
    CompiledPropagator,
    Propagator,
    SearchResult,
    SearchStatus,
    StopReason,
    Termination,
    _chain,
    _frozen,
    _warm,
    _writable,
    check_count,
    checked_run,
    drive,
)
from nonprehensile.planning.search.state_space import DEFAULT_GOAL_BIAS, StateSpace

__all__ = ["SSTSettings", "SSTSearch", "SSTResult", "AnytimeCurve", "HISTORY"]

#: Improvements of the best cost kept in the anytime curve (the first ones).
HISTORY = 4096


@dataclass(frozen=True)
class SSTSettings:
    """SST's own settings.

    Parameters
    ----------
    selection_radius : float
        ``δ_BN``: the best-near selection's radius, in the space's metric (normalised weighted
        L1), default 0.3.
    witness_radius : float
        ``δ_s``: the witnesses' radius (a new witness when no witness is this near), default
        0.05; smaller keeps more of the tree (slower, closer to optimal).
    inputs : int or None
        Inputs tried per step of an extension, the one ending closest to the sample kept
        (1: a random control, as in the paper); None (default): the propagator's ``n_inputs``.
    steps : int
        The most steps Δt of an extension (each extension draws its number in [1, steps]),
        default 20: an extension must move further than ``witness_radius`` to be kept.

    The defaults were chosen on ``grasp-8.2`` and ``roll-balance`` (seeds 0–3, 10⁴–10⁵
    samples; ``docs/planning.md``): (0.3, 0.05, 20) gave lower costs on both than (0.1, 0.02,
    10), (0.2, 0.02, 10) or (0.05, 0.02, 5).
    """

    selection_radius: float = 0.3
    witness_radius: float = 0.05
    inputs: int | None = None
    steps: int = 20

    def __post_init__(self) -> None:
        checks.number("selection_radius", self.selection_radius, low=0.0)
        checks.number("witness_radius", self.witness_radius, low=0.0)
        if self.inputs is not None:
            check_count("inputs", self.inputs, 1, 10**6)
        check_count("steps", self.steps, 1, 10**4)


@dataclass(frozen=True)
class AnytimeCurve:
    """The best cost each time it improved: at ``iterations`` (samples drawn), ``time_s``
    (seconds after the search started, interpolated within the ~50 ms chunk that found it)."""

    iterations: NDArray[np.int64]
    time_s: NDArray[np.float64]
    cost: NDArray[np.float64]

    def __post_init__(self) -> None:
        for name, dtype in (("iterations", np.int64), ("time_s", float), ("cost", float)):
            a = np.array(getattr(self, name), dtype=dtype)
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    def at(self, iterations: int) -> float:
        """The best cost after ``iterations`` samples (inf before the first solution)."""
        k = int(np.searchsorted(self.iterations, iterations, side="right"))
        return float(self.cost[k - 1]) if k else math.inf

    def to_json_dict(self) -> dict[str, Any]:
        return {"iterations": [int(i) for i in self.iterations], "time_s": [float(t) for t in self.time_s],
                "cost": [float(c) for c in self.cost]}


@dataclass(frozen=True)
class SSTResult(SearchResult):
    """A :class:`~nonprehensile.planning.search.interface.SearchResult` (the live tree, the path
    to the best solution) with SST's own figures: the best cost, the anytime curve, the
    witnesses, the nodes pruned and the steps tried (``propagations``; inputs that failed
    are ``inconsistent``)."""

    best_cost: float
    anytime: AnytimeCurve
    witnesses: int
    pruned: int
    propagations: int


@dataclass(frozen=True)
class SSTSearch:
    """SST for any :class:`~nonprehensile.planning.search.interface.Propagator`.

    Parameters
    ----------
    space, propagator, start, goal, seed, goal_bias
        As :class:`~nonprehensile.planning.search.interface.TreeSearch`'s.
    objective : sequence of 4 floats
        Weights of the (duration, effort, jerk, robustness) terms summed into the cost,
        default duration only.
    input_weights : sequence of floats or None
        The effort's and jerk's weights per input (None: ones).
    settings : SSTSettings
    max_samples : int
        Samples drawn when the termination gives no cap.
    """

    space: StateSpace
    propagator: Any
    start: NDArray[np.float64]
    goal: Any
    seed: int | None = None
    goal_bias: float = DEFAULT_GOAL_BIAS
    objective: tuple[float, ...] = (1.0, 0.0, 0.0, 0.0)
    input_weights: tuple[float, ...] | None = None
    settings: SSTSettings = SSTSettings()
    max_samples: int = 10_000

    def __post_init__(self) -> None:
        if not isinstance(self.space, StateSpace):
            raise ValueError(f"space: expected a StateSpace (got {type(self.space).__name__})")
        if not isinstance(self.propagator, Propagator):
            raise ValueError(f"propagator: expected a Propagator (got {type(self.propagator).__name__})")
        if not isinstance(self.goal, Goal):
            raise ValueError(f"goal: expected a goal (got {type(self.goal).__name__})")
        s = np.array(self.start, dtype=float).reshape(-1)
        if s.size < self.space.dim or not np.all(np.isfinite(s)):
            raise ValueError(f"start: expected {self.space.dim} or more finite values")
        s.setflags(write=False)
        object.__setattr__(self, "start", s)
        checks.seed("seed", self.seed)
        gb = self.goal_bias
        if not checks.is_number(gb) or not 0.0 <= gb < 1.0:
            raise ValueError(f"goal_bias: must be a number in [0, 1) (got {gb!r})")
        obj = tuple(float(x) for x in self.objective)
        if len(obj) != TERMS or not all(math.isfinite(x) and x >= 0.0 for x in obj) or not any(obj):
            raise ValueError(f"objective: expected {TERMS} finite weights >= 0, not all zero (got {list(obj)})")
        object.__setattr__(self, "objective", obj)
        if not isinstance(self.settings, SSTSettings):
            raise ValueError(f"settings: expected SSTSettings (got {type(self.settings).__name__})")
        check_count("max_samples", self.max_samples, 1, MAX_SAMPLES)

    def solve(self, termination: Termination | None = None) -> SSTResult:
        """Draw samples until the budget (the least of ``termination.max_samples`` and
        ``max_iterations``, else this search's ``max_samples``), its time or its condition; the
        goal does not stop SST (``stop_at_goal`` is not read)."""
        term, cp = checked_run(termination, self.propagator, self.start)
        # SST's budget is samples drawn: the smallest of the termination's two caps (a tree
        # search's node cap and its draws cap both bound the draws), else this search's
        caps = [c for c in (term.max_samples, term.max_iterations) if c is not None]
        budget = min(caps) if caps else self.max_samples
        margin = cp.margin if cp.margin is not None else no_margin
        grow = _sl.specialise_sst(cp.prepare, cp.sample, cp.step, cp.forces, margin, cache=bool(cp.cache))
        goal = self.goal.compiled()
        warm = _SSTRun(self, cp, goal, 1, np.random.default_rng(0))
        compile_s = _warm(grow, lambda: warm.chunk(grow, 0), warm.args(0))
        run = _SSTRun(self, cp, goal, int(budget), np.random.default_rng(self.seed))
        stop, elapsed, marks = drive(run, grow, term)
        return run.result(stop, elapsed, compile_s, marks)


#: The most node slots a search allocates (~0.2 kB each), and the first allocation; pruning
#: frees slots for reuse, so a search holds its live nodes only.
MAX_SLOTS, FIRST_SLOTS = 4_000_000, 4096


class _SSTRun:
    """The arrays of one SST search and the calls that run it."""

    def __init__(self, search: SSTSearch, cp: CompiledPropagator, goal: Any, budget: int,
                 rng: np.random.Generator) -> None:
        sp = search.space
        dim = sp.dim
        self.search = search
        self.cp = cp
        self.goal = goal
        target = search.goal.target
        self.has_target = target is not None
        self.target = np.array(target, dtype=float) if self.has_target else np.zeros(dim)
        self.rng = rng
        self.budget = budget
        self.exhausted = False
        steps = search.settings.steps
        self.config = np.zeros(_sl.CONFIG, np.int64)
        self.config[_sl.CF_INPUTS] = search.settings.inputs or search.propagator.n_inputs
        self.config[_sl.CF_STEPS] = steps
        self.config[_sl.CF_MAX_IT] = budget
        self.config[_sl.CF_COUNT_OOB] = int(bool(cp.count_out_of_bounds))
        self.config[_sl.CF_HAS_TARGET] = int(self.has_target)
        self.counters = np.zeros(_sl.COUNTERS, np.int64)
        self.reals = np.zeros(_sl.REALS)
        self.reals[_sl.R_BIAS] = float(search.goal_bias)
        self.reals[_sl.R_DBN] = search.settings.selection_radius
        self.reals[_sl.R_DS] = search.settings.witness_radius
        self.reals[_sl.R_DT] = float(search.propagator.dt)
        self.reals[_sl.R_OBJ:_sl.R_OBJ + TERMS] = search.objective
        self.params = _writable(cp.params)
        self.scratch = _writable(cp.scratch)
        mp = cp.margin_params if cp.margin_params is not None else np.zeros(1)
        self.mparams = np.array(mp, dtype=float)
        self.space = np.vstack([sp.normalized_weights, sp.low, sp.high])
        w = search.input_weights if search.input_weights is not None else (1.0,) * cp.input_dim
        self.uw = np.array(w, dtype=float)
        if self.uw.shape != (cp.input_dim,):
            raise ValueError(f"input_weights: expected {cp.input_dim} weights (got {len(self.uw)})")
        # the arrays start small and double when the loop asks (it stops before drawing)
        cap = min(budget * steps + 1, FIRST_SLOTS, MAX_SLOTS)
        self.nodes = np.empty((cap, cp.state_dim))
        self.nodes[0] = search.start
        self.parent = np.full(cap, -1, np.int64)
        self.inputs = np.zeros((cap, cp.input_dim))
        self.forces = np.zeros((cap, cp.forces_dim))
        self.cost = np.zeros(cap)
        self.status = np.zeros(cap, np.int8)
        self.children = np.zeros(cap, np.int64)
        self.free = np.empty(cap, np.int64)
        wcap = min(budget + 1, FIRST_SLOTS)
        self.wit = np.empty((wcap, dim))
        self.wrep = np.empty(wcap, np.int64)
        self.rpts = np.empty((wcap, dim))
        self.rcost = np.empty(wcap)
        # the witnesses' grid over (x, y) (the tree loop's, _tree_kernel.grid_insert)
        cells = GRID_CELLS * GRID_CELLS
        self.grid = (np.empty(2), np.empty(2), np.full(cells, -1, np.int64), np.full(wcap, -1, np.int64),
                     np.full((cells, dim), np.inf), np.full((cells, dim), -np.inf))
        self.hist_it = np.zeros(HISTORY, np.int64)
        self.hist_cost = np.zeros(HISTORY)

    _NODE_ARRAYS = ("nodes", "parent", "inputs", "forces", "cost", "status", "children", "free")
    _WITNESS_ARRAYS = ("wit", "wrep", "rpts", "rcost")

    def _enlarge(self) -> bool:
        """Double the arrays the loop ran out of; False when the nodes are at MAX_SLOTS."""
        steps = int(self.config[_sl.CF_STEPS])
        cap = self.nodes.shape[0]
        free_slots = cap - int(self.counters[_sl.C_FRESH]) + int(self.counters[_sl.C_FREE_TOP])
        if free_slots < steps:
            if cap >= MAX_SLOTS:
                return False
            self._grow_arrays(self._NODE_ARRAYS, min(2 * cap, MAX_SLOTS))
        if int(self.counters[_sl.C_WIT]) >= self.wit.shape[0]:
            size = 2 * self.wit.shape[0]
            self._grow_arrays(self._WITNESS_ARRAYS, size)
            nxt = np.full(size, -1, np.int64)
            nxt[: self.grid[3].shape[0]] = self.grid[3]
            self.grid = self.grid[:3] + (nxt,) + self.grid[4:]
        return True

    def _grow_arrays(self, names: tuple[str, ...], size: int) -> None:
        for name in names:
            a = getattr(self, name)
            b = np.zeros((size,) + a.shape[1:], a.dtype)
            b[: a.shape[0]] = a
            setattr(self, name, b)

    def args(self, it_stop: int) -> tuple[Any, ...]:
        return (self.params, self.scratch, self.mparams, self.config, self.counters, self.reals, self.space, self.uw,
                self.target, self.goal, self.rng, self.nodes, self.parent, self.inputs, self.forces, self.cost,
                self.status, self.children, self.free, self.wit, self.wrep, self.rpts, self.rcost, self.grid,
                self.hist_it, self.hist_cost, int(it_stop))

    def iterations(self) -> int:
        return int(self.counters[_sl.C_IT])

    def chunk(self, grow: Any, it_stop: int) -> None:
        while True:
            grow(*self.args(it_stop))
            if not self.counters[_sl.C_FULL]:
                return
            if not self._enlarge():
                self.exhausted = True
                return

    def stop_reason(self) -> StopReason | None:
        if self.exhausted:
            return StopReason.SAMPLES
        if self.counters[_sl.C_IT] >= self.budget:
            return StopReason.ITERATIONS
        return None

    def result(self, stop: StopReason, elapsed: float, compile_s: float,
               marks: list[tuple[int, float]]) -> SSTResult:
        c = self.counters
        used = int(c[_sl.C_FRESH])
        live = np.flatnonzero(self.status[:used] != _sl.FREE)
        # the live tree, renumbered in slot order (the root stays 0)
        new_index = np.full(used, -1, np.int64)
        new_index[live] = np.arange(live.size)
        nodes = self.nodes[live].copy()
        parent = np.where(self.parent[live] >= 0, new_index[np.maximum(self.parent[live], 0)], -1)
        sp = self.search.space
        best = int(c[_sl.C_BEST])
        if best >= 0:
            last, status = int(new_index[best]), SearchStatus.SOLVED
        else:
            active = np.flatnonzero(self.status[live] == _sl.ACTIVE)
            if self.has_target:
                last = int(active[np.argmin(sp.distance(nodes[active, : sp.dim], self.target))])
            else:
                last = int(active[-1])
            status = SearchStatus.APPROXIMATE if live.size > 1 else SearchStatus.FAILED
        path = _chain(parent, last)
        dist = float(sp.distance(nodes[last, : sp.dim], self.target)) if self.has_target else math.nan
        h = int(c[_sl.C_HIST])
        its = self.hist_it[:h].copy()
        mark_it = np.array([0] + [m[0] for m in marks], dtype=float)
        mark_t = np.array([0.0] + [m[1] for m in marks])
        curve = AnytimeCurve(_frozen(its), _frozen(np.interp(its.astype(float), mark_it, mark_t)),
                             _frozen(self.hist_cost[:h].copy()))
        best_cost = float(self.reals[_sl.R_BEST]) if best >= 0 else math.inf
        return SSTResult(status, stop, _frozen(nodes), _frozen(parent), _frozen(self.inputs[live].copy()),
                         _frozen(self.forces[live].copy()), _frozen(path), int(live.size), int(c[_sl.C_IT]),
                         int(c[_sl.C_DEAD_END]), int(c[_sl.C_INCONSISTENT]), dist, float(elapsed), float(compile_s),
                         best_cost, curve, int(c[_sl.C_WIT]), int(c[_sl.C_PRUNED]), int(c[_sl.C_PROPAGATIONS]))
