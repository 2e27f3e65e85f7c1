"""Benchmark of the palm–object forward simulation (model.simulator.simulate).

Runs each scenario N times after a warm-up (JIT compilation / cache load) on the compiled
path and on the pure-Python reference path (``fast=False``, the same as
``NONPREHENSILE_REFERENCE=1``), prints the wall time per run, the real-time factor
(simulated seconds / wall seconds) and the speed-up, and writes
``benchmarks/results/simulator.json``.

    python benchmarks/bench_simulator.py [-n 50] [--reference-runs 5] [--no-reference]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np

from nonprehensile.hybrid import PiecewiseConstantInput
from nonprehensile.model import Params, flat_rest_state, make_state
from nonprehensile.model.simulator import simulate

RESULTS = Path(__file__).resolve().parent / "results" / "simulator.json"


def _tilted(p: Params, th: float = 0.2) -> np.ndarray:
    r_ay = math.sin(th) * (-p.l_o) + math.cos(th) * (-p.w_o)
    return make_state(q_o=(0.0, p.w_m - r_ay, th))


def scenarios(p: Params) -> dict:
    return {
        "tip-over": (flat_rest_state(p),
                     PiecewiseConstantInput([0, 0.05, 0.2], [[4.0, 0, 0], [5.0, 0, 0], [0, 0, 0]]), 1.0),
        "toss-and-land": (flat_rest_state(p),
                          PiecewiseConstantInput([0, 0.1], [[0, -12.0, 0], [0, 8.0, 0]]), 0.6),
        "roll-back": (_tilted(p), PiecewiseConstantInput([0.0], [[0.0, 0.0, 0.0]]), 0.5),
    }


def _time(fn, n: int) -> list[float]:
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-n", type=int, default=50, help="timed runs of the compiled path")
    ap.add_argument("--reference-runs", type=int, default=5, help="timed runs of the reference path")
    ap.add_argument("--no-reference", action="store_true")
    ap.add_argument("--out", type=Path, default=RESULTS)
    args = ap.parse_args()
    p = Params()
    report = {"python": platform.python_version(), "machine": platform.machine(),
              "cpu_count": os.cpu_count(), "runs": args.n, "scenarios": {}}
    t0 = time.perf_counter()
    simulate(p, *scenarios(p)["tip-over"][:2], 0.01)  # JIT compile or cache load
    report["warmup_s"] = time.perf_counter() - t0
    for name, (z0, u, t_final) in scenarios(p).items():
        fast = simulate(p, z0, u, t_final, fast=True)  # warm-up
        wall = _time(lambda: simulate(p, z0, u, t_final, fast=True), args.n)
        best, med = min(wall), statistics.median(wall)
        entry = {"t_final": t_final, "events": len(fast.events),
                 "wall_s_median": med, "wall_s_min": best,
                 "realtime_factor_median": t_final / med, "realtime_factor_best": t_final / best}
        line = (f"{name:14s} fast: {med * 1e3:7.3f} ms/run (best {best * 1e3:.3f}), "
                f"{t_final / med:7.0f}x real time (best {t_final / best:.0f}x), {len(fast.events)} events")
        if not args.no_reference:
            ref = simulate(p, z0, u, t_final, fast=False)
            rwall = _time(lambda: simulate(p, z0, u, t_final, fast=False), args.reference_runs)
            rmed = statistics.median(rwall)
            dt = max(abs(a.t - b.t) for a, b in zip(fast.events, ref.events)) if ref.events else 0.0
            same = ([(e.source, e.target, e.guard) for e in fast.events]
                    == [(e.source, e.target, e.guard) for e in ref.events])
            entry.update({"reference_wall_s_median": rmed, "reference_realtime_factor": t_final / rmed,
                          "speedup_median": rmed / med, "max_event_time_diff_s": dt,
                          "same_events": same})
            line += (f" | reference: {rmed * 1e3:7.2f} ms/run ({t_final / rmed:.0f}x), "
                     f"speed-up {rmed / med:.0f}x, events {'same' if same else 'DIFFER'} (max dt {dt:.1e} s)")
        print(line)
        report["scenarios"][name] = entry
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(report, indent=2) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
