"""A planner comparison: ours (RG-RRT, RRT) and OMPL's control planners on one task, seed by seed.

The planners are the registry's (:mod:`nonprehensile.planning.registry`): "ours" are its tree
planners (our search with a strategy), the others run their own search (OMPL's); a planner
registered in the process (and in every worker's) is compared like the built-in ones.

One run is one (planner, seed) pair.  Every planner gets the same goal region (the task's
box), the same sample cap (tree nodes) and the same wall-time limit per run, through one
:class:`~nonprehensile.planning.search.interface.Termination`; each run stops at the goal.  A row
holds whether it solved, its planning time (compilation apart), its tree size, its
propagations (one-step integrations; for ours an upper bound, ``num_inputs`` per extension)
and the closest node's goal distance.  :func:`summary_from_rows` gives, per planner, the
success rate with its 95 % Wilson interval, the median and longest time, the median tree and
propagations, the runs the time limit stopped, the median time against RG-RRT's, and, fair by
samples, how often ours solve within the median tree (and propagations) each OMPL planner
reached.  OMPL (``pip install 'nonprehensile[compare]'``) is needed only for its planners.

Examples
--------
>>> s = planners_study("roll-balance", ("rg-rrt", "rrt"), 2, max_samples=300, time_limit_s=5)
>>> [r.key for r in s.runs]
['planners:roll-balance:rg-rrt:0', 'planners:roll-balance:rg-rrt:1', 'planners:roll-balance:rrt:0', 'planners:roll-balance:rrt:1']
>>> s.kind, s.definition["max_samples"], s.definition["time_limit_s"]
('planners', 300, 5.0)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

# (OURS, the registry's tree planners, and ALL_PLANNERS, all of its planners in the order the
# summary lists them, are read from the registry on access: module __getattr__)
__all__ = ["STUDY_NAME", "DEFAULT_TIME_LIMIT_S", "planners_study", "planners_run", "solve_with",
           "run_metrics", "summary_from_rows", "summary_text", "plot_from_rows", "study_planners"]

#: The study's default name in a results store.
STUDY_NAME = "planners"
#: Wall-time limit of one run unless asked otherwise (seconds).
DEFAULT_TIME_LIMIT_S = 10.0
# a run unsolved at 98 % of the limit or more was stopped by it (the limit is checked between chunks)
_BY_TIME = 0.98


def study_planners(*, ours: bool | None = None) -> tuple[str, ...]:
    """The planners the study takes, in the order its summary lists them: the registry's
    (``ours`` True: its tree planners only, False: the others).

    Examples
    --------
    >>> study_planners(ours=True), study_planners(ours=False)
    (('rg-rrt', 'rrt'), ('sst', 'ompl-rrt', 'ompl-kpiece1', 'ompl-est'))
    """
    from nonprehensile.planning import registry

    return registry.names(tree=ours)


def __getattr__(name: str) -> Any:
    if name == "OURS":
        return study_planners(ours=True)
    if name == "ALL_PLANNERS":
        return study_planners()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _check_planners(planners: Sequence[str]) -> tuple[str, ...]:
    out = tuple(planners) if not isinstance(planners, str) else (planners,)
    known = study_planners()
    bad = [p for p in out if p not in known]
    if not out or bad or len(set(out)) != len(out):
        what = f"unknown {bad[0]!r}" if bad else "none given" if not out else "a planner named twice"
        raise ValueError(f"planners: distinct names of {', '.join(known)} ({what})")
    return out


def _check_time_limit(t: Any) -> float:
    if isinstance(t, bool) or not isinstance(t, (int, float)) or not (math.isfinite(t) and 0 < t <= 86_400):
        raise ValueError(f"time_limit_s: seconds per run, above 0 and at most 86400 (got {t!r})")
    return float(t)


def solve_with(planner: str, task: Any, built: tuple[Any, Any], seed: int, termination: Any,
               keep_tree: bool = False) -> Any:
    """Plan ``task`` (its ``built`` problem and propagator) with ``planner`` (a registry name:
    ours or OMPL's) and the task's goal bias under ``termination``: a
    :class:`~nonprehensile.planning.palm.result.PlanResult`."""
    from nonprehensile.planning import registry

    problem, prop = built
    cap = int(termination.max_samples if termination.max_samples is not None else task.max_samples)
    options = registry.PlannerOptions(seed=seed, max_samples=cap, goal_bias=task.goal_bias, keep_tree=keep_tree,
                                      task=task.name)
    return registry.build(planner, problem, prop, options).solve(termination)


def run_metrics(planner: str, result: Any, prop: Any, time_limit_s: float | None) -> dict[str, Any]:
    """A run's metrics: solved, tree size, propagations (ours: an upper bound, ``num_inputs``
    per extension tried), the invalid ones, goal distance, iterations, path steps and whether
    the time limit stopped it."""
    if planner in study_planners(ours=True):
        props = (int(result.iterations) - int(result.stats["rg_rejections"])) * int(prop.n_inputs)
        invalid = int(result.stats["inconsistent_inputs"])
    else:
        props, invalid = int(result.stats["propagations"]), int(result.stats["invalid_propagations"])
    solved = bool(result.status)
    return {"solved": solved, "samples": int(result.samples), "propagations": props,
            "invalid_propagations": invalid, "goal_distance": float(result.goal_distance),
            "iterations": int(result.iterations), "steps": int(result.path.n_steps),
            "stopped_by_time": bool(time_limit_s is not None and not solved
                                    and result.time_s >= _BY_TIME * time_limit_s)}


def planners_study(task: Any, planners: Sequence[str] | None = None, seeds: int = 20, *, seed: int = 0,
                   max_samples: int | None = None, time_limit_s: float = DEFAULT_TIME_LIMIT_S,
                   name: str = STUDY_NAME) -> Any:
    """The comparison as a :class:`~nonprehensile.studies.Study`: for every planner (None:
    every planner of the registry), seeds ``seed ... seed + seeds - 1`` (planner by planner).

    The store checks the task (its name and a digest of its content), the sample cap and the
    time limit; planners and seeds may be added later.  Every planner with its own search
    (OMPL's) asked for is checked here against the task (OMPL's: a box goal) and what it needs
    (:class:`~nonprehensile.planning.registry.PlannerUnavailable`, one line naming the extra),
    before any run.
    """
    from nonprehensile.experiments.rrt_vs_rgrrt import _task_digest, task_context
    from nonprehensile.planning import registry
    from nonprehensile.planning.search.interface import MAX_SAMPLES, check_count
    from nonprehensile.planning.tasks.single_mode import Task, load_task
    from nonprehensile.studies.study import RunSpec, Study

    names = _check_planners(study_planners() if planners is None else planners)
    check_count("seeds", seeds, 1, 10**6)
    check_count("seed", seed, 0, 2**63 - 1 - seeds)
    limit = _check_time_limit(time_limit_s)
    t = task if isinstance(task, Task) else load_task(task)
    cap = int(t.max_samples if max_samples is None else max_samples)
    others = [p for p in names if not registry.get(p).tree]
    check_count("max_samples", cap, 2 if others else 1, MAX_SAMPLES)
    if others:
        for p in others:
            registry.get(p).check()  # its extra missing: one line, before the task is built
        problem, prop = t.build()
        for p in others:  # a goal the planner cannot take (OMPL's: not a box) is refused now
            registry.build(p, problem, prop, registry.PlannerOptions(max_samples=cap))
    text = task_context(t)
    specs = tuple(RunSpec(name, t.name, p, seed + i) for p in names for i in range(seeds))
    definition = {"task": t.name, "task_digest": _task_digest(text), "max_samples": cap, "time_limit_s": limit}
    return Study(name, "planners", definition, specs, planners_run,
                 context={"task": text, "max_samples": cap, "time_limit_s": limit})


def planners_run(context: dict[str, Any], spec: Any) -> dict[str, Any]:
    """The study's run function: one planner, one seed, under the study's cap and time limit."""
    from nonprehensile.experiments.rrt_vs_rgrrt import _TASKS, task_from_context
    from nonprehensile.planning.search.interface import Termination

    task = task_from_context(context["task"])
    built = _TASKS[context["task"]][1]
    limit = context["time_limit_s"]
    r = solve_with(spec.planner, task, built, spec.seed,
                   Termination(max_samples=int(context["max_samples"]), time_s=limit))
    return {"status": r.status.value, "time_s": float(r.time_s), "compile_s": float(r.compile_time_s),
            "metrics": run_metrics(spec.planner, r, built[1], limit)}


# ------------------------------------------------------------------------------ summary
def _wilson(k: int, n: int) -> list[float]:
    from scipy.stats import binomtest

    ci = binomtest(k, n).proportion_ci(0.95, method="wilson")
    return [float(ci.low), float(ci.high)]


def _order(planner: str) -> tuple[int, str]:
    known = study_planners()
    return (known.index(planner) if planner in known else len(known), planner)


def _planner_stats(rs: list[dict[str, Any]]) -> dict[str, Any]:
    n = len(rs)
    ok = [r for r in rs if r["metrics"]["solved"]]
    t = [float(r["time_s"]) for r in rs]
    props = sum(r["metrics"]["propagations"] for r in rs)
    invalid = sum(r["metrics"]["invalid_propagations"] for r in rs)
    return {"runs": n, "seeds": sorted(int(r["seed"]) for r in rs), "solved": len(ok), "success_rate": len(ok) / n,
            "ci95": _wilson(len(ok), n), "median_time_s": float(np.median(t)), "max_time_s": float(max(t)),
            "median_time_solved_s": float(np.median([r["time_s"] for r in ok])) if ok else None,
            "median_samples": float(np.median([r["metrics"]["samples"] for r in rs])),
            "median_propagations": float(np.median([r["metrics"]["propagations"] for r in rs])),
            "valid_fraction": (props - invalid) / props if props else None,
            "median_goal_distance": float(np.median([r["metrics"]["goal_distance"] for r in rs])),
            "stopped_by_time": int(sum(bool(r["metrics"]["stopped_by_time"]) for r in rs)),
            "cpu_s": float(sum(r.get("cpu_s") or 0.0 for r in rs)),
            "compile_s": float(sum(r.get("compile_s") or 0.0 for r in rs))}


def summary_from_rows(entry: dict[str, Any], rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Per planner (ours first): runs, solved, success rate and its 95 % Wilson interval, the
    median and longest planning time, the median time of the solved runs, the median tree and
    propagations, the valid fraction of the propagations, the runs stopped by the time limit;
    the median time against RG-RRT's; and, fair by samples, our planners' success within each
    OMPL planner's median tree and its median propagations.

    Examples
    --------
    >>> rows = [{"planner": p, "seed": k, "time_s": 0.1 * (k + 1), "cpu_s": 0.1, "compile_s": 0.0, "version": "0.1.0",
    ...          "metrics": {"solved": k < 2, "samples": 10 * (k + 1), "propagations": 20, "invalid_propagations": 5,
    ...                      "goal_distance": 0.0, "stopped_by_time": False}}
    ...         for p in ("rg-rrt", "ompl-rrt") for k in range(4)]
    >>> entry = {"definition": {"task": "t", "max_samples": 100, "time_limit_s": 1.0}}
    >>> s = summary_from_rows(entry, rows)
    >>> s["planners"]["rg-rrt"]["solved"], s["planners"]["rg-rrt"]["median_time_s"], s["planners"]["ompl-rrt"]["valid_fraction"]
    (2, 0.25, 0.75)
    >>> s["fair_by_samples"]["ompl-rrt"]["rg-rrt"]   # solved within the median tree (25 nodes): seeds 0, 1
    0.5
    """
    d = entry["definition"]
    by: dict[str, list[dict[str, Any]]] = {}
    for r in rows:
        by.setdefault(r["planner"], []).append(r)
    stats = {p: _planner_stats(by[p]) for p in sorted(by, key=_order)}
    ratios = {}
    base = stats.get("rg-rrt")
    if base is not None:
        for p, s in stats.items():
            ratios[p] = {"success_vs_rg_rrt": s["success_rate"] - base["success_rate"],
                         "median_time_vs_rg_rrt": s["median_time_s"] / max(base["median_time_s"], 1e-9)}
    fair = {}
    ours = study_planners(ours=True)
    for p, s in stats.items():
        if p in ours:
            continue
        n, m = s["median_samples"], s["median_propagations"]
        fair[p] = {"tree_nodes": n, "propagations": m, p: s["success_rate"]}
        for o in ours:
            if o in by:
                rs = by[o]
                fair[p][o] = sum(bool(r["metrics"]["solved"]) and r["metrics"]["samples"] <= n for r in rs) / len(rs)
                fair[p][f"{o}_within_propagations"] = sum(
                    bool(r["metrics"]["solved"]) and r["metrics"]["propagations"] <= m for r in rs) / len(rs)
    return {"task": d["task"], "max_samples": d["max_samples"], "time_limit_s": d["time_limit_s"],
            "runs": len(rows), "planners": stats, "ratios": ratios, "fair_by_samples": fair,
            "versions": sorted({r["version"] for r in rows})}


def summary_text(entry: dict[str, Any], s: dict[str, Any]) -> list[str]:
    """The summary as the text ``experiment planners`` and ``experiment summary`` print."""
    lines = [f"{s['task']}: {len(s['planners'])} planners, the task's goal region, cap {s['max_samples']} samples and "
             f"{s['time_limit_s']:g} s a run: {s['runs']} runs",
             f"{'planner':13s}  runs  solved  success (95 % CI)    median time  longest  median solved  median tree  "
             "median propag.  valid  by time"]
    for p, st in s["planners"].items():
        solved_t = st["median_time_solved_s"]
        valid = st["valid_fraction"]
        lines.append(f"{p:13s}  {st['runs']:4d}  {st['solved']:6d}  {st['success_rate']:.3f} ({st['ci95'][0]:.3f}-"
                     f"{st['ci95'][1]:.3f})  {st['median_time_s']:9.3f} s  {st['max_time_s']:5.2f} s  "
                     f"{'-' if solved_t is None else f'{solved_t:.3f} s':>13s}  {st['median_samples']:11.0f}  "
                     f"{st['median_propagations']:14.0f}  {'-' if valid is None else f'{valid:.3f}':>5s}  "
                     f"{st['stopped_by_time']:7d}")
    others = [p for p in s["ratios"] if p != "rg-rrt"]
    if others:
        lines.append("median time vs rg-rrt: " + ", ".join(
            f"{p} x{s['ratios'][p]['median_time_vs_rg_rrt']:.2g}" for p in others))
    for p, f in s["fair_by_samples"].items():
        ours = [o for o in study_planners(ours=True) if o in f]
        if not ours:
            continue
        lines.append(f"fair by samples: within {f['tree_nodes']:,.0f} nodes (the median tree of {p}) "
                     + ", ".join(f"{o} solves {f[o]:.2f}" for o in ours) + f", {p} {f[p]:.2f}; within its "
                     f"median {f['propagations']:,.0f} propagations "
                     + ", ".join(f"{o} {f[o + '_within_propagations']:.2f}" for o in ours))
    return lines


def plot_from_rows(entry: dict[str, Any], rows: list[dict[str, Any]]) -> Any:
    """Success rate (95 % Wilson interval) and planning times (log scale) per planner."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    s = summary_from_rows(entry, rows)
    names = list(s["planners"])
    x = np.arange(len(names))
    rate = np.array([s["planners"][p]["success_rate"] for p in names])
    lo = np.array([s["planners"][p]["ci95"][0] for p in names])
    hi = np.array([s["planners"][p]["ci95"][1] for p in names])
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(11, 4))
    ours = study_planners(ours=True)
    ax0.bar(x, rate, color=["tab:blue" if p in ours else "tab:orange" for p in names])
    ax0.errorbar(x, rate, yerr=[rate - lo, hi - rate], fmt="none", ecolor="k", capsize=4)
    ax0.set_ylim(0, 1.05)
    ax0.set_ylabel("success rate (95 % Wilson interval)")
    times = {p: [max(float(r["time_s"]), 1e-4) for r in rows if r["planner"] == p] for p in names}
    ax1.boxplot([times[p] for p in names], positions=list(x))
    ax1.axhline(s["time_limit_s"], color="tab:red", lw=1, ls="--", label=f"time limit {s['time_limit_s']:g} s")
    ax1.set_yscale("log")
    ax1.set_ylabel("planning time per run (s)")
    ax1.legend(loc="lower right")
    for ax in (ax0, ax1):
        ax.set_xticks(x)
        ax.set_xticklabels(names, rotation=20)
        ax.grid(alpha=0.3, axis="y")
    fig.suptitle(f"{s['task']}: cap {s['max_samples']} samples, {s['time_limit_s']:g} s a run ({s['runs']} runs)")
    fig.tight_layout()
    return fig
