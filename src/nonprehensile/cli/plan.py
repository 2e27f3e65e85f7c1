"""``nonprehensile plan | replay | experiment``: contact-mode planning from the command line."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from nonprehensile.cli.common import (
    EXIT_INTERRUPTED,
    EXIT_NOT_SOLVED,
    EXIT_STATUS_EPILOG,
    MAX_SAMPLES,
    MAX_SEED,
    CLIError,
    bounded_int,
    check_outputs,
    print_json,
    report_stream,
    save_figure_atomic,
    seed_int,
    write_json_atomic,
)

__all__ = ["register", "MAX_RUNS", "unsolved_reason"]

#: Cap on ``experiment --runs`` (the thesis ran 1000 pairs).
MAX_RUNS = 10_000


def _tasks_epilog() -> str:
    # Computed only when help is shown: importing the task module costs ~1 s.
    from nonprehensile.planning.tasks import builtin_task_names

    return (f"built-in tasks: {', '.join(builtin_task_names())}\n"
            f"caps: --max-samples <= {MAX_SAMPLES:,} (as in task files), 0 <= --seed < 2**63\n"
            + EXIT_STATUS_EPILOG)


def _experiment_epilog() -> str:
    from nonprehensile.planning.tasks import builtin_task_names

    return (f"built-in tasks: {', '.join(builtin_task_names())}\n"
            f"caps: --runs <= {MAX_RUNS:,}, --samples <= {MAX_SAMPLES:,}, seeds --seed ... "
            "--seed + --runs - 1 below 2**63\n" + EXIT_STATUS_EPILOG)


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "plan", help="plan within one contact mode (RG-RRT / RRT)",
        description="Plan palm accelerations that take the block from the task's start to its goal "
                    "region within one contact mode, with RRT or reachability-guided RRT (thesis "
                    "§7.3). Exit status 1 when the goal is not reached within the sample budget.",
        epilog=_tasks_epilog)
    p.add_argument("task", help="a built-in task name (listed below) or a YAML task file")
    p.add_argument("--planner", choices=("rg-rrt", "rrt"), default="rg-rrt", help="the planner")
    p.add_argument("--seed", type=seed_int, default=0, help="random seed, 0 <= seed < 2**63")
    p.add_argument("--max-samples", type=bounded_int(1, MAX_SAMPLES), default=None, metavar="N",
                   help=f"tree size budget, 1 to {MAX_SAMPLES:,} (default: the task's max_samples)")
    p.add_argument("--nearest", choices=("grid", "brute", "kdtree"), default="grid",
                   help="exact nearest-neighbour method in grasp")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.add_argument("--out", metavar="plan.json", help="write the plan as JSON ('-': stdout)")
    p.add_argument("--plot", metavar="FILE.png",
                   help="save the tree/path figure; format from the suffix (PNG, SVG, PDF, ...), '-' for stdout")
    p.set_defaults(func=_cmd_plan)

    r = subparsers.add_parser(
        "replay", help="re-simulate a plan open loop",
        description="Feed a plan's palm accelerations to the forward simulator from the plan's start "
                    "state and compare the simulated block with the planned one. Exit status 1 when "
                    "the replay diverges (the reason on one line).")
    r.add_argument("plan", help="plan JSON written by `plan --out`")
    r.add_argument("--json", action="store_true", help="print the replay report as JSON")
    r.set_defaults(func=_cmd_replay)

    e = subparsers.add_parser(
        "experiment", help="chapter-8 experiments",
        description="rrt-vs-rgrrt: grow RRT and RG-RRT trees to --samples nodes for --runs seeds each "
                    "and compare the distances of their closest nodes to the goal (thesis fig. 8.2).",
        epilog=_experiment_epilog)
    e.add_argument("name", choices=("rrt-vs-rgrrt",), help="the experiment")
    e.add_argument("--runs", type=bounded_int(1, MAX_RUNS), default=100,
                   help=f"seeds per planner, 1 to {MAX_RUNS:,}")
    e.add_argument("--samples", type=bounded_int(1, MAX_SAMPLES), default=10_000,
                   help=f"tree size of each run, 1 to {MAX_SAMPLES:,}")
    e.add_argument("--seed", type=seed_int, default=0, help="first seed")
    e.add_argument("--task", default="grasp-8.1", help="built-in task name or YAML task file")
    e.add_argument("--json", action="store_true", help="print a JSON summary")
    e.add_argument("--out", metavar="runs.json", help="write all runs as JSON ('-': stdout)")
    e.add_argument("--plot", metavar="FILE.png",
                   help="save the histogram figure; format from the suffix, '-' for stdout (PNG)")
    e.set_defaults(func=_cmd_experiment)


def unsolved_reason(summary: dict[str, Any]) -> str:
    """One line saying why a plan is not solved.

    Examples
    --------
    >>> unsolved_reason({"status": "approximate", "samples": 10000, "goal_distance": 0.1234})
    'not solved: approximate after 10000 samples, goal distance 0.123 (tolerance not met)'
    """
    status, samples = summary["status"], summary["samples"]
    if status == "failed":
        return f"not solved: failed after {samples} samples (no extension from the start was possible)"
    return (f"not solved: {status} after {samples} samples, goal distance "
            f"{summary['goal_distance']:.3g} (tolerance not met)")


def _cmd_plan(args: argparse.Namespace) -> int:
    from nonprehensile.planning.rrt import plan
    from nonprehensile.planning.tasks import load_task

    targets = check_outputs(json_stdout=args.json, out=args.out, plot=args.plot)
    task = load_task(args.task)
    result = plan(task, planner=args.planner, seed=args.seed, max_samples=args.max_samples,
                  nearest=args.nearest, keep_tree=args.plot is not None)
    figure = None
    if targets["--plot"] is not None:  # drawn first: a drawing error leaves no file at all
        from nonprehensile.viz.tree import plot_tree

        figure = plot_tree(result)
    if targets["--out"] is not None:
        write_json_atomic(targets["--out"], result.to_json_dict())
    if figure is not None:
        save_figure_atomic(figure, targets["--plot"])
    summary = result.summary()
    if args.json:
        print_json(summary)
    else:
        compile_s = summary.get("compile_time_s")
        compiled = f" (+ {compile_s:.1f} s compiling kernels)" if compile_s else ""
        print(f"{summary['planner']} {summary['task']}: {summary['status']} after {summary['samples']} samples "
              f"in {summary['time_s']:.3f} s{compiled}; goal distance {summary['goal_distance']:.4f}; "
              f"{summary['path_length']} steps ({summary['duration_s']:.2f} s)", file=report_stream(targets))
    if not summary["solved"]:
        sys.stderr.write(f"nonprehensile: {unsolved_reason(summary)}\n")
        return EXIT_NOT_SOLVED
    return 0


def _cmd_replay(args: argparse.Namespace) -> int:
    from nonprehensile.planning.replay import replay
    from nonprehensile.planning.result import load_plan

    report = replay(load_plan(args.plan))  # a bad plan file: one ValueError line naming it
    if args.json:
        print_json(report.to_json_dict())
    else:
        print(f"max object deviation {report.max_object_deviation_m:.3g} m, angle "
              f"{report.max_angle_deviation_rad:.3g} rad, combinations "
              f"{'match' if report.combinations_match else 'DIFFER'}")
    if not report.ok:
        sys.stderr.write(f"nonprehensile: replay diverged: {report.reason or 'see the report'}\n")
        return EXIT_NOT_SOLVED
    return 0


def _cmd_experiment(args: argparse.Namespace) -> int:
    from nonprehensile.experiments.rrt_vs_rgrrt import run_comparison

    if args.seed + args.runs - 1 > MAX_SEED:
        raise CLIError(f"--seed: the last seed {args.seed} + {args.runs} - 1 must be below 2**63")
    targets = check_outputs(json_stdout=args.json, out=args.out, plot=args.plot)
    from nonprehensile.planning.tasks import load_task

    task = load_task(args.task)  # a bad task is one line before the progress bar starts
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    console = Console(file=sys.stderr)
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TimeRemainingColumn(), console=console, transient=True,
                  disable=not console.is_terminal) as bar:  # a log file gets no bar (and no stray newline)
        tid = bar.add_task("rrt vs rg-rrt", total=2 * args.runs)
        result = run_comparison(args.runs, args.samples, args.seed, task,
                                progress=lambda done, total: bar.update(tid, completed=done))
    if result.interrupted:
        sys.stderr.write(f"nonprehensile: interrupted; keeping {len(result.runs)} finished runs\n")
    figure = None
    if targets["--plot"] is not None:
        from nonprehensile.viz.histogram import plot_comparison

        figure = plot_comparison(result)
    if targets["--out"] is not None:
        write_json_atomic(targets["--out"], result.to_json_dict())
    if figure is not None:
        save_figure_atomic(figure, targets["--plot"])
    s = result.summary()
    if args.json:
        print_json(s)
    else:
        out = report_stream(targets)
        unpaired = s.get("unpaired_runs", 0)
        print(f"{s['paired_runs']} paired runs (the same seed for both planners)"
              + (f"; {unpaired} unpaired run(s) left out" if unpaired else ""), file=out)
        for p, st in s["planners"].items():
            print(f"{p:7s} runs {st['runs']:4d}  mean distance {st['mean_distance']}  "
                  f"median {st['median_distance']}", file=out)
        print(f"relative improvement (mean) {s['relative_improvement_mean']}", file=out)
    return EXIT_INTERRUPTED if result.interrupted else 0
