"""Open-loop margin study: do plans keep their combination when the world's μ is lower?

For each task and seed: plan with the current defaults, measure the plan's margins
(:func:`nonprehensile.planning.margins.plan_margins`: smallest normal force, largest
``|f|/(μN)``, the μ it needs), then replay its palm inputs open loop in the forward simulator
(:func:`nonprehensile.planning.replay.replay`) in a world whose μ is the plan's times
``1 - e`` for each error ``e`` (0 is the nominal world, a check).  A seed *holds* at ``e`` when
the simulation runs the whole plan in the planned combination (``combinations_match``: the
planned combination at every step's midpoint, no other one entered) and that combination is
consistent at the start: the replay starts the simulator in it without checking its forces,
and the simulator reclassifies at every later step boundary but not at t = 0.

In grasp (FF) and roll (FN) the dynamics do not depend on μ while the fixed corner sticks, so
a plan holds at ``e`` exactly when its sticking contacts stay in the smaller cone: the margins
predict it (``mu_needed <= μ (1 - e)``), up to the force peaks between the nodes the report
samples.  The table gives both, and how often they agree.  Writes
``benchmarks/results/margins.json`` (commit, date, per-seed rows).  A built-in multi-mode task
(``--tasks grasp-roll-8.3``) is planned with the hybrid planner and holds when the replay goes
through the planned jumps, in order, to the end.

    python benchmarks/bench_margins.py [--seeds 20] [--tasks grasp-8.2,roll-balance,grasp-roll-8.3] [--errors 0.05,0.1,0.2]
"""

from __future__ import annotations

import argparse
import datetime
import json
import platform
import statistics
import subprocess
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _git(*args: str) -> str | None:
    try:
        return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None


def _scaled_mu(params, factor: float):
    from nonprehensile.model import Params

    d = params.to_dict()
    d["mu"] = params.mu * factor
    return Params.from_mapping(d)


def _is_hybrid(task: str) -> bool:
    from nonprehensile.planning.tasks.multi_mode import builtin_hybrid_task_names

    return task in builtin_hybrid_task_names()


def _row(task: str, seed: int, errors: list[float]) -> dict:
    from nonprehensile.model.dynamics import contact_dynamics
    from nonprehensile.model.geometry import face_index
    from nonprehensile.model.layout import TH_O
    from nonprehensile.planning.hybrid.planner import plan_hybrid
    from nonprehensile.planning.margins import plan_margins
    from nonprehensile.planning.replay import replay
    from nonprehensile.planning.registry import plan

    t0 = time.perf_counter()
    hybrid = _is_hybrid(task)
    r = plan_hybrid(task, seed=seed) if hybrid else plan(task, seed=seed, keep_tree=False)
    plan_s = time.perf_counter() - t0
    if hybrid:
        first = r.segments[0].path if r.segments else None
        steps, duration = int(sum(g.path.n_steps for g in r.segments)), r.duration
    else:
        first, steps, duration = r.path, r.path.n_steps, r.path.n_steps * r.dt
    row = {"seed": seed, "status": r.status.value, "plan_time_s": r.time_s, "wall_s": plan_s,
           "samples": r.samples, "steps": steps, "duration_s": duration,
           "sequence": list(r.sequence) if hybrid and r.sequence else None, "margins": None, "worlds": []}
    if not r.status:
        return row
    m = plan_margins(r)
    row["margins"] = m.to_json_dict()
    # the face the plan starts on: a segment's own, or a single-mode plan's start's
    face = r.segments[0].face if hybrid else face_index(r.params, float(r.start_z[TH_O]))
    for e in errors:
        world = _scaled_mu(r.params, 1.0 - e)
        rep = replay(r, params=world)
        # replay() starts the simulator in the plan's first combination as given, and the
        # simulator checks only that its corners touch: a first step already outside the
        # smaller cone would run unnoticed (no guard crossing), so it is checked here
        start = contact_dynamics(world, r.start_z, first.palm_accel[0], first.combinations[0], face)
        predicted = m.mu_needed is None or m.mu_needed <= world.mu
        row["worlds"].append({
            # a multi-mode plan's combinations_match: the same jumps in the same order, to the end
            "error": e, "mu": world.mu, "held": bool(rep.combinations_match and start.consistent),
            "jumps_match": bool(rep.jumps_match),
            "replay_combinations_match": bool(rep.combinations_match), "start_consistent": bool(start.consistent),
            "start_violations": list(start.violations), "replay_ok": bool(rep.ok),
            "predicted_held": bool(predicted), "simulated_s": rep.duration_s,
            "simulated_combinations": list(rep.simulated_combinations),
            "max_object_deviation_m": rep.max_object_deviation_m, "reason": rep.reason,
        })
    return row


def _summary(task: str, rows: list[dict], errors: list[float]) -> dict:
    solved = [x for x in rows if x["margins"] is not None]
    mn = [x["margins"]["min_normal_fraction"] for x in solved if x["margins"]["min_normal_fraction"] is not None]
    mu = [x["margins"]["mu_needed"] for x in solved if x["margins"]["mu_needed"] is not None]
    per_e = []
    for i, e in enumerate(errors):
        w = [x["worlds"][i] for x in solved]
        per_e.append({"error": e, "held": sum(v["held"] for v in w), "replay_ok": sum(v["replay_ok"] for v in w),
                      "predicted_held": sum(v["predicted_held"] for v in w),
                      "agree": sum(v["held"] == v["predicted_held"] for v in w), "of": len(w)})
    return {
        "task": task, "seeds": len(rows), "solved": len(solved),
        "median_plan_time_s": statistics.median(x["plan_time_s"] for x in rows),
        "min_normal_fraction": {"min": min(mn, default=None), "median": statistics.median(mn) if mn else None},
        "mu_needed": {"median": statistics.median(mu) if mu else None, "max": max(mu, default=None)},
        "per_error": per_e, "rows": rows,
    }


def _fmt(v, spec: str) -> str:
    return "-" if v is None else format(v, spec)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--tasks", default="grasp-8.2,roll-balance,grasp-roll-8.3")
    ap.add_argument("--errors", default="0.05,0.10,0.20", help="relative errors e of mu (the world has mu (1 - e))")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "margins.json"))
    args = ap.parse_args()
    tasks = [t for t in args.tasks.split(",") if t]
    errors = [0.0] + [float(e) for e in args.errors.split(",") if e]  # 0: the nominal world, a check

    from nonprehensile.planning.hybrid.planner import plan_hybrid
    from nonprehensile.planning.replay import replay
    from nonprehensile.planning.registry import plan

    t0 = time.perf_counter()
    for task in tasks:  # compile (or load) the planner's and the simulator's kernels first
        if _is_hybrid(task):
            plan_hybrid(task, seed=10_000)  # replays itself when solved
        else:
            replay(plan(task, seed=10_000, keep_tree=False, max_samples=200))
    compile_s = time.perf_counter() - t0
    print(f"compilation and warm-up: {compile_s:.1f} s")

    studies = [_summary(t, [_row(t, s, errors) for s in range(args.seeds)], errors) for t in tasks]

    print()
    print(f"{'task':14s} {'solved':>7s} {'min N/mg':>9s} {'med N/mg':>9s} {'med mu_need':>11s} "
          f"{'max mu_need':>11s} | " + " ".join(f"{'e=' + format(e, 'g'):>16s}" for e in errors))
    print(f"{'':14s} {'':>7s} {'':>9s} {'':>9s} {'':>11s} {'':>11s} | "
          + " ".join(f"{'held (pred)':>16s}" for _ in errors))
    for s in studies:
        cells = " ".join(f"{str(p['held']) + '/' + str(p['of']) + ' (' + str(p['predicted_held']) + ')':>16s}"
                         for p in s["per_error"])
        print(f"{s['task']:14s} {str(s['solved']) + '/' + str(s['seeds']):>7s} "
              f"{_fmt(s['min_normal_fraction']['min'], '.3f'):>9s} {_fmt(s['min_normal_fraction']['median'], '.3f'):>9s} "
              f"{_fmt(s['mu_needed']['median'], '.3f'):>11s} {_fmt(s['mu_needed']['max'], '.3f'):>11s} | {cells}")
    print("held: the replay in mu (1 - e) kept the planned combination over the whole plan; "
          "pred: mu_needed <= mu (1 - e)")
    disagree = [(s["task"], x["seed"], w["error"]) for s in studies for x in s["rows"] for w in x["worlds"]
                if w["held"] != w["predicted_held"]]
    if disagree:
        print("held != predicted:", ", ".join(f"{t} seed {sd} e={e:g}" for t, sd, e in disagree))

    out = {"benchmark": "margins", "commit": _git("rev-parse", "HEAD"),
           "dirty": bool(_git("status", "--porcelain", "--", "src")),
           "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
           "machine": platform.machine(), "python": platform.python_version(), "compile_s": compile_s,
           "seeds": args.seeds, "errors": errors, "studies": studies}
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
