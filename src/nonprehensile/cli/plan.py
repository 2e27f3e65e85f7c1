"""``nonprehensile plan | replay``: planning from the command line (``experiment``: cli/experiment.py).

``plan TASK`` plans a single-mode task (RRT / RG-RRT inside one contact mode) or a multi-mode
one (``kind: multi-mode``: the two-level hybrid planner, :mod:`nonprehensile.planning.hybrid.planner`)
with the same options and exit statuses; ``replay`` re-simulates a plan file of either kind.
For a multi-mode task ``--planner`` replaces the task's ``planner`` and ``--max-samples`` caps
every segment's tree (each mode's ``max_samples``; the task's ``budget.max_samples`` still caps
their sum); ``--nearest`` is refused (one line): the hybrid planner keeps its own method.

``--planner`` takes any planner of the registry (:mod:`nonprehensile.planning.registry`, read
when the option is, so a planner registered by the caller is offered too; ``--help`` lists them
with their summaries).  OMPL's (``ompl-rrt`` & co., :mod:`nonprehensile.planning.palm.ompl_planners`,
the extra ``compare``) plan single-mode tasks: the task's goal, sample cap and goal bias, a plan
file like ours.  ``--tree`` writes the search tree into
``--out``'s plan file, so that ``plot --what tree`` draws it from the file alone.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterator, Sequence
from typing import Any, overload

from nonprehensile.cli.common import (
    EXIT_NOT_SOLVED,
    EXIT_STATUS_EPILOG,
    MAX_SAMPLES,
    CLIError,
    bounded_float,
    bounded_int,
    check_outputs,
    print_json,
    report_stream,
    save_figure_atomic,
    seed_int,
    write_json_atomic,
)

__all__ = ["register", "MAX_JUMPS_SHOWN", "PLANNERS", "PlannerNames", "unsolved_reason", "hybrid_unsolved_reason"]

#: Jumps listed in ``plan``'s text summary of a multi-mode plan (``--json`` lists all).
MAX_JUMPS_SHOWN = 10
#: ``--planner``'s default for a single-mode task (a multi-mode task names its own; restates
#: :data:`nonprehensile.planning.registry.DEFAULT_PLANNER`, so that building the parser imports
#: no planning code; a test holds them equal).
DEFAULT_PLANNER = "rg-rrt"
#: ``--nearest``'s default (single-mode tasks only).
DEFAULT_NEAREST = "grid"
#: Cap on ``--time-limit`` (seconds).
MAX_TIME_LIMIT_S = 86_400.0


class _LazyNames(Sequence[str]):
    """A sequence of names read from planning code at every use (:meth:`names`): building the
    parser imports no planning code, and what is added after it was built is a choice too."""

    def names(self) -> tuple[str, ...]:
        raise NotImplementedError

    @overload
    def __getitem__(self, i: int) -> str: ...
    @overload
    def __getitem__(self, i: slice) -> Sequence[str]: ...
    def __getitem__(self, i: int | slice) -> str | Sequence[str]:
        return self.names()[i]

    def __len__(self) -> int:
        return len(self.names())

    def __iter__(self) -> Iterator[str]:
        return iter(self.names())

    def __contains__(self, name: object) -> bool:
        return name in self.names()

    def __eq__(self, other: object) -> bool:
        return tuple(self) == tuple(other) if isinstance(other, Sequence) else NotImplemented

    __hash__ = None  # type: ignore[assignment]  # equal to tuples, mutable as what it reads is

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.names()!r})"


class _Objectives(_LazyNames):
    """The cost objectives (:data:`nonprehensile.planning.cost.OBJECTIVES`)."""

    def names(self) -> tuple[str, ...]:
        from nonprehensile.planning.cost import OBJECTIVES

        return OBJECTIVES


class PlannerNames(_LazyNames):
    """The planner registry's names (:func:`nonprehensile.planning.registry.names`, with its
    filters), read at every use: building the parser imports no planning code, and a planner
    registered after the parser was built is a choice too.

    Examples
    --------
    >>> tuple(PlannerNames(tree=True))
    ('rg-rrt', 'rrt')
    >>> "ompl-est" in PlannerNames(), "ompl-est" in PlannerNames(multi_mode=True)
    (True, False)
    """

    def __init__(self, *, tree: bool | None = None, multi_mode: bool | None = None) -> None:
        self._filters = {"tree": tree, "multi_mode": multi_mode}

    def names(self) -> tuple[str, ...]:
        from nonprehensile.planning import registry

        return registry.names(**self._filters)


#: ``--planner``'s choices: the registry's planners (OMPL's: single-mode tasks only).
PLANNERS = PlannerNames()


def planners_epilog() -> str:
    """The registry's planners, one line each with its summary (``--help``'s epilog)."""
    from nonprehensile.planning import registry

    lines = ["planners:"]
    for name in registry.names():
        spec = registry.get(name)
        notes = ([] if spec.multi_mode else ["single-mode tasks"]) + ([f"extra {spec.extra}"] if spec.extra else [])
        lines.append(f"  {name:13s} {spec.summary}" + (f" ({', '.join(notes)})" if notes else ""))
    return "\n".join(lines) + "\n"


def _or(names: Sequence[str]) -> str:
    return names[0] if len(names) == 1 else f"{', '.join(names[:-1])} or {names[-1]}"


def _tasks_epilog() -> str:
    # Computed only when help is shown: importing the task module costs ~1 s.
    from nonprehensile.planning.tasks.multi_mode import builtin_hybrid_task_names
    from nonprehensile.planning.tasks.single_mode import builtin_task_names

    return (f"built-in tasks: {', '.join(builtin_task_names())}\n"
            f"built-in multi-mode tasks: {', '.join(builtin_hybrid_task_names())}\n"
            + planners_epilog() +
            f"caps: --max-samples <= {MAX_SAMPLES:,} (as in task files), 0 <= --seed < 2**63\n"
            + EXIT_STATUS_EPILOG)


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "plan", help="plan within one contact mode (RG-RRT / RRT) or across modes",
        description="Plan palm accelerations that take the block from the task's start to its goal "
                    "region within one contact mode, with RRT or reachability-guided RRT (thesis "
                    "§7.3), or, for a multi-mode task (`kind: multi-mode`), through a sequence of "
                    "contact modes and the jumps between them with the two-level hybrid planner "
                    "(thesis ch. 7): sequences of the mode graph above, RG-RRT in each mode. Every "
                    "solved multi-mode plan has been replayed in the simulator. Exit status 1 when "
                    "the goal is not reached within the budget (the reason on one line).\n\n"
                    "A multi-mode task: --json prints the whole plan, --planner replaces the task's "
                    "planner in every segment, --nearest is refused, and --max-samples caps every "
                    "segment's tree (the task's budget.max_samples caps their sum).\n\n"
                    "--planner: the planners listed below; OMPL's control planners (ompl-*) run on our model "
                    "(single-mode tasks; the task's goal region, sample cap and goal bias; pip install "
                    "'nonprehensile[compare]'). --tree with --out: the plan file also holds the search tree, "
                    "for `nonprehensile plot plan.json --what tree`.",
        epilog=_tasks_epilog)
    p.add_argument("task", help="a built-in task name (listed below) or a YAML task file "
                                "(single-mode, or with `kind: multi-mode`)")
    # metavar given: argparse would list the choices as the parser is built (no planning code then)
    p.add_argument("--planner", choices=PLANNERS, default=None, metavar="PLANNER",
                   help=f"the planner, one of %(choices)s (default: {DEFAULT_PLANNER}; a multi-mode task: its "
                        "own `planner`); ompl-*: OMPL's control planners, single-mode tasks only (pip install "
                        "'nonprehensile[compare]')")
    p.add_argument("--seed", type=seed_int, default=0, help="random seed, 0 <= seed < 2**63")
    p.add_argument("--max-samples", type=bounded_int(1, MAX_SAMPLES), default=None, metavar="N",
                   help=f"tree size budget, 1 to {MAX_SAMPLES:,} (default: the task's max_samples; "
                        "a multi-mode task: the cap of every segment's tree)")
    p.add_argument("--time-limit", type=bounded_float(0.0, MAX_TIME_LIMIT_S), default=None, metavar="S",
                   help="stop planning after S seconds of wall time (single-mode tasks; default: none, the "
                        "sample cap alone); what an OMPL planner on grasp-8.2 needs, whose trees grow slowly")
    p.add_argument("--nearest", choices=("grid", "brute", "kdtree"), default=None,
                   help=f"exact nearest-neighbour method of our planners, any single-mode task (all three "
                        f"give the same plan; --json reports the one used) (default: {DEFAULT_NEAREST})")
    p.add_argument("--cost", choices=_Objectives(), default=None, metavar="OBJECTIVE",
                   help="the objective the plan is scored by: duration, effort, jerk or robustness (default: "
                        "the task's, else duration); every plan reports all four (docs/planning.md, 'Costs')")
    p.add_argument("--json", action="store_true",
                   help="print a JSON summary (a multi-mode task: the whole plan, as --out writes it)")
    p.add_argument("--out", metavar="plan.json", help="write the plan as JSON ('-': stdout)")
    p.add_argument("--tree", action="store_true",
                   help="with --out: the plan file also holds the search tree (`plot --what tree` draws it; "
                        "single-mode tasks only)")
    p.add_argument("--plot", metavar="FILE.png",
                   help="save the tree/path figure (a multi-mode plan: the object's and palm's paths by "
                        "mode, the jumps marked); format from the suffix (PNG, SVG, PDF, ...), '-' for stdout")
    p.set_defaults(func=_cmd_plan)

    r = subparsers.add_parser(
        "replay", help="re-simulate a plan open loop",
        description="Feed a plan's palm accelerations to the forward simulator from the plan's start "
                    "state and compare the simulated block with the planned one; for a multi-mode "
                    "plan, also whether the simulator crosses the plan's jumps, in the same order, "
                    "each within 1 ms of its planned time (reported per segment). Exit status 1 when "
                    "the replay diverges (the reason on one line).")
    r.add_argument("plan", help="plan JSON written by `plan --out` (single- or multi-mode)")
    r.add_argument("--json", action="store_true", help="print the replay report as JSON")
    r.set_defaults(func=_cmd_replay)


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


def hybrid_unsolved_reason(plan: Any) -> str:
    """One line saying why a multi-mode :class:`~nonprehensile.planning.plan.Plan` is not
    solved: the planner's message and the last segment attempt that failed.

    Examples
    --------
    >>> from types import SimpleNamespace as NS
    >>> failed = NS(solved=False, segment=1, combination="FN", reason="approximate after 5 samples")
    >>> unsolved = NS(status=NS(value="failed"), diagnostics=NS(message="every mode sequence tried failed (2)",
    ...                                                         attempts=(failed,)))
    >>> hybrid_unsolved_reason(unsolved)
    'not solved (failed): every mode sequence tried failed (2); last failure: segment 1 (FN): approximate after 5 samples'
    """
    d = plan.diagnostics
    text = f"not solved ({plan.status.value}): {d.message or 'no plan found'}"
    last = next((a for a in reversed(d.attempts) if not a.solved and a.reason), None)
    if last is not None:
        text += f"; last failure: segment {last.segment} ({last.combination}): {last.reason}"
    return text.splitlines()[0]


def _is_multi_mode(name: str) -> bool:
    """Whether ``name`` is a multi-mode task: a built-in one, or a YAML file with
    ``kind: multi-mode`` (anything else is left to the single-mode loader and its errors)."""
    from pathlib import Path

    from nonprehensile.planning.tasks.multi_mode import builtin_hybrid_task_names, is_hybrid_mapping
    from nonprehensile.planning.tasks.single_mode import builtin_task_names

    if name in builtin_hybrid_task_names():
        return True
    if name in builtin_task_names():
        return False
    path = Path(name)
    try:
        is_file = path.is_file()
    except (OSError, ValueError):  # a NUL byte or an over-long name
        is_file = False
    if not is_file:
        if path.suffix not in (".yaml", ".yml"):  # a name that is no built-in of either kind
            raise CLIError(f"unknown task {name!r} (built-in tasks: {', '.join(builtin_task_names())}; "
                           f"multi-mode: {', '.join(builtin_hybrid_task_names())}; or a YAML file)")
        return False
    from nonprehensile.files import read_yaml

    return is_hybrid_mapping(read_yaml(path))  # a malformed file: one line naming it


def _check_options(args: argparse.Namespace) -> None:
    """The option combinations refused before anything is read (one line each)."""
    if args.tree and args.out is None:
        raise CLIError("--tree: writes the tree into the plan file; give --out plan.json")
    if args.planner is not None and args.nearest is not None and args.planner not in PlannerNames(tree=True):
        raise CLIError(f"--nearest: applies to our planners only ({args.planner} keeps its own "
                       "nearest-neighbour structure)")


def _single_mode_plan(args: argparse.Namespace, task: Any) -> Any:
    """The single-mode plan with ours or OMPL's planner (the tree kept for --plot or --tree)."""
    from nonprehensile.planning import registry
    from nonprehensile.planning.search.interface import Termination

    keep_tree = args.plot is not None or args.tree
    spec = registry.get(args.planner or DEFAULT_PLANNER)
    options = registry.PlannerOptions(seed=args.seed, goal_bias=task.goal_bias,
                                      max_samples=task.max_samples if args.max_samples is None else args.max_samples,
                                      nearest=args.nearest or DEFAULT_NEAREST, keep_tree=keep_tree, task=task.name,
                                      cost=task.cost)
    problem, prop = task.build()
    try:
        planner = spec.build(problem, prop, options)
    except registry.PlannerUnavailable as exc:  # an ImportError: one line naming the extra, exit 2
        raise CLIError(str(exc)) from None
    # the clock is one more stop; without it the planner's own (the goal, the caps)
    return planner.solve(Termination(time_s=args.time_limit) if args.time_limit is not None else None)


def _cmd_plan(args: argparse.Namespace) -> int:
    from nonprehensile.planning.plan import PlanSettings, as_plan
    from nonprehensile.planning.plan_file import plan_to_json_dict

    _check_options(args)
    targets = check_outputs(json_stdout=args.json, out=args.out, plot=args.plot)
    if _is_multi_mode(args.task):
        from nonprehensile.planning.hybrid.planner import HybridPlanner

        task = _with_cost(_multi_mode_task(args), args.cost)
        result: Any = HybridPlanner(task, seed=args.seed).solve()
    else:
        from nonprehensile.planning.tasks.single_mode import load_task

        task = _with_cost(load_task(args.task), args.cost)
        result = _single_mode_plan(args, task)
    # the task's settings go with the plan: a user's task file's limits are in its plan file
    plan = as_plan(result, PlanSettings.from_task(task))
    figure = _plan_figure(plan) if targets["--plot"] is not None else None  # first: a drawing error leaves no file
    data = plan_to_json_dict(plan, include_tree=args.tree)
    if targets["--out"] is not None:
        write_json_atomic(targets["--out"], data)
    if figure is not None:
        save_figure_atomic(figure, targets["--plot"])
    margins = _margins(plan)
    margins_json = margins.to_json_dict() if margins is not None else None
    if args.json and plan.multi_mode:  # the plan file holds the plan; margins and peaks are measured from it
        print_json({**data, "palm_motion": plan.palm_motion() if plan.segments else None, "margins": margins_json})
    elif args.json:
        tree = (args.planner or DEFAULT_PLANNER) in PlannerNames(tree=True)
        print_json({**_summary(plan), "nearest": args.nearest or DEFAULT_NEAREST if tree else None,
                    "margins": margins_json, "cost": data["cost"],
                    "anytime": data["diagnostics"].get("anytime")})
    else:
        out = report_stream(targets)
        for line in _hybrid_summary(plan) if plan.multi_mode else [_single_mode_line(plan)]:
            print(line, file=out)
        if margins is not None:
            print("  " + _margins_line(margins, task.margins), file=out)
        if plan.step_times.size:  # a plan with steps (as its margins)
            print("  " + _cost_line(plan), file=out)
    if not plan.solved:
        reason = hybrid_unsolved_reason(plan) if plan.multi_mode else unsolved_reason(_summary(plan))
        sys.stderr.write(f"nonprehensile: {reason}\n")
        return EXIT_NOT_SOLVED
    return 0


def _with_cost(task: Any, objective: str | None) -> Any:
    """The task with ``--cost``'s objective (its input weights kept), before planning: a planner
    that minimises a cost (SST) minimises it."""
    if objective is None:
        return task
    return task.model_copy(update={"cost": task.cost.model_copy(update={"objective": objective})})


def _plan_figure(plan: Any) -> Any:
    """``--plot``'s figure: a single-mode plan's tree and path, a multi-mode plan's paths by mode."""
    if plan.multi_mode:
        from nonprehensile.viz.hybrid_plan import plot_hybrid_plan

        return plot_hybrid_plan(plan)
    from nonprehensile.viz.tree import plot_tree

    return plot_tree(plan)


def _summary(plan: Any) -> dict[str, Any]:
    """A single-mode plan's short JSON summary (what ``plan --json`` prints)."""
    (seg,) = plan.segments
    d = plan.diagnostics
    return {"solved": plan.solved, "status": plan.status.value, "planner": plan.planner, "task": plan.task,
            "mode": seg.mode, "seed": plan.seed, "samples": d.samples, "iterations": d.iterations,
            "time_s": d.time_s, "compile_time_s": d.compile_time_s, "goal_distance": d.goal_distance,
            "combinations": plan.distinct_combinations, "path_length": seg.path.n_steps,
            "duration_s": seg.path.n_steps * seg.dt}


def _single_mode_line(plan: Any) -> str:
    """The text summary of a single-mode plan, one line."""
    s = _summary(plan)
    compile_s = s["compile_time_s"]
    compiled = f" (+ {compile_s:.1f} s compiling kernels)" if compile_s and compile_s >= 0.05 else ""
    return (f"{s['planner']} {s['task']}: {s['status']} after {s['samples']} samples in {s['time_s']:.3f} s"
            f"{compiled}; goal distance {s['goal_distance']:.4f}; {s['path_length']} steps ({s['duration_s']:.2f} s)")


def _multi_mode_task(args: argparse.Namespace) -> Any:
    """The multi-mode task with the command line's --planner and --max-samples applied."""
    from nonprehensile.planning.palm.result import MODE_NAMES
    from nonprehensile.planning.tasks.multi_mode import load_hybrid_task

    if args.nearest is not None:
        raise CLIError("--nearest: applies to single-mode tasks only (a multi-mode task keeps the "
                       "hybrid planner's own method)")
    segment_planners = PlannerNames(multi_mode=True)
    if args.planner is not None and args.planner not in segment_planners:
        raise CLIError(f"--planner: {args.planner} plans single-mode tasks only ({args.task} is a multi-mode "
                       f"task: {_or(segment_planners.names())} in every segment)")
    if args.tree:
        raise CLIError("--tree: a multi-mode plan file keeps no trees (single-mode tasks only)")
    if args.time_limit is not None:
        raise CLIError("--time-limit: applies to single-mode tasks only (a multi-mode task's budget is its "
                       "samples)")
    task = load_hybrid_task(args.task)
    changes: dict[str, Any] = {}
    if args.planner is not None:
        changes["planner"] = args.planner
    if args.max_samples is not None:  # every mode, named in the task or not, gets the cap
        changes["modes"] = {m: task.settings(m).model_copy(update={"max_samples": args.max_samples})
                            for m in MODE_NAMES}
    # both values were checked by argparse (choices, caps); the task keeps its one Params
    return task.model_copy(update=changes) if changes else task


def _margins(plan: Any) -> Any:
    """The plan's contact margins (:func:`nonprehensile.planning.margins.plan_margins`), or
    None for a plan with no segment or a segment without a step."""
    from nonprehensile.planning.margins import plan_margins

    if not plan.segments or any(s.path.n_steps == 0 for s in plan.segments):
        return None
    return plan_margins(plan)


def _cost_line(plan: Any) -> str:
    """One line: the plan's cost under its objective, and every term."""
    from nonprehensile.planning.cost import plan_cost

    c = plan_cost(plan)
    return f"cost ({c.objective}): {c.summary()}"


def _margins_line(m: Any, asked: Any) -> str:
    """One line: what the plan keeps from its contact edges, and what it was planned with."""
    parts = []
    if m.min_normal_N is not None:
        parts.append(f"smallest normal force {m.min_normal_N:.3g} N ({100 * m.min_normal_fraction:.1f} % of m g)")
    if m.max_friction_ratio is not None:
        parts.append(f"largest |f|/muN {m.max_friction_ratio:.3f} (needs mu >= {m.mu_needed:.3f} of {m.mu:g})")
    planned = (f"planned with friction margin {100 * asked.friction:g} %, normal floor "
               f"{100 * asked.normal_floor:g} % of m g" if asked is not None else "")
    return "margins: " + ("; ".join(parts) if parts else "no contact") + (f" ({planned})" if planned else "")


def _hybrid_summary(r: Any) -> list[str]:
    """The text summary of a multi-mode plan, one entry a line."""
    d = r.diagnostics
    seq = " -> ".join(r.sequence) if r.sequence else "no sequence solved"
    compiled = f" + {d.compile_time_s:.1f} s compiling kernels" if d.compile_time_s >= 0.05 else ""
    lines = [f"{r.planner} {r.task}: {r.status.value} in {d.time_s:.3f} s (sequence planner "
             f"{d.time_sequence_s:.3f} s, segments {d.time_segments_s:.3f} s{compiled}); {d.samples} samples; {seq}"
             + (f"; {r.duration:.2f} s" if r.segments else "")]
    for n, seg in enumerate(r.segments):
        t = seg.path.times
        lines.append(f"  segment {n}: {seg.combination} ({seg.mode}), {seg.path.n_steps} steps, "
                     f"{t[-1] - t[0]:.3f} s from t = {t[0]:.3f} s, {seg.samples} samples"
                     + (", bridged to its jump by the simulator" if seg.bridged else ""))
    for j in r.jumps[:MAX_JUMPS_SHOWN]:
        impact = (f", impact: impulse ({j.impulse[0]:.3g}, {j.impulse[1]:.3g}) N s, {j.impulse[2]:.3g} N m s"
                  if j.impact and j.impulse is not None else "")
        lines.append(f"  jump at {j.t:.4f} s: {j.source} -> {j.target}, guard {j.guard} ({j.kind.value}){impact}")
    if len(r.jumps) > MAX_JUMPS_SHOWN:
        lines.append(f"  ... {len(r.jumps) - MAX_JUMPS_SHOWN} more jumps ({len(r.jumps)} in all; --json lists all)")
    if r.segments:
        m = r.palm_motion()
        lines.append(f"  palm: peak speed {m['peak_speed_m_s']:.3g} m/s, angular speed "
                     f"{m['peak_angular_speed_rad_s']:.3g} rad/s, acceleration {m['peak_accel_m_s2']:.3g} m/s^2, "
                     f"angular acceleration {m['peak_angular_accel_rad_s2']:.3g} rad/s^2")
    solved = sum(a.solved for a in d.attempts)
    shown = "; ".join(" ".join(s) for s in d.sequences_tried[:5]) + ("; ..." if len(d.sequences_tried) > 5 else "")
    lines.append(f"  tried: {len(d.sequences_tried)} sequence(s) ({shown or 'none'}); {len(d.attempts)} segment "
                 f"attempt(s): {solved} solved, {len(d.attempts) - solved} failed")
    if r.replay is not None:
        lines.append("  replay: " + _replay_line(r.replay))
    return lines


def _replay_line(report: Any) -> str:
    """One line of a multi-mode replay: matched or not, the largest deviation, the jumps."""
    err = report.max_jump_time_error_s
    jumps = (f"jumps match ({len(report.planned_jumps)}, largest time error {err:.3g} s)" if report.jumps_match
             else "jumps DIFFER" + (f" (largest time error {err:.3g} s)" if err is not None else ""))
    return (f"{'matched' if report.ok else 'DIVERGED'}; max object deviation {report.max_object_deviation_m:.3g} m, "
            f"angle {report.max_angle_deviation_rad:.3g} rad; {jumps}")


def _cmd_replay(args: argparse.Namespace) -> int:
    from nonprehensile.planning.plan_file import load_plan
    from nonprehensile.planning.replay import replay

    plan = load_plan(args.plan)  # any version; a bad plan file: one ValueError line naming it
    report = replay(plan)
    if args.json:
        print_json(report.to_json_dict())
    elif plan.multi_mode and not plan.segments:
        print(f"empty plan (status {plan.status.value}): nothing to replay")
    elif plan.multi_mode:
        print(_replay_line(report))
        for n, seg in enumerate(report.segments):
            jump = ("" if seg.jump_time_error_s is None
                    else f"; its jump {seg.jump_time_error_s:.3g} s from the planned time")
            print(f"  segment {n}: {seg.combination}, object within {seg.max_object_deviation_m:.3g} m, "
                  f"{seg.max_angle_deviation_rad:.3g} rad{jump}")
    else:
        print(f"max object deviation {report.max_object_deviation_m:.3g} m, angle "
              f"{report.max_angle_deviation_rad:.3g} rad, combinations "
              f"{'match' if report.combinations_match else 'DIFFER'}")
    if not report.ok:
        sys.stderr.write(f"nonprehensile: replay diverged: {report.reason or 'see the report'}\n")
        return EXIT_NOT_SOLVED
    return 0
