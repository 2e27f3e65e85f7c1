"""OMPL's control planners against ours on the same tasks, goal regions and budgets, on the study runner.

For each task, one planner-comparison study (``nonprehensile.experiments.planners``, the study
``experiment planners`` runs) of our RG-RRT and RRT and OMPL's RRT, KPIECE1 and EST over
``--seeds`` seeds: one run per (planner, seed), each with the task's goal box, the task's
sample cap (tree nodes) and the same wall-time limit, on a local cluster of ``--workers``
processes, every finished run written at once to the results store ``--results`` (study
``planners-TASK``; run again, the bench resumes from what the store holds; ``--fresh`` starts
it anew).  Everything printed about the runs comes from the store: per planner the success rate
(95 % Wilson interval), the median and longest planning time, the median tree and
propagations, how many runs the time limit stopped, the ratios to RG-RRT and, fair by samples,
our planners' success within the median tree and the median propagations each OMPL planner
reached (``experiment summary STORE`` prints the same).  Apart from the study, in this process
before it starts: the cost of one propagation (our compiled step called from Python, and
through OMPL's callbacks).  Writes ``--out`` (the summaries, the runs' rows, the propagation
costs, the command).

    nice python benchmarks/bench_ompl.py [--seeds 20] [--time-limit 10] [--tasks grasp-8.2,roll-balance]
        [--workers 2] [--results benchmarks/results/ompl.sqlite] [--fresh]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    from nonprehensile.experiments.planners import ALL_PLANNERS, planners_study, summary_from_rows, summary_text
    from nonprehensile.planning.palm.ompl_planners import propagation_cost_s
    from nonprehensile.planning.tasks.single_mode import load_task
    from nonprehensile.studies import ResultsStore, run_study

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--time-limit", type=float, default=10.0, help="seconds per run, every planner")
    ap.add_argument("--tasks", default="grasp-8.2,roll-balance")
    ap.add_argument("--planners", default=",".join(ALL_PLANNERS))
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="local cluster processes")
    ap.add_argument("--results", default="benchmarks/results/ompl.sqlite",
                    help="the results store, relative to the repository (resumed when it exists)")
    ap.add_argument("--fresh", action="store_true", help="delete --results first")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "ompl.json"))
    args = ap.parse_args()
    planners = tuple(args.planners.split(","))
    store_path = ROOT / args.results
    if args.fresh:
        for suffix in ("", "-wal", "-shm"):
            Path(str(store_path) + suffix).unlink(missing_ok=True)
    results = []
    t_all = time.perf_counter()
    with ResultsStore(store_path) as store:
        for name in args.tasks.split(","):
            task = load_task(name)
            problem, prop = task.build()
            cost = propagation_cost_s(prop, problem, 2000)  # before the study: no worker competes
            study = planners_study(task, planners, args.seeds, time_limit_s=args.time_limit,
                                   name=f"planners-{name}")
            run = run_study(study, store, workers=args.workers, progress=sys.stderr.isatty())
            entry = store.study(study.name)
            wanted = {s.key for s in study.runs}
            rows = [r for r in store.rows(study.name) if r["key"] in wanted]
            s = summary_from_rows(entry, rows)  # this command's planners and seeds (the store may hold more)
            print(f"\n{name}: one propagation {cost['direct_s'] * 1e6:.1f} us (our step from Python), "
                  f"{cost['ompl_callback_s'] * 1e6:.1f} us (through OMPL's callbacks); study {study.name}: "
                  f"{run.done} ran now, {run.skipped} already stored, in {run.wall_s:.1f} s on {run.workers} "
                  f"worker(s) ({store_path.name})", flush=True)
            for line in summary_text(entry, s):
                print("  " + line, flush=True)
            cpu = {p: v["cpu_s"] for p, v in s["planners"].items()}
            print("  CPU time of the runs (compilation included): "
                  + ", ".join(f"{p} {c:.1f} s" for p, c in cpu.items()), flush=True)
            results.append({"task": name, "study": study.name, "max_samples": s["max_samples"],
                            "time_limit_s": s["time_limit_s"], "seeds": args.seeds, "propagation_cost_s": cost,
                            "summary": s, "run": {"done": run.done, "skipped": run.skipped, "wall_s": run.wall_s,
                                                  "workers": run.workers, "chunk": run.chunk},
                            "rows": rows})
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                            cwd=ROOT).stdout.strip()
    shown = {k: v for k, v in vars(args).items() if k not in ("out", "fresh")}
    out = {"commit": commit, "date": time.strftime("%Y-%m-%d %H:%M"), "machine": platform.platform(),
           "load_average": os.getloadavg(),
           "command": "nice python benchmarks/bench_ompl.py " + " ".join(
               f"--{k.replace('_', '-')} {v}" for k, v in shown.items()) + (" --fresh" if args.fresh else ""),
           "wall_s": time.perf_counter() - t_all, "results": results}
    tmp = Path(args.out).with_suffix(".json.tmp")
    tmp.write_text(json.dumps(out, indent=1) + "\n")
    tmp.replace(args.out)  # no half-written file
    print(f"wrote {args.out} and {store_path}")


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
