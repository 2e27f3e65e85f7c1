"""``nonprehensile modes`` and ``nonprehensile simulate``: the palm–object hybrid model."""

from __future__ import annotations

import argparse
import time
from typing import Any

from nonprehensile.cli.common import check_output_path, positive_float, print_json, save_figure_atomic, write_json_atomic

__all__ = ["register"]


def _modes(args: argparse.Namespace) -> int:
    from nonprehensile.model import mode_graph, to_dot, to_json_dict

    graph = mode_graph()
    if args.plot:
        from nonprehensile.viz.mode_graph import plot_mode_graph

        save_figure_atomic(plot_mode_graph(graph), args.plot)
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
    elif not args.plot:
        data = to_json_dict(graph)
        for node in data["nodes"]:
            outs = [f"{e['target']}({e['ddim']:+d}{', impact' if e['impact'] else ''})"
                    for e in data["edges"] if e["source"] == node["id"]]
            print(f"{node['id']:2s}  {node['mode']:10s}  dim {node['dim']:2d}  -> {', '.join(outs)}")
    return 0


def _simulate(args: argparse.Namespace) -> int:
    from nonprehensile.model.scenarios import load_scenario
    from nonprehensile.model.simulator import simulate

    scenario = load_scenario(args.scenario)
    for target in (args.out, args.plot):
        if target:
            check_output_path(target)
    if args.duration is not None:
        scenario = scenario.model_copy(update={"duration": args.duration})
    params = scenario.model_params
    start = time.perf_counter()
    traj = simulate(params, scenario.initial_state(), scenario.palm_input, scenario.duration)
    wall = time.perf_counter() - start
    if args.plot or args.out:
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
    if args.out:
        write_json_atomic(args.out, {**summary, "trajectory": traj.to_json_dict()})
    if args.plot:
        from nonprehensile.viz.trajectory import plot_trajectory

        save_figure_atomic(plot_trajectory(traj, params, title=scenario.name), args.plot)
    if args.json:
        print_json(summary)
    else:
        print(f"{scenario.name}: {scenario.duration:g} s simulated in {wall * 1e3:.1f} ms, "
              f"termination: {traj.termination}")
        print(f"  start {traj.combinations[0]}")
        for e in traj.events:
            print(f"  t = {e.t:.6f} s  {e.source} -> {e.target}  ({e.guard}{', impact' if e.impact else ''})")
        print(f"  final {traj.final_combination}")
        for note in traj.notes:
            print(f"  note: {note}")
    return 0


def register(sub: Any) -> None:
    p = sub.add_parser("modes", help="the mode graph: modes, combinations, dimensions, adjacency")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--json", action="store_true", help="print the graph as JSON")
    g.add_argument("--dot", action="store_true", help="print the graph in Graphviz DOT")
    p.add_argument("--plot", metavar="FILE.png", help="draw the graph (thesis fig. 6.1)")
    p.set_defaults(func=_modes)

    s = sub.add_parser("simulate", help="forward hybrid simulation of a scenario",
                       description="Simulate a scenario (built-in name or YAML path) through "
                                   "mode changes and impacts.")
    s.add_argument("scenario", metavar="SCENARIO", help="built-in name (tip-over, tilted-slide, "
                   "toss-and-land, roll-back, slide-roll) or a YAML file")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.add_argument("--out", metavar="traj.json", help="write the full trajectory as JSON")
    s.add_argument("--plot", metavar="FILE.png", help="draw snapshots and the mode timeline")
    s.add_argument("--duration", type=positive_float, default=None, help="override the horizon (s)")
    s.set_defaults(func=_simulate)
