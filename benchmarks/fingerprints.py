"""Behaviour fingerprints: what users see, recorded so that a refactor can prove it kept it.

Plans of every built-in task (grasp-8.2 seeds 0-9, every other task seeds 0-4: status,
samples, iterations and the whole path), of every built-in multi-mode task (seeds 0-4: status,
sequence, samples, iterations, the jumps and every segment's path) and the events of every
built-in scenario (from, to, guard, time).  A record without the multi-mode plans (older) is
compared on what it has.  ``--write FILE`` records them; ``--check FILE`` compares the current code
with a record (counts and names exactly, path arrays and event times to ``--tol``) and
exits 1 on any difference, listing each.  ``--add FILE`` records only the tasks and scenarios
FILE has no record of (new built-ins), keeping every record it has byte for byte.

    python benchmarks/fingerprints.py --write benchmarks/results/fingerprints.json
    python benchmarks/fingerprints.py --check benchmarks/results/fingerprints.json
    python benchmarks/fingerprints.py --add benchmarks/results/fingerprints.json
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from nonprehensile.model.scenarios import builtin_scenarios, load_scenario
from nonprehensile.model.simulator import simulate
try:
    from nonprehensile.planning.registry import plan
except ImportError:  # a tree from before the planner registry (compared against)
    from nonprehensile.planning.rrt import plan
try:
    from nonprehensile.planning.tasks.single_mode import builtin_task_names
except ImportError:  # a tree from before planning/ was split by level
    from nonprehensile.planning.tasks import builtin_task_names  # type: ignore[no-redef]

PATH_KEYS = ("times", "object_world", "object_palm", "palm", "palm_accel", "contact_forces")


def plan_fingerprints(skip: frozenset[str] = frozenset()) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for task in builtin_task_names():
        if task in skip:
            continue
        seeds = range(10) if task == "grasp-8.2" else range(5)
        for seed in seeds:
            r = plan(task, seed=seed, keep_tree=False)
            d = r.to_json_dict()
            out[f"{task}/{seed}"] = {"status": d["status"], "samples": d["samples"],
                                     "iterations": d["iterations"], "stats": d["stats"],
                                     "goal_distance": d["goal_distance"],
                                     "combinations": d["path"]["combinations"],
                                     **{k: d["path"][k] for k in PATH_KEYS}}
            print(f"  {task} seed {seed}: {d['status']} {d['samples']} samples", file=sys.stderr)
    return out


def hybrid_fingerprints(skip: frozenset[str] = frozenset()) -> dict[str, Any]:
    try:
        from nonprehensile.planning.hybrid.planner import plan_hybrid
        from nonprehensile.planning.tasks.multi_mode import builtin_hybrid_task_names
    except ImportError:  # a tree from before planning/ was split by level
        from nonprehensile.planning.hybrid import plan_hybrid  # type: ignore[no-redef]
        from nonprehensile.planning.hybrid_task import builtin_hybrid_task_names  # type: ignore[no-redef]

    out: dict[str, Any] = {}
    for task in builtin_hybrid_task_names():
        if task in skip:
            continue
        for seed in range(5):
            d = plan_hybrid(task, seed=seed).to_json_dict()
            out[f"{task}/{seed}"] = {
                "status": d["status"], "sequence": d["sequence"], "samples": d["samples"],
                "iterations": d["iterations"],
                "jumps": [[j["source"], j["target"], j["guard"], j["kind"], j["t"]] for j in d["jumps"]],
                "segments": [{"combination": sg["combination"], "face": sg["face"],
                              "combinations": sg["path"]["combinations"],
                              **{k: sg["path"][k] for k in PATH_KEYS}} for sg in d["segments"]]}
            print(f"  {task} seed {seed}: {d['status']} {d['samples']} samples", file=sys.stderr)
    return out


def event_fingerprints(skip: frozenset[str] = frozenset()) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for name in builtin_scenarios():
        if name in skip:
            continue
        sc = load_scenario(name)
        traj = simulate(sc.model_params, sc.initial_state(), sc.palm_input, sc.duration)
        out[name] = {"events": [[e.source, e.target, e.guard, float(e.t)] for e in traj.events],
                     "final_state": traj.final_state.tolist(), "termination": str(traj.termination)}
    return out


def _paths(where: str, a: dict[str, Any], b: dict[str, Any], tol: float, diffs: list[str]) -> None:
    """The path arrays of two records: shapes exactly, values to ``tol``."""
    for k in PATH_KEYS:
        x, y = np.asarray(a[k], float), np.asarray(b[k], float)
        if x.shape != y.shape:
            diffs.append(f"{where}: {k} shape {x.shape} -> {y.shape}")
        elif x.size and np.max(np.abs(x - y)) > tol:
            diffs.append(f"{where}: {k} differs by {np.max(np.abs(x - y)):.3g}")


def compare(ref: dict[str, Any], new: dict[str, Any], tol: float) -> list[str]:
    diffs: list[str] = []
    for key, a in ref["plans"].items():
        b = new["plans"].get(key)
        if b is None:
            diffs.append(f"plan {key}: missing")
            continue
        for k in ("status", "samples", "iterations", "stats", "combinations"):
            if a[k] != b[k]:
                diffs.append(f"plan {key}: {k} {a[k]!r} -> {b[k]!r}")
        _paths(f"plan {key}", a, b, tol, diffs)
    for key, a in ref.get("hybrid", {}).items():
        b = new["hybrid"].get(key)
        if b is None:
            diffs.append(f"multi-mode plan {key}: missing")
            continue
        for k in ("status", "sequence", "samples", "iterations"):
            if a[k] != b[k]:
                diffs.append(f"multi-mode plan {key}: {k} {a[k]!r} -> {b[k]!r}")
        if [j[:4] for j in a["jumps"]] != [j[:4] for j in b["jumps"]]:
            diffs.append(f"multi-mode plan {key}: jumps {[j[:3] for j in a['jumps']]} -> {[j[:3] for j in b['jumps']]}")
        elif a["jumps"] and max(abs(x[4] - y[4]) for x, y in zip(a["jumps"], b["jumps"])) > tol:
            diffs.append(f"multi-mode plan {key}: jump times differ")
        if len(a["segments"]) != len(b["segments"]):
            diffs.append(f"multi-mode plan {key}: {len(a['segments'])} -> {len(b['segments'])} segments")
            continue
        for n, (sa, sb) in enumerate(zip(a["segments"], b["segments"])):
            for k in ("combination", "face", "combinations"):
                if sa[k] != sb[k]:
                    diffs.append(f"multi-mode plan {key}: segment {n} {k} differs")
            _paths(f"multi-mode plan {key}: segment {n}", sa, sb, tol, diffs)
    for key, a in ref["events"].items():
        b = new["events"].get(key)
        if b is None:
            diffs.append(f"scenario {key}: missing")
            continue
        ea, eb = a["events"], b["events"]
        if [e[:3] for e in ea] != [e[:3] for e in eb]:
            diffs.append(f"scenario {key}: events {[e[:3] for e in ea]} -> {[e[:3] for e in eb]}")
        elif ea and max(abs(x[3] - y[3]) for x, y in zip(ea, eb)) > 1e-9:
            diffs.append(f"scenario {key}: event times differ by "
                         f"{max(abs(x[3] - y[3]) for x, y in zip(ea, eb)):.3g} s")
        if a["termination"] != b["termination"]:
            diffs.append(f"scenario {key}: termination {a['termination']} -> {b['termination']}")
    return diffs


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--write", type=Path, help="record the fingerprints in this JSON file")
    g.add_argument("--check", type=Path, help="compare with the fingerprints in this JSON file")
    g.add_argument("--add", type=Path, help="record the built-in tasks and scenarios this JSON file has no "
                                            "record of, leaving every record it has as it is")
    ap.add_argument("--tol", type=float, default=1e-12, help="path tolerance (default 1e-12)")
    args = ap.parse_args()
    if args.add:
        ref = json.loads(args.add.read_text())
        ref.setdefault("hybrid", {})
        names = {k: frozenset(key.split("/")[0] for key in ref[k]) for k in ("plans", "hybrid")}
        added = {"plans": plan_fingerprints(names["plans"]), "hybrid": hybrid_fingerprints(names["hybrid"]),
                 "events": event_fingerprints(frozenset(ref["events"]))}
        for k, records in added.items():
            ref[k].update(records)
        args.add.write_text(json.dumps(ref) + "\n")
        print(f"added {len(added['plans'])} plans, {len(added['hybrid'])} multi-mode plans and "
              f"{len(added['events'])} scenarios to {args.add} (its other records unchanged)")
        return 0
    new = {"plans": plan_fingerprints(), "hybrid": hybrid_fingerprints(), "events": event_fingerprints()}
    if args.write:
        args.write.write_text(json.dumps(new) + "\n")
        print(f"wrote {len(new['plans'])} plans, {len(new['hybrid'])} multi-mode plans and {len(new['events'])} "
              f"scenarios to {args.write}")
        return 0
    diffs = compare(json.loads(args.check.read_text()), new, args.tol)
    for d in diffs:
        print(d)
    print(f"{len(new['plans'])} plans, {len(new['hybrid'])} multi-mode plans, {len(new['events'])} scenarios: "
          + ("identical" if not diffs else f"{len(diffs)} differences"))
    return 1 if diffs else 0


if __name__ == "__main__":
    sys.exit(main())
