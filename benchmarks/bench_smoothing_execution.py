"""Closed-loop execution of smoothed vs raw plans (issue 21 item 3): grasp-roll-8.3 and slide-5cm, seed-0 plans.

Each plan (the raw plan and its smoothed plan, :func:`nonprehensile.planning.smoothing.smooth`)
is executed ``--runs`` times by :func:`nonprehensile.control.robustness.robustness` with the
same study seed, so run k of the raw and of the smoothed plan meet the same μ/m draw (μ ±20 %,
m ±10 %) and the same camera noise (the default camera).  grasp-roll-8.3: the study's success
rule for a plan ending balanced (default hold, 2 s balanced); slide-5cm: ``hold_s=0`` and the
plan's end reached within 5 mm (the slide criterion of docs/control.md).  Prints, per plan, the
success rate, the median and largest tracking error, the median final error and the plan's
peak palm speed, turn rate and accelerations; writes ``benchmarks/results/smoothing_execution.json``.

    python benchmarks/bench_smoothing_execution.py [--runs 100] [--roll-runs 100]

(a grasp-roll-8.3 run holds the balance for seconds after the plan: ~13 s a run on a loaded
2-core machine, ~7 times a slide-5cm run.)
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



def _study(plan, runs: int, slide: bool) -> dict:
    import math

    from nonprehensile.control.robustness import robustness

    kw = {"hold_s": 0.0, "max_final_error_m": 5e-3} if slide else {}
    r = robustness(plan, runs=runs, seed=0, **kw)
    track = [o.max_tracking_error_m for o in r.outcomes if math.isfinite(o.max_tracking_error_m)]
    final = [o.final_error for o in r.outcomes if math.isfinite(o.final_error)]
    return {"runs": r.runs_done, "successes": r.successes, "success_rate": r.success_rate, "ci95": r.ci95,
            "rule": r.success_rule(), "median_tracking_error_m": statistics.median(track) if track else None,
            "max_tracking_error_m": max(track) if track else None,
            "median_final_error_m": statistics.median(final) if final else None,
            "balanced": r.balanced, "time_s": r.time_s, "palm_motion": plan.palm_motion(),
            "outcomes": [o.to_json_dict() for o in r.outcomes]}


def main() -> None:
    from nonprehensile.planning.hybrid.planner import plan_hybrid
    from nonprehensile.planning.plan import as_plan
    from nonprehensile.planning.registry import plan as plan_single
    from nonprehensile.planning.smoothing import smooth

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=100, help="runs of each slide-5cm plan")
    ap.add_argument("--roll-runs", type=int, default=100, help="runs of each grasp-roll-8.3 plan")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "smoothing_execution.json"))
    args = ap.parse_args()
    t_all = time.perf_counter()
    out: dict = {"benchmark": "smoothing_execution", "commit": commit(), "machine": platform.platform(),
                 "runs": {"slide-5cm": args.runs, "grasp-roll-8.3": args.roll_runs}, "tasks": {}}
    for task, slide in (("slide-5cm", True), ("grasp-roll-8.3", False)):
        raw = as_plan(plan_hybrid(task, seed=0) if not slide else plan_single(task, seed=0, keep_tree=False))
        new = smooth(raw)
        row = {}
        for name, p in (("raw", raw), ("smoothed", new)):
            s = _study(p, args.runs if slide else args.roll_runs, slide)
            row[name] = s
            pm = s["palm_motion"]
            print(f"{task:15s} {name:8s} success {s['successes']:3d}/{s['runs']} | tracking error median "
                  f"{s['median_tracking_error_m'] * 1e3:6.2f} mm max {s['max_tracking_error_m'] * 1e3:6.2f} mm | final "
                  f"median {s['median_final_error_m'] * 1e3:6.2f} mm | peak speed {pm['peak_speed_m_s']:.3f} m/s, turn "
                  f"{pm['peak_angular_speed_rad_s']:.2f} rad/s, accel {pm['peak_accel_m_s2']:.2f} m/s^2, angular "
                  f"{pm['peak_angular_accel_rad_s2']:.1f} rad/s^2 | {s['time_s']:.0f} s", flush=True)
        out["tasks"][task] = row
        out["wall_s"] = time.perf_counter() - t_all
        Path(args.out).write_text(json.dumps(out, indent=1) + "\n")  # after each task
    print(f"wrote {args.out} ({out['wall_s']:.0f} s)")


if __name__ == "__main__":
    main()
