"""Planning with and without the margins and palm limits: success rates, times, palm peaks.

For every built-in task (single-mode and multi-mode) and seed, plan twice: with the task's own
margins and palm limits (the defaults unless its file says otherwise), and with both switched
off (``Margins.none()``, ``PalmLimits.none()``, the thesis's planner).  Prints per task and
variant the plans solved, the median and longest planning time and the palm's largest peaks,
and whether the default 3R arm follows each solved plan (``arm``: ``nonprehensile.arm.follow``,
with the wrist's distance from joint 1 and each joint's range: docs/arm.md's reach survey);
writes ``benchmarks/results/limits.json``.  Kernels are compiled before anything is timed
(one throwaway plan per task).

    python benchmarks/bench_limits.py [--seeds 10] [--tasks grasp-8.2,grasp-roll-8.3] [--merge]

``--merge`` re-measures only the named tasks: their rows replace those of the same task in the
existing file, every other task's rows are kept, and each row says the commit and date it was
measured at (``measured``).
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import subprocess
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def _peaks(paths) -> list[float]:
    from nonprehensile.model.layout import THD_M, XD_M, YD_M

    v = w = a = al = 0.0
    for p in paths:
        z = np.asarray(p.z)
        u = np.asarray(p.palm_accel).reshape(-1, 3)
        v = max(v, float(np.max(np.hypot(z[:, XD_M], z[:, YD_M]))))
        w = max(w, float(np.max(np.abs(z[:, THD_M]))))
        if u.size:
            a = max(a, float(np.max(np.hypot(u[:, 0], u[:, 1]))))
            al = max(al, float(np.max(np.abs(u[:, 2]))))
    return [v, w, a, al]


def _arm(result) -> dict:
    """The default arm on a solved plan: follows or not, the wrist's distance from joint 1
    (min, max) and each joint's range (min, max) over the reachable nodes."""
    from nonprehensile.arm import ArmParams, follow
    from nonprehensile.model.geometry import rotation

    arm = ArmParams()
    rep = follow(result, arm)
    tr = rep.trajectory
    wrist = np.array([p[:2] + rotation(float(p[2])) @ np.asarray(arm.wrist_in_palm) for p in tr.palm])
    d = np.hypot(*(wrist - np.asarray(arm.base_xy)).T)
    q = tr.q[tr.reachable]
    return {"follows": bool(rep.ok), "message": rep.message, "branch": int(tr.branch),
            "wrist_distance_m": [float(d.min()), float(d.max())],
            "q_range": [[float(q[:, j].min()), float(q[:, j].max())] for j in range(3)] if q.size else None,
            "peak_qd": rep.peak_qd.tolist()}


def _arm_line(result: dict) -> str:
    """The arm on a task's solved plans: how many it follows, the wrist's distance from joint 1."""
    arms = [x["arm"] for x in result["rows"] if x["arm"]]
    if not arms:
        return "arm -"
    lo = min(a["wrist_distance_m"][0] for a in arms)
    hi = max(a["wrist_distance_m"][1] for a in arms)
    return f"arm follows {sum(a['follows'] for a in arms)}/{len(arms)}, wrist {lo:.3f}-{hi:.3f} m from joint 1"


def _run(name: str, multi: bool, variant: str, seeds: int) -> dict:
    from nonprehensile.planning.hybrid.planner import plan_hybrid
    from nonprehensile.planning.tasks.multi_mode import load_hybrid_task
    from nonprehensile.planning.palm.limits import Margins, PalmLimits
    from nonprehensile.planning.registry import plan
    from nonprehensile.planning.tasks.single_mode import load_task

    task = load_hybrid_task(name) if multi else load_task(name)
    if variant == "off":
        task = task.model_copy(update={"margins": Margins.none(), "palm_limits": PalmLimits.none()})
    rows = []
    for seed in range(seeds):
        t0 = time.perf_counter()
        r = plan_hybrid(task, seed=seed) if multi else plan(task, seed=seed, keep_tree=False)
        dt = time.perf_counter() - t0
        solved = bool(r.status) and (not multi or bool(r.segments))
        paths = [s.path for s in r.segments] if multi else ([r.path] if r.path is not None else [])
        rows.append({"seed": seed, "solved": solved, "time_s": dt, "samples": int(r.samples),
                     "palm_peaks": _peaks(paths) if solved and paths else None,
                     "arm": _arm(r) if solved and paths else None})
    ok = [x for x in rows if x["solved"]]
    peaks = np.max([x["palm_peaks"] for x in ok], axis=0).tolist() if ok else None
    return {"task": name, "variant": variant, "solved": len(ok), "seeds": seeds,
            "median_time_s": statistics.median(x["time_s"] for x in rows),
            "max_time_s": max(x["time_s"] for x in rows),
            "limits": task.palm_limits.model_dump(mode="json"), "margins": task.margins.model_dump(mode="json"),
            "palm_peaks_speed_omega_accel_alpha": peaks, "rows": rows}


def main() -> None:
    from nonprehensile.planning.tasks.multi_mode import builtin_hybrid_task_names
    from nonprehensile.planning.tasks.single_mode import builtin_task_names

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--tasks", default="")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "limits.json"))
    ap.add_argument("--merge", action="store_true",
                    help="replace only these tasks' rows in the existing --out file, keep the others")
    args = ap.parse_args()
    tasks = [(n, False) for n in builtin_task_names()] + [(n, True) for n in builtin_hybrid_task_names()]
    if args.tasks:
        keep = set(args.tasks.split(","))
        tasks = [t for t in tasks if t[0] in keep]
    t0 = time.perf_counter()
    for name, multi in tasks:  # compile every kernel once, outside the timings
        _run(name, multi, "default", 1)
    compile_s = time.perf_counter() - t0
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=ROOT).stdout.strip()
    measured = {"commit": commit, "date": time.strftime("%Y-%m-%d %H:%M")}
    out = []
    print(f"{'task':18s} {'variant':8s} solved  median   longest  peak v   w     a     alpha  the 3R arm")
    for name, multi in tasks:
        for variant in ("default", "off"):
            r = {**_run(name, multi, variant, args.seeds), "measured": measured}
            out.append(r)
            pk = r["palm_peaks_speed_omega_accel_alpha"] or [float("nan")] * 4
            print(f"{name:18s} {variant:8s} {r['solved']:2d}/{r['seeds']:<3d} {r['median_time_s']:7.3f}s "
                  f"{r['max_time_s']:7.2f}s  {pk[0]:5.2f} {pk[1]:5.1f} {pk[2]:5.1f} {pk[3]:6.0f}  {_arm_line(r)}", flush=True)
    doc = {**measured, "machine": platform.platform(), "warm_up_s": compile_s, "seeds": args.seeds, "results": out}
    if args.merge and Path(args.out).is_file():
        # the file's header stays that of its full run; the new rows carry their own `measured`
        doc = json.loads(Path(args.out).read_text())
        names = {name for name, _ in tasks}
        kept = [r for r in doc["results"] if r["task"] not in names]
        order = [r["task"] for r in doc["results"]]
        doc["results"] = sorted(kept + out, key=lambda r: order.index(r["task"]) if r["task"] in order else len(order))
    Path(args.out).write_text(json.dumps(doc, indent=1) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
