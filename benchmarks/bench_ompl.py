"""OMPL's control planners against ours on the same tasks, goal regions and budgets.

For each task and seed, plan with our RG-RRT and RRT and with OMPL's RRT, KPIECE1 and EST
(``nonprehensile.planning.ompl_planners``: our model as OMPL's state propagator and validity
checker, our goal box and metric), each under the same budget: the task's sample cap (tree
nodes) and the same wall-time limit.  Prints per task and planner the success rate (95 %
Wilson interval), the median and longest planning time, the median tree size and propagations,
how many runs the time limit stopped, and the ratios to RG-RRT; then, fair by samples, our
planners' success within the median tree size, and within the median number of propagations,
each OMPL planner reached.  The cost of one
propagation (our compiled step called from Python, and through OMPL's callbacks) is measured
apart, and so is compilation (one throwaway plan per planner and task before any timing).
Writes ``benchmarks/results/ompl.json``.

    nice python benchmarks/bench_ompl.py [--seeds 20] [--time-limit 10] [--tasks grasp-8.2,roll-balance]
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import subprocess
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
OURS = ("rg-rrt", "rrt")


def _wilson(k: int, n: int) -> list[float]:
    from scipy.stats import binomtest

    ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    return [float(ci.low), float(ci.high)]


def _one(task, problem, prop, planner: str, seed: int, time_limit: float) -> dict:
    from nonprehensile.planning.interface import Termination
    from nonprehensile.planning.ompl_planners import OMPLPlanner
    from nonprehensile.planning.rrt import RRTPlanner

    term = Termination(max_samples=int(task.max_samples), time_s=float(time_limit))
    if planner in OURS:
        r = RRTPlanner(problem, prop, rg=planner == "rg-rrt", max_samples=task.max_samples, seed=seed,
                       goal_bias=task.goal_bias, keep_tree=False, task=task.name).solve(term)
        # every extension tries n_inputs inputs: an upper bound on our propagations
        props = (r.iterations - r.stats["rg_rejections"]) * int(prop.n_inputs)
        invalid = r.stats["inconsistent_inputs"]
    else:
        r = OMPLPlanner(problem, prop, planner=planner, max_samples=task.max_samples, seed=seed,
                        goal_bias=task.goal_bias, keep_tree=False, task=task.name).solve(term)
        props, invalid = r.stats["propagations"], r.stats["invalid_propagations"]
    return {"seed": seed, "solved": bool(r.status), "status": r.status.value, "time_s": float(r.time_s),
            "compile_s": float(r.compile_time_s), "samples": int(r.samples), "propagations": int(props),
            "invalid_propagations": int(invalid), "goal_distance": float(r.goal_distance),
            "stopped_by_time": bool(not r.status and r.time_s >= 0.98 * time_limit),
            "steps": int(r.path.n_steps)}


def _summary(rows: list[dict]) -> dict:
    n = len(rows)
    k = sum(r["solved"] for r in rows)
    t = [r["time_s"] for r in rows]
    ts = [r["time_s"] for r in rows if r["solved"]]
    return {"runs": n, "solved": k, "success_rate": k / n, "ci95": _wilson(k, n),
            "median_time_s": statistics.median(t), "max_time_s": max(t),
            "median_time_solved_s": statistics.median(ts) if ts else None,
            "median_samples": statistics.median(r["samples"] for r in rows),
            "median_propagations": statistics.median(r["propagations"] for r in rows),
            "valid_fraction": (sum(r["propagations"] - r["invalid_propagations"] for r in rows)
                               / max(1, sum(r["propagations"] for r in rows))),
            "stopped_by_time": sum(r["stopped_by_time"] for r in rows)}


def main() -> None:
    from nonprehensile.planning.ompl_planners import OMPL_PLANNERS, propagation_cost_s
    from nonprehensile.planning.tasks import load_task

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--time-limit", type=float, default=10.0, help="seconds per run, every planner")
    ap.add_argument("--tasks", default="grasp-8.2,roll-balance")
    ap.add_argument("--planners", default=",".join(OURS + OMPL_PLANNERS))
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "ompl.json"))
    args = ap.parse_args()
    planners = args.planners.split(",")
    results = []
    t_all = time.perf_counter()
    for name in args.tasks.split(","):
        task = load_task(name)
        problem, prop = task.build()
        warm = {p: _one(task, problem, prop, p, 10**6, 1.0)["compile_s"] for p in planners}  # compile apart
        cost = propagation_cost_s(prop, problem, 2000)
        print(f"\n{name}: sample cap {task.max_samples:,}, time limit {args.time_limit:g} s, {args.seeds} seeds; "
              f"one propagation {cost['direct_s'] * 1e6:.1f} us (our step from Python), "
              f"{cost['ompl_callback_s'] * 1e6:.1f} us (through OMPL's callbacks)", flush=True)
        print(f"  {'planner':13s} {'solved':>7s} {'ci95':>13s} {'median':>8s} {'max':>7s} {'med solved':>10s} "
              f"{'tree':>8s} {'propag.':>9s} {'valid':>6s} {'by time':>7s}")
        per = {}
        for p in planners:
            rows = [_one(task, problem, prop, p, s, args.time_limit) for s in range(args.seeds)]
            s = _summary(rows)
            per[p] = {"summary": s, "runs": rows, "compile_s": warm[p]}
            ms = f"{s['median_time_solved_s']:.3f}s" if s["median_time_solved_s"] is not None else "-"
            print(f"  {p:13s} {s['solved']:3d}/{s['runs']:<3d} {s['ci95'][0]:5.2f}-{s['ci95'][1]:4.2f}  "
                  f"{s['median_time_s']:7.3f}s {s['max_time_s']:6.2f}s {ms:>10s} {s['median_samples']:8.0f} "
                  f"{s['median_propagations']:9.0f} {s['valid_fraction']:6.3f} {s['stopped_by_time']:7d}", flush=True)
        ratios = {}
        base = per.get("rg-rrt")
        if base is not None:
            b = base["summary"]
            for p in planners:
                s = per[p]["summary"]
                ratios[p] = {"success_vs_rg_rrt": s["success_rate"] - b["success_rate"],
                             "median_time_vs_rg_rrt": s["median_time_s"] / max(b["median_time_s"], 1e-9)}
            print("  vs rg-rrt: " + "; ".join(f"{p} success {ratios[p]['success_vs_rg_rrt']:+.2f}, median time "
                                              f"x{ratios[p]['median_time_vs_rg_rrt']:.1f}" for p in planners
                                              if p != "rg-rrt"))
        by_samples = {}
        for p in planners:
            if p in OURS:
                continue
            n = per[p]["summary"]["median_samples"]
            by_samples[p] = {"tree_nodes": n}
            for o in OURS:
                if o in per:
                    rows = per[o]["runs"]
                    by_samples[p][o] = sum(r["solved"] and r["samples"] <= n for r in rows) / len(rows)
            m = per[p]["summary"]["median_propagations"]
            by_samples[p]["propagations"] = m
            for o in OURS:
                if o in per:
                    rows = per[o]["runs"]
                    by_samples[p][f"{o}_within_propagations"] = (
                        sum(r["solved"] and r["propagations"] <= m for r in rows) / len(rows))
            print(f"  fair by samples: within {n:,.0f} nodes (the median tree {p} reached) "
                  + ", ".join(f"{o} solves {by_samples[p][o]:.2f}" for o in OURS if o in by_samples[p])
                  + f", {p} {per[p]['summary']['success_rate']:.2f}; within its median {m:,.0f} propagations "
                  + ", ".join(f"{o} {by_samples[p][o + '_within_propagations']:.2f}" for o in OURS
                              if o + "_within_propagations" in by_samples[p]), flush=True)
        results.append({"task": name, "max_samples": int(task.max_samples), "time_limit_s": args.time_limit,
                        "seeds": args.seeds, "propagation_cost_s": cost, "planners": per, "ratios": ratios,
                        "fair_by_samples": by_samples})
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                            cwd=ROOT).stdout.strip()
    out = {"commit": commit, "date": time.strftime("%Y-%m-%d %H:%M"), "machine": platform.platform(),
           "command": "nice python benchmarks/bench_ompl.py " + " ".join(
               f"--{k.replace('_', '-')} {v}" for k, v in vars(args).items() if k != "out"),
           "wall_s": time.perf_counter() - t_all, "results": results}
    tmp = Path(args.out).with_suffix(".json.tmp")
    tmp.write_text(json.dumps(out, indent=1) + "\n")
    tmp.replace(args.out)  # no half-written file
    print(f"wrote {args.out}")


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
