"""``nonprehensile demo``: the main job on embedded defaults.

Four steps, each standing on the one before: the hybrid core on the chapter-2 bouncing ball,
the palm–object model through a tip-over with impacts, the contact-mode planner on the
thesis's grasp task 8.2 with its plan replayed open loop in the forward simulator, and the
two-level hybrid planner on task 8.3 (grasp, then roll to the balance), replayed through its
jump. Pictures go
to ``--out-dir`` (default ``demo-output/``).

Every compiled (Numba) kernel the demo uses — the simulator's, which the replay also runs, and
the planner's — is compiled or loaded from the cache first and that time is printed on its
own line, so that no timing below includes compilation.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from nonprehensile.cli.common import CLIError, save_figure_atomic, seed_int

__all__ = ["register"]


def _run(args: argparse.Namespace) -> int:
    if not args.out_dir.strip():
        raise CLIError("--out-dir: expected a folder, got an empty name")
    out = Path(args.out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CLIError(f"--out-dir: cannot create {out} ({exc.strerror})") from None
    print("nonprehensile demo")

    # 0. Compile (or load from Numba's on-disk cache) every kernel used below, timed apart.
    from nonprehensile.bouncing_ball import ground_ball_closed_form, impact_times, simulate_ground_ball
    from nonprehensile.model.scenarios import load_scenario
    from nonprehensile.model.simulator import simulate
    from nonprehensile.planning.replay import replay
    from nonprehensile.planning.rrt import plan
    from nonprehensile.planning.tasks import load_task

    sc = load_scenario("tip-over")
    p = sc.model_params
    task = load_task("grasp-8.2")
    t0 = time.perf_counter()
    simulate(p, sc.initial_state(), sc.palm_input, sc.duration)  # flow segments, guards, impacts
    sim_compile = time.perf_counter() - t0
    tiny = plan(task, planner="rg-rrt", seed=args.seed, max_samples=50, keep_tree=False)
    plan_compile = tiny.compile_time_s  # the planner times its own kernel's compilation
    t0 = time.perf_counter()
    replay(tiny)  # the replay's simulator path (piecewise-constant inputs, FF)
    replay_compile = time.perf_counter() - t0
    from nonprehensile.planning.hybrid import plan_hybrid

    t0 = time.perf_counter()
    plan_hybrid("grasp-roll-8.3", seed=args.seed)  # the roll planner's kernels, the sequence planner's graph
    hybrid_compile = time.perf_counter() - t0
    print(f"0. compiled kernels (or loaded them from Numba's cache), kept out of every timing below: "
          f"simulator {sim_compile:.2f} s, planner {plan_compile:.2f} s, replay {replay_compile:.2f} s, "
          f"hybrid planner {hybrid_compile:.2f} s")

    # 1. The hybrid core on the bouncing ball (closed form known).
    h, lam, g, n = 0.5, 0.8, 9.81, 10
    sol = simulate_ground_ball(h, lam, g, n)
    cf = ground_ball_closed_form(h, lam, g, n)
    times = impact_times(sol)
    err = max(abs(a - b) for a, b in zip(times, cf.impact_times))
    print(f"1. hybrid core, bouncing ball (h = {h} m, λ = {lam}): {len(sol.jumps)} impacts, first at "
          + ", ".join(f"{t:.7f}" for t in times[:3]) + f" s; |error| vs closed form ≤ {err:.1e} s")

    # 2. The palm–object model: tip-over, rocking impacts, back to grasp.
    from nonprehensile.viz.trajectory import plot_trajectory

    wall = float("inf")
    for _ in range(5):  # best of five: the machine's own noise is not the simulator's
        t0 = time.perf_counter()
        traj = simulate(p, sc.initial_state(), sc.palm_input, sc.duration)
        wall = min(wall, time.perf_counter() - t0)
    impacts = sum(e.impact for e in traj.events)
    first = traj.events[0]
    print(f"2. palm–object model, tip-over: {first.source} → {first.target} at t = {first.t:.3f} s "
          f"({first.guard}), {impacts} plastic impacts, final {traj.final_combination}; "
          f"{sc.duration:g} s simulated in {wall * 1e3:.2f} ms, best of 5 ({sc.duration / wall:,.0f}× real time)")
    dense = simulate(p, sc.initial_state(), sc.palm_input, sc.duration, sample_dt=sc.duration / 400)
    save_figure_atomic(plot_trajectory(dense, p, title="tip-over"), out / "tip-over.png")

    # 3. The contact-mode planner on the thesis's grasp task 8.2, replayed open loop.
    from nonprehensile.viz.tree import plot_tree

    result = plan(task, planner="rg-rrt", seed=args.seed)
    status = "solved" if result.status else str(result.status.value)
    print(f"3. RG-RRT on grasp-8.2 (seed {args.seed}): {status} with {result.samples} samples in "
          f"{result.time_s:.2f} s (planning only; compilation {result.compile_time_s:.2f} s), goal distance "
          f"{result.goal_distance:.3f}, {len(result.path.times) - 1} steps of {task.dt} s")
    if result.status:
        rep = replay(result)
        print(f"   open-loop replay in the forward simulator: max object deviation "
              f"{rep.max_object_deviation_m:.1e} m, " + ("plan reproduced" if rep.ok else f"DIVERGED: {rep.reason}"))
    save_figure_atomic(plot_tree(result), out / "grasp-8.2-tree.png")

    # 4. The two-level hybrid planner on the thesis's task 8.3: grasp, then roll to the balance.
    import json

    from nonprehensile.output import to_jsonable, write_text
    from nonprehensile.viz.hybrid_plan import plot_hybrid_plan

    hybrid = plan_hybrid("grasp-roll-8.3", seed=args.seed)
    if hybrid.status:
        jump = hybrid.jumps[0]
        rep = hybrid.replay
        peaks = hybrid.palm_motion()
        print(f"4. two-level planner on grasp-roll-8.3 (seed {args.seed}): {' -> '.join(hybrid.sequence)} in "
              f"{hybrid.time_s:.2f} s (planning only; compilation {hybrid.compile_time_s:.2f} s), {hybrid.samples} "
              f"samples; {jump.source} -> {jump.target} at t = {jump.t:.2f} s ({jump.guard}), balanced at "
              f"t = {hybrid.duration:.2f} s")
        print(f"   open-loop replay: {'same jumps' if rep.jumps_match else 'OTHER JUMPS'}, max object deviation "
              f"{rep.max_object_deviation_m:.1e} m; palm peaks {peaks['peak_speed_m_s']:.2f} m/s, "
              f"{peaks['peak_accel_m_s2']:.1f} m/s^2, {peaks['peak_angular_accel_rad_s2']:.0f} rad/s^2")
    else:
        print(f"4. two-level planner on grasp-roll-8.3 (seed {args.seed}): {hybrid.status.value} ({hybrid.message})")
    write_text(out / "grasp-roll-8.3-plan.json", json.dumps(to_jsonable(hybrid.to_json_dict()), indent=1) + "\n",
               option="--out-dir")
    save_figure_atomic(plot_hybrid_plan(hybrid), out / "grasp-roll-8.3.png")
    print(f"pictures: {out / 'tip-over.png'}, {out / 'grasp-8.2-tree.png'}, {out / 'grasp-roll-8.3.png'}; "
          f"plan: {out / 'grasp-roll-8.3-plan.json'}")
    return 0


def register(sub: Any) -> None:
    p = sub.add_parser("demo", help="run the demonstration on embedded defaults",
                       description="Bouncing ball, tip-over simulation, a grasp plan and a grasp-then-roll plan, "
                                   "with pictures.")
    p.add_argument("--out-dir", default="demo-output", help="folder for the pictures (default demo-output/)")
    p.add_argument("--seed", type=seed_int, default=0, help="planner seed, 0 <= seed < 2**63 (default 0)")
    p.set_defaults(func=_run)
