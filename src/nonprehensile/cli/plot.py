"""``nonprehensile plot``: a picture of a plan or an execution, drawn from its file alone."""

from __future__ import annotations

import argparse
from typing import Any

from nonprehensile.cli.common import EXIT_STATUS_EPILOG, CLIError, bounded_int, check_outputs, report_stream

__all__ = ["register", "WHAT", "MAX_EDGES"]

#: What ``--what`` draws, with the files it applies to.
WHAT = {
    "states": "the object's pose (in the planning frame, or --frame) and the palm's pose against time",
    "inputs": "the palm's accelerations (the plan's inputs) and its speeds against the task's palm limits",
    "forces": "the normal force of each corner with the normal floor, |f| of the sticking contact "
              "against mu N and mu (1 - e) N, from the model's contact solve",
    "tree": "a single-mode plan's tree (a plan file that holds one), thesis fig. 8.3",
    "paths": "a plan's path with the goal box and workspace bounds (a single-mode plan), or a "
             "multi-mode plan's paths by mode",
    "modes": "the mode graph (thesis fig. 6.1) with the file's mode sequence highlighted",
    "anytime": "an anytime planner's best cost against samples drawn and time (a plan of --planner sst)",
}
#: Cap on ``--max-edges``.
MAX_EDGES = 5_000_000


def register(sub: Any) -> None:
    import textwrap

    lines = "\n".join(textwrap.fill(v, 88, initial_indent=f"  {k:<8}", subsequent_indent=" " * 10)
                      for k, v in WHAT.items())
    p = sub.add_parser(
        "plot", help="draw a plan or an execution: states, inputs, contact forces, tree, paths, mode graph",
        description="Draw a picture of a plan file (`nonprehensile plan --out`, single- or multi-mode) "
                    "or an execution file (`nonprehensile execute --out DIR`: DIR/execution.json) from "
                    "the file alone. The task's margins, palm limits and workspace come from the plan file "
                    "(a file written before they were recorded: the built-in task it names), or from "
                    "--task; an execution's block comes from the plan file it names, relative to the "
                    "execution file's folder (its world's mu and m; another plan found there is refused), "
                    "or from --plan. The format is the suffix of --out (PNG, SVG, PDF, ...).",
        epilog=f"--what:\n{lines}\ncap: --max-edges <= {MAX_EDGES:,}\n" + EXIT_STATUS_EPILOG)
    p.add_argument("file", metavar="FILE.json", help="a plan file or an execution file (execution.json)")
    p.add_argument("--out", required=True, metavar="FILE.png",
                   help="the picture; format from the suffix, '-' for stdout (PNG) (default: none, required)")
    p.add_argument("--what", choices=tuple(WHAT), default="states", help="what to draw (list below)")
    p.add_argument("--frame", choices=("W", "M"), default=None,
                   help="--what states: the object's frame, W (world) or M (relative to the palm) "
                        "(default: the plan's planning frame; W for a multi-mode plan or an execution)")
    p.add_argument("--task", metavar="TASK", default=None,
                   help="the plan's task (built-in name or YAML file), for its limits and workspace "
                        "(default: the plan file's own; a file without them: the built-in task the plan names)")
    p.add_argument("--plan", dest="with_plan", metavar="PLAN.json", default=None,
                   help="for an execution file: the plan it executed (default: the file its `plan` field "
                        "names, relative to the execution file's folder; refused when its task, seed or "
                        "SHA-256 is not the recorded one)")
    p.add_argument("--max-edges", type=bounded_int(0, MAX_EDGES), default=200_000, metavar="N",
                   help="--what tree: draw at most N edges")
    p.set_defaults(func=_cmd_plot)


def _task(name: str | None, hybrid: bool | None) -> Any:
    """The task given by --task, of the kind the plan needs (None: try single-mode first)."""
    if name is None:
        return None
    from nonprehensile.planning.tasks.multi_mode import load_hybrid_task
    from nonprehensile.planning.tasks.single_mode import load_task

    loaders = [load_hybrid_task] if hybrid else [load_task] if hybrid is False else [load_task, load_hybrid_task]
    first: ValueError | None = None
    for load in loaders:
        try:
            return load(name)
        except ValueError as exc:
            first = first or exc
    raise CLIError(f"--task: {first}")


def _figure(args: argparse.Namespace) -> tuple[Any, str]:
    from nonprehensile.files import read_json
    from nonprehensile.viz.data import is_execution, is_simulation

    data = read_json(args.file)  # one ValueError line naming the file
    if is_simulation(data):
        raise CLIError(f"{args.file}: a simulation file (`simulate SCENARIO --plot FILE.png` draws its snapshots, "
                       "`animate` and `report` show it)")
    if is_execution(data):
        return _execution_figure(args)
    if args.with_plan is not None:
        raise CLIError(f"{args.file}: --plan is only for an execution file (this is a plan)")
    from nonprehensile.planning.plan_file import load_plan

    plan = load_plan(args.file)  # any version; one ValueError line naming the file and the field
    hybrid = plan.multi_mode
    task = _task(args.task, hybrid)
    what = args.what
    if what in ("states", "inputs", "forces"):
        return _time_figure(what, plan, args, task), f"{what} of the {'multi-mode ' if hybrid else ''}plan"
    if what == "modes":
        seq = plan.sequence if hybrid else _runs(plan.combinations)
        return _modes(seq), "the mode graph with the plan's sequence"
    if what == "anytime":
        return _anytime(plan, args.file), "the anytime curve"
    if hybrid:
        if what == "tree":
            raise CLIError(f"{args.file}: a multi-mode plan keeps no trees (--what paths draws its paths by mode)")
        from nonprehensile.viz.hybrid_plan import plot_hybrid_plan

        return plot_hybrid_plan(plan), "the multi-mode plan's paths by mode"
    from nonprehensile.viz.tree import plot_tree

    if what == "tree":
        tree = plan.segments[0].tree
        if tree is None:
            raise CLIError(f"{args.file}: tree: the plan file holds no tree (--what paths draws its path, "
                           "goal box and workspace)")
        return plot_tree(plan, max_edges=args.max_edges, task=task), f"the tree ({tree.states.shape[0]:,} nodes)"
    return plot_tree(plan, max_edges=0, task=task), "the plan's path, goal box and workspace"


def _time_figure(what: str, source: Any, args: argparse.Namespace, task: Any) -> Any:
    from nonprehensile.viz.time_plots import plot_forces, plot_inputs, plot_states

    if what == "states":
        return plot_states(source, frame=args.frame, task=task)
    if what == "inputs":
        return plot_inputs(source, task=task)
    return plot_forces(source, task=task)


def _anytime(plan: Any, file: str) -> Any:
    from nonprehensile.viz.anytime import plot_anytime

    curve = plan.diagnostics.anytime
    if curve is None:
        raise CLIError(f"{file}: anytime: the plan file holds no anytime curve (a plan of `--planner sst` does)")
    objective = plan.settings.cost.objective if plan.settings is not None else "cost"
    d = plan.diagnostics
    return plot_anytime({f"{plan.planner}, seed {plan.seed}": curve}, objective,
                        ends={f"{plan.planner}, seed {plan.seed}": (d.iterations, d.time_s)})


def _runs(combinations: Any) -> tuple[str, ...]:
    """The combinations in the order they are entered (consecutive repeats merged)."""
    out: list[str] = []
    for c in combinations:
        if not out or out[-1] != c:
            out.append(c)
    return tuple(out)


def _modes(sequence: Any) -> Any:
    from nonprehensile.model import mode_graph
    from nonprehensile.viz.mode_graph import plot_mode_graph

    return plot_mode_graph(mode_graph(), highlight=tuple(sequence) if sequence else None)


def _execution_figure(args: argparse.Namespace) -> tuple[Any, str]:
    from nonprehensile.viz.time_plots import time_series

    what = args.what
    if what in ("tree", "paths", "anytime"):
        raise CLIError(f"--what {what}: applies to plan files (this is an execution file; `nonprehensile execute "
                       "--out` draws its path against the plan's)")
    series = time_series(args.file, task=_task(args.task, None), plan_path=args.with_plan)
    if what == "modes":
        return _modes(_runs(series.combinations)), "the mode graph with the execution's sequence"
    return _time_figure(what, series, args, None), f"{what} of the execution"


def _cmd_plot(args: argparse.Namespace) -> int:
    from nonprehensile.output import save_figure

    targets = check_outputs(out=args.out, figures=("--out",))
    figure, what = _figure(args)
    save_figure(figure, targets["--out"], "--out")  # rendered in memory first: no half-written file
    where = "standard output" if targets["--out"].is_stdout else args.out
    print(f"{args.file}: drew {what} to {where}", file=report_stream(targets))
    return 0
