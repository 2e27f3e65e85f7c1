"""Runs k in [--start, --stop) of bench_smoothing_execution's grasp-roll-8.3 studies (seed-0 plans).

The runs robustness(plan, runs=stop, seed=0) would make after its first ``start``: run k's world
and camera seed from ``control.robustness.run_world(params, 0, k)`` and the study's success rule
(``run_succeeded``, 2 s balanced), so a study of 50 runs extended here is the study of 100.
Appends one JSON line per run to ``--out`` (written as it goes).

    python benchmarks/bench_smoothing_execution_extend.py --start 50 --stop 100
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    from nonprehensile.control.execute import DEFAULT_HOLD_S, execute
    from nonprehensile.control.robustness import run_succeeded, run_world
    from nonprehensile.control.sensors import Camera
    from nonprehensile.planning.hybrid.planner import plan_hybrid
    from nonprehensile.planning.plan import as_plan
    from nonprehensile.planning.smoothing import smooth

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--start", type=int, default=50)
    ap.add_argument("--stop", type=int, default=100)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "smoothing_execution_extend.jsonl"))
    args = ap.parse_args()
    raw = as_plan(plan_hybrid("grasp-roll-8.3", seed=0))
    plans = {"raw": raw, "smoothed": smooth(raw)}
    with open(args.out, "a") as f:
        for k in range(args.start, args.stop):
            for name, plan in plans.items():
                world, camera_seed = run_world(plan.params, 0, k)
                r = execute(plan, world=world, camera=Camera(), feedback=True, seed=camera_seed, hold_s=DEFAULT_HOLD_S)
                row = {"plan": name, "run": k, "success": run_succeeded(r, min_balance_s=2.0),
                       "max_tracking_error_m": float(r.max_tracking_error_m), "final_error_m": float(r.final_error_m),
                       "mode_sequence": list(r.mode_sequence), "balance_time_s": float(r.balance_time_s)}
                f.write(json.dumps(row) + "\n")
                f.flush()
                print(row, flush=True)


if __name__ == "__main__":
    main()
