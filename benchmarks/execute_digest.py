"""Digests of closed-loop execution: proof that a refactor of ``control/`` kept every run bit for bit.

SHA-256 of the arrays of :class:`~nonprehensile.control.execute.ExecutionResult` (``t``, ``z``,
``u``, ``estimates``, ``faces``), of its combinations and of its summary (floats by their exact
``repr``), for:

* ``grasp-roll-8.3`` seed 0 (multi-mode), closed loop with the default camera, runs 0-2 of a
  robustness study (``run_world(plan.params, 0, k)``: the world and camera seed the tests use);
  open loop (``feedback=False``); closed loop on the true state (``camera=None``);
* ``grasp-8.2`` seed 0 (single-mode), closed loop with the default camera, run 0;
* ``robustness(plan, runs=5, seed=0)`` of the multi-mode plan: successes and every outcome.

The plans' own digests are recorded too, so that a difference caused by a planner change (not
by control) is told apart.

    python benchmarks/execute_digest.py --write /tmp/exec_before.json
    python benchmarks/execute_digest.py --check /tmp/exec_before.json    # exit 1 on a difference
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from typing import Any

import numpy as np


def _h(a: Any) -> str:
    a = np.ascontiguousarray(a)
    return hashlib.sha256(str(a.dtype).encode() + str(a.shape).encode() + a.tobytes()).hexdigest()


def _hs(obj: Any) -> str:
    # repr keeps every bit of a float (shortest round-trip form)
    return hashlib.sha256(repr(obj).encode()).hexdigest()


def _plan_digest(plan: Any) -> str:
    from nonprehensile.control.controllers import plan_segments

    parts = []
    for s in plan_segments(plan):
        parts.append(f"{s.combination}/{s.face}")
        for name in ("times", "z", "palm_accel", "object_world"):
            parts.append(_h(np.asarray(getattr(s.path, name), dtype=float)))
    return _hs(tuple(parts))


def _result_digest(r: Any) -> dict[str, Any]:
    # the plant's name (recorded since the MuJoCo plant) and its actuator (recorded since the
    # actuator model: None, off, in every run here) are not part of the run
    s = {k: v for k, v in r.summary().items() if k not in ("plant", "actuator")}
    return {"t": _h(r.t), "z": _h(r.z), "u": _h(r.u), "estimates": _h(r.estimates), "faces": _h(r.faces),
            "combinations": _hs(r.combinations), "summary": _hs(sorted(s.items())),
            "n": int(r.t.size), "held": bool(r.mode_sequence_held), "final_error": repr(float(r.final_error_m))}


def digests() -> dict[str, Any]:
    from nonprehensile.control.execute import execute
    from nonprehensile.control.robustness import robustness, run_world
    from nonprehensile.control.sensors import Camera
    try:
        from nonprehensile.planning.hybrid.planner import plan_hybrid
    except ImportError:  # a tree from before planning/ was split by level
        from nonprehensile.planning.hybrid import plan_hybrid  # type: ignore[no-redef]
    try:
        from nonprehensile.planning.registry import plan as rrt_plan
    except ImportError:  # a tree from before the planner registry (compared against)
        from nonprehensile.planning.rrt import plan as rrt_plan

    out: dict[str, Any] = {}
    multi = plan_hybrid("grasp-roll-8.3", seed=0)
    single = rrt_plan("grasp-8.2", seed=0)
    out["plan/grasp-roll-8.3/0"] = _plan_digest(multi)
    out["plan/grasp-8.2/0"] = _plan_digest(single)
    for k in range(3):
        world, cam_seed = run_world(multi.params, 0, k)
        out[f"multi/closed/run{k}"] = _result_digest(execute(multi, world=world, camera=Camera(), seed=cam_seed))
        print(f"  multi closed run {k}", file=sys.stderr)
    out["multi/open"] = _result_digest(execute(multi, feedback=False, camera=None))
    world, cam_seed = run_world(multi.params, 0, 0)
    out["multi/open/run0-camera"] = _result_digest(execute(multi, world=world, feedback=False, seed=cam_seed))
    out["multi/true-state"] = _result_digest(execute(multi, camera=None))
    world, cam_seed = run_world(single.params, 0, 0)
    out["single/closed/run0"] = _result_digest(execute(single, world=world, camera=Camera(), seed=cam_seed))
    print("  single", file=sys.stderr)
    rob = robustness(multi, runs=5, seed=0)
    out["robustness/grasp-roll-8.3/5"] = {"successes": int(rob.successes),
                                          "outcomes": _hs([sorted(o.to_json_dict().items()) for o in rob.outcomes])}
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--write", metavar="FILE", help="record the digests to FILE")
    g.add_argument("--check", metavar="FILE", help="compare with FILE; exit 1 on any difference")
    a = ap.parse_args(argv)
    d = digests()
    if a.write:
        with open(a.write, "w", encoding="utf-8") as f:
            json.dump(d, f, indent=1, sort_keys=True)
        print(f"wrote {a.write}")
    if a.check:
        with open(a.check, encoding="utf-8") as f:
            ref = json.load(f)
        bad = [k for k in sorted(set(ref) | set(d)) if ref.get(k) != d.get(k)]
        for k in bad:
            print(f"DIFFERS {k}: {ref.get(k)} -> {d.get(k)}")
        if bad:
            if any(k.startswith("plan/") for k in bad):
                print("note: a plan differs (a planner change, not control's)")
            return 1
        print(f"identical: {len(d)} entries")
        return 0
    if not a.write:
        print(json.dumps(d, indent=1, sort_keys=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
