"""Smoothing (``planning.smoothing.smooth``) on every built-in task, RG-RRT's and the hybrid planner's plans.

For every task and seed: RG-RRT's plan, then its smoothed plan; per run the palm jerk RMS and
effort before and after (``planning.cost.plan_cost``), their ratios, the smoothing time, the
smoothed plan's replay (ok, largest object deviation, the jumps) and whether every fine step
passes the propagator's check at 8 instants (``check_plan_steps``).  Prints one row per task
(medians and the worst ratio over the seeds smoothed) and writes
``benchmarks/results/smoothing.json``.  Seeds the planner does not solve are counted and
skipped; a plan smoothing refuses or cannot smooth is counted with its one-line reason.  The
checks are the model's, not smoothing's own: every fine step re-stepped by its mode's
propagator from the smoothed plan's nodes (``check_plan_steps``, 8 instants) and the open-loop
replay in the simulator.

    python benchmarks/bench_smoothing.py [--seeds 10] [--tasks grasp-8.2,grasp-roll-8.3]
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time
from pathlib import Path

from _provenance import commit

ROOT = Path(__file__).resolve().parent.parent



def run(task: str, seed: int) -> dict:
    from nonprehensile.planning.hybrid.planner import plan_hybrid
    from nonprehensile.planning.plan import as_plan
    from nonprehensile.planning.registry import plan
    from nonprehensile.planning.replay import replay
    from nonprehensile.planning.smoothing import SmoothingFailure, check_plan_steps, smooth_with_report
    from nonprehensile.planning.tasks.multi_mode import builtin_hybrid_task_names

    hybrid = task in builtin_hybrid_task_names()
    raw = as_plan(plan_hybrid(task, seed=seed) if hybrid else plan(task, seed=seed, keep_tree=False))
    row: dict = {"task": task, "seed": seed, "raw_status": raw.status.value}
    if not raw.solved:
        return row
    try:
        new, rep = smooth_with_report(raw)
    except SmoothingFailure as exc:
        return {**row, "smoothed": False, "reason": str(exc)}
    ok, why = check_plan_steps(new, 8)
    b, a = rep.before, rep.after
    again = replay(new)  # the simulator's replay, run here again
    pm_raw, pm_new = raw.palm_motion(), new.palm_motion()
    return {**row, "smoothed": True, "jerk_rms_before": b.jerk_rms, "jerk_rms_after": a.jerk_rms,
            "jerk_rms_ratio": b.jerk_rms / a.jerk_rms, "effort_before": b.effort, "effort_after": a.effort,
            "effort_ratio": b.effort / a.effort, "duration_before": b.duration_s, "duration_after": a.duration_s,
            "time_s": rep.time_s, "iterations": rep.iterations, "attempts": rep.attempts,
            "replay_ok": again.ok, "replay_reason": again.reason, "replay_deviation_m": again.max_object_deviation_m,
            "jumps_match": again.jumps_match, "jump_time_error_s": again.max_jump_time_error_s,
            "jumps": list(again.simulated_jumps), "steps_check_8": ok, "check_reason": why,
            "palm_motion_before": pm_raw, "palm_motion_after": pm_new}


def main() -> None:
    from nonprehensile.planning.tasks.multi_mode import builtin_hybrid_task_names
    from nonprehensile.planning.tasks.single_mode import builtin_task_names

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--tasks", default=None, help="comma-separated tasks (default: every built-in one)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "smoothing.json"))
    args = ap.parse_args()
    tasks = args.tasks.split(",") if args.tasks else builtin_task_names() + builtin_hybrid_task_names()
    t_all = time.perf_counter()
    rows, summary = [], []
    for task in tasks:
        t0 = time.perf_counter()
        runs = [run(task, s) for s in range(args.seeds)]
        rows += runs
        done = [r for r in runs if r.get("smoothed")]
        med = (lambda k, done=done: statistics.median(r[k] for r in done)) if done else (lambda k: float("nan"))
        s = {"task": task, "seeds": args.seeds, "solved": sum(r["raw_status"] == "solved" for r in runs),
             "smoothed": len(done),
             "jerk_rms_before": med("jerk_rms_before"), "jerk_rms_after": med("jerk_rms_after"),
             "min_jerk_ratio": min((r["jerk_rms_ratio"] for r in done), default=float("nan")),
             "effort_before": med("effort_before"), "effort_after": med("effort_after"),
             "min_effort_ratio": min((r["effort_ratio"] for r in done), default=float("nan")),
             "median_jerk_ratio": med("jerk_rms_ratio"), "median_effort_ratio": med("effort_ratio"),
             "time_s": med("time_s"), "max_replay_deviation_m": max((r["replay_deviation_m"] for r in done),
                                                                    default=float("nan")),
             "max_jump_time_error_s": max((r["jump_time_error_s"] or 0.0 for r in done), default=float("nan")),
             "all_replay_ok": all(r["replay_ok"] and r["jumps_match"] for r in done),
             "all_steps_check_8": all(r["steps_check_8"] for r in done),
             "not_smoothed": sorted({r["reason"] for r in runs if r.get("smoothed") is False}),
             "wall_s": time.perf_counter() - t0}
        s["passes"] = bool(done) and all(r["jerk_rms_ratio"] >= 10.0 and r["effort_ratio"] > 1.0 and r["replay_ok"]
                                         and r["jumps_match"] and r["steps_check_8"] for r in done)
        summary.append(s)
        print(f"{task:16s} smoothed {s['smoothed']:2d}/{s['solved']:2d} solved of {args.seeds} | jerk rms ratio "
              f"median {s['median_jerk_ratio']:6.1f} min {s['min_jerk_ratio']:6.1f} | effort ratio median "
              f"{s['median_effort_ratio']:6.2f} min {s['min_effort_ratio']:5.2f} | replay dev <= "
              f"{s['max_replay_deviation_m']:.1e} m, jumps <= {s['max_jump_time_error_s']:.1e} s, ok "
              f"{s['all_replay_ok']} | 8-instant check {s['all_steps_check_8']} | {s['time_s']:5.1f} s median"
              + (f" | not smoothed: {s['not_smoothed'][0]}" if s["not_smoothed"] else ""), flush=True)
    out = {"benchmark": "smoothing", "commit": commit(), "machine": platform.platform(),
           "python": platform.python_version(), "seeds": args.seeds, "wall_s": time.perf_counter() - t_all,
           "summary": summary, "runs": rows}
    Path(args.out).write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
