"""The planning interface: propagators, strategies, termination, and the one tree search.

The split follows OMPL's: a :class:`~nonprehensile.planning.search.state_space.StateSpace` (bounds,
metric, sampler, frame), a :class:`Propagator` (control sampling, one step, the reachable-set
approximation, and :meth:`Propagator.compiled`, which hands the compiled loop its functions and
packed arrays), a goal (:mod:`nonprehensile.planning.search.goals`), a :class:`Termination`, and the
planner, :class:`TreeSearch`, whose :meth:`TreeSearch.solve` runs the one compiled loop of
:mod:`._loop` for any propagator — the palm's grasp and contact-mode propagators, or a
pendulum written in a test file (``docs/planning.md``) — and any :class:`Strategy`: which node
a sample extends and how many inputs are tried (:data:`RRT`, :data:`RG_RRT`, or one written
elsewhere, registered as a planner in the planner registry, :mod:`.registry`).

A propagator's *node* is its full state (the palm's object state in W in grasp, the model
state z in the other modes, (θ, ω) for a pendulum); the first ``space.dim`` coordinates of a
node are its planning state, which the metric, the bounds and the box goals read.

Examples
--------
>>> Termination(max_samples=500, time_s=2.0).time_s
2.0
>>> StopReason.GOAL.value, SearchStatus.APPROXIMATE.value
('goal', 'approximate')
>>> RG_RRT.name, RG_RRT.reach, RRT.reach
('rg-rrt', True, False)
"""

from __future__ import annotations

import enum
import math
import time
from collections.abc import Callable
from dataclasses import InitVar, dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from nonprehensile import checks
from nonprehensile.planning.search import _loop
from nonprehensile.planning.search._tree_kernel import SELECT_NEAREST, SELECT_REACHABLE, select_node
from nonprehensile.planning.search.goals import CompiledGoal, Goal
from nonprehensile.planning.search.state_space import DEFAULT_GOAL_BIAS, StateSpace

__all__ = ["Propagator", "CompiledPropagator", "Strategy", "RRT", "RG_RRT", "Termination", "StopReason",
           "SearchStatus", "SearchResult", "TreeSearch", "check_count", "drive", "checked_run", "NEAREST_METHODS",
           "MAX_SAMPLES", "MAX_ITERATIONS"]

#: Nearest-neighbour methods (all exact, ties to the lowest index: the same tree).
NEAREST_METHODS = ("grid", "brute", "kdtree")
_NN = {"grid": _loop.NN_GRID, "brute": _loop.NN_SCAN, "kdtree": _loop.NN_KDTREE}
#: Largest tree (the task files' cap): the arrays are allocated up front (~0.4 kB a node).
MAX_SAMPLES = 5_000_000
#: Largest iteration cap (int64 counters in the loop).
MAX_ITERATIONS = 2**62


@dataclass(frozen=True)
class CompiledPropagator:
    """What a propagator hands the compiled loop: five compiled functions and packed arrays.

    Signatures (Numba ``@njit`` functions; ``params`` and ``scratch`` are the tuples below)::

        prepare(params, scratch, node) -> bool        once per extension; False: all inputs fail
        sample(params, scratch, node, rng, u, extra) -> bool   draw one input into u
        step(params, scratch, node, u, out) -> bool   one step Δt into out; False: inconsistent
        reach(params, scratch, node, rows)            R(node), rows (reach_rows, P); NaN: unused
        forces(params, scratch, node, u, extra, out)  the record of the chosen edge (forces_dim)

    ``extra`` is a float array of ``max(forces_dim, 4)`` the sampler may fill (e.g. the forces
    it drew) and ``forces`` may copy.

    Attributes
    ----------
    prepare, sample, step, reach, forces
        The functions.
    params : tuple of ndarray
        Packed read-only parameters.
    scratch : tuple of ndarray
        Work arrays, written by the functions (fresh from every ``compiled()`` call).
    state_dim, input_dim, forces_dim, reach_rows : int
        Node size, input size, size of the per-edge record, rows of R(node).
    count_out_of_bounds : bool
        Whether a candidate that leaves the state space counts as an inconsistent input (the
        palm's contact modes count it; grasp does not).
    cache : bool
        Whether the loop's copy for these functions may be cached on disk (False for functions
        defined outside a module file).
    margin, margin_params
        ``margin(margin_params, node, u, record) -> s``, the step's smallest contact margin in
        [0, 1] (the robustness cost, read by the SST planner; ``record`` is what ``forces``
        wrote), and its packed float array; None: a system without contacts (``s = 1``).
    """

    prepare: Any
    sample: Any
    step: Any
    reach: Any
    forces: Any
    params: tuple[Any, ...]
    scratch: tuple[Any, ...]
    state_dim: int
    input_dim: int
    forces_dim: int
    reach_rows: int
    count_out_of_bounds: bool = False
    cache: bool = True
    margin: Any = None
    margin_params: Any = None


@runtime_checkable
class Propagator(Protocol):
    """A system's one-step dynamics for the planner (see the module docstring).

    Python methods (for tests, studies and replays) and :meth:`compiled` (for the loop) must
    use the same compiled functions, so there is one implementation of the dynamics.
    """

    dt: float
    n_inputs: int

    def sample_inputs(self, node: NDArray[np.float64], rng: np.random.Generator, n: int) -> NDArray[np.float64]:
        """``n`` admissible inputs at ``node`` (rows; NaN where none could be drawn)."""

    def step(self, node: NDArray[np.float64], u: NDArray[np.float64]) -> tuple[NDArray[np.float64], Any]:
        """One step Δt from ``node`` under ``u``: (new node, consistent)."""

    def reachable_set(self, node: NDArray[np.float64]) -> NDArray[np.float64]:
        """The reachable-set approximation R(node), rows of planning states (NaN: unused)."""

    def compiled(self) -> CompiledPropagator:
        """The compiled functions and packed arrays for the loop."""


class StopReason(enum.Enum):
    """Why a search stopped."""

    GOAL = "goal"  # a node met the goal
    SAMPLES = "samples"  # the tree reached its cap
    ITERATIONS = "iterations"  # the iteration cap
    TIME = "time"  # the time budget
    CONDITION = "condition"  # the caller's condition


class SearchStatus(enum.Enum):
    """Outcome of a search; truthy only when the goal was reached."""

    SOLVED = "solved"
    APPROXIMATE = "approximate"  # stopped before the goal; path to the closest node
    FAILED = "failed"  # no extension was ever possible

    def __bool__(self) -> bool:
        return self is SearchStatus.SOLVED


def _is_int(v: Any) -> bool:
    # bool is an int subclass, but True is not a count
    return checks.is_integer(v)


def check_count(name: str, v: Any, low: int, high: int) -> int:
    """``v`` as an int in [low, high], or a one-line ``ValueError`` naming ``name``."""
    if not _is_int(v):
        raise ValueError(f"{name}: must be an integer (got {v!r})")
    if not low <= v <= high:
        raise ValueError(f"{name}: must be between {low} and {high:,} (got {v})")
    return int(v)


@dataclass(frozen=True)
class Strategy:
    """How the tree search grows its tree: the node a sample extends, and the inputs tried.

    Each iteration the loop draws a sample ``q`` (the goal's target with probability
    ``goal_bias``) and finds its nearest node ``near`` (at ``dnear``, the weighted metric); then
    ``select(variant, rng, q, near, dnear, n, reach, wn)`` (a Numba-compiled function) returns
    the node to extend, or -1 to reject the sample (counted in ``rg_rejections``); the loop then
    tries ``inputs`` admissible inputs from that node and keeps the step that ends closest to
    ``q``.  ``n`` is the tree's size, ``reach`` the reachable sets (``reach[i]``: rows of
    planning states, a NaN row unused; filled only when ``reach`` is True), ``wn`` the metric's
    normalised weights.  A ``select`` that draws from ``rng`` changes the random stream of
    everything after it (the plan is still the same for the same seed).

    Parameters
    ----------
    name : str
        The planner's name: results and plan files record it, and the planner registry
        (:mod:`.registry`) lists it.
    select : compiled function
        As above.
    variant : int
        Passed to ``select`` as is: one compiled ``select`` serves several strategies, so they
        share one compiled loop (:data:`RRT` and :data:`RG_RRT` do).
    reach : bool
        Whether the loop computes R(node) of every node (``select`` reads ``reach[near]``);
        False: ``reach`` is one scratch row, not to be read.
    inputs : int or None
        Inputs tried per extension; None: the propagator's ``n_inputs``.
    cache : bool
        Whether the loop's copy with ``select`` may be cached on disk (False for a ``select``
        defined outside a module file, e.g. in an interactive session).

    Examples
    --------
    >>> RRT.name, RRT.variant != RG_RRT.variant, RRT.select is RG_RRT.select
    ('rrt', True, True)
    """

    name: str
    select: Any
    variant: int = 0
    reach: bool = False
    inputs: int | None = None
    cache: bool = True

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name or not self.name.isprintable() or " " in self.name:
            raise ValueError(f"name: expected a planner name without spaces (got {self.name!r})")
        if not callable(self.select):
            raise ValueError(f"select: expected a compiled function (got {type(self.select).__name__})")
        check_count("variant", self.variant, -(2**62), 2**62)
        for field in ("reach", "cache"):
            if not checks.is_flag(getattr(self, field)):
                raise ValueError(f"{field}: must be True or False (got {getattr(self, field)!r})")
        if self.inputs is not None:
            check_count("inputs", self.inputs, 1, 10**6)


#: RRT: every sample extends its nearest node, with the best of the propagator's inputs.
RRT = Strategy("rrt", select_node, SELECT_NEAREST, reach=False)
#: RG-RRT (Algorithm 2): a sample extends its nearest node only if that node's reachable set
#: comes closer to it than the node itself; otherwise it is drawn again.
RG_RRT = Strategy("rg-rrt", select_node, SELECT_REACHABLE, reach=True)


@dataclass(frozen=True)
class Termination:
    """When a search stops (whichever comes first; the goal too unless ``stop_at_goal`` is False).

    Parameters
    ----------
    max_samples : int or None
        Tree-size cap; None: the planner's own.
    max_iterations : int or None
        Cap on samples drawn (RG rejections included); None: ``50 * max_samples``.
    time_s : float or None
        Time budget in seconds, checked every ``check_every`` iterations.
    condition : callable or None
        ``condition() -> bool``, called every ``check_every`` iterations; True stops the search.
    stop_at_goal : bool
        False grows the tree to its cap whatever it reaches (studies); the goal still gives the
        goal-biased samples and the closest-node distance.
    check_every : int
        Iterations between two checks of the time budget and the condition (the loop runs in
        chunks of ~50 ms, which end at these checks too; a chunk resumes exactly where the last
        one stopped: the plan does not depend on the chunks).
    """

    max_samples: int | None = None
    max_iterations: int | None = None
    time_s: float | None = None
    condition: Callable[[], bool] | None = None
    stop_at_goal: bool = True
    check_every: int = 1024

    def __post_init__(self) -> None:
        if self.max_samples is not None:
            check_count("max_samples", self.max_samples, 1, MAX_SAMPLES)
        if self.max_iterations is not None:
            check_count("max_iterations", self.max_iterations, 1, MAX_ITERATIONS)
        t = self.time_s
        if t is not None and (not checks.is_number(t)
                              or not (math.isfinite(t) and t > 0)):
            raise ValueError(f"time_s: must be a finite number of seconds > 0 or None (got {t!r})")
        if self.condition is not None and not callable(self.condition):
            raise ValueError(f"condition: must be a callable or None (got {type(self.condition).__name__})")
        if not checks.is_flag(self.stop_at_goal):
            raise ValueError(f"stop_at_goal: must be True or False (got {self.stop_at_goal!r})")
        check_count("check_every", self.check_every, 1, MAX_ITERATIONS)


@dataclass(frozen=True)
class SearchResult:
    """A search's tree and outcome (read-only arrays).

    ``nodes`` (n, state_dim), ``parent`` (n,) (root -1), ``inputs`` (n, input_dim) and
    ``forces`` (n, forces_dim) of the edge into each node (row 0 zeros), ``path`` the node
    indices from the root to the goal node (solved) or to the node closest to the goal's target
    (else; the last node when there is no target), ``goal_distance`` the metric distance of the
    path's end to the target (NaN without one).
    """

    status: SearchStatus
    stop: StopReason
    nodes: NDArray[np.float64]
    parent: NDArray[np.int64]
    inputs: NDArray[np.float64]
    forces: NDArray[np.float64]
    path: NDArray[np.int64]
    samples: int
    iterations: int
    rg_rejections: int
    inconsistent: int
    goal_distance: float
    time_s: float
    compile_time_s: float


def _frozen(a: NDArray[Any]) -> NDArray[Any]:
    a.setflags(write=False)
    return a


def _chain(parent: NDArray[np.int64], last: int) -> NDArray[np.int64]:
    idx = [last]
    while parent[idx[-1]] >= 0:
        idx.append(int(parent[idx[-1]]))
    return np.array(idx[::-1], dtype=np.int64)


@dataclass(frozen=True)
class TreeSearch:
    """The tree search of a :class:`Strategy` (RG-RRT, RRT, ...) for any :class:`Propagator`.

    Parameters
    ----------
    space : StateSpace
    propagator : Propagator
    start : array_like (state_dim,)
        The root node (its first ``space.dim`` coordinates inside the space).
    goal : Goal
    strategy : Strategy
        :data:`RG_RRT` (default), :data:`RRT` or another.
    seed : int or None
        Seed of the ``numpy.random.Generator``; the same seed gives the same tree.
    goal_bias : float
        Probability of drawing the goal's target as the sample (Appendix C ``bias``).
    nearest : {"grid", "brute", "kdtree"}
        Nearest-neighbour method (exact; the same tree).  The grid needs P ≥ 2.
    max_samples : int
        The tree cap when the termination gives none.
    rg : bool or None
        The older spelling of ``strategy`` (True: :data:`RG_RRT`, False: :data:`RRT`), kept
        for callers written before strategies; it replaces ``strategy`` when given.
    """

    space: StateSpace
    propagator: Any
    start: NDArray[np.float64]
    goal: Any
    strategy: Strategy = RG_RRT
    seed: int | None = None
    goal_bias: float = DEFAULT_GOAL_BIAS
    nearest: str = "grid"
    max_samples: int = 10_000
    rg: InitVar[bool | None] = None

    def __post_init__(self, rg: bool | None = None) -> None:
        if not isinstance(self.space, StateSpace):
            raise ValueError(f"space: expected a StateSpace (got {type(self.space).__name__})")
        if not isinstance(self.propagator, Propagator):
            raise ValueError(f"propagator: expected a Propagator (sample_inputs, step, reachable_set, compiled; "
                             f"got {type(self.propagator).__name__})")
        if not isinstance(self.goal, Goal):
            raise ValueError(f"goal: expected a goal (contains, compiled, target; got {type(self.goal).__name__})")
        try:
            s = np.array(self.start, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ValueError("start: expected numbers") from None
        if s.size < self.space.dim or not np.all(np.isfinite(s)):
            raise ValueError(f"start: expected {self.space.dim} or more finite values")
        s.setflags(write=False)
        object.__setattr__(self, "start", s)
        if rg is not None:
            if not checks.is_flag(rg):
                raise ValueError(f"rg: must be True or False (got {rg!r})")
            object.__setattr__(self, "strategy", RG_RRT if rg else RRT)
        if not isinstance(self.strategy, Strategy):
            raise ValueError(f"strategy: expected a Strategy (RRT, RG_RRT, ...; got {type(self.strategy).__name__})")
        if self.seed is not None and (not _is_int(self.seed) or not 0 <= self.seed < 2**63):
            raise ValueError(f"seed: must be an integer in [0, 2**63) or None (got {self.seed!r})")
        gb = self.goal_bias
        if not checks.is_number(gb) \
                or not 0.0 <= gb < 1.0:
            raise ValueError(f"goal_bias: must be a number in [0, 1) (got {gb!r})")
        if not isinstance(self.nearest, str) or self.nearest not in NEAREST_METHODS:
            raise ValueError(f"nearest: expected one of {', '.join(NEAREST_METHODS)}, got {self.nearest!r}")
        if self.nearest == "grid" and self.space.dim < 2:
            raise ValueError("nearest: the grid needs two or more planning coordinates")
        check_count("max_samples", self.max_samples, 1, MAX_SAMPLES)

    def solve(self, termination: Termination | None = None) -> SearchResult:
        """Grow the tree until ``termination`` (default: the goal or ``max_samples`` nodes)."""
        term, cp = checked_run(termination, self.propagator, self.start)
        cap = int(term.max_samples if term.max_samples is not None else self.max_samples)
        max_it = term.max_iterations if term.max_iterations is not None else 50 * cap
        max_it = min(int(max_it), MAX_ITERATIONS)
        goal = self.goal.compiled()
        target = self.goal.target
        st = self.strategy
        grow = _loop.specialise(cp.prepare, cp.sample, cp.step, cp.reach, cp.forces, st.select,
                                cache=bool(cp.cache and st.cache))
        compile_s = _warm_up(grow, self, cp, goal, target)
        run = _Run(self, cp, goal, target, cap, max_it, term.stop_at_goal, np.random.default_rng(self.seed))
        stop, elapsed, _ = drive(run, grow, term)
        return run.result(stop, elapsed, compile_s)


def checked_run(termination: Any, propagator: Any, start: NDArray[np.float64]
                ) -> tuple[Termination, CompiledPropagator]:
    """A search's termination (default: none) and its propagator's compiled functions, checked
    (one line naming what is wrong): every search's (the tree's, SST's) first step."""
    term = Termination() if termination is None else termination
    if not isinstance(term, Termination):
        raise ValueError(f"termination: expected a Termination (got {type(term).__name__})")
    cp = propagator.compiled()
    if not isinstance(cp, CompiledPropagator):
        raise ValueError(f"propagator: compiled() must return a CompiledPropagator (got {type(cp).__name__})")
    if start.size != cp.state_dim:
        raise ValueError(f"start: expected {cp.state_dim} values (the propagator's node), got {start.size}")
    return term, cp


def drive(run: Any, grow: Any, term: Termination) -> tuple[StopReason, float, list[tuple[int, float]]]:
    """Run a compiled loop in chunks until ``run.stop_reason()`` or ``term``'s time budget or
    condition: ``(stop, seconds, marks)``, ``marks`` the (iterations, seconds) at each chunk's end.

    ``run`` has ``iterations()``, ``chunk(grow, it_stop)`` and ``stop_reason()`` (the tree
    loop's and the SST loop's runs).  The loop always runs in chunks, sized to
    take about :data:`CHUNK_TARGET_S` each, so that a signal's Python handler (Ctrl-C, the
    CLI's SIGTERM) runs between two chunks, within a fraction of a second; a chunk resumes
    exactly where the last one stopped, so neither the chunks' sizes nor the budget checks
    change the result.  The time budget and the condition are checked every
    ``check_every`` iterations (chunks end there too).
    """
    every = term.check_every if term.time_s is not None or term.condition is not None else None
    next_check = every if every is not None else MAX_ITERATIONS
    size = FIRST_CHUNK
    t0 = time.perf_counter()
    deadline = t0 + term.time_s if term.time_s is not None else math.inf
    marks: list[tuple[int, float]] = []
    stop = None
    while True:
        it = run.iterations()
        it_stop = min(it + size, next_check)
        tc = time.perf_counter()
        run.chunk(grow, it_stop)
        now = time.perf_counter()
        size = _chunk_size(size, run.iterations() - it, now - tc)
        marks.append((run.iterations(), now - t0))
        stop = run.stop_reason()
        if stop is not None:
            break
        if run.iterations() < next_check:
            continue
        next_check += every
        if now >= deadline:
            stop = StopReason.TIME
            break
        if term.condition is not None and term.condition():
            stop = StopReason.CONDITION
            break
    return stop, time.perf_counter() - t0, marks


#: Iterations of the loop's first chunk, and the most of any chunk.
FIRST_CHUNK, MAX_CHUNK = 64, 1 << 22
#: Seconds a chunk aims at (a signal waits for the chunk under way to end).
CHUNK_TARGET_S = 0.05


def _chunk_size(size: int, ran: int, seconds: float) -> int:
    """The next chunk's iterations: aimed at :data:`CHUNK_TARGET_S` from the last chunk's rate,
    at most twice the last size (a tree's iterations slow down as it grows) and at least 1."""
    if ran <= 0:
        return size
    aim = int(CHUNK_TARGET_S * ran / seconds) if seconds > 0 else MAX_CHUNK
    return max(1, min(aim, 2 * size, MAX_CHUNK))


class _Run:
    """The arrays of one search (tree, index, counters) and the calls that grow them."""

    def __init__(self, search: TreeSearch, cp: CompiledPropagator, goal: CompiledGoal, target: Any, cap: int,
                 max_it: int, stop_at_goal: bool, rng: np.random.Generator) -> None:
        sp = search.space
        dim = sp.dim
        self.search = search
        self.cp = cp
        self.goal = goal
        self.cap = cap
        self.has_target = target is not None
        self.target = np.array(target, dtype=float) if self.has_target else np.zeros(dim)
        self.rng = rng
        nn = _NN[search.nearest]
        st = search.strategy
        self.config = np.zeros(_loop.CONFIG, np.int64)
        self.config[_loop.CF_INPUTS] = int(st.inputs if st.inputs is not None else search.propagator.n_inputs)
        self.config[_loop.CF_REACH] = int(bool(st.reach))
        self.config[_loop.CF_VARIANT] = int(st.variant)
        self.config[_loop.CF_NN] = nn
        self.config[_loop.CF_MAX_IT] = max_it
        self.config[_loop.CF_COUNT_OOB] = int(bool(cp.count_out_of_bounds))
        self.config[_loop.CF_HAS_TARGET] = int(self.has_target)
        self.config[_loop.CF_STOP_AT_GOAL] = int(bool(stop_at_goal))
        # the propagator's packed arrays as writable copies: Numba types a read-only array apart,
        # and the loop then compiles every model kernel it calls a second time (~20 s cold)
        # instead of reusing the simulator's; the copies hold the same values
        self.params = _writable(cp.params)
        self.scratch = _writable(cp.scratch)
        self.counters = np.zeros(_loop.COUNTERS, np.int64)
        self.counters[_loop.C_GOAL] = -1
        self.reals = np.zeros(_loop.REALS)
        self.reals[_loop.R_BIAS] = float(search.goal_bias)
        self.space = np.vstack([sp.normalized_weights, sp.low, sp.high])
        self.nodes = np.empty((cap, cp.state_dim))
        self.nodes[0] = search.start
        self.parent = np.empty(cap, np.int64)
        self.inputs = np.zeros((cap, cp.input_dim))
        self.forces = np.zeros((cap, cp.forces_dim))
        self.reach = np.empty((cap if st.reach else 1, cp.reach_rows, dim))
        self.index = _loop.make_index(cap, dim, nn)

    def iterations(self) -> int:
        return int(self.counters[_loop.C_IT])

    def chunk(self, grow: Any, it_stop: int) -> None:
        grow(self.params, self.scratch, self.config, self.counters, self.reals, self.space, self.target, self.goal,
             self.rng, self.nodes, self.parent, self.inputs, self.forces, self.reach, self.index, int(it_stop))

    def stop_reason(self) -> StopReason | None:
        c = self.counters
        if c[_loop.C_GOAL] >= 0:
            return StopReason.GOAL
        if c[_loop.C_N] >= self.cap:
            return StopReason.SAMPLES
        if c[_loop.C_IT] >= self.config[_loop.CF_MAX_IT]:
            return StopReason.ITERATIONS
        return None

    def result(self, stop: StopReason, elapsed: float, compile_s: float) -> SearchResult:
        c = self.counters
        n = int(c[_loop.C_N])
        nodes = self.nodes[:n].copy()
        parent = self.parent[:n].copy()
        sp = self.search.space
        goal_idx = int(c[_loop.C_GOAL])
        if goal_idx >= 0:
            last, status = goal_idx, SearchStatus.SOLVED
        else:
            if self.has_target:
                last = int(np.argmin(sp.distance(nodes[:, : sp.dim], self.target)))
            else:
                last = n - 1
            status = SearchStatus.APPROXIMATE if n > 1 else SearchStatus.FAILED
        path = _chain(parent, last)
        dist = float(sp.distance(nodes[last, : sp.dim], self.target)) if self.has_target else math.nan
        return SearchResult(status, stop, _frozen(nodes), _frozen(parent), _frozen(self.inputs[:n].copy()),
                            _frozen(self.forces[:n].copy()), _frozen(path), n, int(c[_loop.C_IT]),
                            int(c[_loop.C_REJECTED]), int(c[_loop.C_INCONSISTENT]), dist, float(elapsed),
                            float(compile_s))


def _writable(a: Any) -> Any:
    """``a`` with every read-only array in it (tuples of arrays, nested) replaced by a writable
    copy; writable arrays and anything else as they are."""
    if isinstance(a, np.ndarray):
        return a if a.flags.writeable else a.copy()
    if isinstance(a, tuple):
        values = [_writable(v) for v in a]
        return type(a)(*values) if hasattr(a, "_fields") else tuple(values)
    return a


def _warm_up(grow: Any, search: TreeSearch, cp: CompiledPropagator, goal: CompiledGoal, target: Any) -> float:
    """Compile (or load from Numba's cache) the loop's copy for these argument types before the
    clock starts: one call on a two-node scratch tree with a throwaway generator, which
    touches neither the search's generator nor its arrays (the plan is the same bit for bit)."""
    run = _Run(search, cp, goal, target, 2, 0, True, np.random.default_rng(0))
    args = (run.params, run.scratch, run.config, run.counters, run.reals, run.space, run.target, goal, run.rng,
            run.nodes, run.parent, run.inputs, run.forces, run.reach, run.index, 0)
    return _warm(grow, lambda: grow(*args), args)


def _warm(kernel: Any, call: Callable[[], Any], args: tuple[Any, ...]) -> float:
    """Seconds spent running ``call`` (the first call of ``kernel`` with ``args``'s types);
    0.0 when this process already holds that compiled (then nothing is run)."""
    if not hasattr(kernel, "overloads"):  # NUMBA_DISABLE_JIT: nothing is compiled
        return 0.0
    if tuple(kernel.typeof_pyval(a) for a in args) in kernel.overloads:
        return 0.0
    t0 = time.perf_counter()
    call()
    return time.perf_counter() - t0
