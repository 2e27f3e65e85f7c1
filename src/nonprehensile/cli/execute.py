"""``nonprehensile execute`` and ``nonprehensile robustness``: a plan executed in the forward
simulator with a sampled controller, a noisy late camera and a drawn world (issue 10 items 2
and 3; ``docs/control.md``).

Both commands draw the world the same way: run ``k`` of seed ``S`` scales μ and m by uniform
draws in ``1 ± --mu-error`` / ``1 ± --mass-error`` and seeds the camera's noise, all from
``SeedSequence([S, k])`` (:func:`nonprehensile.control.robustness.run_world`); so
``execute PLAN --seed S --run K`` repeats run K of ``robustness PLAN --seed S`` exactly.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from nonprehensile.cli.common import (
    EXIT_INTERRUPTED,
    EXIT_NOT_SOLVED,
    EXIT_STATUS_EPILOG,
    STUDY_FLAGS,
    CLIError,
    bounded_float,
    bounded_int,
    print_json,
    seed_int,
)
from nonprehensile.cli.experiment import study_name

__all__ = ["register", "check_out_dir", "plot_execution", "why_not_held"]

_EPILOG_EXECUTE = EXIT_STATUS_EPILOG.replace(
    "  1    ran but did not succeed (plan not solved, replay diverged, output not written);",
    "  1    ran but did not succeed (execute: the planned mode sequence was not held, e.g. the\n"
    "       block fell; robustness: success rate below --min-rate; output not written);")


def _fraction(text: str) -> float:
    """A relative error in [0, 1)."""
    try:
        value = float(text.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid float value: {text!r}") from None
    if not math.isfinite(value) or not 0.0 <= value < 1.0:
        raise argparse.ArgumentTypeError(f"must be in [0, 1) (got {text})")
    return value


def check_out_dir(given: str | None, option: str = "--out") -> Path | None:
    """Check an output folder before any work: an existing writable folder, or a new one
    whose parent exists and is writable (created only when the results are written)."""
    from nonprehensile.output import check_output

    if given is None:
        return None
    if given == "-":
        raise CLIError(f"{option}: expected a folder ('-' is not accepted here)")
    if not given.strip() or "\0" in given:
        raise CLIError(f"{option}: expected a folder, got {given!r}")
    path = Path(given)
    if path.is_dir():
        check_output(path / "execution.json", option)  # probes a file in it: writable?
    elif path.exists() or path.is_symlink():
        raise CLIError(f"{option}: {given} is not a directory")
    else:
        check_output(path, option)  # the parent exists and is writable
    return path


def _plan_reference(args: argparse.Namespace, plan: Any, folder: Path | None) -> tuple[dict[str, Any], dict[str, Any]]:
    """What the results record of the plan file, (printed, written): ``plan`` as given, and in
    a file written into ``folder`` relative to that folder; with the plan's task, seed and
    SHA-256 (the readers refuse another plan found there: ``viz.data.execution_plan``).  Taken
    once, when the plan is read, so that a plan file replaced during a long run is not recorded."""
    from nonprehensile.viz.data import plan_reference

    written = plan_reference(args.plan, Path.cwd() if folder is None else folder, plan)
    return {**written, "plan": args.plan}, written


def _camera(args: argparse.Namespace) -> Any:
    from nonprehensile.control.sensors import Camera

    if args.no_camera:
        return None
    return Camera(sigma_position_m=args.noise_mm * 1e-3, sigma_angle_rad=math.radians(args.noise_deg),
                  latency_frames=args.latency_frames)


def _actuator(args: argparse.Namespace) -> Any:
    """The palm's actuator asked for (--actuator-lag, --actuator-latency), None when off."""
    from nonprehensile.control.actuator import Actuator, actuator_or_none

    return actuator_or_none(Actuator(lag_s=args.actuator_lag, latency_s=args.actuator_latency))


def _actuator_text(actuator: Any) -> str:
    if actuator is None:
        return ""
    return f"; palm actuator lag {actuator.lag_s * 1e3:g} ms, latency {actuator.latency_s * 1e3:g} ms"


def _camera_text(cam: Any) -> str:
    if cam is None:
        return "no camera (the controller sees the true state)"
    lat = {0: "no latency", 1: "one frame late"}.get(cam.latency_frames, f"{cam.latency_frames} frames late")
    return (f"camera {cam.rate_hz:g} Hz, {cam.sigma_position_m * 1e3:g} mm / {math.degrees(cam.sigma_angle_rad):g} deg, "
            f"{lat}")


def _load_plan(path: str) -> Any:
    from nonprehensile.planning.plan_file import load_plan

    return load_plan(path)  # any version; a bad file: one ValueError line naming the file and the field


def _plan_paths(plan: Any) -> list[Any]:
    from nonprehensile.planning.plan import as_plan

    return [s.path for s in as_plan(plan).segments]


def plot_execution(plan: Any, run: Any, title: str | None = None) -> Any:
    """Planned against executed: the object's COM path in W (left), its angle in W against
    time (right); the executed curves coloured by the world's combination. Returns the figure."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    import numpy as np

    from nonprehensile.model.geometry import object_pose_world
    from nonprehensile.planning.search.layout import PS_TH, PS_X, PS_Y

    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(11, 4.5))
    for i, path in enumerate(_plan_paths(plan)):
        ow = np.asarray(path.object_world)
        label = "planned" if i == 0 else None  # drawn on top: executed paths overlay it closely
        ax0.plot(ow[:, PS_X], ow[:, PS_Y], "--", color="k", lw=1.0, zorder=3, label=label)
        ax1.plot(path.times, ow[:, PS_TH], "--", color="k", lw=1.0, zorder=3, label=label)
    pose = np.array([object_pose_world(z) for z in run.z])
    combos = np.array(run.combinations)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for j, c in enumerate(dict.fromkeys(run.combinations)):
        sel = np.where(combos == c, 1.0, np.nan)  # gaps where the world is in another combination
        ax0.plot(pose[:, 0] * sel, pose[:, 1] * sel, "-", color=colors[j % len(colors)], lw=1.5, label=f"executed {c}")
        ax1.plot(run.t * sel, pose[:, 2] * sel, "-", color=colors[j % len(colors)], lw=1.5, label=f"executed {c}")
    ax0.set_xlabel("x (m), W")
    ax0.set_ylabel("y (m), W")
    ax0.set_aspect("equal", adjustable="datalim")
    ax1.set_xlabel("t (s)")
    ax1.set_ylabel("object angle (rad), W")
    for ax in (ax0, ax1):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def _close(figure: Any) -> None:
    # pyplot keeps every figure open: a process running many commands (tests) would pile them up
    import matplotlib.pyplot as plt

    plt.close(figure)


def _mm(v: float) -> str:
    return "n/a" if not math.isfinite(v) else f"{v * 1e3:.2f} mm"


def _world_text(plan: Any, world: Any) -> str:
    p = plan.params
    return (f"world mu {world.mu:.3f} (x{world.mu / p.mu:.3f}), m {world.m * 1e3:.1f} g (x{world.m / p.m:.3f})")


def why_not_held(run: Any) -> str:
    """Why a run did not hold its planned sequence, in words."""
    last = run.planned_sequence[-1]
    if run.fell:  # entered the plan's last combination, then left it (a fall, for FN)
        return f"left {last} for {run.mode_sequence[-1]} at t = {run.t[-1]:.3f} s"
    if tuple(run.mode_sequence) != tuple(run.planned_sequence):
        return f"went {' -> '.join(run.mode_sequence)}, planned {' -> '.join(run.planned_sequence)}"
    return f"stopped at t = {run.t[-1]:.3f} s"


def _plant_list(text: str) -> tuple[str, ...]:
    """A ``--plants`` option: distinct names of :data:`PLANTS`, comma-separated."""
    names = tuple(p.strip() for p in text.split(","))
    if any(n not in PLANTS for n in names) or len(set(names)) != len(names):
        raise argparse.ArgumentTypeError(f"distinct names of {', '.join(PLANTS)}, comma-separated (got {text!r})")
    return names


def _check_plant(name: str) -> None:
    """The plant asked for can run here: MuJoCo missing for ``--plant mujoco`` is one line
    naming the extra, exit status 2 (as OMPL missing for ``plan --planner ompl-*``)."""
    from nonprehensile.control.plants import check_plant
    from nonprehensile.errors import PlantUnavailable

    try:
        check_plant(name)
    except PlantUnavailable as exc:
        raise CLIError(f"--plant: {exc}") from None


# ------------------------------------------------------------------------------ execute
def _cmd_execute(args: argparse.Namespace) -> int:
    from nonprehensile.control.execute import execute
    from nonprehensile.control.robustness import run_world
    from nonprehensile.output import output_folder, save_figure, write_json

    out = check_out_dir(args.out)
    _check_plant(args.plant)
    camera = _camera(args)
    actuator = _actuator(args)
    plan = _load_plan(args.plan)
    printed, written = _plan_reference(args, plan, out)
    world, camera_seed = run_world(plan.params, args.seed, args.run, mu_error=args.mu_error,
                                   mass_error=args.mass_error)
    run = execute(plan, world=world, camera=camera, feedback=not args.open_loop, seed=camera_seed, hold_s=args.hold,
                  plant=args.plant, actuator=actuator)
    summary = {**printed, **run.summary(),
               "world": {"mu": world.mu, "m": world.m, "mu_scale": world.mu / plan.params.mu,
                         "m_scale": world.m / plan.params.m},
               "draw": {"seed": args.seed, "run": args.run, "mu_error": args.mu_error, "mass_error": args.mass_error,
                        "camera_seed": camera_seed},
               "camera": None if camera is None else {
                   "rate_hz": camera.rate_hz, "sigma_position_m": camera.sigma_position_m,
                   "sigma_angle_rad": camera.sigma_angle_rad, "latency_frames": camera.latency_frames},
               "hold_s": args.hold}
    if out is not None:
        figure = plot_execution(plan, run, title=f"{Path(args.plan).name}: planned vs executed")
        full = {**summary, **written, "trajectory": run.to_json_dict()["trajectory"]}
        try:
            with output_folder(out, "--out") as where:  # appears with its files only
                write_json(where / "execution.json", full, "--out")
                save_figure(figure, where / "execution.png", "--out")
        finally:
            _close(figure)
    if args.json:
        print_json(summary)
    else:
        loop = "open loop (the plan's inputs alone)" if args.open_loop else "closed loop"
        print(f"{args.plan}: {loop}, {_camera_text(camera)}; {_world_text(plan, world)} "
              f"[seed {args.seed}, run {args.run}]" + (f"; plant {run.plant}" if run.plant != "simulator" else "")
              + _actuator_text(run.actuator))
        held = "held" if run.mode_sequence_held else f"NOT held: {why_not_held(run)}"
        print(f"  modes {' -> '.join(run.mode_sequence)} (planned {' -> '.join(run.planned_sequence)}): {held}")
        if run.planned_sequence[-1] == "FN":
            when = "never" if math.isnan(run.transition_time_s) else f"at t = {run.transition_time_s:.3f} s"
            print(f"  transition to FN {when}; balanced {run.balance_time_s:.2f} s after it"
                  + (" (then fell)" if run.fell else " (to the end)"))
        print(f"  max tracking error {_mm(run.max_tracking_error_m)}; final error {_mm(run.final_error_m)}, "
              f"{math.degrees(run.final_angle_error_rad):.2f} deg; {run.t[-1]:.2f} s simulated")
        v = run.limit_violation
        print("  palm limits and reach: " + ("kept" if v is None else f"LEFT: {v['kind']} at t = {v['t']:.3f} s "
                                                                      f"({v['why']})"))
        if run.planned_sequence[-1] == "FN":
            print(f"  palm at the end {run.final_palm_speed:.3g} m/s, {run.final_palm_angular_speed:.3g} rad/s "
                  f"(mean over the last 0.2 s): " + ("at rest" if run.at_rest else "NOT at rest"))
        if out is not None:
            print(f"  wrote {out / 'execution.json'}, {out / 'execution.png'}")
    if not run.mode_sequence_held:
        sys.stderr.write(f"nonprehensile: the planned mode sequence was not held ({why_not_held(run)})\n")
        return EXIT_NOT_SOLVED
    if run.limit_violation is not None:
        v = run.limit_violation
        sys.stderr.write(f"nonprehensile: the executed palm path left the palm limits: {v['kind']} at "
                         f"t = {v['t']:.3f} s ({v['why']})\n")
        return EXIT_NOT_SOLVED
    if not run.at_rest:
        sys.stderr.write(f"nonprehensile: the palm is not at rest at the end ({run.final_palm_speed:.3g} m/s, "
                         f"{run.final_palm_angular_speed:.3g} rad/s)\n")
        return EXIT_NOT_SOLVED
    return 0


# --------------------------------------------------------------------------- robustness
def _cmd_robustness(args: argparse.Namespace) -> int:
    from nonprehensile.control.robustness import robustness
    from nonprehensile.output import output_folder, save_figure, write_json

    out = check_out_dir(args.out)
    _check_plant(args.plant)
    camera = _camera(args)
    actuator = _actuator(args)
    plan = _load_plan(args.plan)
    printed, written = _plan_reference(args, plan, out)
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    settings = dict(runs=args.runs, seed=args.seed, mu_error=args.mu_error, mass_error=args.mass_error,
                    camera=camera, feedback=not args.open_loop, hold_s=args.hold, min_balance_s=args.min_balance,
                    max_final_error_m=None if args.max_final_error_mm is None else args.max_final_error_mm * 1e-3,
                    plant=args.plant, actuator=actuator)
    if args.plants is not None:
        return _robustness_plants(args, plan, settings, printed, written, out)
    if args.results is not None or args.scheduler is not None:
        result = _robustness_on_runner(args, plan, settings)
    else:
        console = Console(file=sys.stderr)
        with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                      TimeRemainingColumn(), console=console, transient=True,
                      disable=not console.is_terminal) as bar:  # a log file gets no bar
            tid = bar.add_task("robustness", total=args.runs)
            result = robustness(plan, **settings, workers=args.workers or 1,
                                progress=lambda done, total: bar.update(tid, completed=done))
    if result.interrupted:
        sys.stderr.write(f"nonprehensile: interrupted; keeping {result.runs_done} finished runs\n")
    summary = {**printed, **result.summary()}
    if out is not None and result.runs_done:
        figure = _plot_study(result, title=f"{Path(args.plan).name}: {result.successes}/{result.runs_done} succeeded")
        try:
            with output_folder(out, "--out") as where:  # appears with its files only
                write_json(where / "robustness.json", {**written, **result.to_json_dict()}, "--out")
                save_figure(figure, where / "robustness.png", "--out")
        finally:
            _close(figure)
    if args.json:
        print_json(summary)
    else:
        _print_study(args, result, camera, out)
    if result.interrupted:
        return EXIT_INTERRUPTED
    if result.success_rate < args.min_rate:
        sys.stderr.write(f"nonprehensile: success rate {result.success_rate:.3f} is below --min-rate "
                         f"{args.min_rate:g}\n")
        return EXIT_NOT_SOLVED
    return 0


def _robustness_plants(args: argparse.Namespace, plan: Any, settings: dict[str, Any], printed: dict[str, Any],
                       written: dict[str, Any], out: Path | None) -> int:
    """``robustness --plants``: the study on each plant (the same draws and noise), the paired
    table, and with ``--out`` the results, the table and a failing run drawn on every plant."""
    from nonprehensile.control.plants_study import comparison_text, failure_runs, plants_comparison, plot_failure
    from nonprehensile.control.robustness import STUDY_NAME, robustness
    from nonprehensile.output import output_folder, save_figure, write_json

    if args.plant != "simulator":
        raise CLIError("--plants: give the plants there, not with --plant")
    for name in args.plants:
        _check_plant(name)
    results: dict[str, Any] = {}
    for name in args.plants:
        settings["plant"] = name
        if args.results is not None or args.scheduler is not None:
            r = _robustness_on_runner(args, plan, settings, name=f"{args.study or STUDY_NAME}-{name}")
        else:
            r = robustness(plan, **settings, workers=args.workers or 1)
        results[name] = r
        if r.interrupted:
            sys.stderr.write(f"nonprehensile: interrupted on {name}; keeping {r.runs_done} finished runs\n")
            break
    cmp = plants_comparison(results)
    failure = None
    if out is not None and not any(r.interrupted for r in results.values()):
        failure = failure_runs(plan, results)
        figures = {} if failure is None else plot_failure(plan, *failure)
        try:
            with output_folder(out, "--out") as where:  # appears with its files only
                write_json(where / "plants.json", {**written, "comparison": cmp,
                                                   "results": {p: r.to_json_dict() for p, r in results.items()},
                                                   "failure_run": None if failure is None else failure[0]}, "--out")
                for p, fig in figures.items():
                    save_figure(fig, where / f"failure_{p}.png", "--out")
        finally:
            for fig in figures.values():
                _close(fig)
    if args.json:
        print_json({**printed, "comparison": cmp, "results": {p: r.summary() for p, r in results.items()}})
    else:
        loop = "open loop" if args.open_loop else "closed loop"
        act = next(iter(results.values())).actuator
        print(f"{args.plan}: {args.runs} runs a plant ({loop}, {_camera_text(settings['camera'])}; mu "
              f"±{args.mu_error * 100:g} %, m ±{args.mass_error * 100:g} %, seed {args.seed}{_actuator_text(act)}), "
              f"the same draws and noise on every plant")
        for line in comparison_text(cmp):
            print(line)
        if out is not None and (out / "plants.json").exists():
            drawn = "" if failure is None else (f" and run {failure[0]} (failed) drawn on every plant: "
                                                + ", ".join(str(out / f"failure_{p}.png") for p in failure[1]))
            print(f"  wrote {out / 'plants.json'}{drawn}")
    if any(r.interrupted for r in results.values()):
        return EXIT_INTERRUPTED
    if min(r.success_rate for r in results.values()) < args.min_rate:
        sys.stderr.write(f"nonprehensile: a plant's success rate is below --min-rate {args.min_rate:g}\n")
        return EXIT_NOT_SOLVED
    return 0


def _robustness_on_runner(args: argparse.Namespace, plan: Any, settings: dict[str, Any],
                          name: str | None = None) -> Any:
    """The study on the study runner (``--results`` / ``--scheduler``): every run stored as it
    finishes, the stored runs skipped; the result is rebuilt from the store's rows."""
    import contextlib
    import tempfile

    from nonprehensile.control.robustness import STUDY_NAME, robustness_from_rows, robustness_study
    from nonprehensile.studies import ResultsStore, run_study

    study = robustness_study(plan, **settings, name=name or args.study or STUDY_NAME)
    with contextlib.ExitStack() as stack:
        path = args.results
        if path is None:  # --scheduler alone: a temporary store
            path = Path(stack.enter_context(tempfile.TemporaryDirectory(prefix="nonprehensile-study-"))) / "s.sqlite"
        store = stack.enter_context(ResultsStore(path))
        run = run_study(study, store, scheduler=args.scheduler,
                        workers=None if args.scheduler is not None else args.workers, chunk=args.chunk)
        wanted = {s.key for s in study.runs}
        rows = [r for r in store.rows(study.name) if r["key"] in wanted]
        result = robustness_from_rows(store.study(study.name), rows, runs_requested=args.runs,
                                      interrupted=run.interrupted, workers=run.workers, time_s=run.wall_s)
    if run.skipped:
        sys.stderr.write(f"nonprehensile: {run.skipped} of {args.runs} runs were already in {args.results}\n")
    return result


def _print_study(args: argparse.Namespace, result: Any, camera: Any, out: Path | None) -> None:
    loop = "open loop" if args.open_loop else "closed loop"
    on = f", plant {args.plant}" if args.plant != "simulator" else ""
    print(f"{args.plan}: {result.runs_done} runs ({loop}, {_camera_text(camera)}; mu ±{args.mu_error * 100:g} %, "
          f"m ±{args.mass_error * 100:g} %, seed {args.seed}{on}{_actuator_text(result.actuator)}) "
          f"in {result.time_s:.1f} s")
    if not result.runs_done:
        return
    lo, hi = result.ci95
    print(f"  success {result.successes}/{result.runs_done} = {result.success_rate:.3f} "
          f"(95 % Wilson interval {lo:.3f}-{hi:.3f}); success: {result.success_rule()}")
    if result.balanced is not None and result.balanced != result.successes:
        print(f"  balanced >= {result.min_balance_s:g} s without a fall, whatever the modes before: "
              f"{result.balanced}/{result.runs_done}")
    labels = {"lowest_balance": ("lowest balance", lambda o: f"{o.balance_time_s:.2f} s"),
              "largest_tracking_error": ("largest tracking error", lambda o: _mm(o.max_tracking_error_m)),
              "largest_final_error": ("largest final error", lambda o: _mm(o.final_error))}
    for key, runs in result.worst().items():
        name, fmt = labels[key]
        print(f"  {name}: " + "; ".join(f"run {o.run} {fmt(o)} (mu x{o.mu_scale:.3f}, m x{o.m_scale:.3f}, "
                                         f"{'->'.join(o.mode_sequence)})" for o in runs))
    if result.failures:
        shown = ", ".join(str(o.run) for o in result.failures[:20])
        more = f" and {len(result.failures) - 20} more" if len(result.failures) > 20 else ""
        print(f"  failed runs: {shown}{more} (repeat one: execute {args.plan} --seed {args.seed} --run K)")
    if out is not None:
        print(f"  wrote {out / 'robustness.json'}, {out / 'robustness.png'}")


def _plot_study(result: Any, title: str | None = None) -> Any:
    from nonprehensile.control.robustness import plot_robustness

    return plot_robustness(result, title)


# ---------------------------------------------------------------------------- register
def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("plan", metavar="PLAN.json", help="a plan file written by `plan --out` (single- or multi-mode)")
    p.add_argument("--noise-mm", type=bounded_float(0.0, 1000.0, low_open=False), default=1.0, metavar="F",
                   help="camera position noise, standard deviation in mm, in [0, 1000]")
    p.add_argument("--noise-deg", type=bounded_float(0.0, 180.0, low_open=False), default=1.0, metavar="F",
                   help="camera angle noise, standard deviation in degrees, in [0, 180]")
    p.add_argument("--latency-frames", type=bounded_int(0, 1000), default=1, metavar="N",
                   help="camera latency in frames of 4 ms (250 Hz), in [0, 1000]")
    p.add_argument("--no-camera", action="store_true", help="no camera: the controller sees the true state")
    p.add_argument("--mu-error", type=_fraction, default=0.2, metavar="F",
                   help="world mu drawn uniformly in mu (1 +- F), F in [0, 1); 0: the plan's mu")
    p.add_argument("--mass-error", type=_fraction, default=0.1, metavar="F",
                   help="world mass (and inertia) drawn uniformly in m (1 +- F), F in [0, 1); 0: the plan's m")
    p.add_argument("--open-loop", action="store_true",
                   help="play the plan's inputs alone (no feedback; the palm coasts after the plan)")
    p.add_argument("--hold", type=bounded_float(0.0, 60.0, low_open=False), default=3.0, metavar="S",
                   help="seconds the controller runs after the plan's end, in [0, 60] (default 3: long "
                        "enough to see a balance fall and the palm come to rest)")
    p.add_argument("--seed", type=seed_int, default=0, help="seed of the draws, 0 <= seed < 2**63")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="folder to write the results (JSON) and a picture into; created if missing "
                        "(its parent must exist)")
    p.add_argument("--plant", choices=PLANTS, default="simulator",
                   help="what the controller drives: the forward simulator (default) or MuJoCo's palm and "
                        "block (the extra 'validation'; docs/control.md); the results record it (plant)")
    p.add_argument("--actuator-lag", type=bounded_float(0.0, MAX_ACTUATOR_S, low_open=False), default=0.0,
                   metavar="S", help="the palm's actuator: a first-order lag of time constant S seconds on the "
                                     f"commanded palm acceleration, in [0, {MAX_ACTUATOR_S:g}] (default 0: off; "
                                     "both plants; the results record it: actuator)")
    p.add_argument("--actuator-latency", type=bounded_float(0.0, MAX_ACTUATOR_S, low_open=False), default=0.0,
                   metavar="S", help="the palm's actuator: the commanded palm acceleration arrives S seconds "
                                     f"late, in [0, {MAX_ACTUATOR_S:g}] (default 0: off)")


#: control.robustness's caps, restated so that building the parser imports no model code
#: (a test holds them equal)
MAX_RUNS = 100_000
MAX_WORKERS = 64
#: control.plants.PLANTS, restated for the same reason
PLANTS = ("simulator", "mujoco")
#: control.actuator.MAX_ACTUATOR_S, restated for the same reason
MAX_ACTUATOR_S = 1.0


def register(sub: Any) -> None:
    p = sub.add_parser(
        "execute", help="execute a plan closed loop in the simulator, with camera noise and a drawn world",
        description="Execute a plan file in the forward simulator with a sampled controller (1 kHz, "
                    "zero-order hold): grasp segments tracked (feedforward + PD kept inside the grasp's "
                    "consistent set), slide segments (LL, RR) held by their contact forces (SlideTracking: "
                    "the place along the palm tracked, each corner's normal force a target; the sliding "
                    "block estimated from the camera by the SlideEKF), roll segments by their TVLQR, a plan "
                    "ending balanced held by the balance tail (docs/control.md). "
                    "The camera gives the object's pose at 250 Hz with Gaussian noise, late; the world's "
                    "mu and m are drawn around the plan's (seed S, run K: the same draw as run K of "
                    "`robustness --seed S`). Exit status 1 when the world did not keep the planned mode "
                    "sequence to the end (e.g. the block fell).\n\n"
                    "--json prints mode_sequence_held, mode_sequence, max_tracking_error_m, final_error (m), "
                    "final_angle_error_rad, transition_time_s, balance_time_s (seconds in FN after the "
                    "transition, for a plan ending balanced), fell, the world and the draw; --out DIR "
                    "writes them with the trajectory (t, z, u, combinations, faces) to DIR/execution.json and "
                    "DIR/execution.png "
                    "(planned against executed); DIR appears only with its files. The file names its plan "
                    "relative to DIR (`plan`) with the plan's task, seed and SHA-256 (plan_task, plan_seed, "
                    "plan_sha256): plot, animate and report read that plan wherever they are run from, and "
                    "refuse another one found there.",
        epilog=_EPILOG_EXECUTE)
    _common(p)
    p.add_argument("--run", type=bounded_int(0, MAX_RUNS - 1), default=0, metavar="K",
                   help="which run of the seed's draws (robustness's run index)")
    p.add_argument("--json", action="store_true", help="print the outcome as JSON")
    p.set_defaults(func=_cmd_execute)

    q = sub.add_parser(
        "robustness", help="Monte-Carlo executions of a plan over camera noise and world draws",
        description="Execute a plan file --runs times (as `execute` does: grasps tracked, slides held by "
                    "their contact forces with the SlideEKF's estimate, rolls by their TVLQR, a balance "
                    "tail), run K in the world drawn from "
                    "(seed, K), and report the success rate with its 95 % Wilson score interval and the "
                    "worst runs. A run succeeds when the planned mode sequence held to the end and, for a "
                    "plan ending balanced on a corner, the block stayed balanced at least --min-balance "
                    "seconds after the transition (and, with --max-final-error-mm, ended that close to "
                    "the plan's end). --workers splits the runs across processes (the same result); "
                    "--results FILE.sqlite runs them on the study runner (dask.distributed, or a running "
                    "cluster's --scheduler) and stores each finished run at once, so that a killed study "
                    "resumes where it stopped (docs/studies.md). --plants simulator,mujoco runs the same "
                    "study (draws, camera noise) on each plant and pairs the runs (docs/control.md, \"The "
                    "same study on both plants\"). "
                    "Exit status 1 when the success rate is below --min-rate (default 0: never; --plants: "
                    "any plant's); Ctrl-C "
                    "stops and reports the finished runs (status 130).\n\n"
                    "--json prints runs, runs_requested, successes, success_rate, ci95, the success rule, "
                    "failures, the worst cases and the set-up; --out DIR writes them with every run to "
                    "DIR/robustness.json (its plan named relative to DIR, with its task, seed and SHA-256) "
                    "and a picture of the draws to DIR/robustness.png; DIR appears only with its files.",
        epilog=_EPILOG_EXECUTE)
    _common(q)
    q.add_argument("--runs", type=bounded_int(1, MAX_RUNS), required=True, metavar="N",
                   help=f"number of runs, in [1, {MAX_RUNS:,}] (about 1.5 s each)")
    q.add_argument("--workers", type=bounded_int(1, MAX_WORKERS), default=None, metavar="K",
                   help=f"processes to run them on, in [1, {MAX_WORKERS}]; the result does not depend on it "
                        "(default: 1; with --results: a local cluster of this machine's cores)")
    q.add_argument("--results", metavar="FILE.sqlite", default=None,
                   help="run on the study runner (dask.distributed) and write every finished run to this results "
                        "store at once; run again, the study skips the runs it holds (docs/studies.md)")
    q.add_argument("--scheduler", metavar="tcp://HOST:PORT", default=None,
                   help="run on this running dask scheduler (with --results: resumable)")
    q.add_argument("--study", metavar="NAME", default=None, type=study_name,
                   help="the study's name in the --results store (default: robustness)")
    q.add_argument("--chunk", type=bounded_int(1, 1000), default=None, metavar="N",
                   help="runs per task on the study runner (default: about 16 tasks a worker, at most 10 runs)")
    q.add_argument("--min-balance", type=bounded_float(0.0, 60.0, low_open=False), default=2.0, metavar="S",
                   help="seconds balanced after the transition a success needs (a plan ending balanced)")
    q.add_argument("--max-final-error-mm", type=bounded_float(0.0, 1e6), default=None, metavar="F",
                   help="also require the final position error to be at most F mm")
    q.add_argument("--min-rate", type=bounded_float(0.0, 1.0, low_open=False), default=0.0, metavar="R",
                   help="exit with status 1 when the success rate is below R, in [0, 1]; 0: never")
    q.add_argument("--plants", type=_plant_list, default=None, metavar="P1,P2",
                   help="run the study on each of these plants (distinct names of "
                        f"{', '.join(PLANTS)}, comma-separated) with the same draws and camera noise, and "
                        "report them side by side with the runs where they disagree; --out DIR also "
                        "writes DIR/plants.json and a failing run drawn on every plant "
                        "(DIR/failure_PLANT.png); instead of --plant")
    q.add_argument("--json", action="store_true", help="print the summary as JSON")
    q.set_defaults(func=_cmd_robustness, library_flags=STUDY_FLAGS)
