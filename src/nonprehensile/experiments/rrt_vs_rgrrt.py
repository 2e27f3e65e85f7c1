"""Thesis 8.1: RRT vs RG-RRT on grasp-8.1 with a fixed sample cap, over many seeds."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["RunRecord", "ComparisonResult", "run_comparison"]


@dataclass(frozen=True)
class RunRecord:
    """One planner run: final distance to the goal and the closest node's (x, y)."""

    planner: str
    seed: int
    solved: bool
    samples: int
    time_s: float
    goal_distance: float
    final_xy: tuple[float, float]


@dataclass(frozen=True)
class ComparisonResult:
    """All finished runs, and the summary statistics (``interrupted`` if cut short)."""

    task: str
    max_samples: int
    runs: tuple[RunRecord, ...]
    interrupted: bool = False
    goal_xy: tuple[float, float] = (0.0, 0.0)

    def of(self, planner: str) -> list[RunRecord]:
        return [r for r in self.runs if r.planner == planner]

    def summary(self) -> dict[str, Any]:
        out: dict[str, Any] = {"task": self.task, "max_samples": self.max_samples,
                               "interrupted": self.interrupted}
        stats = {}
        for p in ("rrt", "rg-rrt"):
            d = np.array([r.goal_distance for r in self.of(p)])
            # The thesis's figure 8.2 compares configurations: the closest node's (x, y)
            # against the goal's, as well as the planner's own weighted metric.
            e = np.array([np.hypot(r.final_xy[0] - self.goal_xy[0], r.final_xy[1] - self.goal_xy[1])
                          for r in self.of(p)])
            stats[p] = {"runs": int(d.size), "solved": int(sum(r.solved for r in self.of(p))),
                        "mean_distance": float(d.mean()) if d.size else None,
                        "median_distance": float(np.median(d)) if d.size else None,
                        "mean_position_error_m": float(e.mean()) if e.size else None,
                        "median_position_error_m": float(np.median(e)) if e.size else None}
        out["planners"] = stats

        def improvement(key: str) -> float | None:
            a, b = stats["rrt"][key], stats["rg-rrt"][key]
            return (a - b) / a if a and b is not None else None

        out["relative_improvement_mean"] = improvement("mean_distance")
        out["relative_improvement_median"] = improvement("median_distance")
        out["relative_improvement_position_mean"] = improvement("mean_position_error_m")
        return out

    def to_json_dict(self) -> dict[str, Any]:
        d = self.summary()
        d["runs"] = [r.__dict__ | {"final_xy": list(r.final_xy)} for r in self.runs]
        return d


def run_comparison(runs: int = 1000, max_samples: int = 10_000, seed: int = 0, task: str = "grasp-8.1",
                   progress: Callable[[int, int], None] | None = None,
                   stop_on_goal: bool = False) -> ComparisonResult:
    """Run both planners ``runs`` times with seeds ``seed … seed+runs-1``.

    As in the thesis, each run grows the tree to ``max_samples`` unless ``stop_on_goal``, and
    records the distance from the closest node to the goal.  A ``KeyboardInterrupt`` keeps
    the finished runs (``interrupted=True``).
    """
    from nonprehensile.planning.rrt import RRTPlanner
    from nonprehensile.planning.tasks import load_task

    t = load_task(task)
    problem, prop = t.build()
    if not stop_on_goal:  # run to the cap: a goal region nobody reaches, same goal state
        from nonprehensile.planning.problem import GoalRegion, PlanningProblem

        problem = PlanningProblem(problem.space, problem.start,
                                  GoalRegion(problem.goal.goal, np.full(6, 1e-300)), problem.start_z)
    records: list[RunRecord] = []
    total = 2 * runs
    interrupted = False
    try:
        for i in range(runs):
            for name in ("rrt", "rg-rrt"):
                r = RRTPlanner(problem, prop, rg=name == "rg-rrt", max_samples=max_samples, seed=seed + i,
                               goal_bias=t.goal_bias, keep_tree=False, task=t.name).solve()
                last = r.path.object_world[-1]
                solved = bool(np.all(np.abs(last - t.goal.array()) <= np.array(t.tolerance)))
                records.append(RunRecord(name, seed + i, solved, r.samples, r.time_s, r.goal_distance,
                                         (float(last[0]), float(last[1]))))
                if progress is not None:
                    progress(len(records), total)
    except KeyboardInterrupt:
        interrupted = True
    return ComparisonResult(t.name, max_samples, tuple(records), interrupted,
                            (float(t.goal.x), float(t.goal.y)))
