"""Thesis 8.1: RRT vs RG-RRT on grasp-8.1 with a fixed sample cap, over many seeds.

Honest comparisons: the summary uses only *paired* runs — seeds for which both planners
finished (an interrupted study can end between the two runs of a seed) — and every distance
is taken in the task's own planning frame: the object in W for grasp tasks, the object
relative to the palm (z[:6], ``path.object_palm``) for the other modes, whose goals are given
in that frame.

The study (issue 11): :func:`comparison_study` describes the same runs for
:func:`nonprehensile.studies.run_study` (one run description per planner and seed, run by
:func:`study_run` on any worker), and :func:`summary_from_rows` computes the same paired
summary from the results store's rows alone.  The serial :func:`run_comparison` and the study
call the one :func:`planner_run`, so their records are equal.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

# (PLANNERS, the two planners compared, is read on access: module __getattr__)
__all__ = ["STUDY_NAME", "RunRecord", "ComparisonResult", "run_comparison", "planner_run",
           "task_context", "task_from_context", "comparison_study", "study_run", "comparison_from_rows",
           "summary_from_rows", "summary_text", "plot_from_rows"]

#: The study's default name in a results store.
STUDY_NAME = "rrt-vs-rgrrt"



def _compared() -> tuple[str, str]:
    """The two planners compared, in the order each seed runs them: RRT, then RG-RRT (their
    strategies' names, as the registry lists them)."""
    from nonprehensile.planning.search.interface import RG_RRT, RRT

    return RRT.name, RG_RRT.name


def __getattr__(name: str) -> Any:
    if name == "PLANNERS":
        return _compared()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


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
        rrt, rg = _compared()
        done = {p: {r.seed for r in self.of(p)} for p in (rrt, rg)}
        return sorted(done[rrt] & done[rg])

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
        rrt, rg = _compared()
        for p in (rrt, rg):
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
            a, b = stats[rrt][key], stats[rg][key]
            return (a - b) / a if a and b is not None else None

        out["relative_improvement_mean"] = improvement("mean_distance")
        out["relative_improvement_median"] = improvement("median_distance")
        out["relative_improvement_position_mean"] = improvement("mean_position_error_m")
        return out

    def to_json_dict(self) -> dict[str, Any]:
        d = self.summary()
        d["runs"] = [r.__dict__ | {"final_xy": list(r.final_xy)} for r in self.runs]
        return d


def planner_run(task: Any, planner: str, seed: int, max_samples: int, termination: Any,
                built: tuple[Any, Any] | None = None) -> tuple[RunRecord, Any]:
    """One planner run of the comparison: (its record, the PlanResult).

    The closest node is taken in the frame the task's goal is given in (the planning state);
    ``solved`` is that node inside the goal box.  ``built`` is ``task.build()`` when the
    caller has it already (the propagator is stateless between runs).
    """
    from nonprehensile.planning import registry

    problem, prop = task.build() if built is None else built
    options = registry.PlannerOptions(seed=seed, max_samples=max_samples, goal_bias=task.goal_bias, keep_tree=False,
                                      task=task.name)
    r = registry.build(planner, problem, prop, options).solve(termination)
    frame = r.path.object_world if task.mode == "grasp" else r.path.object_palm
    last = frame[-1]
    solved = bool(np.all(np.abs(last - task.goal.array()) <= np.array(task.tolerance)))
    return RunRecord(planner, seed, solved, r.samples, r.time_s, r.goal_distance,
                     (float(last[0]), float(last[1]))), r


def run_comparison(runs: int = 1000, max_samples: int = 10_000, seed: int = 0, task: Any = "grasp-8.1",
                   progress: Callable[[int, int], None] | None = None,
                   stop_on_goal: bool = False) -> ComparisonResult:
    """Run both planners ``runs`` times with seeds ``seed … seed+runs-1``.

    As in the thesis, each run grows the tree to ``max_samples`` unless ``stop_on_goal``, and
    records the distance from the closest node to the goal, in the task's planning frame.
    A ``KeyboardInterrupt`` keeps the finished runs (``interrupted=True``).
    """
    from nonprehensile.planning.search.interface import MAX_SAMPLES, check_count
    from nonprehensile.planning.tasks.single_mode import load_task

    check_count("runs", runs, 1, 10**7)
    check_count("max_samples", max_samples, 1, MAX_SAMPLES)
    check_count("seed", seed, 0, 2**63 - 1 - runs)
    from nonprehensile.planning.tasks.single_mode import Task

    from nonprehensile.planning.search.interface import Termination

    t = task if isinstance(task, Task) else load_task(task)
    problem, prop = t.build()
    # As in the thesis, the tree grows to its cap (the goal region does not stop it).
    termination = Termination(stop_at_goal=stop_on_goal)
    records: list[RunRecord] = []
    total = 2 * runs
    interrupted = False
    try:
        for i in range(runs):
            for name in _compared():
                records.append(planner_run(t, name, seed + i, max_samples, termination, (problem, prop))[0])
                if progress is not None:
                    progress(len(records), total)
    except KeyboardInterrupt:
        interrupted = True
    return ComparisonResult(t.name, max_samples, tuple(records), interrupted,
                            (float(t.goal.x), float(t.goal.y)))


# ------------------------------------------------------------------------------ the study
# A worker rebuilds each task once from its JSON (the context), then reuses it.
_TASKS: dict[str, tuple[Any, tuple[Any, Any]]] = {}


def task_context(task: Any) -> str:
    """A task as the JSON text a worker rebuilds it from (:func:`task_from_context`): a
    remote worker needs no task file.

    Examples
    --------
    >>> from nonprehensile.planning.tasks.single_mode import load_task
    >>> t = load_task("grasp-8.1")
    >>> task_from_context(task_context(t)) == t
    True
    """
    import json

    return json.dumps(task.to_yaml_dict(), sort_keys=True)


def task_from_context(text: str) -> Any:
    """The task of :func:`task_context`'s text (built once per process)."""
    cached = _TASKS.get(text)
    if cached is None:
        import json

        from nonprehensile.planning.tasks.single_mode import task_from_mapping

        task = task_from_mapping(json.loads(text), "task")
        cached = _TASKS[text] = (task, task.build())
    return cached[0]


def _task_digest(text: str) -> str:
    import hashlib

    return hashlib.sha256(text.encode()).hexdigest()[:16]


def comparison_study(runs: int, max_samples: int = 10_000, seed: int = 0, task: Any = "grasp-8.1", *,
                     name: str = STUDY_NAME, stop_on_goal: bool = False) -> Any:
    """The comparison as a :class:`~nonprehensile.studies.Study`: seeds ``seed ...
    seed + runs - 1``, both planners each (RRT then RG-RRT, seed by seed).

    The definition the store checks is the task (its name and a digest of its content),
    ``max_samples`` and ``stop_on_goal``; ``runs`` and ``seed`` are not part of it (a study
    may be extended with more seeds).

    Examples
    --------
    >>> s = comparison_study(2, 300)
    >>> [r.key for r in s.runs]
    ['rrt-vs-rgrrt:grasp-8.1:rrt:0', 'rrt-vs-rgrrt:grasp-8.1:rg-rrt:0', 'rrt-vs-rgrrt:grasp-8.1:rrt:1', 'rrt-vs-rgrrt:grasp-8.1:rg-rrt:1']
    >>> s.definition["max_samples"], s.kind
    (300, 'rrt-vs-rgrrt')
    """
    from nonprehensile.planning.search.interface import MAX_SAMPLES, check_count
    from nonprehensile.planning.tasks.single_mode import Task, load_task
    from nonprehensile.studies.study import RunSpec, Study

    check_count("runs", runs, 1, 10**7)
    check_count("max_samples", max_samples, 1, MAX_SAMPLES)
    check_count("seed", seed, 0, 2**63 - 1 - runs)
    t = task if isinstance(task, Task) else load_task(task)
    text = task_context(t)
    specs = tuple(RunSpec(name, t.name, p, seed + i) for i in range(runs) for p in _compared())
    definition = {"task": t.name, "task_digest": _task_digest(text), "max_samples": int(max_samples),
                  "stop_on_goal": bool(stop_on_goal), "goal_xy": [float(t.goal.x), float(t.goal.y)]}
    return Study(name, "rrt-vs-rgrrt", definition, specs, study_run,
                 context={"task": text, "max_samples": int(max_samples), "stop_on_goal": bool(stop_on_goal)})


def study_run(context: dict[str, Any], spec: Any) -> dict[str, Any]:
    """The study's run function: one planner run (:func:`planner_run`) as a result row."""
    from nonprehensile.planning.search.interface import Termination

    task = task_from_context(context["task"])
    rec, r = planner_run(task, spec.planner, spec.seed, context["max_samples"],
                         Termination(stop_at_goal=context["stop_on_goal"]), _TASKS[context["task"]][1])
    return {"status": r.status.value, "time_s": rec.time_s, "compile_s": r.compile_time_s,
            "metrics": {"solved": rec.solved, "samples": rec.samples, "goal_distance": rec.goal_distance,
                        "final_xy": list(rec.final_xy), "iterations": r.iterations}}


def comparison_from_rows(entry: dict[str, Any], rows: list[dict[str, Any]]) -> ComparisonResult:
    """The :class:`ComparisonResult` of a stored study (its rows, by seed then planner)."""
    d = entry["definition"]
    order = {p: i for i, p in enumerate(_compared())}
    records = tuple(RunRecord(r["planner"], int(r["seed"]), bool(r["metrics"]["solved"]), int(r["metrics"]["samples"]),
                              float(r["time_s"]), float(r["metrics"]["goal_distance"]),
                              (float(r["metrics"]["final_xy"][0]), float(r["metrics"]["final_xy"][1])))
                    for r in sorted(rows, key=lambda r: (r["seed"], order.get(r["planner"], 9))))
    return ComparisonResult(d["task"], int(d["max_samples"]), records, False, tuple(d["goal_xy"]))


def summary_from_rows(entry: dict[str, Any], rows: list[dict[str, Any]]) -> dict[str, Any]:
    """The paired summary (:meth:`ComparisonResult.summary`) of a stored study, and its
    timings: planning time per run, compile time and run wall time summed over the rows."""
    s = comparison_from_rows(entry, rows).summary()
    s.pop("interrupted", None)
    times = [r["time_s"] for r in rows if r["time_s"] is not None]
    s["timings"] = {"runs": len(rows), "planning_s": float(sum(times)),
                    "mean_planning_s": float(np.mean(times)) if times else None,
                    "compile_s": float(sum(r["compile_s"] or 0.0 for r in rows)),
                    "run_wall_s": float(sum(r["wall_s"] or 0.0 for r in rows)),
                    "run_cpu_s": float(sum(r.get("cpu_s") or 0.0 for r in rows)),
                    "workers": len({r["worker"] for r in rows})}
    s["versions"] = sorted({r["version"] for r in rows})
    return s


def summary_text(entry: dict[str, Any], s: dict[str, Any]) -> list[str]:
    """The summary as the text ``experiment rrt-vs-rgrrt`` prints."""
    unpaired = s.get("unpaired_runs", 0)
    lines = [f"{s['task']}, {s['max_samples']} samples: {s['paired_runs']} paired runs (the same seed for both "
             "planners)" + (f"; {unpaired} unpaired run(s) left out" if unpaired else "")]
    for p, st in s["planners"].items():
        mean, med = st["mean_distance"], st["median_distance"]
        err = st["mean_position_error_m"]
        lines.append(f"{p:7s} runs {st['runs']:4d}  solved {st['solved']:4d}  mean distance "
                     f"{'-' if mean is None else f'{mean:.4f}'}  median {'-' if med is None else f'{med:.4f}'}  "
                     f"mean (x, y) error {'-' if err is None else f'{100 * err:.2f} cm'}")
    imp, imp_xy = s["relative_improvement_mean"], s["relative_improvement_position_mean"]
    lines.append(f"relative improvement (mean) {'-' if imp is None else f'{imp:.3f}'}; "
                 f"(x, y) error {'-' if imp_xy is None else f'{imp_xy:.3f}'}")
    t = s.get("timings")
    if t and t["runs"]:
        lines.append(f"planning {t['planning_s']:.1f} s over {t['runs']} runs ({t['mean_planning_s']:.3f} s a run), "
                     f"compiling {t['compile_s']:.1f} s, by {t['workers']} worker process(es)")
    return lines


def plot_from_rows(entry: dict[str, Any], rows: list[dict[str, Any]]) -> Any:
    """The thesis's figure 8.2 (:func:`nonprehensile.viz.histogram.plot_comparison`) of a
    stored study."""
    from nonprehensile.viz.histogram import plot_comparison

    return plot_comparison(comparison_from_rows(entry, rows))
