"""``nonprehensile joints``: a plan's joint trajectory on the 3R arm, and whether the arm can
follow it (reach, joint limits, joint speeds and accelerations, singularities)."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from nonprehensile.cli.common import EXIT_NOT_SOLVED, EXIT_STATUS_EPILOG, CLIError, check_outputs, print_json, report_stream

__all__ = ["register"]


def _branch(text: str) -> int | None:
    t = text.strip().lower()
    if t == "auto":
        return None
    if t in ("1", "+1", "-1"):
        return int(t)
    raise argparse.ArgumentTypeError(f"expected auto, +1 or -1 (got {text!r})")


def register(sub: Any) -> None:
    p = sub.add_parser(
        "joints", help="a plan's joint trajectory on the 3R arm, and whether the arm can follow it",
        description="The joint trajectory of a plan file (single- or multi-mode) on the planar 3R arm "
                    "whose third link is the palm: closed-form inverse kinematics at every node on one "
                    "elbow branch, joint velocities J^-1 v and accelerations J^-1 (u - dJ/dt qd), and the "
                    "checks: the palm pose within reach, joint limits, joint speeds and accelerations, "
                    "|det J| above the arm's floor. Exit status 1 when the arm cannot follow the plan; "
                    "the line on stderr says where (time, sample) and why. The arm's parameters are a "
                    "YAML file (--arm; the package default: two 20 cm links, docs/arm.md).\n\n"
                    "--csv writes the columns t,q1,q2,q3,qd1,qd2,qd3,qdd1,qdd2,qdd3 (qdd: with the step "
                    "starting at the node); --json prints the report with the trajectory, as --out "
                    "writes it.",
        epilog=EXIT_STATUS_EPILOG)
    p.add_argument("plan", metavar="PLAN.json",
                   help="a plan file written by `plan --out`, or an execution file (`execute --out DIR`: "
                        "DIR/execution.json), whose executed palm path is followed")
    p.add_argument("--arm", metavar="FILE", default=None,
                   help="arm parameter file (YAML) (default: the package's data/arm/3r.yaml)")
    p.add_argument("--branch", type=_branch, default=None, metavar="{auto,+1,-1}",
                   help="elbow branch, the sign of q2, kept along the whole trajectory; auto: the arm "
                        "file's preferred one, or the other when only that one can follow (default: auto)")
    p.add_argument("--csv", metavar="OUT", default=None, help="write the joint trajectory as CSV ('-': stdout)")
    p.add_argument("--out", metavar="OUT", default=None,
                   help="write the report and the joint trajectory as JSON ('-': stdout)")
    p.add_argument("--json", action="store_true",
                   help='print {"ok", "message", "branch", "counts", "violations", "peak_qd", "peak_qdd", '
                        '"trajectory": {"columns", "rows"}, "arm"}')
    p.set_defaults(func=_cmd_joints)


def _execution(path: str) -> tuple[Any, dict[str, Any]] | None:
    """An execution file (``execute --out``): its executed palm path
    (:class:`~nonprehensile.arm.trajectory.ExecutedPalmPath`, what the arm must follow: the
    closed loop's palm, not the plan's) and the report's reference to it; None for any other
    file (a plan: ``load_plan`` reads it, or says what is wrong with it)."""
    from nonprehensile.arm.trajectory import ExecutedPalmPath
    from nonprehensile.files import read_json
    from nonprehensile.viz.data import is_execution

    try:
        data = read_json(path)
    except ValueError:
        return None
    if not is_execution(data):
        return None
    try:
        executed = ExecutedPalmPath.from_trajectory(data.get("trajectory"))
    except ValueError as exc:
        raise CLIError(f"{path}: {exc}") from None
    ref = {k: data[k] for k in ("task", "seed", "plan_sha256") if k in data}
    return executed, {**ref, "execution": path, "executed_plan": data.get("plan")}


def _cmd_joints(args: argparse.Namespace) -> int:
    from nonprehensile.arm import follow, load_arm, write_csv, write_json
    from nonprehensile.planning.plan_file import load_plan
    from nonprehensile.viz.data import plan_reference, relative_path

    targets = check_outputs(json_stdout=args.json, csv=args.csv, out=args.out)
    try:
        arm = load_arm(args.arm)
    except ValueError as exc:
        raise CLIError(f"--arm: {exc}") from None
    executed = _execution(args.plan)
    if executed is not None:  # the executed palm path of an execution file
        plan, ref = executed
        extra = {**ref, "arm": arm.to_dict()}
    else:
        plan = load_plan(args.plan)  # any version; a bad plan file: one ValueError line naming it
        # the plan: as given (printed), relative to the file's folder in --out, with its task, seed, SHA-256
        ref = plan_reference(args.plan, ".", plan)
        extra = {**ref, "plan": args.plan, "arm": arm.to_dict()}
    report = follow(plan, arm, args.branch)
    if targets["--csv"] is not None:
        write_csv(report.trajectory, targets["--csv"], "--csv")
    out = targets["--out"]
    if out is not None:
        key = "execution" if executed is not None else "plan"
        here = {} if out.is_stdout else {key: relative_path(args.plan, out.path.parent)}
        write_json(report, out, "--out", **{**extra, **here})
    if args.json:
        print_json({**extra, **report.to_json_dict()})
    else:
        stream = report_stream(targets)
        tr = report.trajectory
        print(f"{args.plan}: {tr.n} samples over {tr.t[-1] - tr.t[0]:.3f} s, elbow {tr.branch:+d}", file=stream)
        print("  peak joint speeds (rad/s): " + ", ".join(f"{v:.3g}" for v in report.peak_qd)
              + "; accelerations (rad/s²): " + ", ".join(f"{v:.4g}" for v in report.peak_qdd)
              + f"; smallest |det J| {report.min_abs_det:.3g} m²", file=stream)
        seen: set[str] = set()
        for v in report.violations:   # the first of each kind
            if v.kind not in seen:
                seen.add(v.kind)
                print(f"  {v.kind} ({report.counts[v.kind]}): first at t = {v.t:.4f} s (sample {v.index}): {v.why}",
                      file=stream)
        if report.note:
            print(f"  {report.note}", file=stream)
        if report.ok:
            print(f"  {report.message}", file=stream)
    if not report.ok:
        sys.stderr.write(f"nonprehensile: {report.message}\n")
        return EXIT_NOT_SOLVED
    return 0
