"""RRT and RG-RRT (Algorithm 2) for one contact mode — the same code, RG test on or off.

Main loop (Appendix C): sample ``z_rand`` (the goal with probability ``goal_bias``), find the
nearest node by the weighted normalised metric, and — for RG-RRT — accept it only if some
state of the node's reachable-set approximation R(z_near) is closer to ``z_rand`` than
``z_near`` itself (otherwise draw again); then extend with the best of N admissible inputs
(those whose combination stays consistent over the step), add the node, compute its R set,
and stop when a node lies in the goal region or the tree holds ``max_samples`` nodes.

In grasp the whole loop runs in a compiled kernel (:mod:`._grasp_kernel`); the other modes run
the compiled loop of :mod:`._mode_kernel` with the same dynamics as
:class:`~nonprehensile.planning.propagators.ModelPropagator`.  Nearest
neighbours are exact in both, with the goal sample's nearest node tracked incrementally. In
grasp three methods return the same node: a grid over the positions with per-cell pruning
(``nearest="grid"``, default; 1.4× faster than the scan at 10^4 nodes, 4–6× at
5·10^4–10^5), a plain scan
(``"brute"``) and a periodically rebuilt k-d tree (``"kdtree"``); see
``benchmarks/bench_planner.py``.

Compilation is kept out of the planning time: before the clock starts, :meth:`RRTPlanner.solve`
calls the kernel once on a two-node scratch tree with a throwaway generator (that triggers
Numba's compilation, or its load from the on-disk cache, in a fresh process) and reports that
time as ``PlanResult.compile_time_s``. The warm-up touches neither the planner's generator nor
its arrays, so the plan is the same bit for bit.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nonprehensile.planning import _grasp_kernel as _k
from nonprehensile.planning import _mode_kernel as _mk
from nonprehensile.planning.problem import PlanningProblem
from nonprehensile.planning.propagators import GraspPropagator, ModelPropagator, object_world_state

from nonprehensile.planning.result import PlanPath, PlanResult, PlanStatus, PlanTree
from nonprehensile.planning.state_space import DEFAULT_GOAL_BIAS

__all__ = ["PLANNERS", "NEAREST_METHODS", "MAX_SAMPLES", "RRTPlanner", "plan"]

PLANNERS = ("rg-rrt", "rrt")
#: Nearest-neighbour methods of the grasp kernel.
_NN_METHODS = {"grid": _k.NN_GRID, "brute": _k.NN_SCAN, "kdtree": _k.NN_KDTREE}
NEAREST_METHODS = tuple(_NN_METHODS)
#: Largest tree (the task files' cap): the arrays are allocated up front (~0.4 kB a node).
MAX_SAMPLES = 5_000_000
#: Largest ``max_iterations`` (int64 counters in the kernels).
MAX_ITERATIONS = 2**62


def _is_int(v: Any) -> bool:
    # bool is an int subclass, but True is not a count
    return isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_))


def _check_count(name: str, v: Any, low: int, high: int) -> int:
    if not _is_int(v):
        raise ValueError(f"{name}: must be an integer (got {v!r})")
    if not low <= v <= high:
        raise ValueError(f"{name}: must be between {low} and {high:,} (got {v})")
    return int(v)


def _check_seed(v: Any) -> int | None:
    if v is None:
        return None
    if not _is_int(v) or not 0 <= v < 2**63:
        raise ValueError(f"seed: must be an integer in [0, 2**63) or None (got {v!r})")
    return int(v)


def _check_bool(name: str, v: Any) -> bool:
    if not isinstance(v, (bool, np.bool_)):
        raise ValueError(f"{name}: must be True or False (got {v!r})")
    return bool(v)


def _check_choice(name: str, v: Any, choices: tuple[str, ...]) -> str:
    if not isinstance(v, str) or v not in choices:
        raise ValueError(f"{name}: expected one of {', '.join(choices)}, got {v!r}")
    return v


@dataclass
class RRTPlanner:
    """RRT / RG-RRT planner for one contact mode.

    Parameters
    ----------
    problem : PlanningProblem
    propagator : GraspPropagator or ModelPropagator
    rg : bool
        Apply the reachability-guided test (RG-RRT); False gives plain RRT.
    max_samples : int
        Sample cap: maximum tree size (Appendix C ``threshold``).
    seed : int or None
        Seed of the ``numpy.random.Generator``; the same seed gives the same plan.
    goal_bias : float
        Probability of sampling the goal (Appendix C ``bias``).
    max_iterations : int or None
        Cap on random samples drawn (RG rejections included); default ``50 * max_samples``.
    nearest : {"grid", "brute", "kdtree"}
        Nearest-neighbour method (grasp kernel only; both are exact and give the same plan).
    keep_tree : bool
        Attach the tree to the result (for plotting).
    task : str or None
        Task name recorded in the result.
    """

    problem: PlanningProblem
    propagator: Any
    rg: bool = True
    max_samples: int = 10_000
    seed: int | None = None
    goal_bias: float = DEFAULT_GOAL_BIAS
    max_iterations: int | None = None
    nearest: str = "grid"
    keep_tree: bool = True
    task: str | None = None

    @property
    def name(self) -> str:
        return "rg-rrt" if self.rg else "rrt"

    def __post_init__(self) -> None:
        self._validate()

    def _validate(self) -> None:
        """One-line ``ValueError`` naming the first bad argument (fields are mutable, so
        :meth:`solve` checks again)."""
        if not isinstance(self.problem, PlanningProblem):
            raise ValueError(f"problem: expected a PlanningProblem (got {type(self.problem).__name__})")
        if not isinstance(self.propagator, (GraspPropagator, ModelPropagator)):
            raise ValueError(f"propagator: expected a GraspPropagator or ModelPropagator "
                             f"(got {type(self.propagator).__name__})")
        _check_bool("rg", self.rg)
        _check_count("max_samples", self.max_samples, 1, MAX_SAMPLES)
        _check_seed(self.seed)
        gb = self.goal_bias
        if isinstance(gb, (bool, np.bool_)) or not isinstance(gb, (int, float, np.integer, np.floating)) \
                or not 0.0 <= gb < 1.0:
            raise ValueError(f"goal_bias: must be a number in [0, 1) (got {gb!r})")
        if self.max_iterations is not None:
            _check_count("max_iterations", self.max_iterations, 1, MAX_ITERATIONS)
        _check_choice("nearest", self.nearest, NEAREST_METHODS)
        _check_bool("keep_tree", self.keep_tree)
        if self.task is not None and not isinstance(self.task, str):
            raise ValueError(f"task: must be a name or None (got {type(self.task).__name__})")

    def solve(self) -> PlanResult:
        """Plan; returns a :class:`PlanResult` (``bool(result.status)`` when solved)."""
        self._validate()
        rng = np.random.default_rng(self.seed)
        max_it = self.max_iterations if self.max_iterations is not None else 50 * self.max_samples
        max_it = min(int(max_it), MAX_ITERATIONS)
        if isinstance(self.propagator, GraspPropagator):
            return self._solve_grasp(rng, max_it)
        return self._solve_generic(rng, max_it)

    # --------------------------------------------------------------------------------------
    def _solve_grasp(self, rng: np.random.Generator, max_it: int) -> PlanResult:
        prop: GraspPropagator = self.propagator
        pb = self.problem
        sp = pb.space
        cap = int(self.max_samples)
        nodes = np.empty((cap, 6))
        nodes[0] = pb.start
        parent = np.empty(cap, np.int64)
        inputs = np.zeros((cap, 3))
        cforces = np.zeros((cap, 4))
        reach = np.empty((cap if self.rg else 1, 5, 6))

        def run(cap, max_it, rng, nodes, parent, inputs, cforces, reach):
            return _k.grasp_rrt(
                prop.phys, float(prop.dt), int(prop.n_check), float(prop.coef), int(prop.n_inputs),
                float(self.goal_bias), sp.normalized_weights, sp.low, sp.high, pb.goal.goal,
                pb.goal.tolerance, int(cap), int(max_it), bool(self.rg), _NN_METHODS[self.nearest], rng,
                nodes, parent, inputs, cforces, reach)

        compile_s = _warm(_k.grasp_rrt, lambda: run(
            2, 0, np.random.default_rng(0), np.tile(pb.start, (2, 1)), np.empty(2, np.int64),
            np.zeros((2, 3)), np.zeros((2, 4)), np.empty((2, 5, 6))))
        t0 = time.perf_counter()
        n, it, goal_idx, rejected, inconsistent = run(cap, max_it, rng, nodes, parent, inputs, cforces, reach)
        elapsed = time.perf_counter() - t0
        nodes = nodes[:n]
        parent = parent[:n]
        if goal_idx >= 0:
            last, status = int(goal_idx), PlanStatus.SOLVED
        else:
            last = int(np.argmin(sp.distance(nodes, pb.goal.goal)))
            status = PlanStatus.APPROXIMATE if n > 1 else PlanStatus.FAILED
        idx = _chain(parent, last)
        ow = nodes[idx]
        z = prop.full_state(ow)
        path = PlanPath(times=np.arange(len(idx)) * prop.dt, object_world=ow,
                        object_palm=z[:, :6], palm=z[:, 6:], palm_accel=inputs[idx[1:]],
                        contact_forces=cforces[idx[1:]],
                        combinations=tuple("FF" for _ in idx[1:]))
        return self._result(status, n, it, elapsed, float(sp.distance(ow[-1], pb.goal.goal)),
                            path, {"rg_rejections": int(rejected), "inconsistent_inputs": int(inconsistent)},
                            PlanTree(nodes.copy(), parent.copy()) if self.keep_tree else None, compile_s)

    # --------------------------------------------------------------------------------------
    def _solve_generic(self, rng: np.random.Generator, max_it: int) -> PlanResult:
        prop: ModelPropagator = self.propagator
        pb = self.problem
        sp = pb.space
        wn = sp.normalized_weights
        goal = pb.goal.goal
        cap = int(self.max_samples)
        Z = np.zeros((cap, 12))
        parent = np.full(cap, -1, np.int64)
        inputs = np.zeros((cap, 3))
        cforces = np.zeros((cap, 4))
        Z[0] = pb.start_z
        c, bd, coef = prop._args()

        def run(max_it, rng, Z, parent, inputs, cforces):
            return _mk.mode_rrt(
                prop.pk, prop.comb_id, int(prop.face), float(prop.dt), int(prop.n_sub), prop.margins, c, bd,
                coef, int(prop.n_inputs), float(self.goal_bias), wn, sp.low, sp.high, goal, pb.goal.tolerance,
                int(max_it), bool(self.rg), rng, Z, parent, inputs, cforces)

        compile_s = _warm(_mk.mode_rrt, lambda: run(
            0, np.random.default_rng(0), np.tile(pb.start_z, (2, 1)), np.full(2, -1, np.int64),
            np.zeros((2, 3)), np.zeros((2, 4))))
        t0 = time.perf_counter()
        n, it, goal_idx, rejected, inconsistent = run(max_it, rng, Z, parent, inputs, cforces)
        Z, parent = Z[:n], parent[:n]
        S = Z[:, :6]
        elapsed = time.perf_counter() - t0
        if goal_idx >= 0:
            last, status = goal_idx, PlanStatus.SOLVED
        else:
            last = int(np.argmin(sp.distance(S[:n], goal)))
            status = PlanStatus.APPROXIMATE if n > 1 else PlanStatus.FAILED
        idx = _chain(parent[:n], last)
        zp = Z[idx]
        forces = cforces[idx[1:]]
        path = PlanPath(times=np.arange(len(idx)) * prop.dt, object_world=object_world_state(zp),
                        object_palm=zp[:, :6], palm=zp[:, 6:], palm_accel=inputs[idx[1:]],
                        contact_forces=forces,
                        combinations=tuple(prop.combination for _ in idx[1:]))
        return self._result(status, n, it, elapsed, float(sp.distance(S[last], goal)), path,
                            {"rg_rejections": int(rejected), "inconsistent_inputs": int(inconsistent)},
                            PlanTree(S[:n].copy(), parent[:n].copy()) if self.keep_tree else None, compile_s)

    def _result(self, status, n, it, elapsed, dist, path, stats, tree, compile_s) -> PlanResult:
        pb = self.problem
        params = self.propagator.params
        pd = params.to_dict() if hasattr(params, "to_dict") else {}
        return PlanResult(status=status, planner=self.name, mode=self.propagator.mode, seed=self.seed,
                          samples=int(n), iterations=int(it), time_s=float(elapsed),
                          goal_distance=dist, dt=float(self.propagator.dt), goal=pb.goal.goal.copy(),
                          tolerance=pb.goal.tolerance.copy(), start_z=pb.start_z.copy(), path=path,
                          task=self.task, params={k: float(v) for k, v in pd.items()},
                          stats=stats, tree=tree, compile_time_s=float(compile_s))


def _warm(kernel: Any, call: Any) -> float:
    """Seconds spent compiling (or loading from cache) ``kernel`` by running ``call`` once;
    0.0 when this process already holds it compiled (then nothing is run)."""
    if getattr(kernel, "signatures", None):
        return 0.0
    t0 = time.perf_counter()
    call()
    return time.perf_counter() - t0


def _chain(parent: NDArray[np.int64], last: int) -> list[int]:
    idx = [last]
    while parent[idx[-1]] >= 0:
        idx.append(int(parent[idx[-1]]))
    return idx[::-1]


def plan(task: Any, *, planner: str = "rg-rrt", seed: int | None = 0, max_samples: int | None = None,
         nearest: str = "grid", keep_tree: bool = True) -> PlanResult:
    """Plan a :class:`~nonprehensile.planning.tasks.Task` (or a task name / YAML path).

    ``max_samples`` None means the task's own cap; otherwise an integer in
    [1, :data:`MAX_SAMPLES`].  Bad arguments are one-line ``ValueError`` s naming them.

    Examples
    --------
    >>> try:
    ...     plan("grasp-8.1", max_samples=0)
    ... except ValueError as exc:
    ...     print(exc)
    max_samples: must be between 1 and 5,000,000 (got 0)
    """
    from nonprehensile.planning.tasks import Task, load_task

    # the cheap checks first: a bad argument is reported before any task is read
    _check_choice("planner", planner, PLANNERS)
    _check_seed(seed)
    if max_samples is not None:
        _check_count("max_samples", max_samples, 1, MAX_SAMPLES)
    _check_choice("nearest", nearest, NEAREST_METHODS)
    _check_bool("keep_tree", keep_tree)
    if not isinstance(task, Task):
        if not isinstance(task, (str, Path)):
            raise ValueError(f"task: expected a Task, a built-in task name or a YAML path (got {type(task).__name__})")
        task = load_task(task)
    problem, prop = task.build()
    return RRTPlanner(problem, prop, rg=planner == "rg-rrt", seed=seed,
                      max_samples=task.max_samples if max_samples is None else max_samples,
                      goal_bias=task.goal_bias, nearest=nearest, keep_tree=keep_tree, task=task.name).solve()
