"""The hybrid planner on every built-in multi-mode task, over seeds: success, time, replay.

For each task and seed: plan (the sequence planner's order, the task's budget), then the
result's own open-loop replay (the planner replays every plan it reports solved): whether it
went through the same jumps, the largest jump-time error and object deviation.  Prints per
task the success rate, the median and the largest planning time, the sequences and segments
tried, and the palm's peaks (``--no-feedback``: the same with the failure feedback to the
sequence planner switched off).  The longest single propagation is
reported too: the longest bridge (the forward simulator's stretch to a flow edge's guard, the
one propagation whose integration work is not fixed) and the longest time per draw of any
segment attempt (a draw's steps are a fixed number of RK4 substeps).  Compilation is done once before
anything is timed (a throwaway plan of each task) and reported apart.  Writes
``benchmarks/results/hybrid.json``.

    python benchmarks/bench_hybrid.py [--seeds 20] [--tasks grasp-roll-8.3,...]
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


class _Longest:
    """The longest single call of a function the planner makes (a bridge: the one propagation of
    a plan whose integration work is not fixed; a tree's steps are a fixed number of RK4 substeps)."""

    def __init__(self, module, name: str) -> None:
        self.module, self.name, self.inner = module, name, getattr(module, name)
        self.longest = 0.0
        self.calls = 0

    def __enter__(self):
        def timed(*a, **k):
            t = time.perf_counter()
            try:
                return self.inner(*a, **k)
            finally:
                self.longest = max(self.longest, time.perf_counter() - t)
                self.calls += 1
        setattr(self.module, self.name, timed)
        return self

    def __exit__(self, *exc) -> None:
        setattr(self.module, self.name, self.inner)


def _study(name: str, seeds: int, feedback: bool = True, task=None) -> dict:
    import nonprehensile.planning.hybrid.planner as hybrid
    from nonprehensile.planning.hybrid.planner import HybridPlanner
    from nonprehensile.planning.tasks.multi_mode import load_hybrid_task

    task = task or load_hybrid_task(name)
    rows = []
    for seed in range(seeds):
        with _Longest(hybrid, "bridge") as bridges:
            r = HybridPlanner(task, seed=seed, feedback=feedback).solve()
        draws = [a.time_s / a.iterations for a in r.attempts if a.iterations]
        rep = r.replay
        rows.append({
            "seed": seed, "status": r.status.value, "time_s": r.time_s, "samples": r.samples,
            "sequence": None if r.sequence is None else list(r.sequence),
            "sequences_tried": len(r.sequences_tried),
            "segments_solved": sum(a.solved for a in r.attempts),
            "segments_failed": sum(not a.solved for a in r.attempts),
            "time_sequence_s": r.time_sequence_s, "time_segments_s": r.time_segments_s,
            "duration_s": r.duration, "jumps": len(r.jumps),
            "replay_ok": None if rep is None else rep.ok,
            "jumps_match": None if rep is None else rep.jumps_match,
            "max_jump_time_error_s": None if rep is None else rep.max_jump_time_error_s,
            "max_object_deviation_m": None if rep is None else rep.max_object_deviation_m,
            "palm_motion": r.palm_motion(), "message": r.message,
            "bridges": bridges.calls, "longest_bridge_s": bridges.longest,
            "longest_attempt_s": max((a.time_s for a in r.attempts), default=0.0),
            "longest_time_per_draw_s": max(draws, default=0.0),
        })
    solved = [x for x in rows if x["status"] == "solved"]
    times = [x["time_s"] for x in rows]
    return {
        "task": name, "feedback": feedback, "seeds": seeds, "solved": len(solved),
        "median_time_s": statistics.median(times), "max_time_s": max(times),
        "all_replay": all(x["replay_ok"] and x["jumps_match"] for x in solved),
        "max_jump_time_error_s": max((x["max_jump_time_error_s"] for x in solved), default=None),
        "max_object_deviation_m": max((x["max_object_deviation_m"] for x in solved), default=None),
        "median_sequences_tried": statistics.median(x["sequences_tried"] for x in rows),
        "median_plan_duration_s": statistics.median(x["duration_s"] for x in solved) if solved else None,
        "peak_palm_accel_m_s2": max((x["palm_motion"]["peak_accel_m_s2"] for x in solved), default=None),
        "peak_palm_speed_m_s": max((x["palm_motion"]["peak_speed_m_s"] for x in solved), default=None),
        "longest_bridge_s": max(x["longest_bridge_s"] for x in rows),
        "longest_attempt_s": max(x["longest_attempt_s"] for x in rows),
        "longest_time_per_draw_s": max(x["longest_time_per_draw_s"] for x in rows),
        "rows": rows,
    }


def main() -> None:
    from nonprehensile.planning.hybrid.planner import HybridPlanner
    from nonprehensile.planning.tasks.multi_mode import builtin_hybrid_task_names, load_hybrid_task

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--tasks", default=",".join(builtin_hybrid_task_names()))
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "hybrid.json"))
    ap.add_argument("--no-feedback", action="store_true", help="switch the failure feedback off")
    args = ap.parse_args()
    names = [n for n in args.tasks.split(",") if n]
    t0 = time.perf_counter()
    for name in names:  # compile (or load) every kernel the studies use, before timing
        HybridPlanner(load_hybrid_task(name), seed=10_000).solve()
    compile_s = time.perf_counter() - t0
    print(f"compilation and warm-up: {compile_s:.1f} s")
    studies = []
    for name in names:
        s = _study(name, args.seeds, feedback=not args.no_feedback)
        studies.append(s)
        print(f"{name:18s} solved {s['solved']:2d}/{s['seeds']}  median {s['median_time_s']:6.2f} s  "
              f"max {s['max_time_s']:6.2f} s  replay {'ok' if s['all_replay'] else 'MISMATCH'}  "
              f"jump err <= {s['max_jump_time_error_s'] or 0:.1e} s  dev <= {s['max_object_deviation_m'] or 0:.1e} m  "
              f"sequences (median) {s['median_sequences_tried']}  plan {s['median_plan_duration_s'] or 0:.2f} s  "
              f"peak palm accel {s['peak_palm_accel_m_s2'] or 0:.1f} m/s^2  longest bridge "
              f"{s['longest_bridge_s']:.3f} s, attempt {s['longest_attempt_s']:.2f} s, per draw "
              f"{s['longest_time_per_draw_s'] * 1e3:.3f} ms")
    out = {"machine": platform.machine(), "python": platform.python_version(), "compile_s": compile_s,
           "studies": studies}
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
