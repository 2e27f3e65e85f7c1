"""The same seed gives the same plan on an idle machine and on a loaded one.

Plans every seed of the given multi-mode tasks twice — first as the machine is, then with one
busy process per core beside it — and compares each plan file with its timings stripped (the
SHA-256 of its canonical JSON).  Budgets are counts (tree nodes, draws), so the two must be
equal; a wall-time budget would make them differ.  Prints per task the seeds planned, how many
plans are equal, the planning time at each load; writes ``benchmarks/results/load.json``.

    python benchmarks/bench_load.py [--seeds 20] [--tasks roll-back]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import multiprocessing
import os
import platform
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TIMINGS = ("time_s", "time_sequence_s", "time_segments_s", "compile_time_s")


def _busy(stop) -> None:  # one core's worth of load
    x = 0
    while not stop.is_set():
        x = (x * 1103515245 + 12345) % 2147483648


def _digest(result) -> str:
    d = result.to_json_dict()
    for k in TIMINGS:
        d.pop(k, None)
    d["attempts"] = [{k: v for k, v in a.items() if k != "time_s"} for a in d["attempts"]]
    return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()


def _plans(names: list[str], seeds: int) -> dict:
    from nonprehensile.planning.hybrid.planner import plan_hybrid

    out = {}
    for name in names:
        rows = []
        for seed in range(seeds):
            t = time.perf_counter()
            r = plan_hybrid(name, seed=seed)
            rows.append({"seed": seed, "status": r.status.value, "time_s": time.perf_counter() - t,
                         "sha256": _digest(r)})
        out[name] = rows
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--tasks", default="roll-back")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "load.json"))
    args = ap.parse_args()
    names = [n for n in args.tasks.split(",") if n]
    from nonprehensile.planning.hybrid.planner import plan_hybrid

    for name in names:  # compile (or load) the kernels before anything is timed
        plan_hybrid(name, seed=10_000)
    load0 = os.getloadavg()[0]
    as_is = _plans(names, args.seeds)
    stop = multiprocessing.Event()
    workers = [multiprocessing.Process(target=_busy, args=(stop,), daemon=True) for _ in range(os.cpu_count() or 1)]
    for w in workers:
        w.start()
    try:
        time.sleep(2.0)
        loaded = _plans(names, args.seeds)
        load1 = os.getloadavg()[0]  # the 1-minute average lags: read at the end of the loaded runs
    finally:
        stop.set()
        for w in workers:
            w.join()
    studies = []
    for name in names:
        a, b = as_is[name], loaded[name]
        same = sum(x["sha256"] == y["sha256"] for x, y in zip(a, b))
        ta, tb = sum(x["time_s"] for x in a), sum(x["time_s"] for x in b)
        solved = sum(x["status"] == "solved" for x in a)
        studies.append({"task": name, "seeds": args.seeds, "solved": solved, "equal_plans": same,
                        "time_as_is_s": ta, "time_loaded_s": tb, "as_is": a, "loaded": b})
        print(f"{name:18s} solved {solved}/{args.seeds}  equal plans {same}/{args.seeds}  "
              f"time {ta:.1f} s (load {load0:.1f}) vs {tb:.1f} s with {len(workers)} busy processes (load {load1:.1f})")
    out = {"machine": platform.machine(), "python": platform.python_version(), "cores": os.cpu_count(),
           "load_as_is": load0, "load_loaded": load1, "studies": studies}
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
