"""The sequence planner (thesis §7.2): mode sequences over the mode graph, cheapest first.

The high level of the two-level planner. Given a start set and a goal set of contact
combinations (a mode name stands for all of its combinations), it yields the sequences of
combinations ``c_0 -> c_1 -> ... -> c_k`` along edges of the mode graph
(:func:`nonprehensile.model.graph.mode_graph`) with ``c_0`` in the start set and ``c_k`` in
the goal set, **lazily** and in order of cost:

    cost = Σ_{i=0..k} (w[mode(c_i)] + p[c_i])  +  Σ_{i=1..k} (|Δdim(c_{i-1}, c_i)| + p[c_{i-1}, c_i])

* ``|Δdim|`` is the change of dimension of the control-state set along the edge, i.e. the
  number of constraints switched on or off: the thesis's "fewest dimension changes".
* ``w`` is a weight per mode, paid each time a combination of that mode is in the sequence
  (start and goal included): by default slide and slide-roll cost 2 (as much as switching one
  more pair of constraints), the others 0, because friction-driven modes are hard to enter,
  leave and control (§7.2). They are penalised, never forbidden: completeness needs them.
* ``p`` are the feedback penalties, 0 until a failure is reported (below).

Ties in cost are broken by the number of jumps ``k`` (fewer first), then by the tuple of
combination names (lexicographically), so that the order is total and deterministic. Each
mode is entered at most ``max_visits`` times in a sequence (2 by default, the thesis's rule;
the start counts as a visit; the graph has no edge between two combinations of one mode, so
every combination of a mode in the sequence is one entry), which makes the set finite.

**Search.** Best-first over partial sequences (a priority queue keyed by cost so far plus an
exact lower bound of the cost still to pay, ``(cost, jumps)`` lexicographic shortest
distance to the goal set ignoring the visit limit; then the names). The key never decreases
from a partial sequence to its extensions and is exact on complete ones, so complete
sequences come out in key order; every partial sequence is generated once, by its one
parent, so none comes twice; partial sequences that cannot reach the goal set within the
visit limit are dropped (an exact test), so the search ends as soon as none is left, and
every sequence comes eventually (the tree of partial sequences is finite). Costs are exact
rationals inside (``fractions.Fraction``): ties are ties, whatever the weights.

**Feedback** (beyond the thesis, like the lead of OMPL's Syclop): the lower level reports
what it learned. ``report_failure(edge=(a, b))`` adds ``failure_penalty`` (config, default
4) to the cost of every later traversal of that edge; ``report_failure(node=c)`` adds it to
every later visit of combination ``c`` (a mode name penalises each of its combinations).
``report_success`` takes ``success_credit`` back off (never below zero). Penalties
accumulate over reports and are shared by every search of the planner; a running search
re-keys its queue at its next step, so what it yields next follows the new costs, still
without repeats and still complete. A sequence's reported ``cost`` is its cost when
yielded (so with feedback, costs down the list may decrease); ``penalty`` is the part of
it due to feedback.

Examples
--------
>>> planner = SequencePlanner()
>>> search = planner.sequences("FF", "FN")          # grasp to rolling about corner A
>>> [str(next(search)) for _ in range(2)]
['FF -> FN', 'FF -> FN -> FF -> FN']
>>> planner.report_failure(edge=("FF", "FN"))      # the grasp -> roll segment failed
>>> [(str(s), s.cost) for s in (next(search), next(search))]   # the next ones go round it
[('FF -> NN -> FN', 8.0), ('FF -> LL -> LN -> FN', 8.0)]
"""

from __future__ import annotations

import dataclasses
import heapq
import math
from collections import Counter
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from numbers import Real
from types import MappingProxyType
from typing import Any

from nonprehensile.model.constants import MODES

__all__ = [
    "DEFAULT_MODE_WEIGHTS",
    "ModeSequence",
    "SequenceConfig",
    "SequenceEdge",
    "SequencePlanner",
    "SequenceSearch",
]

#: Weight paid per visit of a combination of each mode: the friction-driven modes (slide,
#: slide-roll) are discouraged, as §7.2 suggests, but stay reachable.
DEFAULT_MODE_WEIGHTS: Mapping[str, float] = MappingProxyType(
    {"grasp": 0.0, "slide": 2.0, "roll": 0.0, "slide-roll": 2.0, "free-flight": 0.0})


def _nonnegative(field_name: str, value: Any, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(value) \
            or value < 0 or (positive and value == 0):
        bound = "> 0" if positive else ">= 0"
        raise ValueError(f"{field_name}: must be a finite number {bound} (got {value!r})")
    return float(value)


@dataclass(frozen=True)
class SequenceConfig:
    """The sequence planner's settings (immutable).

    Parameters
    ----------
    mode_weights
        Weight per visit of a combination of each mode (finite, >= 0). Modes not given keep
        their default (:data:`DEFAULT_MODE_WEIGHTS`: slide and slide-roll 2, others 0).
    max_visits
        How many times a mode may be entered in one sequence (>= 1; the thesis: 2).
    failure_penalty
        Added to an edge's or a combination's cost per reported failure (> 0).
    success_credit
        Taken off that penalty per reported success (>= 0; never below zero).

    Examples
    --------
    >>> SequenceConfig(mode_weights={"slide": 5}).mode_weights["slide"]
    5.0
    >>> SequenceConfig(max_visits=0)
    Traceback (most recent call last):
    ...
    ValueError: max_visits: must be an integer >= 1 (got 0)
    """

    mode_weights: Mapping[str, float] = field(default_factory=lambda: DEFAULT_MODE_WEIGHTS)
    max_visits: int = 2
    failure_penalty: float = 4.0
    success_credit: float = 4.0

    def __post_init__(self) -> None:
        if not isinstance(self.mode_weights, Mapping):
            raise ValueError(f"mode_weights: must be a mapping of mode -> weight (got {self.mode_weights!r})")
        weights = dict(DEFAULT_MODE_WEIGHTS)
        for mode, w in self.mode_weights.items():
            if mode not in MODES:
                raise ValueError(f"mode_weights: unknown mode {mode!r} (choose from {', '.join(MODES)})")
            weights[mode] = _nonnegative(f"mode_weights[{mode!r}]", w)
        object.__setattr__(self, "mode_weights", MappingProxyType(weights))
        if isinstance(self.max_visits, bool) or not isinstance(self.max_visits, int) or self.max_visits < 1:
            raise ValueError(f"max_visits: must be an integer >= 1 (got {self.max_visits!r})")
        object.__setattr__(self, "failure_penalty",
                           _nonnegative("failure_penalty", self.failure_penalty, positive=True))
        object.__setattr__(self, "success_credit", _nonnegative("success_credit", self.success_credit))

    __hash__ = None  # type: ignore[assignment]  # holds a mapping


@dataclass(frozen=True)
class SequenceEdge:
    """One jump of a sequence: an edge of the mode graph with its labels."""

    source: str
    target: str
    guards: tuple[str, ...]
    kinds: tuple[str, ...]
    impact: bool
    ddim: int

    def to_json_dict(self) -> dict[str, Any]:
        return {"source": self.source, "target": self.target, "guards": list(self.guards),
                "kinds": list(self.kinds), "impact": self.impact, "ddim": self.ddim}


@dataclass(frozen=True)
class ModeSequence:
    """One mode sequence, start to goal (immutable).

    Attributes
    ----------
    combinations
        The combinations visited, start first (``("FF", "FN")``).
    modes
        Their modes (``("grasp", "roll")``).
    cost
        Its cost when it was produced (module docstring), penalties included.
    jumps
        Number of jumps, ``len(combinations) - 1``.
    edges
        The jumps, in order, with their guard names, kinds, impact flags and Δdim.
    penalty
        The part of ``cost`` due to reported failures (0 without feedback).
    """

    combinations: tuple[str, ...]
    modes: tuple[str, ...]
    cost: float
    jumps: int
    edges: tuple[SequenceEdge, ...]
    penalty: float = 0.0

    def __post_init__(self) -> None:
        n = len(self.combinations)
        if n == 0 or len(self.modes) != n or self.jumps != n - 1 or len(self.edges) != n - 1:
            raise ValueError("combinations: a sequence needs one mode per combination and one edge per jump")

    # A sequence reads as its combinations: ``tuple(seq)``, ``seq[-1]``, ``len(seq)``.
    def __iter__(self) -> Iterator[str]:
        return iter(self.combinations)

    def __len__(self) -> int:
        return len(self.combinations)

    def __getitem__(self, index: Any) -> Any:
        return self.combinations[index]

    @property
    def edge_pairs(self) -> tuple[tuple[str, str], ...]:
        """The jumps as ``(source, target)`` pairs."""
        return tuple(zip(self.combinations[:-1], self.combinations[1:]))

    def __str__(self) -> str:
        return " -> ".join(self.combinations)

    def to_json_dict(self) -> dict[str, Any]:
        """JSON form; ``"modes"`` lists the combinations (the CLI's key), ``"mode_names"`` the modes."""
        return {"modes": list(self.combinations), "mode_names": list(self.modes), "cost": self.cost,
                "jumps": self.jumps, "penalty": self.penalty,
                "edges": [e.to_json_dict() for e in self.edges]}


class SequencePlanner:
    """Mode sequences over a mode graph, lazily in order of cost, with failure feedback.

    Parameters
    ----------
    config
        :class:`SequenceConfig` (weights, visit limit, penalties).
    **settings
        Instead of ``config``: its fields (``mode_weights=``, ``max_visits=``, ...).
    graph
        The mode graph (a ``networkx.DiGraph`` whose nodes carry ``mode`` and ``dim``, whose
        edges may carry ``ddim``, ``guards``, ``kinds`` and ``impact``); default
        ``mode_graph(params)``. It is read once: later changes to it are not seen.
    params
        :class:`~nonprehensile.model.params.Params` for the default graph.

    Examples
    --------
    >>> next(SequencePlanner().sequences("FF", "FF")).combinations   # no jump at all
    ('FF',)
    >>> seq = next(SequencePlanner(mode_weights={"slide": 0}).sequences("FF", "NN"))
    >>> tuple(seq), seq[-1], len(seq)
    (('FF', 'NN'), 'NN', 2)
    """

    def __init__(self, config: SequenceConfig | None = None, *, graph: Any = None, params: Any = None,
                 **settings: Any) -> None:
        if settings:
            if config is not None:
                raise ValueError("config: give a SequenceConfig or its fields, not both")
            unknown = sorted(set(settings) - {f.name for f in dataclasses.fields(SequenceConfig)})
            if unknown:
                raise ValueError(f"{unknown[0]}: not a setting of the sequence planner "
                                 f"(choose from {', '.join(f.name for f in dataclasses.fields(SequenceConfig))})")
            config = SequenceConfig(**settings)
        self.config = SequenceConfig() if config is None else config
        if not isinstance(self.config, SequenceConfig):
            raise ValueError(f"config: must be a SequenceConfig (got {type(self.config).__name__})")
        if graph is None:
            from nonprehensile.model.graph import mode_graph

            graph = mode_graph(params)
        self._mode: dict[str, str] = {}
        for node, attrs in graph.nodes(data=True):
            mode = attrs.get("mode")
            if mode not in self.config.mode_weights or not isinstance(attrs.get("dim"), int):
                raise ValueError(f"graph: node {node!r} needs a known mode and an integer dim (got {attrs!r})")
            self._mode[node] = mode
        self._combinations = tuple(graph.nodes)
        self._edges: dict[tuple[str, str], SequenceEdge] = {}
        for a, b, attrs in graph.edges(data=True):
            ddim = attrs.get("ddim", graph.nodes[b]["dim"] - graph.nodes[a]["dim"])
            self._edges[a, b] = SequenceEdge(a, b, tuple(attrs.get("guards", ())), tuple(attrs.get("kinds", ())),
                                             bool(attrs.get("impact", False)), int(ddim))
        # successors sorted by name: every loop over them is deterministic
        self._succ = {c: tuple(sorted(b for (a, b) in self._edges if a == c)) for c in self._combinations}
        self._pred = {c: tuple(sorted(a for (a, b) in self._edges if b == c)) for c in self._combinations}
        self._node_penalty: dict[str, Fraction] = {}
        self._edge_penalty: dict[tuple[str, str], Fraction] = {}
        self._version = 0  # bumped at every change of a penalty; searches re-key on it

    # ---------------------------------------------------------------- vocabulary

    @property
    def combinations(self) -> tuple[str, ...]:
        """The graph's combinations, in its order."""
        return self._combinations

    def resolve(self, spec: str | Iterable[str], field_name: str = "start") -> frozenset[str]:
        """The set of combinations named by ``spec``: a mode or combination name, or several.

        Examples
        --------
        >>> sorted(SequencePlanner().resolve(["roll", "FF"]))
        ['FF', 'FN', 'NF']
        >>> SequencePlanner().resolve("XX", "goal")
        Traceback (most recent call last):
        ...
        ValueError: goal: unknown mode or combination 'XX' (choose from grasp, slide, roll, slide-roll, free-flight; FF, LL, RR, FN, NF, LN, NL, RN, NR, NN)
        """
        names = [spec] if isinstance(spec, str) else list(spec)
        out: set[str] = set()
        for name in names:
            if name in self._mode:
                out.add(name)
            elif isinstance(name, str) and name in self.config.mode_weights:
                out.update(c for c in self._combinations if self._mode[c] == name)
            else:
                modes = [m for m in MODES if m in self._mode.values()]
                raise ValueError(f"{field_name}: unknown mode or combination {name!r} (choose from "
                                 f"{', '.join(modes)}; {', '.join(self._combinations)})")
        if not out:
            raise ValueError(f"{field_name}: names no combination (got {spec!r})")
        return frozenset(out)

    # ---------------------------------------------------------------- feedback

    def _targets(self, edge: Any, node: Any, verb: str) -> tuple[dict, list]:
        if (edge is None) == (node is None):
            raise ValueError(f"{verb}: give exactly one of edge=(source, target) or node=combination")
        if edge is not None:
            try:
                key = tuple(edge)
            except TypeError:
                key = ()
            if len(key) != 2 or key not in self._edges:
                raise ValueError(f"edge: {edge!r} is not an edge of the mode graph")
            return self._edge_penalty, [key]
        return self._node_penalty, sorted(self.resolve(node, "node"))

    def report_failure(self, *, edge: tuple[str, str] | None = None, node: str | None = None) -> None:
        """A segment across ``edge`` (or in combination/mode ``node``) failed: add
        ``config.failure_penalty`` to its cost for every sequence produced from now on."""
        table, keys = self._targets(edge, node, "report_failure")
        step = Fraction(self.config.failure_penalty)
        for k in keys:
            table[k] = table.get(k, Fraction(0)) + step
        self._version += 1

    def report_success(self, *, edge: tuple[str, str] | None = None, node: str | None = None) -> None:
        """A segment across ``edge`` (or in ``node``) succeeded: take ``config.success_credit``
        off its penalty (never below zero)."""
        table, keys = self._targets(edge, node, "report_success")
        credit = Fraction(self.config.success_credit)
        for k in keys:
            if table.get(k):
                table[k] = max(Fraction(0), table[k] - credit)
                self._version += 1

    def penalties(self) -> dict[str, dict]:
        """The current non-zero penalties: ``{"nodes": {c: p}, "edges": {(a, b): p}}``."""
        return {"nodes": {k: float(v) for k, v in sorted(self._node_penalty.items()) if v},
                "edges": {k: float(v) for k, v in sorted(self._edge_penalty.items()) if v}}

    # ---------------------------------------------------------------- costs

    def _node_cost(self, c: str, with_penalty: bool = True) -> Fraction:
        w = Fraction(self.config.mode_weights[self._mode[c]])
        return w + self._node_penalty.get(c, 0) if with_penalty else w

    def _step_cost(self, a: str, b: str, with_penalty: bool = True) -> Fraction:
        """The cost of jumping a -> b and visiting b."""
        base = abs(self._edges[a, b].ddim) + self._node_cost(b, with_penalty)
        return base + self._edge_penalty.get((a, b), 0) if with_penalty else base

    def cost(self, combinations: Iterable[str], *, with_penalty: bool = True) -> float:
        """The cost of a sequence of combinations under the current penalties (or without).

        Examples
        --------
        >>> SequencePlanner().cost(["FF", "LL", "LN", "FN"])   # |Δdim| 1 + 2 + 1, weights 2 + 2
        8.0
        """
        return float(self._exact_cost(tuple(combinations), with_penalty))

    def _exact_cost(self, seq: tuple[str, ...], with_penalty: bool = True) -> Fraction:
        for a, b in zip(seq[:-1], seq[1:]):
            if (a, b) not in self._edges:
                raise ValueError(f"combinations: {a} -> {b} is not an edge of the mode graph")
        if not seq or seq[0] not in self._mode:
            raise ValueError(f"combinations: must start with a combination of the graph (got {seq!r})")
        total = self._node_cost(seq[0], with_penalty)
        for a, b in zip(seq[:-1], seq[1:]):
            total += self._step_cost(a, b, with_penalty)
        return total

    # ---------------------------------------------------------------- search

    def sequences(self, start: str | Iterable[str], goal: str | Iterable[str]) -> SequenceSearch:
        """The mode sequences from ``start`` to ``goal`` (mode or combination names, or sets
        of them), lazily, cheapest first; the iterator ends when none is left.

        Bad names raise ``ValueError`` here, not at the first ``next``.
        """
        return SequenceSearch(self, self.resolve(start, "start"), self.resolve(goal, "goal"))

    def _make(self, seq: tuple[str, ...]) -> ModeSequence:
        cost = self._exact_cost(seq)
        return ModeSequence(
            combinations=seq, modes=tuple(self._mode[c] for c in seq), cost=float(cost), jumps=len(seq) - 1,
            edges=tuple(self._edges[a, b] for a, b in zip(seq[:-1], seq[1:])),
            penalty=float(cost - self._exact_cost(seq, with_penalty=False)))


@dataclass
class SequenceSearch(Iterator[ModeSequence]):
    """A running enumeration (from :meth:`SequencePlanner.sequences`): an iterator of
    :class:`ModeSequence`. ``produced`` and ``expanded`` count sequences yielded and partial
    sequences taken from the queue."""

    planner: SequencePlanner
    start: frozenset[str]
    goal: frozenset[str]
    produced: int = 0
    expanded: int = 0
    _heap: list = field(default_factory=list, repr=False)
    _version: int = field(default=-1, repr=False)
    _h: dict = field(default_factory=dict, repr=False)
    _step: dict = field(default_factory=dict, repr=False)
    _node: dict = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        self._refresh_costs()
        for s in sorted(self.start):
            seq = (s,)
            if self._completable(seq):
                self._push(seq, self._node[s])

    def _refresh_costs(self) -> None:
        """Step costs and the exact lower bound ``h`` under the planner's current penalties."""
        pl = self.planner
        self._version = pl._version
        # The costs are sums of floats' exact values (weights, penalties), dyadic rationals:
        # scaled by the largest denominator they are integers, whose sums are exact too and
        # ~10x cheaper than Fraction's (a long enumeration with feedback re-keys its queue
        # at every report). The order is the exact one either way.
        step = {(a, b): pl._step_cost(a, b) for (a, b) in pl._edges}
        node = {c: pl._node_cost(c) for c in pl._mode}
        scale = math.lcm(*(v.denominator for v in (*step.values(), *node.values())))
        self._step = {k: v.numerator * (scale // v.denominator) for k, v in step.items()}
        self._node = {k: v.numerator * (scale // v.denominator) for k, v in node.items()}
        # (cost, jumps) lexicographic shortest distance to the goal set, by Dijkstra backwards;
        # the visit limit is ignored, so it is a lower bound (and a consistent one).
        h: dict[str, tuple[int, int]] = {}
        queue = [(0, 0, g) for g in sorted(self.goal)]
        while queue:
            cost, jumps, b = heapq.heappop(queue)
            if b in h:
                continue
            h[b] = (cost, jumps)
            for a in pl._pred[b]:
                if a not in h:
                    heapq.heappush(queue, (cost + self._step[a, b], jumps + 1, a))
        self._h = h

    def _cost_to_come(self, seq: tuple[str, ...]) -> int:
        """``planner._exact_cost(seq)`` (scaled) from the refreshed tables, without its edge
        checks (every queued prefix is a path of the graph)."""
        step = self._step
        total = self._node[seq[0]]
        for a, b in zip(seq[:-1], seq[1:]):
            total += step[a, b]
        return total

    def _push(self, seq: tuple[str, ...], g: int) -> None:
        hc, hj = self._h[seq[-1]]
        heapq.heappush(self._heap, (g + hc, len(seq) - 1 + hj, seq, g))

    def _completable(self, seq: tuple[str, ...]) -> bool:
        """Whether ``seq`` may be completed within the visit limit: a goal is reachable from its
        end through combinations whose mode has a visit left (a path that needs two visits of
        one mode may pass this test and then fail to complete; it is expanded and dropped,
        never yielded)."""
        if seq[-1] not in self._h:
            return False
        if seq[-1] in self.goal:
            return True
        limit = self.planner.config.max_visits
        mode = self.planner._mode
        used = Counter(mode[c] for c in seq)
        succ = self.planner._succ
        seen: set[str] = set()
        todo = [seq[-1]]
        while todo:
            for b in succ[todo.pop()]:
                if b not in seen and used[mode[b]] < limit:
                    if b in self.goal:
                        return True
                    seen.add(b)
                    todo.append(b)
        return False

    def __iter__(self) -> SequenceSearch:
        return self

    def __next__(self) -> ModeSequence:
        if self._version != self.planner._version:  # feedback arrived: re-key the queue
            self._refresh_costs()
            entries, self._heap = self._heap, []
            for _, _, seq, _ in entries:
                self._push(seq, self._cost_to_come(seq))
        limit = self.planner.config.max_visits
        while self._heap:
            _, _, seq, g = heapq.heappop(self._heap)
            self.expanded += 1
            mode = self.planner._mode
            used = Counter(mode[c] for c in seq)
            for b in self.planner._succ[seq[-1]]:
                if used[mode[b]] < limit:
                    child = seq + (b,)
                    if self._completable(child):
                        self._push(child, g + self._step[seq[-1], b])
            if seq[-1] in self.goal:
                self.produced += 1
                return self.planner._make(seq)
        raise StopIteration
