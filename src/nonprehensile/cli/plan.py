"""``nonprehensile plan | replay | experiment``: contact-mode planning from the command line."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from nonprehensile.cli.common import (CLIError, check_output_path, nonnegative_int, positive_int,
                                      print_json, save_figure_atomic, write_json_atomic)

__all__ = ["register"]


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("plan", help="plan within one contact mode (RG-RRT / RRT)")
    p.add_argument("task", help="built-in task name or YAML task file")
    p.add_argument("--planner", choices=("rg-rrt", "rrt"), default="rg-rrt")
    p.add_argument("--seed", type=nonnegative_int, default=0)
    p.add_argument("--max-samples", type=positive_int, default=None)
    p.add_argument("--nearest", choices=("grid", "brute", "kdtree"), default="grid",
                   help="exact nearest-neighbour method in grasp (default grid)")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.add_argument("--out", help="write the plan as JSON")
    p.add_argument("--plot", help="save the tree/path figure (PNG, SVG, ...)")
    p.set_defaults(func=_cmd_plan)

    r = subparsers.add_parser("replay", help="re-simulate a plan open loop")
    r.add_argument("plan", help="plan JSON written by `plan --out`")
    r.add_argument("--json", action="store_true")
    r.set_defaults(func=_cmd_replay)

    e = subparsers.add_parser("experiment", help="chapter-8 experiments")
    e.add_argument("name", choices=("rrt-vs-rgrrt",))
    e.add_argument("--runs", type=positive_int, default=100)
    e.add_argument("--samples", type=positive_int, default=10_000)
    e.add_argument("--seed", type=nonnegative_int, default=0)
    e.add_argument("--task", default="grasp-8.1")
    e.add_argument("--json", action="store_true")
    e.add_argument("--out", help="write all runs as JSON")
    e.add_argument("--plot", help="save the histogram figure")
    e.set_defaults(func=_cmd_experiment)


def _cmd_plan(args: argparse.Namespace) -> int:
    from nonprehensile.planning.rrt import plan
    from nonprehensile.planning.tasks import load_task

    task = load_task(args.task)
    for target in (args.out, args.plot):
        if target:
            check_output_path(target)
    result = plan(task, planner=args.planner, seed=args.seed, max_samples=args.max_samples,
                  nearest=args.nearest, keep_tree=bool(args.plot))
    if args.out:
        write_json_atomic(args.out, result.to_json_dict())
    if args.plot:
        from nonprehensile.viz.tree import plot_tree

        save_figure_atomic(plot_tree(result), args.plot)
    summary = result.summary()
    if args.json:
        print_json(summary)
    else:
        print(f"{summary['planner']} {summary['task']}: {summary['status']} after {summary['samples']} samples "
              f"in {summary['time_s']:.3f} s; goal distance {summary['goal_distance']:.4f}; "
              f"{summary['path_length']} steps ({summary['duration_s']:.2f} s)")
    return 0


def _cmd_replay(args: argparse.Namespace) -> int:
    from nonprehensile.planning.replay import replay
    from nonprehensile.planning.result import PlanResult

    path = Path(args.plan)
    if not path.is_file():
        raise CLIError(f"{path}: no such plan file")
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise CLIError(f"{path}: not valid JSON (line {exc.lineno})") from None
    if not isinstance(data, dict):
        raise CLIError(f"{path}: a plan file must be a JSON object")
    report = replay(PlanResult.from_json_dict(data))
    if args.json:
        print_json(report.to_json_dict())
    else:
        print(f"max object deviation {report.max_object_deviation_m:.3g} m, angle "
              f"{report.max_angle_deviation_rad:.3g} rad, combinations "
              f"{'match' if report.combinations_match else 'DIFFER'}")
    return 0


def _cmd_experiment(args: argparse.Namespace) -> int:
    from nonprehensile.experiments.rrt_vs_rgrrt import run_comparison

    for target in (args.out, args.plot):
        if target:
            check_output_path(target)
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn
    from rich.console import Console

    console = Console(file=sys.stderr)
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TimeRemainingColumn(), console=console, transient=True) as bar:
        tid = bar.add_task("rrt vs rg-rrt", total=2 * args.runs)
        result = run_comparison(args.runs, args.samples, args.seed, args.task,
                                progress=lambda done, total: bar.update(tid, completed=done))
    if result.interrupted:
        sys.stderr.write(f"nonprehensile: interrupted; keeping {len(result.runs)} finished runs\n")
    if args.out:
        write_json_atomic(args.out, result.to_json_dict())
    if args.plot:
        from nonprehensile.viz.histogram import plot_comparison

        save_figure_atomic(plot_comparison(result), args.plot)
    s = result.summary()
    if args.json:
        print_json(s)
    else:
        for p, st in s["planners"].items():
            print(f"{p:7s} runs {st['runs']:4d}  mean distance {st['mean_distance']}  median {st['median_distance']}")
        print(f"relative improvement (mean) {s['relative_improvement_mean']}")
    return 130 if result.interrupted else 0
