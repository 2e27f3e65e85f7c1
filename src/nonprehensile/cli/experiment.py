"""``nonprehensile experiment rrt-vs-rgrrt | planners | sweep | summary``: studies on the study runner.

``rrt-vs-rgrrt``, ``planners`` (ours against OMPL's planners) and ``sweep`` run their runs on ``dask.distributed`` (a local cluster of
this machine's cores, or ``--scheduler tcp://HOST:PORT``) and write every finished run to the
results store ``--results FILE.sqlite`` at once; run again, a study skips what the file
holds, so a killed study resumes.  Without ``--results`` the store is a temporary file.
``summary FILE`` prints the table and draws the plots from the store alone
(:mod:`nonprehensile.studies`, ``docs/studies.md``).
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from nonprehensile.cli.common import (
    EXIT_INTERRUPTED,
    EXIT_STATUS_EPILOG,
    MAX_SAMPLES,
    MAX_SEED,
    STUDY_FLAGS,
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
from nonprehensile.cli.plan import PlannerNames, planners_epilog

__all__ = ["register", "study_name", "planner_list", "MAX_RUNS", "MAX_WORKERS", "MAX_VALUES", "PLANNERS",
           "MAX_TIME_LIMIT_S"]

#: Cap on ``experiment rrt-vs-rgrrt --runs`` (the thesis ran 1000 pairs) and ``sweep --seeds``.
MAX_RUNS = 10_000
#: Cap on ``--workers`` (restates :data:`nonprehensile.studies.runner.MAX_WORKERS`; a test holds them equal).
MAX_WORKERS = 256
#: Cap on the number of ``sweep --values``.
MAX_VALUES = 1000
#: The sweep's parameters (restates :data:`nonprehensile.experiments.sweep.SWEEP_PARAMS`, so that
#: building the parser imports no planning code; a test holds them equal).
SWEEP_PARAMS = ("mu", "m", "mass", "l_o", "w_o", "size", "samples", "goal_bias", "num_inputs", "coef")
#: The planners of ``planners`` and ``sweep``: the registry's, read at every use
#: (:class:`~nonprehensile.cli.plan.PlannerNames`).
PLANNERS = PlannerNames()
#: Cap on ``planners --time-limit`` (seconds a run; restates the library's check).
MAX_TIME_LIMIT_S = 86_400.0


def _epilog() -> str:
    from nonprehensile.planning.tasks.single_mode import builtin_task_names

    return (f"built-in tasks: {', '.join(builtin_task_names())}\n"
            f"caps: --runs, --seeds <= {MAX_RUNS:,}, --samples <= {MAX_SAMPLES:,}, --workers <= {MAX_WORKERS}, "
            "seeds below 2**63\n" + EXIT_STATUS_EPILOG.replace("  130  interrupted",
                                                              "  130  interrupted (Ctrl-C or SIGTERM; the finished "
                                                              "runs stay in --results)"))


def _planners_epilog() -> str:
    return planners_epilog() + _epilog()


def _values(text: str) -> list[float]:
    parts = [p.strip() for p in text.split(",")]
    if not parts or any(not p for p in parts) or len(parts) > MAX_VALUES:
        raise argparse.ArgumentTypeError(f"expected 1 to {MAX_VALUES} comma-separated numbers (got {text!r})")
    out = []
    for p in parts:
        try:
            v = float(p)
        except ValueError:
            raise argparse.ArgumentTypeError(f"invalid number {p!r} in {text!r}") from None
        if v != v or v in (float("inf"), float("-inf")):
            raise argparse.ArgumentTypeError(f"must be finite (got {p!r})")
        out.append(int(v) if v.is_integer() and "." not in p and "e" not in p.lower() else v)
    return out


def planner_list(text: str) -> tuple[str, ...]:
    """A ``--planners`` option: distinct names of :data:`PLANNERS`, comma-separated."""
    names = tuple(p.strip() for p in text.split(","))
    known = PLANNERS.names()
    bad = [p for p in names if p not in known]
    if bad or len(set(names)) != len(names):
        what = f"unknown {bad[0]!r}" if bad else "a planner named twice"
        raise argparse.ArgumentTypeError(f"distinct names of {', '.join(known)}, comma-separated ({what})")
    return names


def study_name(text: str) -> str:
    """A ``--study`` option: the study's name in a results store (its runs' keys begin with it)."""
    if not text or len(text) > 100 or ":" in text or not text.isprintable():
        raise argparse.ArgumentTypeError(f"a printable name of 1 to 100 characters without ':' (got {text!r})")
    return text


def _runner_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--results", metavar="FILE.sqlite", default=None,
                   help="the results store (SQLite): every finished run is written at once; run again, the study "
                        "skips the runs it holds (default: a temporary file, deleted at the end)")
    p.add_argument("--study", metavar="NAME", type=study_name, default=None,
                   help="the study's name in the store (default: the experiment's name, sweep-PARAM for a sweep)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", default=None,
                   help="run on this running dask scheduler (an HPC cluster's) instead of a local cluster")
    p.add_argument("--workers", type=bounded_int(0, MAX_WORKERS), default=None, metavar="K",
                   help="local cluster: worker processes (default: this machine's cores); 0 runs in this process")
    p.add_argument("--chunk", type=bounded_int(1, 1000), default=None, metavar="N",
                   help="runs per task (default: about 16 tasks a worker, at most 10 runs a task)")


def register(subparsers: argparse._SubParsersAction) -> None:
    e = subparsers.add_parser(
        "experiment", help="studies: rrt-vs-rgrrt (chapter 8.1), planner comparisons, parameter sweeps, summaries",
        description="Studies of many independent runs on dask.distributed, with a resumable SQLite results "
                    "store (docs/studies.md): rrt-vs-rgrrt (thesis fig. 8.2), planners (ours against OMPL's on "
                    "one task), sweep (a parameter or a planner setting), summary (a store's table and plots, "
                    "nothing re-run).",
        epilog=EXIT_STATUS_EPILOG)
    sub = e.add_subparsers(dest="experiment", metavar="{rrt-vs-rgrrt,planners,sweep,summary}", required=True,
                           help="the study to run, or summary of a results store")

    c = sub.add_parser(
        "rrt-vs-rgrrt", help="grow RRT and RG-RRT trees for --runs seeds each and compare (fig. 8.2)",
        description="Grow RRT and RG-RRT trees to --samples nodes for --runs seeds each and compare the "
                    "distances of their closest nodes to the goal (thesis fig. 8.2), over the paired runs "
                    "(seeds both planners finished).",
        epilog=_epilog)
    c.add_argument("--runs", type=bounded_int(1, MAX_RUNS), default=100, help=f"seeds per planner, 1 to {MAX_RUNS:,}")
    c.add_argument("--samples", type=bounded_int(1, MAX_SAMPLES), default=10_000,
                   help=f"tree size of each run, 1 to {MAX_SAMPLES:,}")
    c.add_argument("--seed", type=seed_int, default=0, help="first seed")
    c.add_argument("--task", default="grasp-8.1", help="built-in task name or YAML task file")
    _runner_options(c)
    c.add_argument("--json", action="store_true", help="print a JSON summary")
    c.add_argument("--out", metavar="runs.json", help="write all runs as JSON ('-': stdout)")
    c.add_argument("--plot", metavar="FILE.png",
                   help="save the histogram figure; format from the suffix, '-' for stdout (PNG)")
    c.set_defaults(func=_cmd_comparison, library_flags=STUDY_FLAGS)

    q = sub.add_parser(
        "planners", help="ours (rg-rrt, rrt) against OMPL's control planners on one task, --seeds seeds each",
        description="Plan --task with each of --planners for --seeds seeds, one run per (planner, seed), every "
                    "planner with the task's goal region, the same sample cap (--max-samples) and the same "
                    "wall-time limit a run (--time-limit); each run stops at the goal. Prints per planner the "
                    "success rate (95 % Wilson interval), the median and longest planning time, the median tree "
                    "and propagations, the runs the time limit stopped, and, fair by samples, how often ours "
                    "solve within each OMPL planner's median tree. OMPL's planners need the extra: pip install "
                    "'nonprehensile[compare]'.",
        epilog=_planners_epilog)
    q.add_argument("--task", default="grasp-8.2", help="built-in task name or YAML task file (single-mode)")
    q.add_argument("--planners", type=planner_list, default=PLANNERS, metavar="P1,P2,...",
                   help="comma-separated names of the planners listed below (default: all)")
    q.add_argument("--seeds", type=bounded_int(1, MAX_RUNS), default=20, help="seeds per planner")
    q.add_argument("--seed", type=seed_int, default=0, help="first seed")
    q.add_argument("--max-samples", type=bounded_int(2, MAX_SAMPLES), default=None, metavar="N",
                   help="every planner's tree cap (default: the task's max_samples)")
    q.add_argument("--time-limit", type=bounded_float(0.0, MAX_TIME_LIMIT_S, low_open=True), default=10.0,
                   metavar="S", help="every planner's wall-time limit a run, seconds (default: 10)")
    _runner_options(q)
    q.add_argument("--json", action="store_true", help="print a JSON summary")
    q.add_argument("--plot", metavar="FILE.png", help="save success rates and planning times per planner")
    q.set_defaults(func=_cmd_planners, library_flags=STUDY_FLAGS)

    s = sub.add_parser(
        "sweep", help="one planner on one task for each value of a parameter, over --seeds seeds",
        description="Plan --task with --planner for each of --values of --param (the block's mu, m, size, "
                    "l_o, w_o, or the planner's samples, goal_bias, num_inputs, coef) and --seeds seeds each; "
                    "each run stops at the goal region or the cap. Prints the success rate (95 % Wilson "
                    "interval) and the planning time per value.",
        epilog=_planners_epilog)
    s.add_argument("--param", required=True, choices=SWEEP_PARAMS,
                   help="the swept parameter (size: a factor on the block's half-sizes; mass: m)")
    s.add_argument("--values", required=True, type=_values, metavar="V1,V2,...", help="its values, comma-separated")
    s.add_argument("--task", default="grasp-8.2", help="built-in task name or YAML task file")
    # metavar given: argparse would list the choices as the parser is built (no planning code then)
    s.add_argument("--planner", choices=PLANNERS, default="rg-rrt", metavar="PLANNER",
                   help="the planner, one of %(choices)s (listed below; OMPL's: pip install "
                        "'nonprehensile[compare]')")
    s.add_argument("--seeds", type=bounded_int(1, MAX_RUNS), default=10, help="seeds per value")
    s.add_argument("--seed", type=seed_int, default=0, help="first seed")
    s.add_argument("--samples", type=bounded_int(1, MAX_SAMPLES), default=None,
                   help="the tree's cap (default: the task's max_samples)")
    _runner_options(s)
    s.add_argument("--json", action="store_true", help="print a JSON summary")
    s.add_argument("--plot", metavar="FILE.png", help="save success rate and times against the value")
    s.set_defaults(func=_cmd_sweep, library_flags=STUDY_FLAGS)

    m = sub.add_parser(
        "summary", help="a results store's table and plots (nothing re-run)",
        description="Print the summary of the studies in a results store and draw their figure, from the "
                    "stored rows alone.")
    m.add_argument("results", metavar="FILE.sqlite", help="a results store written by a study")
    m.add_argument("--study", metavar="NAME", type=study_name, default=None, help="one study of the store (default: all)")
    m.add_argument("--json", action="store_true", help="print the summaries as JSON")
    m.add_argument("--out", metavar="rows.json", help="write the study's stored rows as JSON ('-': stdout)")
    m.add_argument("--plot", metavar="FILE.png", help="save the study's figure (one study)")
    m.set_defaults(func=_cmd_summary, library_flags=STUDY_FLAGS)


# ---------------------------------------------------------------------------------- helpers
@contextlib.contextmanager
def _store(path: str | None) -> Iterator[Any]:
    """The results store at ``path``, or a temporary one deleted at the end."""
    import tempfile

    from nonprehensile.studies import ResultsStore

    if path is not None:
        store = ResultsStore(path)
        try:
            yield store
        finally:
            store.close()
        return
    with tempfile.TemporaryDirectory(prefix="nonprehensile-study-") as tmp:
        store = ResultsStore(Path(tmp) / "study.sqlite")
        try:
            yield store
        finally:
            store.close()


def _run(study: Any, store: Any, args: argparse.Namespace) -> Any:
    from nonprehensile.studies import run_study

    run = run_study(study, store, scheduler=args.scheduler, workers=args.workers, chunk=args.chunk, progress=True)
    where = f" in {args.results}" if args.results else ""
    if run.interrupted:
        sys.stderr.write(f"nonprehensile: interrupted; keeping {run.skipped + run.done} finished runs{where}\n")
    return run


def _run_line(run: Any, args: argparse.Namespace) -> str:
    """The closing line, e.g. ``40 runs: 30 ran now, 10 already stored, in 12.4 s on 2 worker(s), 2 run(s) a
    task``; a study cut short also says how many runs were not run."""
    where = f" ({args.results})" if args.results else ""
    on = f" on {run.workers} worker(s), {run.chunk} run(s) a task" if run.done else ""
    left = run.requested - run.done - run.skipped
    cut = f", {left} not run (interrupted)" if run.interrupted and left else ""
    return (f"{run.requested} runs: {run.done} ran now, {run.skipped} already stored{cut}, in {run.wall_s:.1f} s"
            f"{on}{where}")


@contextlib.contextmanager
def _unavailable_errors() -> Iterator[None]:
    """A planner's extra missing (OMPL's bindings): one line naming it (exit 2), not an internal error."""
    from nonprehensile.planning.registry import PlannerUnavailable

    try:
        yield
    except PlannerUnavailable as exc:
        raise CLIError(str(exc)) from None


def _check_seeds(seed: int, n: int, option: str) -> None:
    if seed + n - 1 > MAX_SEED:
        raise CLIError(f"--seed: the last seed {seed} + {option} {n} - 1 must be below 2**63")


# ---------------------------------------------------------------------------------- commands
def _cmd_comparison(args: argparse.Namespace) -> int:
    _check_seeds(args.seed, args.runs, "--runs")
    targets = check_outputs(json_stdout=args.json, out=args.out, plot=args.plot)
    from nonprehensile.experiments.rrt_vs_rgrrt import STUDY_NAME, comparison_from_rows, comparison_study
    from nonprehensile.planning.tasks.single_mode import load_task

    task = load_task(args.task)  # a bad task is one line before anything starts
    study = comparison_study(args.runs, args.samples, args.seed, task, name=args.study or STUDY_NAME)
    with _store(args.results) as store:
        run = _run(study, store, args)
        entry = store.study(study.name)
        wanted = {s.key for s in study.runs}
        rows = [r for r in store.rows(study.name) if r["key"] in wanted]  # this command's seeds only
    from dataclasses import replace

    result = replace(comparison_from_rows(entry, rows), interrupted=run.interrupted)
    figure = None
    if targets["--plot"] is not None:
        from nonprehensile.viz.histogram import plot_comparison

        figure = plot_comparison(result)
    if targets["--out"] is not None:
        write_json_atomic(targets["--out"], result.to_json_dict())
    if figure is not None:
        save_figure_atomic(figure, targets["--plot"])
    from nonprehensile.experiments.rrt_vs_rgrrt import summary_from_rows, summary_text

    s = {**summary_from_rows(entry, rows), "interrupted": run.interrupted}
    if args.json:
        print_json({**s, "study": study.name, "run": _run_dict(run)})
    else:
        out = report_stream(targets)
        for line in summary_text(entry, s):
            print(line, file=out)
        print(_run_line(run, args), file=out)
    return EXIT_INTERRUPTED if run.interrupted else 0


def _run_dict(run: Any) -> dict[str, Any]:
    return {"requested": run.requested, "skipped": run.skipped, "done": run.done, "interrupted": run.interrupted,
            "workers": run.workers, "chunk": run.chunk, "wall_s": run.wall_s, "startup_s": run.startup_s}


def _cmd_sweep(args: argparse.Namespace) -> int:
    _check_seeds(args.seed, args.seeds, "--seeds")
    targets = check_outputs(json_stdout=args.json, plot=args.plot)
    from nonprehensile.experiments.sweep import summary_from_rows, sweep_study
    from nonprehensile.planning.tasks.single_mode import load_task

    task = load_task(args.task)
    with _unavailable_errors():
        study = sweep_study(task, args.param, args.values, args.seeds, planner=args.planner, seed=args.seed,
                            max_samples=args.samples, name=args.study)
    return _run_and_report(study, args, targets, summary_from_rows)


def _cmd_planners(args: argparse.Namespace) -> int:
    _check_seeds(args.seed, args.seeds, "--seeds")
    targets = check_outputs(json_stdout=args.json, plot=args.plot)
    from nonprehensile.experiments.planners import STUDY_NAME, planners_study, summary_from_rows
    from nonprehensile.planning.tasks.single_mode import load_task

    if _is_multi_mode_name(args.task):
        raise CLIError(f"--task: {args.task} is a multi-mode task; the planner comparison takes single-mode tasks")
    task = load_task(args.task)  # a bad task is one line before anything starts
    with _unavailable_errors():
        study = planners_study(task, args.planners, args.seeds, seed=args.seed, max_samples=args.max_samples,
                               time_limit_s=args.time_limit, name=args.study or STUDY_NAME)
    return _run_and_report(study, args, targets, summary_from_rows)


def _run_and_report(study: Any, args: argparse.Namespace, targets: dict[str, Any],
                    summary_from_rows: Any) -> int:
    """Run ``study`` into ``--results`` and report this command's rows (the store may hold
    more: other planners, seeds or values of the same study), as text, JSON or a figure."""
    from nonprehensile.studies.study import plot_study, summary_lines

    with _store(args.results) as store:
        run = _run(study, store, args)
        entry = store.study(study.name)
        wanted = {s.key for s in study.runs}
        rows = [r for r in store.rows(study.name) if r["key"] in wanted]
    if not rows:
        return EXIT_INTERRUPTED
    if targets["--plot"] is not None:
        save_figure_atomic(plot_study(entry, rows), targets["--plot"])
    if args.json:
        print_json({**summary_from_rows(entry, rows), "study": study.name, "run": _run_dict(run)})
    else:
        out = report_stream(targets)
        for line in summary_lines(entry, rows):
            print(line, file=out)
        print(_run_line(run, args), file=out)
    return EXIT_INTERRUPTED if run.interrupted else 0


def _is_multi_mode_name(name: str) -> bool:
    """Whether ``name`` is a built-in multi-mode task (a file is left to the single-mode loader)."""
    from nonprehensile.planning.tasks.multi_mode import builtin_hybrid_task_names

    return name in builtin_hybrid_task_names()


def _cmd_summary(args: argparse.Namespace) -> int:
    targets = check_outputs(json_stdout=args.json, out=args.out, plot=args.plot)
    from nonprehensile.studies import ResultsStore
    from nonprehensile.studies.study import plot_study, summarize, summary_lines

    with ResultsStore(args.results, readonly=True) as store:
        entries = [store.study(args.study)] if args.study is not None else store.studies()
        if not entries:
            raise CLIError(f"{args.results}: the store holds no study")
        if len(entries) > 1 and (args.plot is not None or args.out is not None):
            raise CLIError(f"--study: {args.results} holds {len(entries)} studies "
                           f"({', '.join(e['name'] for e in entries)}); name one for --plot or --out")
        data = [(e, store.rows(e["name"])) for e in entries]
    if targets["--plot"] is not None:
        save_figure_atomic(plot_study(*data[0]), targets["--plot"])
    if targets["--out"] is not None:
        write_json_atomic(targets["--out"], {"study": data[0][0], "rows": data[0][1]})
    if args.json:
        summaries = [summarize(e, rows) for e, rows in data]
        print_json(summaries[0] if args.study is not None else summaries)
        return 0
    out = report_stream(targets)
    for n, (e, rows) in enumerate(data):
        if n:
            print(file=out)
        print(f"study {e['name']} ({e['kind']}, {e['runs']} runs stored, nonprehensile "
              f"{', '.join(sorted({r['version'] for r in rows})) or e['version']})", file=out)
        for line in summary_lines(e, rows) if rows else ["  no runs stored yet"]:
            print(line, file=out)
    return 0
