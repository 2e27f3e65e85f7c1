"""Speed of this tree against an earlier commit, side by side in one run on one machine.

Each measurement runs in a fresh interpreter whose ``PYTHONPATH`` points at one tree (this
checkout's ``src/`` or ``git archive BASE`` unpacked in a temporary folder), alternating
between the two trees, and keeps the best of ``--rounds`` (a throughput on a shared machine
is its least-disturbed run).  Only public calls that both trees have are used: ``plan`` on a
built-in task whose goal tolerance is shrunk to 1e-9 (so the tree grows to its cap) for
nodes per second, ``simulate`` on the built-in scenarios for the real-time factor, and the
whole-process time of ``nonprehensile plan grasp-8.2 --seed 0`` (kernels cached).
Compilation is done once per tree before anything is timed.  Prints the ratios new/base
(> 1 is faster for rates, < 1 for times) and writes ``benchmarks/results/compare_<BASE>.json``.

    python benchmarks/compare_commits.py --base 441f39a [--rounds 3]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: (task, nodes) of the tree-growth measurements
GROWTH = [("grasp-8.2", 10_000), ("grasp-8.2", 50_000), ("roll-balance", 5_000), ("slide-5cm", 5_000),
          ("slide-roll", 5_000), ("flight-catch", 5_000)]
SCENARIOS = ["tip-over", "roll-back"]


def _worker() -> None:
    """Run in a child interpreter: one round of every measurement, JSON on stdout."""
    from nonprehensile.model.scenarios import load_scenario
    from nonprehensile.model.simulator import simulate
    try:
        from nonprehensile.planning.registry import plan
    except ImportError:  # a tree from before the planner registry (compared against)
        from nonprehensile.planning.rrt import plan
    try:
        from nonprehensile.planning.tasks import single_mode as T
    except ImportError:  # a tree from before planning/ was split by level
        from nonprehensile.planning import tasks as T  # type: ignore[no-redef]

    def task_data(name: str) -> dict:
        if hasattr(T, "builtin_task_data"):
            return T.builtin_task_data(name)
        return json.loads(json.dumps(T.BUILTIN_TASKS[name]))

    out: dict = {"growth": {}, "simulate": {}}
    for name, nodes in GROWTH:
        data = task_data(name)
        data["tolerance"] = [1e-9] * 6
        task = T.task_from_mapping(data, name)
        for planner in ("rrt", "rg-rrt"):
            plan(task, planner=planner, seed=0, max_samples=50, keep_tree=False)  # compile / load
            r = plan(task, planner=planner, seed=0, max_samples=nodes, keep_tree=False)
            out["growth"][f"{name} {planner} {nodes}"] = r.samples / r.time_s
    for name in SCENARIOS:
        sc = load_scenario(name)
        args = (sc.model_params, sc.initial_state(), sc.palm_input, sc.duration)
        simulate(*args)
        best = min(_timed(simulate, args) for _ in range(30))
        out["simulate"][name] = sc.duration / best
    json.dump(out, sys.stdout)


def _timed(fn, args) -> float:
    t0 = time.perf_counter()
    fn(*args)
    return time.perf_counter() - t0


def _env(src: Path, cache: Path) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(src)
    env["NUMBA_CACHE_DIR"] = str(cache)  # each tree its own compiled kernels
    return env


def _process_time(env: dict) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "nonprehensile", "plan", "grasp-8.2", "--seed", "0"],
                   env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
    return time.perf_counter() - t0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", default="441f39a", help="the earlier commit (default: 441f39a)")
    ap.add_argument("--rounds", type=int, default=3, help="rounds per tree, best kept (default: 3)")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        _worker()
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "base"
        base.mkdir()
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", args.base, "src"], check=True,
                                 capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", str(base)], input=archive, check=True)
        trees = {"base": _env(base / "src", Path(tmp) / "cache-base"),
                 "new": _env(ROOT / "src", Path(tmp) / "cache-new")}
        best: dict = {k: {"growth": {}, "simulate": {}, "process_s": float("inf")} for k in trees}
        for _ in range(args.rounds):
            for name, env in trees.items():
                res = subprocess.run([sys.executable, __file__, "--worker"], env=env, check=True,
                                     capture_output=True, text=True)
                data = json.loads(res.stdout)
                for kind in ("growth", "simulate"):
                    for key, v in data[kind].items():
                        best[name][kind][key] = max(v, best[name][kind].get(key, 0.0))
                best[name]["process_s"] = min(best[name]["process_s"], _process_time(env))
    rows = []
    for kind, unit in (("growth", "nodes/s"), ("simulate", "x real time")):
        for key in best["base"][kind]:
            b, n = best["base"][kind][key], best["new"][kind][key]
            rows.append({"what": f"{key} ({unit})", "base": b, "new": n, "ratio": n / b})
    b, n = best["base"]["process_s"], best["new"]["process_s"]
    rows.append({"what": "process time of `plan grasp-8.2 --seed 0` (s)", "base": b, "new": n, "ratio": n / b})
    for r in rows:
        print(f"{r['what']:48s} base {r['base']:12.4g}  new {r['new']:12.4g}  new/base {r['ratio']:.3f}")
    result = {"base": args.base, "rounds": args.rounds, "machine": platform.machine(),
              "python": platform.python_version(), "cpus": os.cpu_count(), "rows": rows}
    path = ROOT / "benchmarks" / "results" / f"compare_{args.base}.json"
    path.write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
