"""``nonprehensile modes`` and ``nonprehensile simulate``: the palm–object hybrid model."""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

from nonprehensile.cli.common import (
    EXIT_NOT_SOLVED,
    EXIT_STATUS_EPILOG,
    CLIError,
    bounded_float,
    check_outputs,
    print_json,
    report_stream,
    save_figure_atomic,
    write_json_atomic,
)

__all__ = ["register", "MAX_DURATION_S"]


def _failed_terminations() -> frozenset:
    from nonprehensile.hybrid.solution import Termination

    # the run broke down before its end: a NaN state, the integrator, no combination consistent
    # (left C ∪ D), or jumps piling up with no time passing (Zeno: e.g. slip and stick of a
    # corner chattering at one instant); the thesis's Zeno ball is the `ball` command's
    return frozenset({Termination.NAN_STATE, Termination.SOLVER_FAILURE, Termination.LEFT_DOMAIN, Termination.ZENO})

#: Cap on ``simulate --duration`` (about a second of computing at ~1000x real time).
MAX_DURATION_S = 1000.0

_SCENARIOS = "tip-over, tilted-slide, toss-and-land, roll-back, slide-roll"


def _modes(args: argparse.Namespace) -> int:
    from nonprehensile.model import mode_graph, to_dot, to_json_dict

    targets = check_outputs(json_stdout=args.json or args.dot, plot=args.plot)
    if args.highlight is not None and targets["--plot"] is None:
        raise CLIError("--highlight: applies to the picture (give --plot FILE.png)")
    graph = mode_graph()
    if targets["--plot"] is not None:
        from nonprehensile.viz.mode_graph import plot_mode_graph

        try:
            figure = plot_mode_graph(graph, highlight=args.highlight)
        except ValueError as exc:  # an unknown name or a missing edge: name the option
            raise CLIError(str(exc).replace("highlight:", "--highlight:", 1)) from None
        save_figure_atomic(figure, targets["--plot"])
    if args.json:
        data = to_json_dict(graph)
        modes: dict[str, dict[str, Any]] = {}
        for node in data["nodes"]:
            entry = modes.setdefault(node["mode"], {"combinations": [], "dimension": node["dim"]})
            entry["combinations"].append(node["id"])
        data["modes"] = modes
        data["adjacency"] = {n["id"]: sorted({e["target"] for e in data["edges"] if e["source"] == n["id"]})
                             for n in data["nodes"]}
        print_json(data)
    elif args.dot:
        print(to_dot(graph), end="")
    elif args.plot is None:
        data = to_json_dict(graph)
        for node in data["nodes"]:
            outs = [f"{e['target']}({e['ddim']:+d}{', impact' if e['impact'] else ''})"
                    for e in data["edges"] if e["source"] == node["id"]]
            print(f"{node['id']:2s}  {node['mode']:10s}  dim {node['dim']:2d}  -> {', '.join(outs)}")
    return 0


def _simulate(args: argparse.Namespace) -> int:
    from nonprehensile.model.scenarios import load_scenario
    from nonprehensile.model.simulator import simulate

    # Every output is checked before the scenario runs and before any file is written.
    targets = check_outputs(json_stdout=args.json, out=args.out, plot=args.plot)
    scenario = load_scenario(args.scenario)
    if args.duration is not None:
        scenario = scenario.model_copy(update={"duration": args.duration})
    params = scenario.model_params
    start = time.perf_counter()
    traj = simulate(params, scenario.initial_state(), scenario.palm_input, scenario.duration)
    wall = time.perf_counter() - start
    if args.plot is not None or args.out is not None:
        # Dense samples for pictures and files; the timed run above is the plain one.
        traj = simulate(params, scenario.initial_state(), scenario.palm_input, scenario.duration,
                        sample_dt=scenario.duration / 400)
    summary = {
        "scenario": scenario.name,
        "duration_s": scenario.duration,
        "events": [{"t": float(e.t), "from": e.source, "to": e.target, "guard": e.guard,
                    "kind": e.kind, "impact": e.impact} for e in traj.events],
        "initial_combination": traj.combinations[0],
        "final_combination": traj.final_combination,
        "final_state": traj.final_state.tolist(),
        "termination": str(traj.termination),
        "notes": list(traj.notes),
        "samples": len(traj.t),
        "wall_time_s": wall,
    }
    figure = None
    if targets["--plot"] is not None:  # drawn before any file is written: a drawing error leaves none
        from nonprehensile.viz.trajectory import plot_trajectory

        figure = plot_trajectory(traj, params, title=scenario.name)
    if targets["--out"] is not None:
        # the file says what it is and records the scenario's params (the object's shape), so
        # that `animate` draws it from the file alone
        from nonprehensile.viz.data import SIMULATION_FORMAT, SIMULATION_VERSION

        write_json_atomic(targets["--out"], {"format": SIMULATION_FORMAT, "version": SIMULATION_VERSION, **summary,
                                             "params": params.to_dict(), "trajectory": traj.to_json_dict()})
    if figure is not None:
        save_figure_atomic(figure, targets["--plot"])
    if args.json:
        print_json(summary)
    else:
        out = report_stream(targets)
        # what was simulated: the whole duration, or up to where the run ended
        print(f"{scenario.name}: {float(traj.t[-1]):.6g} of {scenario.duration:g} s simulated in {wall * 1e3:.1f} ms, "
              f"termination: {traj.termination}", file=out)
        print(f"  start {traj.combinations[0]}", file=out)
        for e in traj.events:
            # an event with no target ends the run (the block reached the palm's end)
            target = e.target if e.target is not None else "run ends"
            print(f"  t = {e.t:.6f} s  {e.source} -> {target}  ({e.guard}{', impact' if e.impact else ''})",
                  file=out)
        print(f"  final {traj.final_combination}", file=out)
        for note in traj.notes:
            print(f"  note: {note}", file=out)
    if traj.termination in _failed_terminations():
        # the run broke down: scripts must not read its numbers as a result
        sys.stderr.write(f"nonprehensile: simulation failed at t = {float(traj.t[-1]):.6g} s: "
                         f"{traj.termination}\n")
        return EXIT_NOT_SOLVED
    return 0


def _sequence(text: str) -> tuple[str, ...]:
    names = tuple(part.strip() for part in text.split(","))
    if not all(names):
        raise argparse.ArgumentTypeError(f"expected combinations separated by commas, e.g. FF,FN (got {text!r})")
    return names


def register(sub: Any) -> None:
    p = sub.add_parser("modes", help="the mode graph: modes, combinations, dimensions, adjacency",
                       description="The palm-object mode graph: five modes, ten contact combinations, "
                                   "the dimension of each and the transitions between them (with the "
                                   "change of dimension, and whether an impact is involved). Without "
                                   "options, one line per combination.")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--json", action="store_true", help="print the graph as JSON")
    g.add_argument("--dot", action="store_true", help="print the graph in Graphviz DOT")
    p.add_argument("--plot", metavar="FILE.png",
                   help="draw the graph (thesis fig. 6.1); format from the suffix, '-' for stdout (PNG)")
    p.add_argument("--highlight", type=_sequence, default=None, metavar="C1,C2,...",
                   help="with --plot: draw this sequence of combinations bold, e.g. FF,FN (each step an "
                        "edge of the graph)")
    p.set_defaults(func=_modes)

    s = sub.add_parser("simulate", help="forward hybrid simulation of a scenario",
                       description="Simulate a scenario (built-in name or YAML path) through "
                                   "mode changes and impacts, and print its events.",
                       epilog=f"built-in scenarios: {_SCENARIOS}\n"
                              f"cap: --duration <= {MAX_DURATION_S:g} s\n" + EXIT_STATUS_EPILOG)
    s.add_argument("scenario", metavar="SCENARIO", help=f"built-in name ({_SCENARIOS}) or a YAML file")
    s.add_argument("--json", action="store_true", help="print a JSON summary")
    s.add_argument("--out", metavar="traj.json",
                   help="write the summary, the scenario's params and the full sampled trajectory as JSON "
                        "('-': stdout; `animate` draws it)")
    s.add_argument("--plot", metavar="FILE.png",
                   help="draw snapshots and the mode timeline; format from the suffix, '-' for stdout (PNG)")
    s.add_argument("--duration", type=bounded_float(0.0, MAX_DURATION_S), default=None,
                   help=f"override the scenario's horizon, in s, 0 < d <= {MAX_DURATION_S:g} "
                        "(default: the scenario's)")
    s.set_defaults(func=_simulate)
