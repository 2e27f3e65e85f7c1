"""``nonprehensile smooth PLAN --out smoothed.json``: a plan's palm input made smooth on its
fixed mode sequence (:mod:`nonprehensile.planning.smoothing`); exit 0 done, 1 the plan cannot
be smoothed (no smoothed input passed the checks, or a jump the flow takes: a bridged
segment), 2 bad input."""

from __future__ import annotations

import argparse
from typing import Any

from nonprehensile.cli.common import bounded_int, check_outputs, print_json, report_stream, write_json_atomic

__all__ = ["register"]


def _cmd_smooth(args: argparse.Namespace) -> int:
    targets = check_outputs(json_stdout=args.json, out=args.out)
    from nonprehensile.planning.plan_file import load_plan, plan_to_json_dict
    from nonprehensile.planning.smoothing import smooth_with_report

    plan = load_plan(args.plan)  # any version; a bad plan file: one ValueError line naming it
    new, rep = smooth_with_report(plan, substeps=args.substeps, max_iter=args.max_iter)
    out = targets["--out"]
    if out is not None:  # --out is required
        write_json_atomic(out, plan_to_json_dict(new))
    if args.json:
        print_json(rep.to_json_dict())
    else:
        b, a = rep.before, rep.after
        report_stream(targets).write(
            f"smoothed {'-'.join(sg.combination for sg in plan.segments)}: "
            f"jerk rms {b.jerk_rms:.4g} -> {a.jerk_rms:.4g} m/s^3, "
            f"effort {b.effort:.4g} -> {a.effort:.4g} m^2/s^3, duration {b.duration_s:.3g} -> {a.duration_s:.3g} s; "
            f"replay within {rep.replay.max_object_deviation_m:.2g} m; {rep.time_s:.1f} s; wrote {args.out}\n")
    return 0


def register(sub: Any) -> None:
    p = sub.add_parser(
        "smooth", help="smooth a plan's palm input on its contact mode (a plan file in, a plan file out)",
        description="Replace a solved plan's palm input (a box-sampled acceleration held for every "
                    "step) by a piecewise-linear one per segment that minimises its effort and jerk "
                    "(SciPy's SLSQP), subject to each combination's contact conditions with the task's "
                    "margins, the palm limits, the transition states of its jumps and the goal; written as "
                    "finer piecewise-constant steps, a plan like any other (replay, execute). A multi-mode "
                    "plan keeps its mode sequence and jumps; one whose jump the flow takes (a bridged "
                    "segment: an impact or a stick) is not smoothed. Exit 1 when the plan cannot be "
                    "smoothed (no smoothed input passes the planner's own checks and the replay), 2 for "
                    "bad input.")
    p.add_argument("plan", metavar="PLAN.json", help="a plan file (`plan --out`)")
    p.add_argument("--out", required=True, metavar="smoothed.json", help="the smoothed plan ('-': stdout)")
    p.add_argument("--substeps", type=bounded_int(1, 20), default=4, metavar="N",
                   help="fine steps per step of the plan, in [1, 20] (default 4: 2.5 ms)")
    p.add_argument("--max-iter", type=bounded_int(1, 10000), default=150, metavar="N",
                   help="SLSQP iterations per attempt, in [1, 10000] (default 150)")
    p.add_argument("--json", action="store_true", help="print the report (costs before and after, replay) as JSON")
    p.set_defaults(func=_cmd_smooth)
