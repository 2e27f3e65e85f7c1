"""The built-in tasks of the shapes beyond the rectangle, over seeds: success, samples, time, replay.

For each shape (triangle, hexagon, bar) its grasp task (``grasp-8.2-SHAPE``, RG-RRT) and its
roll-to-balance task (``roll-balance-SHAPE``, RG-RRT), and every built-in multi-mode task of
the shape (``roll-back-SHAPE``; ``grasp-roll-hexagon``), each planned with seeds 0..N-1 on the
task's own budget.  Every solved plan is replayed open loop in the forward simulator
(:func:`nonprehensile.planning.replay.replay`, apart from the planner's own check): a multi-mode
plan must go through the same jumps, at the planned times.  Prints a table (success, median
samples, median and largest planning time, replay) and writes
``benchmarks/results/shapes.json``.  Compilation is done once before anything is timed (a
throwaway plan of each task, seed 10 000) and reported apart.

    python benchmarks/bench_shapes.py [--seeds 20] [--tasks grasp-8.2-triangle,...]
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SHAPES = ("triangle", "hexagon", "bar")


def default_tasks() -> list[str]:
    """The single-mode tasks of each shape, then its multi-mode ones (the built-in files)."""
    from nonprehensile.planning.tasks.multi_mode import builtin_hybrid_task_names
    from nonprehensile.planning.tasks.single_mode import builtin_task_names

    single, multi = builtin_task_names(), builtin_hybrid_task_names()
    out = []
    for shape in SHAPES:
        out += [n for n in (f"grasp-8.2-{shape}", f"roll-balance-{shape}") if n in single]
        out += [n for n in multi if n.endswith(f"-{shape}")]
    return out


def _is_multi(name: str) -> bool:
    from nonprehensile.planning.tasks.multi_mode import builtin_hybrid_task_names

    return name in builtin_hybrid_task_names()


def plan_once(name: str, seed: int) -> dict:
    """One plan of a built-in task and its open-loop replay, as a row."""
    from nonprehensile.planning.hybrid.planner import plan_hybrid
    from nonprehensile.planning.registry import plan
    from nonprehensile.planning.replay import replay

    t0 = time.perf_counter()
    if _is_multi(name):
        r = plan_hybrid(name, seed=seed)
        wall = time.perf_counter() - t0
        status, samples, plan_s = r.status.value, int(r.samples), float(r.time_s)
        extra = {"sequence": None if r.sequence is None else list(r.sequence),
                 "jumps": [f"{j.source}->{j.target} ({j.guard}) at {j.t:.4f} s" for j in r.jumps],
                 "message": r.message}
    else:
        r = plan(name, seed=seed, keep_tree=False)
        wall = time.perf_counter() - t0
        status, samples, plan_s = r.status.value, int(r.samples), float(r.time_s)
        extra = {"compile_s": float(r.compile_time_s)}
    row = {"seed": seed, "status": status, "samples": samples, "time_s": plan_s, "wall_s": wall, **extra}
    if status == "solved":
        rep = replay(r)
        row.update(replay_ok=bool(rep.ok), jumps_match=bool(rep.jumps_match),
                   planned_jumps=list(rep.planned_jumps), simulated_jumps=list(rep.simulated_jumps),
                   max_jump_time_error_s=rep.max_jump_time_error_s,
                   max_object_deviation_m=float(rep.max_object_deviation_m))
    return row


def study(name: str, seeds: int) -> dict:
    rows = [plan_once(name, s) for s in range(seeds)]
    solved = [x for x in rows if x["status"] == "solved"]
    return {
        "task": name, "multi_mode": _is_multi(name), "seeds": seeds, "solved": len(solved),
        "median_samples": statistics.median(x["samples"] for x in rows),
        "median_time_s": statistics.median(x["time_s"] for x in rows),
        "max_time_s": max(x["time_s"] for x in rows),
        "median_samples_solved": statistics.median(x["samples"] for x in solved) if solved else None,
        "all_replay": all(x["replay_ok"] and x["jumps_match"] for x in solved),
        "max_object_deviation_m": max((x["max_object_deviation_m"] for x in solved), default=None),
        "max_jump_time_error_s": max((x["max_jump_time_error_s"] or 0.0 for x in solved), default=None),
        "rows": rows,
    }


def table(studies: list[dict]) -> str:
    head = f"{'task':22s} {'solved':>7s} {'median samples':>15s} {'median time':>12s} {'max time':>9s}  replay"
    lines = [head, "-" * len(head)]
    for s in studies:
        lines.append(f"{s['task']:22s} {s['solved']:3d}/{s['seeds']:<3d} {s['median_samples']:15.0f} "
                     f"{s['median_time_s']:10.3f} s {s['max_time_s']:7.2f} s  "
                     f"{'same jumps, ok' if s['all_replay'] else 'MISMATCH'} (dev <= "
                     f"{(s['max_object_deviation_m'] or 0.0) * 1e3:.2g} mm)")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--tasks", default=None, help="comma-separated task names (default: every shape's)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "shapes.json"))
    ap.add_argument("--merge", action="store_true",
                    help="replace only these tasks' studies in an existing --out file (each study keeps the "
                         "compile time of its own run), keeping the others")
    args = ap.parse_args(argv)
    names = [n for n in (args.tasks.split(",") if args.tasks else default_tasks()) if n]
    t0 = time.perf_counter()
    for name in names:  # compile (or load) every kernel, before anything is timed
        plan_once(name, 10_000)
    compile_s = time.perf_counter() - t0
    print(f"compilation and warm-up (one throwaway plan per task): {compile_s:.1f} s", flush=True)
    studies = []
    for name in names:
        studies.append({**study(name, args.seeds), "compile_s": compile_s})
        print(table(studies[-1:]).splitlines()[-1], flush=True)
    if args.merge and Path(args.out).exists():
        old = json.loads(Path(args.out).read_text())
        mine = {s["task"]: s for s in studies}
        kept = [mine.pop(s["task"], {**s, "compile_s": s.get("compile_s", old.get("compile_s"))})
                for s in old["studies"]]
        studies = kept + list(mine.values())
    print()
    print(table(studies))
    out = {"machine": platform.machine(), "python": platform.python_version(), "compile_s": compile_s,
           "seeds": args.seeds, "studies": studies}
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
