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
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nonprehensile.planning import _grasp_kernel as _k
from nonprehensile.planning import _mode_kernel as _mk
from nonprehensile.planning.problem import PlanningProblem
from nonprehensile.planning.propagators import GraspPropagator, ModelPropagator, object_world_state

#: Nearest-neighbour methods of the grasp kernel.
_NN_METHODS = {"brute": _k.NN_SCAN, "kdtree": _k.NN_KDTREE, "grid": _k.NN_GRID}
from nonprehensile.planning.result import PlanPath, PlanResult, PlanStatus, PlanTree
from nonprehensile.planning.state_space import DEFAULT_GOAL_BIAS

__all__ = ["PLANNERS", "RRTPlanner", "plan"]

PLANNERS = ("rg-rrt", "rrt")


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

    def solve(self) -> PlanResult:
        """Plan; returns a :class:`PlanResult` (``bool(result.status)`` when solved)."""
        if self.max_samples < 1:
            raise ValueError("max_samples: must be >= 1")
        if self.nearest not in _NN_METHODS:
            raise ValueError(f"nearest: expected one of {', '.join(_NN_METHODS)}, got {self.nearest!r}")
        rng = np.random.default_rng(self.seed)
        max_it = self.max_iterations if self.max_iterations is not None else 50 * self.max_samples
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
        t0 = time.perf_counter()
        n, it, goal_idx, rejected, inconsistent = _k.grasp_rrt(
            prop.phys, float(prop.dt), int(prop.n_check), float(prop.coef), int(prop.n_inputs),
            float(self.goal_bias), sp.normalized_weights, sp.low, sp.high, pb.goal.goal,
            pb.goal.tolerance, cap, int(max_it), bool(self.rg), _NN_METHODS[self.nearest], rng,
            nodes, parent, inputs, cforces, reach)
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
                            PlanTree(nodes.copy(), parent.copy()) if self.keep_tree else None)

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
        t0 = time.perf_counter()
        n, it, goal_idx, rejected, inconsistent = _mk.mode_rrt(
            prop.pk, prop.comb_id, int(prop.face), float(prop.dt), int(prop.n_sub), prop.margins, c, bd,
            coef, int(prop.n_inputs), float(self.goal_bias), wn, sp.low, sp.high, goal, pb.goal.tolerance,
            int(max_it), bool(self.rg), rng, Z, parent, inputs, cforces)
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
                            PlanTree(S[:n].copy(), parent[:n].copy()) if self.keep_tree else None)

    def _result(self, status, n, it, elapsed, dist, path, stats, tree) -> PlanResult:
        pb = self.problem
        params = self.propagator.params
        pd = params.to_dict() if hasattr(params, "to_dict") else {}
        return PlanResult(status=status, planner=self.name, mode=self.propagator.mode, seed=self.seed,
                          samples=int(n), iterations=int(it), time_s=float(elapsed),
                          goal_distance=dist, dt=float(self.propagator.dt), goal=pb.goal.goal.copy(),
                          tolerance=pb.goal.tolerance.copy(), start_z=pb.start_z.copy(), path=path,
                          task=self.task, params={k: float(v) for k, v in pd.items()},
                          stats=stats, tree=tree)


def _chain(parent: NDArray[np.int64], last: int) -> list[int]:
    idx = [last]
    while parent[idx[-1]] >= 0:
        idx.append(int(parent[idx[-1]]))
    return idx[::-1]


def plan(task: Any, *, planner: str = "rg-rrt", seed: int | None = 0, max_samples: int | None = None,
         nearest: str = "grid", keep_tree: bool = True) -> PlanResult:
    """Plan a :class:`~nonprehensile.planning.tasks.Task` (or a task name / YAML path)."""
    from nonprehensile.planning.tasks import Task, load_task

    if not isinstance(task, Task):
        task = load_task(task)
    if planner not in PLANNERS:
        raise ValueError(f"planner: expected one of {', '.join(PLANNERS)}, got {planner!r}")
    problem, prop = task.build()
    return RRTPlanner(problem, prop, rg=planner == "rg-rrt", seed=seed,
                      max_samples=max_samples or task.max_samples, goal_bias=task.goal_bias,
                      nearest=nearest, keep_tree=keep_tree, task=task.name).solve()
