"""Smoothing (``planning.smoothing.smooth``) on every built-in single-mode task, RG-RRT's plans.

For every task and seed: RG-RRT's plan, then its smoothed plan; per run the palm jerk RMS and
effort before and after (``planning.cost.plan_cost``), their ratios, the smoothing time, the
smoothed plan's replay (ok, largest object deviation, the jumps) and whether every fine step
passes the propagator's check at 8 instants (``check_plan_steps``).  Prints one row per task
(medians and the worst ratio over the seeds smoothed) and writes
``benchmarks/results/smoothing.json``.  Seeds RG-RRT does not solve are counted and skipped;
multi-mode tasks are listed as not smoothed (single-mode plans only).

    python benchmarks/bench_smoothing.py [--seeds 10] [--tasks grasp-8.2,slide-5cm]
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import subprocess
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def run(task: str, seed: int) -> dict:
    from nonprehensile.planning.plan import as_plan
    from nonprehensile.planning.registry import plan
    from nonprehensile.planning.smoothing import SmoothingFailure, check_plan_steps, smooth_with_report

    raw = as_plan(plan(task, seed=seed, keep_tree=False))
    row: dict = {"task": task, "seed": seed, "raw_status": raw.status.value}
    if not raw.solved:
        return row
    try:
        new, rep = smooth_with_report(raw)
    except SmoothingFailure as exc:
        return {**row, "smoothed": False, "reason": str(exc)}
    ok, why = check_plan_steps(new, 8)
    b, a = rep.before, rep.after
    return {**row, "smoothed": True, "jerk_rms_before": b.jerk_rms, "jerk_rms_after": a.jerk_rms,
            "jerk_rms_ratio": b.jerk_rms / a.jerk_rms, "effort_before": b.effort, "effort_after": a.effort,
            "effort_ratio": b.effort / a.effort, "duration_before": b.duration_s, "duration_after": a.duration_s,
            "time_s": rep.time_s, "iterations": rep.iterations, "attempts": rep.attempts,
            "replay_ok": rep.replay.ok, "replay_deviation_m": rep.replay.max_object_deviation_m,
            "jumps_match": rep.replay.jumps_match, "steps_check_8": ok, "check_reason": why,
            "peak_accel_before": raw.palm_motion()["peak_accel_m_s2"],
            "peak_accel_after": new.palm_motion()["peak_accel_m_s2"],
            "peak_angular_accel_before": raw.palm_motion()["peak_angular_accel_rad_s2"],
            "peak_angular_accel_after": new.palm_motion()["peak_angular_accel_rad_s2"]}


def main() -> None:
    from nonprehensile.planning.tasks.multi_mode import builtin_hybrid_task_names
    from nonprehensile.planning.tasks.single_mode import builtin_task_names

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--tasks", default=None, help="comma-separated single-mode tasks (default: every built-in one)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "smoothing.json"))
    args = ap.parse_args()
    tasks = args.tasks.split(",") if args.tasks else builtin_task_names()
    rows, summary = [], []
    for task in tasks:
        t0 = time.perf_counter()
        runs = [run(task, s) for s in range(args.seeds)]
        rows += runs
        done = [r for r in runs if r.get("smoothed")]
        med = (lambda k: statistics.median(r[k] for r in done)) if done else (lambda k: float("nan"))
        s = {"task": task, "seeds": args.seeds, "solved": sum(r["raw_status"] == "solved" for r in runs),
             "smoothed": len(done),
             "jerk_rms_before": med("jerk_rms_before"), "jerk_rms_after": med("jerk_rms_after"),
             "min_jerk_ratio": min((r["jerk_rms_ratio"] for r in done), default=float("nan")),
             "effort_before": med("effort_before"), "effort_after": med("effort_after"),
             "min_effort_ratio": min((r["effort_ratio"] for r in done), default=float("nan")),
             "time_s": med("time_s"), "max_replay_deviation_m": max((r["replay_deviation_m"] for r in done),
                                                                    default=float("nan")),
             "all_replay_ok": all(r["replay_ok"] and r["jumps_match"] for r in done),
             "all_steps_check_8": all(r["steps_check_8"] for r in done), "wall_s": time.perf_counter() - t0}
        summary.append(s)
        print(f"{task:14s} solved {s['solved']:2d}/{args.seeds} smoothed {s['smoothed']:2d} | jerk rms "
              f"{s['jerk_rms_before']:7.1f} -> {s['jerk_rms_after']:6.2f} (min ratio {s['min_jerk_ratio']:6.1f}) | "
              f"effort {s['effort_before']:6.2f} -> {s['effort_after']:6.3f} (min ratio {s['min_effort_ratio']:5.2f}) | "
              f"{s['time_s']:5.1f} s | replay dev <= {s['max_replay_deviation_m']:.1e} m ok {s['all_replay_ok']} | "
              f"8-instant check {s['all_steps_check_8']}", flush=True)
    out = {"benchmark": "smoothing", "commit": _commit(), "machine": platform.platform(),
           "python": platform.python_version(), "seeds": args.seeds, "summary": summary, "runs": rows,
           "not_smoothed": {"multi-mode tasks (single-mode plans only)": builtin_hybrid_task_names()}}
    Path(args.out).write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
