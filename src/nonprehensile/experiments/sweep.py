"""A parameter sweep: one planner on one task for each value of a physical parameter or a
planner setting, over several seeds; success rate and planning time per value.

Parameters swept (:data:`SWEEP_PARAMS`): the block's ``mu`` and ``m`` (its inertia follows
the mass unless the task gives it), ``size`` (a factor on the block's half-sizes ``l_o`` and
``w_o``; a given inertia scales with its square), ``l_o`` and ``w_o`` themselves, and the
planner's ``samples`` (the tree's cap), ``goal_bias``, ``num_inputs`` and ``coef``.  Each run
plans until the goal region is reached or the cap (``stop_at_goal``), as ``plan`` does.  The
planner is any of the registry's (:mod:`nonprehensile.planning.registry`): ours (``rg-rrt``,
``rrt``) or OMPL's (``num_inputs`` does not change an OMPL planner, which draws one control per
extension).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from nonprehensile.studies.study import RunSpec, Study

__all__ = ["SWEEP_PARAMS", "sweep_study", "sweep_run", "swept_task", "summary_from_rows", "summary_text",
           "plot_from_rows"]

#: parameter -> (where it goes, kind): "params" (the block's physics), "task" (a task field)
SWEEP_PARAMS: dict[str, tuple[str, type]] = {
    "mu": ("params", float), "m": ("params", float), "l_o": ("params", float), "w_o": ("params", float),
    "size": ("size", float), "samples": ("task", int), "goal_bias": ("task", float),
    "num_inputs": ("task", int), "coef": ("task", float),
}
_TASK_FIELD = {"samples": "max_samples"}
_ALIASES = {"mass": "m"}


def _canonical_param(param: str) -> str:
    name = _ALIASES.get(param, param)
    if name not in SWEEP_PARAMS:
        raise ValueError(f"param: one of {', '.join(SWEEP_PARAMS)} or mass (got {param!r})")
    return name


def swept_task(task_data: dict[str, Any], param: str, value: Any) -> Any:
    """The task of ``task_data`` (a task's YAML mapping) with ``param`` set to ``value``; a
    value the task refuses is a one-line ``ValueError`` naming it.

    Examples
    --------
    >>> from nonprehensile.planning.tasks.single_mode import load_task
    >>> t = swept_task(load_task("grasp-8.2").to_yaml_dict(), "size", 1.2)
    >>> round(t.physical_params.l_o / 0.0255, 6), round(t.physical_params.w_o / 0.0225, 6)
    (1.2, 1.2)
    """
    from nonprehensile.model import Params
    from nonprehensile.planning.tasks.single_mode import task_from_mapping

    name = _canonical_param(param)
    where, kind = SWEEP_PARAMS[name]
    data = json.loads(json.dumps(task_data))  # a deep copy
    params = dict(data.get("params") or {})
    if where == "params":
        params[name] = kind(value)
    elif where == "size":
        base = Params.from_mapping(params)
        if base.polygon is not None:  # a polygon's l_o, w_o are derived from it: scale the outline
            params.pop("l_o", None)
            params.pop("w_o", None)
            params["polygon"] = _scaled_polygon(base.polygon, float(value))
        else:
            params["l_o"], params["w_o"] = base.l_o * float(value), base.w_o * float(value)
        if "I_o" in params:
            params["I_o"] = float(params["I_o"]) * float(value) ** 2
    else:
        data[_TASK_FIELD.get(name, name)] = kind(value)
    data["params"] = params
    try:
        return task_from_mapping(data, "task")
    except ValueError as exc:
        raise ValueError(f"values: {name} = {value:g}: {exc}") from None


def _scaled_polygon(spec: Mapping[str, Any], factor: float) -> dict[str, Any]:
    """A ``Params.polygon`` mapping with its outline ``factor`` times as large."""
    if "name" in spec:
        from nonprehensile.model.shape import builtin_outline

        size = spec.get("size")
        if size is None:
            x = builtin_outline(spec["name"])[:, 0]
            size = float(x.max() - x.min())
        return {"name": spec["name"], "size": float(size) * factor}
    key = "vertices" if "vertices" in spec else "body_vertices"
    return {key: [[float(x) * factor, float(y) * factor] for x, y in spec[key]]}


def sweep_study(task: Any, param: str, values: Sequence[float], seeds: int, *, planner: str = "rg-rrt",
                seed: int = 0, max_samples: int | None = None, name: str | None = None) -> Study:
    """A sweep as a :class:`~nonprehensile.studies.Study`: for every value, seeds ``seed ...
    seed + seeds - 1``.  Every value's task is checked here, before any run.

    The store checks the task (name and content digest), the parameter, the planner and the
    cap; the values and seeds may be extended.

    Examples
    --------
    >>> s = sweep_study("grasp-8.2", "mu", [1.0, 1.5], 2, max_samples=500)
    >>> s.name, len(s.runs), s.runs[0].key
    ('sweep-mu', 4, 'sweep-mu:grasp-8.2:rg-rrt:0:mu=1.0')
    """
    from nonprehensile.experiments.planners import study_planners
    from nonprehensile.experiments.rrt_vs_rgrrt import _task_digest, task_context
    from nonprehensile.planning import registry
    from nonprehensile.planning.search.interface import MAX_SAMPLES, check_count
    from nonprehensile.planning.tasks.single_mode import Task, load_task

    pname = _canonical_param(param)
    known = study_planners()
    if not isinstance(planner, str) or planner not in known:
        raise ValueError(f"planner: one of {', '.join(known)} (got {planner!r})")
    spec = registry.get(planner)
    spec.check()  # its extra missing (OMPL's): one line naming it, before any run
    check_count("seeds", seeds, 1, 10**6)
    check_count("seed", seed, 0, 2**63 - 1 - seeds)
    if max_samples is not None:
        check_count("max_samples", max_samples, 1, MAX_SAMPLES)
    kind = SWEEP_PARAMS[pname][1]
    vals = []
    for v in values:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"values: finite numbers (got {v!r})")
        if kind is int and v != int(v):
            raise ValueError(f"values: {pname} takes integers (got {v!r})")
        vals.append(kind(v))
    if not vals or len(set(vals)) != len(vals):
        raise ValueError(f"values: one or more distinct values (got {list(values)!r})")
    t = task if isinstance(task, Task) else load_task(task)
    if max_samples is not None:
        t = t.model_copy(update={"max_samples": int(max_samples)})
    data = t.to_yaml_dict()
    for v in vals:
        swept = swept_task(data, pname, v)  # a value the task refuses stops the study before it starts
        if not spec.tree:  # OMPL's: a box goal, a cap >= 2
            problem, prop = swept.build()
            spec.build(problem, prop, registry.PlannerOptions(max_samples=swept.max_samples))
    text = task_context(t)
    study_name = name or f"sweep-{pname}"
    specs = tuple(RunSpec(study_name, t.name, planner, seed + i, ((pname, v),)) for v in vals for i in range(seeds))
    definition = {"task": t.name, "task_digest": _task_digest(text), "param": pname, "planner": planner,
                  "max_samples": int(t.max_samples)}
    return Study(study_name, "sweep", definition, specs, sweep_run, context={"task": text, "param": pname})


_SWEPT: dict[tuple[str, str, Any], tuple[Any, tuple[Any, Any]]] = {}


def sweep_run(context: dict[str, Any], spec: RunSpec) -> dict[str, Any]:
    """The sweep's run function: plan the swept task with the run's seed (ours or OMPL's
    planner: :func:`nonprehensile.experiments.planners.solve_with`)."""
    from nonprehensile.experiments.planners import solve_with
    from nonprehensile.planning.search.interface import Termination

    pname = context["param"]
    value = spec.param(pname)
    k = (context["task"], pname, value)
    if k not in _SWEPT:  # once per process and value
        t = swept_task(json.loads(context["task"]), pname, value)
        _SWEPT[k] = (t, t.build())
    t, (problem, prop) = _SWEPT[k]
    r = solve_with(spec.planner, t, (problem, prop), spec.seed, Termination(max_samples=t.max_samples))
    return {"status": r.status.value, "time_s": r.time_s, "compile_s": r.compile_time_s,
            "metrics": {"solved": bool(r.status), "samples": r.samples, "goal_distance": r.goal_distance,
                        "iterations": r.iterations, "duration_s": float(r.path.times[-1]) if r.path.n_steps else 0.0}}


def summary_from_rows(entry: dict[str, Any], rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Per value: runs, solved, success rate (with its 95 % Wilson interval), the median and
    mean planning time of all runs and of the solved ones, the median samples."""
    from scipy.stats import binomtest

    d = entry["definition"]
    pname = d["param"]
    by: dict[float, list[dict[str, Any]]] = {}
    for r in rows:
        by.setdefault(r["params"][pname], []).append(r)
    values = []
    for v in sorted(by):
        rs = by[v]
        ok = [r for r in rs if r["metrics"]["solved"]]
        t = np.array([r["time_s"] for r in rs], dtype=float)
        ts = np.array([r["time_s"] for r in ok], dtype=float)
        ci = binomtest(len(ok), len(rs)).proportion_ci(0.95, method="wilson")
        values.append({"value": v, "runs": len(rs), "solved": len(ok), "success_rate": len(ok) / len(rs),
                       "ci95": [float(ci.low), float(ci.high)],
                       "median_time_s": float(np.median(t)), "mean_time_s": float(t.mean()),
                       "median_time_solved_s": float(np.median(ts)) if ts.size else None,
                       "median_samples": float(np.median([r["metrics"]["samples"] for r in rs]))})
    return {"task": d["task"], "param": pname, "planner": d["planner"], "max_samples": d["max_samples"],
            "runs": len(rows), "values": values, "versions": sorted({r["version"] for r in rows})}


def summary_text(entry: dict[str, Any], s: dict[str, Any]) -> list[str]:
    lines = [f"{s['planner']} on {s['task']} (cap {s['max_samples']} samples), {s['param']} swept: {s['runs']} runs",
             f"{s['param']:>10s}  runs  solved  success (95 % CI)      median time  median time solved  median samples"]
    for v in s["values"]:
        solved_t = v["median_time_solved_s"]
        lines.append(f"{v['value']:10.4g}  {v['runs']:4d}  {v['solved']:6d}  {v['success_rate']:.3f} "
                     f"({v['ci95'][0]:.3f}-{v['ci95'][1]:.3f})  {v['median_time_s']:9.3f} s  "
                     f"{'-' if solved_t is None else f'{solved_t:.3f} s':>18s}  {v['median_samples']:14.0f}")
    return lines


def plot_from_rows(entry: dict[str, Any], rows: list[dict[str, Any]]) -> Any:
    """Success rate (with its interval) and planning times against the swept value."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    s = summary_from_rows(entry, rows)
    x = np.array([v["value"] for v in s["values"]], dtype=float)
    rate = np.array([v["success_rate"] for v in s["values"]])
    lo = np.array([v["ci95"][0] for v in s["values"]])
    hi = np.array([v["ci95"][1] for v in s["values"]])
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(10, 4))
    ax0.errorbar(x, rate, yerr=[rate - lo, hi - rate], marker="o", capsize=3)
    ax0.set_ylim(-0.05, 1.05)
    ax0.set_ylabel("success rate (95 % Wilson interval)")
    pname = s["param"]
    by: dict[float, list[float]] = {}
    for r in rows:
        by.setdefault(r["params"][pname], []).append(r["time_s"])
    ax1.boxplot([by[v] for v in sorted(by)], positions=list(x), widths=0.6 * (np.min(np.diff(x)) if x.size > 1 else 1))
    ax1.set_ylabel("planning time per run (s)")
    for ax in (ax0, ax1):
        ax.set_xlabel(pname)
        ax.grid(alpha=0.3)
    fig.suptitle(f"{s['planner']} on {s['task']}: {pname} swept ({s['runs']} runs)")
    fig.tight_layout()
    return fig
