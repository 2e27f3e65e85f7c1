"""Chapter 8.1 at full size on the study runner (issue 11): wall time against the serial loop.

1. The serial loop (``experiments.rrt_vs_rgrrt.run_comparison``, one core, this process,
   kernels warm) over ``--serial-runs`` seeds: the mean time of one planner run, and from it
   the serial estimate of the whole study (2 x ``--runs`` planner runs).
2. The study itself, as a user runs it: ``nonprehensile experiment rrt-vs-rgrrt --runs N
   --samples S --results FILE --json`` in a subprocess on a fresh store (a local cluster of
   this machine's cores), timed from outside: cluster start, the workers' imports and kernel
   loads, the runs, the store's writes, the summary.
3. The runner's own cost: ``--overhead-runs`` tiny runs (``--overhead-samples`` nodes) with one
   run a task and with the default chunking; (wall - runs' own time / workers) per run.

Writes ``benchmarks/results/study_rrt_vs_rgrrt.json`` (with the load averages before and
after: the figures hold only on a quiet machine) and, with ``--figure``, the histogram drawn
from the store by ``experiment summary FILE --plot``.

    python benchmarks/bench_study.py [--runs 1000] [--samples 10000] [--serial-runs 40]
        [--results study.sqlite (default: in the temporary folder)] [--figure docs/fig82-rrt-vs-rgrrt.png]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CLI = [sys.executable, "-m", "nonprehensile"]


def _fresh(path: Path) -> None:
    for suffix in ("", "-wal", "-shm"):
        Path(str(path) + suffix).unlink(missing_ok=True)


def serial(runs: int, samples: int) -> dict:
    from nonprehensile.experiments.rrt_vs_rgrrt import run_comparison

    run_comparison(1, 50)  # kernels loaded before the clock
    t0, c0 = time.perf_counter(), time.process_time()
    r = run_comparison(runs, samples)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    plan = [x.time_s for x in r.runs]
    return {"runs": runs, "planner_runs": len(r.runs), "wall_s": wall, "per_run_wall_s": wall / len(r.runs),
            "cpu_s": cpu, "per_run_cpu_s": cpu / len(r.runs), "per_run_planning_s": sum(plan) / len(plan)}


def study(runs: int, samples: int, results: Path, extra: list[str]) -> dict:
    _fresh(results)
    cmd = [*CLI, "experiment", "rrt-vs-rgrrt", "--runs", str(runs), "--samples", str(samples),
           "--results", str(results), "--json", *extra]
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, check=True)
    wall = time.perf_counter() - t0
    out = json.loads(done.stdout)
    t = out["timings"]
    return {"command": "nonprehensile " + " ".join(cmd[len(CLI):]), "wall_s": wall, "runner_wall_s": out["run"]["wall_s"],
            "startup_s": out["run"]["startup_s"],
            "workers": out["run"]["workers"], "chunk": out["run"]["chunk"], "planner_runs": t["runs"],
            "planning_s": t["planning_s"], "per_run_planning_s": t["mean_planning_s"], "compile_s": t["compile_s"],
            "runs_wall_s": t["run_wall_s"], "runs_cpu_s": t["run_cpu_s"], "summary": {k: out[k] for k in (
                "paired_runs", "planners", "relative_improvement_mean", "relative_improvement_median",
                "relative_improvement_position_mean")}}


def paired_bootstrap(results: Path, n: int = 10_000, seed: int = 0) -> dict:
    """95 % intervals of the relative improvements over the paired seeds (percentile
    bootstrap, seeds resampled with their pairs; seeded)."""
    import numpy as np

    from nonprehensile.studies import ResultsStore

    with ResultsStore(results, readonly=True) as store:
        rows = store.rows("rrt-vs-rgrrt")
        goal = np.array(store.study("rrt-vs-rgrrt")["definition"]["goal_xy"])
    by: dict = {}
    for r in rows:
        by.setdefault(r["seed"], {})[r["planner"]] = r["metrics"]
    seeds = sorted(k for k, v in by.items() if len(v) == 2)
    d = np.array([[by[k][p]["goal_distance"] for p in ("rrt", "rg-rrt")] for k in seeds])
    e = np.array([[np.hypot(*(np.array(by[k][p]["final_xy"]) - goal)) for p in ("rrt", "rg-rrt")] for k in seeds])
    idx = np.random.default_rng(seed).integers(0, len(seeds), size=(n, len(seeds)))
    out = {"paired_seeds": len(seeds), "resamples": n}
    for name, v in (("distance", d), ("position_error", e)):
        m = v[idx].mean(axis=1)  # (n, 2): the resampled means of both planners
        rel = (m[:, 0] - m[:, 1]) / m[:, 0]
        out[f"relative_improvement_mean_{name}"] = float((v[:, 0].mean() - v[:, 1].mean()) / v[:, 0].mean())
        out[f"relative_improvement_mean_{name}_ci95"] = [float(np.percentile(rel, 2.5)), float(np.percentile(rel, 97.5))]
        out[f"rg_rrt_closer_in_share_of_seeds_{name}"] = float(np.mean(v[:, 1] < v[:, 0]))
    return out


def overhead(runs: int, samples: int) -> dict:
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for label, extra in (("one_run_a_task", ["--chunk", "1"]), ("default_chunks", [])):
            s = study(runs, samples, Path(tmp) / f"{label}.sqlite", extra)
            own = s["runs_wall_s"] / s["workers"]
            out[label] = {"planner_runs": s["planner_runs"], "chunk": s["chunk"], "wall_s": s["wall_s"],
                          "runs_wall_per_worker_s": own,
                          "startup_s": s["startup_s"],
                          "overhead_per_run_ms": 1e3 * (s["runner_wall_s"] - s["startup_s"] - own) / s["planner_runs"]}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--samples", type=int, default=10_000)
    ap.add_argument("--serial-runs", type=int, default=40)
    ap.add_argument("--overhead-runs", type=int, default=200)
    ap.add_argument("--overhead-samples", type=int, default=200)
    ap.add_argument("--results", type=Path, default=Path(tempfile.gettempdir()) / "study.sqlite")
    ap.add_argument("--figure", type=Path, default=None)
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "study_rrt_vs_rgrrt.json")
    a = ap.parse_args()
    load_before = os.getloadavg()
    base = serial(a.serial_runs, a.samples)
    print(f"serial: {base['per_run_wall_s']:.4f} s a planner run ({base['per_run_cpu_s']:.4f} s CPU; "
          f"{base['planner_runs']} runs; load {load_before[0]:.1f})", flush=True)
    full = study(a.runs, a.samples, a.results, [])
    print(f"study: {full['wall_s']:.1f} s for {full['planner_runs']} planner runs on {full['workers']} workers "
          f"(compile {full['compile_s']:.1f} s summed; runs' CPU {full['runs_cpu_s']:.1f} s; load "
          f"{os.getloadavg()[0]:.1f})", flush=True)
    load_after = os.getloadavg()
    over = overhead(a.overhead_runs, a.overhead_samples)
    estimate = base["per_run_wall_s"] * full["planner_runs"]
    # on a busy machine the wall times stretch; CPU times do not: the runs' CPU per worker
    # plus the runner's fixed costs is the wall time a quiet machine would give
    quiet = full["runs_cpu_s"] / full["workers"] + full["startup_s"] + (full["wall_s"] - full["runner_wall_s"])
    doc = {
        "task": "grasp-8.1", "runs": a.runs, "samples": a.samples, "cores": os.cpu_count(),
        "python": platform.python_version(), "machine": platform.machine(),
        "load_average_before": list(load_before), "load_average_after_study": list(load_after),
        "serial": base, "study": full, "overhead": over, "bootstrap": paired_bootstrap(a.results),
        "serial_estimate_s": estimate, "speedup_vs_serial": estimate / full["wall_s"],
        "parallel_efficiency": estimate / full["wall_s"] / full["workers"],
        "wall_over_serial_estimate": full["wall_s"] / estimate,
        "within_3_minutes": full["wall_s"] <= 180.0,
        "serial_estimate_cpu_s": base["per_run_cpu_s"] * full["planner_runs"],
        "quiet_machine_estimate_s": quiet,
    }
    a.out.write_text(json.dumps(doc, indent=2) + "\n")
    print(f"serial estimate {estimate:.1f} s; speedup {doc['speedup_vs_serial']:.2f} on {full['workers']} workers; "
          f"overhead per run {over['default_chunks']['overhead_per_run_ms']:.1f} ms (chunks of "
          f"{over['default_chunks']['chunk']}), {over['one_run_a_task']['overhead_per_run_ms']:.1f} ms (one run a task)")
    if a.figure is not None:
        subprocess.run([*CLI, "experiment", "summary", str(a.results), "--plot", str(a.figure)], check=True,
                       stdout=subprocess.DEVNULL)
        print(f"wrote {a.out} and {a.figure}")
    else:
        print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
