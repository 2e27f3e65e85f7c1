"""RRT and RG-RRT (Algorithm 2) for one contact mode of the palm — the same code, two strategies.

Main loop (Appendix C): sample ``z_rand`` (the goal with probability ``goal_bias``), find the
nearest node by the weighted normalised metric, and — for RG-RRT — accept it only if some
state of the node's reachable-set approximation R(z_near) is closer to ``z_rand`` than
``z_near`` itself (otherwise draw again); then extend with the best of N admissible inputs
(those whose combination stays consistent over the step), add the node, compute its R set,
and stop when a node lies in the goal region or the tree holds ``max_samples`` nodes.

:class:`RRTPlanner` is the palm's front end to the generic search
(:class:`~nonprehensile.planning.search.interface.TreeSearch`) with a
:class:`~nonprehensile.planning.search.interface.Strategy` (RG-RRT, RRT, or one registered as a planner
in :mod:`nonprehensile.planning.registry`): every mode runs the one compiled loop
of :mod:`._loop` with its propagator's compiled functions
(:meth:`~nonprehensile.planning.palm.propagators.GraspPropagator.compiled`,
:meth:`~nonprehensile.planning.palm.propagators.ModelPropagator.compiled`), and the search's tree
is turned into a :class:`~nonprehensile.planning.palm.result.PlanResult` by the propagator's
``path_states``.  Nearest neighbours are exact, with the goal sample's nearest node tracked
incrementally; three methods return the same node: a grid over the positions with per-cell
pruning (``nearest="grid"``, default; 1.4× faster than the scan at 10^4 nodes, 4–6× at
5·10^4–10^5), a plain scan (``"brute"``) and a periodically rebuilt k-d tree (``"kdtree"``);
see ``benchmarks/bench_planner.py``.

Compilation is kept out of the planning time: before the clock starts, the search calls the
loop once on a two-node scratch tree with a throwaway generator (that triggers Numba's
compilation, or its load from the on-disk cache, in a fresh process) and reports that time as
``PlanResult.compile_time_s``. The warm-up touches neither the planner's generator nor its
arrays, so the plan is the same bit for bit.
"""

from __future__ import annotations

from dataclasses import InitVar, dataclass, replace
from typing import Any

import numpy as np

from nonprehensile import checks
from nonprehensile.model.layout import OBJECT, PALM
from nonprehensile.planning.palm.result import PlanPath, PlanResult, PlanStatus, PlanTree
from nonprehensile.planning.search.interface import (
    MAX_ITERATIONS,
    MAX_SAMPLES,
    NEAREST_METHODS,
    RG_RRT,
    RRT,
    Propagator,
    SearchStatus,
    Strategy,
    Termination,
    TreeSearch,
    check_count,
)
from nonprehensile.planning.search.problem import PlanningProblem
from nonprehensile.planning.search.state_space import DEFAULT_GOAL_BIAS

__all__ = ["NEAREST_METHODS", "MAX_SAMPLES", "RRTPlanner", "plan_result"]

_STATUS = {SearchStatus.SOLVED: PlanStatus.SOLVED, SearchStatus.APPROXIMATE: PlanStatus.APPROXIMATE,
           SearchStatus.FAILED: PlanStatus.FAILED}
#: what a palm propagator adds to the Propagator protocol
_PALM_METHODS = ("initial_node", "path_states", "mode", "combination", "params")

@dataclass
class RRTPlanner:
    """The tree planner (RG-RRT, RRT, ...) for one contact mode of the palm.

    Parameters
    ----------
    problem : PlanningProblem
    propagator : GraspPropagator or ModelPropagator
        Any palm propagator: the :class:`~nonprehensile.planning.search.interface.Propagator`
        protocol plus ``initial_node``, ``path_states``, ``mode``, ``combination``, ``params``.
    strategy : Strategy
        :data:`~nonprehensile.planning.search.interface.RG_RRT` (default),
        :data:`~nonprehensile.planning.search.interface.RRT` or another; the plan records its name.
    max_samples : int
        Sample cap: maximum tree size (Appendix C ``threshold``).
    seed : int or None
        Seed of the ``numpy.random.Generator``; the same seed gives the same plan.
    goal_bias : float
        Probability of sampling the goal (Appendix C ``bias``).
    max_iterations : int or None
        Cap on random samples drawn (RG rejections included); default ``50 * max_samples``.
    nearest : {"grid", "brute", "kdtree"}
        Nearest-neighbour method (all exact: the same plan).
    keep_tree : bool
        Attach the tree to the result (for plotting).
    task : str or None
        Task name recorded in the result.
    rg : bool or None
        The older spelling of ``strategy`` (True: RG-RRT, False: RRT), kept for callers written
        before strategies; it replaces ``strategy`` when given.
    """

    problem: PlanningProblem
    propagator: Any
    strategy: Strategy = RG_RRT
    max_samples: int = 10_000
    seed: int | None = None
    goal_bias: float = DEFAULT_GOAL_BIAS
    max_iterations: int | None = None
    nearest: str = "grid"
    keep_tree: bool = True
    task: str | None = None
    rg: InitVar[bool | None] = None

    @property
    def name(self) -> str:
        """The planner's name (its strategy's)."""
        return self.strategy.name

    def __post_init__(self, rg: bool | None = None) -> None:
        if rg is not None:
            self.strategy = RG_RRT if checks.flag("rg", rg) else RRT
        self._validate()

    def _validate(self) -> None:
        """One-line ``ValueError`` naming the first bad argument (fields are mutable, so
        :meth:`solve` checks again)."""
        if not isinstance(self.problem, PlanningProblem):
            raise ValueError(f"problem: expected a PlanningProblem (got {type(self.problem).__name__})")
        if not isinstance(self.propagator, Propagator) or not all(hasattr(self.propagator, a) for a in _PALM_METHODS):
            raise ValueError(f"propagator: expected a GraspPropagator or ModelPropagator "
                             f"(got {type(self.propagator).__name__})")
        if not isinstance(self.strategy, Strategy):
            raise ValueError(f"strategy: expected a Strategy (RRT, RG_RRT, ...; got {type(self.strategy).__name__})")
        check_count("max_samples", self.max_samples, 1, MAX_SAMPLES)
        checks.seed("seed", self.seed)
        gb = self.goal_bias
        if not checks.is_number(gb) \
                or not 0.0 <= gb < 1.0:
            raise ValueError(f"goal_bias: must be a number in [0, 1) (got {gb!r})")
        if self.max_iterations is not None:
            check_count("max_iterations", self.max_iterations, 1, MAX_ITERATIONS)
        checks.choice("nearest", self.nearest, NEAREST_METHODS)
        checks.flag("keep_tree", self.keep_tree)
        if self.task is not None and not isinstance(self.task, str):
            raise ValueError(f"task: must be a name or None (got {type(self.task).__name__})")

    def search(self) -> TreeSearch:
        """The generic search this planner runs."""
        pb = self.problem
        return TreeSearch(pb.space, self.propagator, self.propagator.initial_node(pb), pb.goal,
                          strategy=self.strategy,
                          seed=self.seed, goal_bias=float(self.goal_bias), nearest=self.nearest,
                          max_samples=int(self.max_samples))

    def solve(self, termination: Termination | None = None) -> PlanResult:
        """Plan; returns a :class:`PlanResult` (``bool(result.status)`` when solved).

        ``termination`` None: the goal, ``max_samples`` nodes or ``max_iterations`` samples.
        With a :class:`~nonprehensile.planning.search.interface.Termination`, its caps (when given)
        replace those, and it may add a time budget, a caller's condition, or grow the tree to
        its cap whatever it reaches (``stop_at_goal=False``, for studies).
        """
        self._validate()
        term = Termination() if termination is None else termination
        if not isinstance(term, Termination):
            raise ValueError(f"termination: expected a Termination (got {type(term).__name__})")
        if term.max_iterations is None and self.max_iterations is not None:
            term = replace(term, max_iterations=int(self.max_iterations))
        sr = self.search().solve(term)
        return plan_result(self.problem, self.propagator, sr, planner=self.name, seed=self.seed, task=self.task,
                           keep_tree=self.keep_tree,
                           stats={"rg_rejections": sr.rg_rejections, "inconsistent_inputs": sr.inconsistent})


def plan_result(problem: PlanningProblem, prop: Any, sr: Any, *, planner: str, seed: int | None, task: str | None,
                keep_tree: bool, stats: dict[str, int], **extra: Any) -> PlanResult:
    """The :class:`PlanResult` of a search's result ``sr`` (its path, through the propagator's
    ``path_states``) for a palm propagator: every tree planner's (RG-RRT, RRT, SST)."""
    pb = problem
    idx = sr.path
    world, z = prop.path_states(sr.nodes[idx])
    path = PlanPath(times=np.arange(len(idx)) * prop.dt, object_world=world, object_palm=z[:, OBJECT],
                    palm=z[:, PALM], palm_accel=sr.inputs[idx[1:]].copy(),
                    contact_forces=sr.forces[idx[1:]].copy(),
                    combinations=tuple(prop.combination for _ in idx[1:]))
    tree = PlanTree(sr.nodes[:, : pb.space.dim].copy(), sr.parent.copy()) if keep_tree else None
    goal = pb.goal
    target = goal.target if goal.target is not None else np.full(6, np.nan)
    tol = np.asarray(getattr(goal, "tolerance", np.nan), dtype=float)
    tol = tol.copy() if tol.shape == (6,) else np.full(6, np.nan)
    from nonprehensile.model import Params

    # the task's one Params travels on into the plan (a system that is not a palm has none)
    params = prop.params if isinstance(prop.params, Params) else None
    return PlanResult(status=_STATUS[sr.status], planner=planner, mode=prop.mode, seed=seed,
                      samples=sr.samples, iterations=sr.iterations, time_s=sr.time_s,
                      goal_distance=sr.goal_distance, dt=float(prop.dt), goal=np.array(target, dtype=float),
                      tolerance=tol, start_z=pb.start_z.copy(), path=path, task=task,
                      params=params, stats=stats, tree=tree, compile_time_s=sr.compile_time_s, **extra)
