"""SST's anytime curve against RG-RRT's first solution, per task and cost objective.

For every task, objective and seed: one SST run to 10× the task's budget ``B`` (the run to ``B``
is its first ``B`` samples: the loop is deterministic and a budget only cuts it, so the curve
gives both), and RG-RRT's plan of the same task and seed, scored under the same objective
(``planning.cost.plan_cost``).  Prints per task and objective the seeds solved at ``B`` and at
``10 B``, the median best cost at each over every seed (a seed unsolved at a budget counts as
infinite there), RG-RRT's median, and the ratios ``median(10 B) / median(B)`` and
``median(10 B) / median(RG-RRT)``; writes ``benchmarks/results/sst.json``.  Kernels are compiled
before anything is timed (one short run per task).

    python benchmarks/bench_sst.py [--seeds 10] [--tasks grasp-8.2:10000,roll-balance:1000]
                                   [--objectives duration,effort] [--hybrid grasp-roll-8.3:0.1]

``--hybrid TASK:F`` adds a multi-mode task planned by SST in every segment: at ``B`` every
mode's sample cap (and the task's budget) is ``F`` times the task's own, at ``10 B`` ten times
that; RG-RRT plans the task as it is.  Multi-mode runs are separate SST runs per budget (a
segment's budget is its own cap).
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import statistics
import time
from dataclasses import replace
from pathlib import Path

from _provenance import commit

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_TASKS = "grasp-8.2:10000,roll-balance:1000"


def _median(values: list[float]) -> float:
    return float(statistics.median(values)) if values else math.nan



def run(task_name: str, budget: int, objective: str, seeds: int) -> dict:
    from nonprehensile.planning import registry
    from nonprehensile.planning.cost import plan_cost
    from nonprehensile.planning.plan import PlanSettings, as_plan
    from nonprehensile.planning.tasks.single_mode import load_task

    task = load_task(task_name)
    task = task.model_copy(update={"cost": task.cost.model_copy(update={"objective": objective})})
    problem, prop = task.build()
    settings = PlanSettings.from_task(task)

    def sst(seed: int, samples: int):
        opts = registry.PlannerOptions(seed=seed, max_samples=samples, goal_bias=task.goal_bias, keep_tree=False,
                                       task=task.name, cost=task.cost)
        return registry.build("sst", problem, prop, opts).solve()

    warm = sst(0, 10)
    rows = []
    for seed in range(seeds):
        t0 = time.perf_counter()
        r = sst(seed, 10 * budget)
        wall = time.perf_counter() - t0
        rg = as_plan(replace(registry.plan(task, seed=seed, keep_tree=False), settings=settings))
        rg_cost = plan_cost(rg).value if rg.solved else math.inf
        curve = r.anytime
        first = int(curve.iterations[0]) if len(curve.iterations) else None
        row = {"seed": seed, "cost_1x": curve.at(budget), "cost_10x": curve.at(10 * budget), "rg_rrt": rg_cost,
               "first_solution_samples": first, "time_10x_s": r.time_s, "wall_s": wall,
               "witnesses": r.stats["witnesses"]}
        if r.solved:  # the plan's own cost is the curve's last value (one formula)
            row["plan_cost"] = plan_cost(as_plan(replace(r, settings=settings))).value
        rows.append(row)
        print(f"  {task_name} {objective} seed {seed}: B {row['cost_1x']:.4g}, 10B {row['cost_10x']:.4g}, "
              f"RG-RRT {rg_cost:.4g} (first at {first}, {r.time_s:.1f} s)", flush=True)
    at_1 = [r["cost_1x"] for r in rows]
    at_10 = [r["cost_10x"] for r in rows]
    rg = [r["rg_rrt"] for r in rows]
    m1, m10, mrg = _median(at_1), _median(at_10), _median(rg)
    return {"task": task_name, "objective": objective, "budget": budget, "seeds": seeds,
            "solved_1x": sum(math.isfinite(c) for c in at_1), "solved_10x": sum(math.isfinite(c) for c in at_10),
            "rg_rrt_solved": sum(math.isfinite(c) for c in rg),
            "median_1x": m1, "median_10x": m10, "median_rg_rrt": mrg,
            "ratio_10x_to_1x": m10 / m1 if math.isfinite(m1) else math.nan,
            "ratio_10x_to_rg_rrt": m10 / mrg, "compile_s": warm.compile_time_s, "runs": rows}


def _scaled(task, factor: float):
    """The multi-mode task with every mode's sample cap and the task's budget times ``factor``."""
    modes = {m: s.model_copy(update={"max_samples": max(1, int(s.max_samples * factor))})
             for m, s in task.modes.items()}
    budget = task.budget.model_copy(update={"max_samples": max(1, int(task.budget.max_samples * factor)),
                                            "max_iterations": max(1, int(task.budget.max_iterations * factor))})
    return task.model_copy(update={"modes": modes, "budget": budget})


def run_hybrid(task_name: str, factor: float, objective: str, seeds: int) -> dict:
    from nonprehensile.planning.cost import plan_cost
    from nonprehensile.planning.hybrid.planner import HybridStatus, plan_hybrid
    from nonprehensile.planning.plan import as_plan
    from nonprehensile.planning.replay import replay
    from nonprehensile.planning.tasks.multi_mode import load_hybrid_task

    task = load_hybrid_task(task_name)
    task = task.model_copy(update={"cost": task.cost.model_copy(update={"objective": objective})})
    sst = task.model_copy(update={"planner": "sst"})
    rows = []
    for seed in range(seeds):
        row: dict = {"seed": seed}
        for key, t in (("1x", _scaled(sst, factor)), ("10x", _scaled(sst, 10 * factor)), ("rg_rrt", task)):
            t0 = time.perf_counter()
            r = plan_hybrid(t, seed=seed)
            plan = as_plan(r)
            ok = r.status is HybridStatus.SOLVED
            row[f"cost_{key}"] = plan_cost(plan).value if ok else math.inf
            row[f"replays_{key}"] = bool(ok and replay(plan).ok)
            row[f"time_{key}_s"] = time.perf_counter() - t0
        rows.append(row)
        print(f"  {task_name} {objective} seed {seed}: B {row['cost_1x']:.4g}, 10B {row['cost_10x']:.4g}, "
              f"RG-RRT {row['cost_rg_rrt']:.4g} ({row['time_10x_s']:.1f} s at 10B)", flush=True)
    m1 = _median([r["cost_1x"] for r in rows])
    m10 = _median([r["cost_10x"] for r in rows])
    mrg = _median([r["cost_rg_rrt"] for r in rows])
    return {"task": task_name, "objective": objective, "budget": f"{factor:g}x the task's caps", "seeds": seeds,
            "solved_1x": sum(math.isfinite(r["cost_1x"]) for r in rows),
            "solved_10x": sum(math.isfinite(r["cost_10x"]) for r in rows),
            "rg_rrt_solved": sum(math.isfinite(r["cost_rg_rrt"]) for r in rows),
            "replayed_10x": sum(r["replays_10x"] for r in rows),
            "median_1x": m1, "median_10x": m10, "median_rg_rrt": mrg,
            "ratio_10x_to_1x": m10 / m1 if math.isfinite(m1) else math.nan,
            "ratio_10x_to_rg_rrt": m10 / mrg, "runs": rows}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--tasks", default=DEFAULT_TASKS, help="task:budget,... (budget B: samples drawn)")
    ap.add_argument("--objectives", default="duration,effort")
    ap.add_argument("--hybrid", default="", help="task:factor,... (multi-mode, SST in every segment)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "sst.json"))
    args = ap.parse_args()
    results = []
    jobs = [(run, name, int(b)) for name, b in (i.split(":") for i in args.tasks.split(",") if i)]
    jobs += [(run_hybrid, name, float(f)) for name, f in (i.split(":") for i in args.hybrid.split(",") if i)]
    for fn, name, budget in jobs:
        for objective in args.objectives.split(","):
            res = fn(name, budget, objective, args.seeds)
            results.append(res)
            print(f"{name} {objective}: solved {res['solved_1x']}/{res['seeds']} at B={res['budget']}, "
                  f"{res['solved_10x']} at 10B; median {res['median_1x']:.4g} -> {res['median_10x']:.4g} "
                  f"(x{res['ratio_10x_to_1x']:.3f}); RG-RRT {res['median_rg_rrt']:.4g} "
                  f"(10B / RG-RRT x{res['ratio_10x_to_rg_rrt']:.3f})", flush=True)
    out = {"commit": commit(), "date": time.strftime("%Y-%m-%d"), "machine": platform.processor() or platform.machine(),
           "python": platform.python_version(), "results": results}
    Path(args.out).write_text(json.dumps(out, indent=1, default=str) + "\n", encoding="utf-8")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
