"""Planner benchmark: grasp tree nodes/s, the other modes' nodes/s, grasp-8.2 over seeds, and
OMPL's control RRT.

Run: ``.venv/bin/python benchmarks/bench_planner.py [--seeds 20] [--ompl-seeds 5] [--ompl-time 20]``.
Writes ``benchmarks/results/bench_planner.json``.

``--quick`` measures only the growth rates the redesign must keep (grasp, default nearest
neighbours, RRT and RG-RRT at 10,000 and 50,000 nodes; every other built-in mode task at
``--mode-nodes``), best of 3 each.  ``--src DIR`` runs against another checkout's ``src``
(e.g. an exported older commit), so two versions are measured by the same script on the same
machine: ``git archive 441f39a src | tar -x -C /tmp/old`` then ``--src /tmp/old/src``.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

if "--src" in sys.argv:  # before the package is imported: measure another checkout
    sys.path.insert(0, sys.argv[sys.argv.index("--src") + 1])

import numpy as np

from nonprehensile.planning.search.problem import GoalRegion, PlanningProblem
from nonprehensile.planning.palm.rrt import RRTPlanner

try:
    from nonprehensile.planning.registry import plan
except ImportError:  # a tree from before the planner registry (compared against)
    from nonprehensile.planning.rrt import plan
from nonprehensile.planning.tasks.single_mode import load_task

#: the built-in tasks of the modes other than grasp
MODE_TASKS = ("roll-balance", "slide-5cm", "slide-roll", "flight-catch")


def nodes_per_second(n: int, rg: bool, nearest: str, repeats: int = 3, task_name: str = "grasp-8.2") -> float:
    """Tree growth rate on a task's space, goal unreachable (runs to the cap).

    The best of ``repeats`` runs: a throughput on a shared machine is its least-disturbed run.
    (The tiny goal box is the one spelling of "grow to the cap" that every version of the
    planner accepts, so old and new checkouts are measured alike.)
    """
    task = load_task(task_name)
    problem, prop = task.build()
    problem = PlanningProblem(problem.space, problem.start, GoalRegion(problem.goal.goal, np.full(6, 1e-300)),
                              problem.start_z)
    RRTPlanner(problem, prop, rg=rg, max_samples=200, seed=0, nearest=nearest, keep_tree=False).solve()  # warm
    best = 0.0
    for _ in range(repeats):
        r = RRTPlanner(problem, prop, rg=rg, max_samples=n, seed=0, nearest=nearest, keep_tree=False).solve()
        best = max(best, r.samples / r.time_s)
    return best


def ompl_grasp_82(seed: int, time_limit: float) -> dict:
    """grasp-8.2 with OMPL's control RRT: same dynamics (exact grasp step), same admissible inputs
    (controls = the 4 cone coefficients in [0, coef]), a Python propagator."""
    from ompl import base as ob
    from ompl import control as oc
    from ompl import util as ou

    task = load_task("grasp-8.2")
    problem, prop = task.build()
    sp = problem.space
    space = ob.RealVectorStateSpace(6)
    b = ob.RealVectorBounds(6)
    for i in range(6):
        b.setLow(i, float(sp.low[i]))
        b.setHigh(i, float(sp.high[i]))
    space.setBounds(b)
    cspace = oc.RealVectorControlSpace(space, 4)
    cb = ob.RealVectorBounds(4)
    cb.setLow(0.0)
    cb.setHigh(float(prop.coef))
    cspace.setBounds(cb)
    ss = oc.SimpleSetup(cspace)
    cone = prop.cone()
    calls = [0]
    valid_props = [0]

    def propagate(start, control, duration, result):
        calls[0] += 1
        s = np.array([start[i] for i in range(6)])
        k = np.array([control[i] for i in range(4)])
        u = prop.wrench_to_input(s, k @ cone)
        new, ok = prop.step(s, u)
        if not ok:
            new = np.full(6, np.nan)  # rejected by the validity checker
        elif sp.contains(new):
            valid_props[0] += 1
        for i in range(6):
            result[i] = float(new[i])

    def valid(state):
        v = [state[i] for i in range(6)]
        return bool(np.all(np.isfinite(v))) and bool(sp.contains(np.array(v)))

    ss.setStatePropagator(propagate)
    ss.setStateValidityChecker(valid)
    si = ss.getSpaceInformation()
    si.setPropagationStepSize(float(prop.dt))
    si.setMinMaxControlDuration(1, 1)
    start = space.allocState()
    goal = space.allocState()
    for i in range(6):
        start[i] = float(problem.start[i])
        goal[i] = float(problem.goal.goal[i])
    g_ref, tol = problem.goal.goal.copy(), problem.goal.tolerance.copy()

    class BoxGoal(ob.GoalState):
        """Our goal region in OMPL: the goal state (sampled by the goal bias, as ours is) and
        the same tolerance box: distance ≤ 0 exactly inside it."""

        def distanceGoal(self, state):  # noqa: N802 - OMPL's name
            v = np.array([state[i] for i in range(6)])
            return max(float(np.max(np.abs(v - g_ref) / tol)) - 1.0, 0.0)

    box = BoxGoal(si)
    box.setState(goal)
    box.setThreshold(0.0)
    ss.setStartState(start)
    ss.setGoal(box)
    planner = oc.RRT(si)
    planner.setGoalBias(task.goal_bias)
    ss.setPlanner(planner)
    t0 = time.perf_counter()
    solved = ss.solve(time_limit)
    el = time.perf_counter() - t0
    # control RRT adds one node per valid propagation (PlannerData has no Python constructor
    # in ompl 2.0's bindings), so the tree size is the count of valid propagations
    return {"seed": seed, "solved": bool(ss.haveExactSolutionPath()), "time_s": el,
            "samples": int(valid_props[0]) + 1, "propagations": calls[0], "status": str(solved)}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--ompl-seeds", type=int, default=5)
    ap.add_argument("--ompl-time", type=float, default=20.0)
    ap.add_argument("--seed-ompl", type=int, default=1)
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "bench_planner.json"))
    ap.add_argument("--quick", action="store_true", help="only the growth rates (see the module docstring)")
    ap.add_argument("--mode-nodes", type=int, default=3000)
    ap.add_argument("--src", default=None, help="the src directory of another checkout to measure")
    a = ap.parse_args()
    out: dict = {"machine": platform.processor() or platform.machine(), "python": platform.python_version(),
                 "src": a.src or "this checkout"}
    if a.quick:
        quick = {}
        for n in (10_000, 50_000):
            for rg in (False, True):
                key = f"grasp_{'rg-rrt' if rg else 'rrt'}_{n}"
                quick[key] = nodes_per_second(n, rg, "grid")
                print(f"nodes/s {key}: {quick[key]:.0f}", flush=True)
        for t in MODE_TASKS:
            for rg in (False, True):
                key = f"{t}_{'rg-rrt' if rg else 'rrt'}_{a.mode_nodes}"
                quick[key] = nodes_per_second(a.mode_nodes, rg, "grid", task_name=t)
                print(f"nodes/s {key}: {quick[key]:.0f}", flush=True)
        out["nodes_per_s"] = quick
        Path(a.out).write_text(json.dumps(out, indent=2) + "\n")
        print("wrote", a.out)
        return
    rates = {}
    for n in (10_000, 50_000, 100_000):
        for rg in (False, True):
            for nearest in ("grid", "brute", "kdtree"):
                key = f"{'rg-rrt' if rg else 'rrt'}_{nearest}_{n}"
                rates[key] = nodes_per_second(n, rg, nearest)
                print(f"nodes/s {key}: {rates[key]:.0f}", flush=True)
    out["grasp_nodes_per_s"] = rates
    for n in (10_000, 50_000, 100_000):
        for p in ("rrt", "rg-rrt"):
            g, b = rates[f"{p}_grid_{n}"], rates[f"{p}_brute_{n}"]
            print(f"ratio grid/scan {p} {n}: {g / b:.2f}", flush=True)
    runs = []
    for s in range(a.seeds):
        r = plan("grasp-8.2", seed=s, keep_tree=False)
        runs.append({"seed": s, "solved": r.solved, "samples": r.samples, "time_s": r.time_s})
        print(runs[-1], flush=True)
    out["grasp_82"] = {"runs": runs, "solved": sum(r["solved"] for r in runs),
                       "median_samples": float(np.median([r["samples"] for r in runs])),
                       "median_time_s": float(np.median([r["time_s"] for r in runs]))}
    try:
        from ompl import util as ou

        ou.RNG.setSeed(a.seed_ompl)  # OMPL allows one seed per process, before any sampling
        om = [ompl_grasp_82(s, a.ompl_time) for s in range(a.ompl_seeds)]
        for r in om:
            print("ompl", r, flush=True)
        rate_ompl = sum(r["samples"] for r in om) / sum(r["time_s"] for r in om)
        ours = [r for r in runs[: a.ompl_seeds]]
        rate_ours = sum(r["samples"] for r in ours) / sum(r["time_s"] for r in ours)
        out["ompl_control_rrt"] = {"runs": om, "solved": sum(r["solved"] for r in om),
                                   "nodes_per_s": rate_ompl, "ours_nodes_per_s_same_seeds": rate_ours,
                                   "speed_ratio_ours_over_ompl": rate_ours / rate_ompl,
                                   "median_time_s": float(np.median([r["time_s"] for r in om]))}
        print(json.dumps({k: v for k, v in out["ompl_control_rrt"].items() if k != "runs"}), flush=True)
        print(f"ratio ours/OMPL nodes per second: {rate_ours / rate_ompl:.1f}; OMPL solved "
              f"{out['ompl_control_rrt']['solved']}/{len(om)} in {a.ompl_time:g} s each, ours "
              f"{out['grasp_82']['solved']}/{len(runs)} (median {out['grasp_82']['median_time_s']:.2f} s)",
              flush=True)
    except Exception as exc:  # noqa: BLE001 - report, don't lose the other figures
        out["ompl_control_rrt"] = {"error": f"{type(exc).__name__}: {exc}"}
        print("ompl failed:", exc)
    Path(a.out).write_text(json.dumps(out, indent=2) + "\n")
    print("wrote", a.out)


if __name__ == "__main__":
    main()
