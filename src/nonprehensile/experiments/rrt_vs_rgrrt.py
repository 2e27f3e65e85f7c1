"""Thesis 8.1: RRT vs RG-RRT on grasp-8.1 with a fixed sample cap, over many seeds.

Honest comparisons: the summary uses only *paired* runs — seeds for which both planners
finished (an interrupted study can end between the two runs of a seed) — and every distance
is taken in the task's own planning frame: the object in W for grasp tasks, the object
relative to the palm (z[:6], ``path.object_palm``) for the other modes, whose goals are given
in that frame.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["PLANNERS", "RunRecord", "ComparisonResult", "run_comparison"]

#: The two planners compared, in the order each seed runs them.
PLANNERS = ("rrt", "rg-rrt")


@dataclass(frozen=True)
class RunRecord:
    """One planner run: the closest node's metric distance to the goal and its (x, y), both
    in the task's planning frame (W for grasp, relative to the palm otherwise)."""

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

    @property
    def paired_seeds(self) -> list[int]:
        """Seeds for which both planners finished, in order."""
        done = {p: {r.seed for r in self.of(p)} for p in PLANNERS}
        return sorted(done["rrt"] & done["rg-rrt"])

    def paired(self, planner: str) -> list[RunRecord]:
        """The runs of ``planner`` whose seed the other planner also finished."""
        seeds = set(self.paired_seeds)
        return [r for r in self.of(planner) if r.seed in seeds]

    def summary(self) -> dict[str, Any]:
        """Statistics over the paired runs only (``paired_runs`` seeds; ``unpaired_runs``
        finished runs left out)."""
        n_paired = len(self.paired_seeds)
        out: dict[str, Any] = {"task": self.task, "max_samples": self.max_samples,
                               "interrupted": self.interrupted, "paired_runs": n_paired,
                               "unpaired_runs": len(self.runs) - 2 * n_paired}
        stats = {}
        for p in PLANNERS:
            runs = self.paired(p)
            d = np.array([r.goal_distance for r in runs])
            # The thesis's figure 8.2 compares configurations: the closest node's (x, y)
            # against the goal's, as well as the planner's own weighted metric.
            e = np.array([np.hypot(r.final_xy[0] - self.goal_xy[0], r.final_xy[1] - self.goal_xy[1])
                          for r in runs])
            stats[p] = {"runs": int(d.size), "solved": int(sum(r.solved for r in runs)),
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


def run_comparison(runs: int = 1000, max_samples: int = 10_000, seed: int = 0, task: Any = "grasp-8.1",
                   progress: Callable[[int, int], None] | None = None,
                   stop_on_goal: bool = False) -> ComparisonResult:
    """Run both planners ``runs`` times with seeds ``seed … seed+runs-1``.

    As in the thesis, each run grows the tree to ``max_samples`` unless ``stop_on_goal``, and
    records the distance from the closest node to the goal, in the task's planning frame.
    A ``KeyboardInterrupt`` keeps the finished runs (``interrupted=True``).
    """
    from nonprehensile.planning.rrt import MAX_SAMPLES, RRTPlanner, _check_count
    from nonprehensile.planning.tasks import load_task

    _check_count("runs", runs, 1, 10**7)
    _check_count("max_samples", max_samples, 1, MAX_SAMPLES)
    _check_count("seed", seed, 0, 2**63 - 1 - runs)
    from nonprehensile.planning.tasks import Task

    from nonprehensile.planning.interface import Termination

    t = task if isinstance(task, Task) else load_task(task)
    problem, prop = t.build()
    # As in the thesis, the tree grows to its cap (the goal region does not stop it).
    termination = Termination(stop_at_goal=stop_on_goal)
    records: list[RunRecord] = []
    total = 2 * runs
    interrupted = False
    try:
        for i in range(runs):
            for name in PLANNERS:
                r = RRTPlanner(problem, prop, rg=name == "rg-rrt", max_samples=max_samples, seed=seed + i,
                               goal_bias=t.goal_bias, keep_tree=False, task=t.name).solve(termination)
                # the closest node in the frame the task's goal is given in (the planning state)
                frame = r.path.object_world if t.mode == "grasp" else r.path.object_palm
                last = frame[-1]
                solved = bool(np.all(np.abs(last - t.goal.array()) <= np.array(t.tolerance)))
                records.append(RunRecord(name, seed + i, solved, r.samples, r.time_s, r.goal_distance,
                                         (float(last[0]), float(last[1]))))
                if progress is not None:
                    progress(len(records), total)
    except KeyboardInterrupt:
        interrupted = True
    return ComparisonResult(t.name, max_samples, tuple(records), interrupted,
                            (float(t.goal.x), float(t.goal.y)))
