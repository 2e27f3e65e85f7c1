"""SST's anytime curve against RG-RRT's first solution, per task and cost objective.

For every task, objective and seed: one SST run to 10× the task's budget ``B`` (the run to ``B``
is its first ``B`` samples: the loop is deterministic and a budget only cuts it, so the curve
gives both), and RG-RRT's plan of the same task and seed, scored under the same objective
(``planning.cost.plan_cost``).  Prints per task and objective the seeds solved at ``B`` and at
``10 B``, the median best cost at each (over the seeds SST solved at ``10 B``; an unsolved seed at
``B`` counts as infinite), RG-RRT's median, and the ratios ``median(10 B) / median(B)`` and
``median(10 B) / median(RG-RRT)``; writes ``benchmarks/results/sst.json``.  Kernels are compiled
before anything is timed (one short run per task).

    python benchmarks/bench_sst.py [--seeds 10] [--tasks grasp-8.2:10000,roll-balance:1000]
                                   [--objectives duration,effort]
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import statistics
import subprocess
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_TASKS = "grasp-8.2:10000,roll-balance:1000"


def _median(values: list[float]) -> float:
    return float(statistics.median(values)) if values else math.nan


def _commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--tasks", default=DEFAULT_TASKS, help="task:budget,... (budget B: samples drawn)")
    ap.add_argument("--objectives", default="duration,effort")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "sst.json"))
    args = ap.parse_args()
    results = []
    for item in args.tasks.split(","):
        name, budget = item.split(":")
        for objective in args.objectives.split(","):
            res = run(name, int(budget), objective, args.seeds)
            results.append(res)
            print(f"{name} {objective}: solved {res['solved_1x']}/{res['seeds']} at B={res['budget']}, "
                  f"{res['solved_10x']} at 10B; median {res['median_1x']:.4g} -> {res['median_10x']:.4g} "
                  f"(x{res['ratio_10x_to_1x']:.3f}); RG-RRT {res['median_rg_rrt']:.4g} "
                  f"(10B / RG-RRT x{res['ratio_10x_to_rg_rrt']:.3f})", flush=True)
    out = {"commit": _commit(), "date": time.strftime("%Y-%m-%d"), "machine": platform.processor() or platform.machine(),
           "python": platform.python_version(), "results": results}
    Path(args.out).write_text(json.dumps(out, indent=1, default=str) + "\n", encoding="utf-8")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
