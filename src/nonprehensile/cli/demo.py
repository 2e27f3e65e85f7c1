"""``nonprehensile demo``: the thesis's whole job on embedded defaults.

Six steps, each standing on the one before: the hybrid core on the chapter-2 bouncing ball,
the palm–object model through a tip-over with impacts, the contact-mode planner on the
thesis's grasp task 8.2 with its plan replayed open loop in the forward simulator, the
two-level hybrid planner on task 8.3 (grasp, then roll to the balance) replayed through its
jump, that plan executed closed loop with the default camera (250 Hz, 1 mm / 1°, one frame
late) in a world whose μ and m are drawn (±20 %, ±10 %; the draw of ``execute PLAN --seed S
--run 0``), and the 3R arm's joint trajectory for the plan. Pictures, the plan, the joint
trajectory (CSV and JSON) and a summary (JSON) go to ``--out`` (default ``demo-output/``).

Every compiled (Numba) kernel the demo uses — the simulator's, which the replay and the
closed loop also run, and the planner's — is compiled or loaded from the cache first and that
time is printed on its own line, so that no timing below includes compilation; the last line
gives the time of steps 1–6.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path
from typing import Any

from nonprehensile.cli.common import EXIT_NOT_SOLVED, CLIError, save_figure_atomic, seed_int

__all__ = ["register"]


def _run(args: argparse.Namespace) -> int:
    from nonprehensile.output import output_folder

    if not args.out_dir.strip():
        raise CLIError("--out/--out-dir: expected a folder, got an empty name")
    out = Path(args.out_dir)
    # made now, written as the steps go; removed with what it holds when a step fails (a full disk)
    with output_folder(out, "--out/--out-dir", staged=False):
        return _steps(args, out)


def _steps(args: argparse.Namespace, out: Path) -> int:
    print("nonprehensile demo")

    # 0. Compile (or load from Numba's on-disk cache) every kernel used below, timed apart.
    from nonprehensile.bouncing_ball import ground_ball_closed_form, impact_times, simulate_ground_ball
    from nonprehensile.model.scenarios import load_scenario
    from nonprehensile.model.simulator import simulate
    from nonprehensile.planning.registry import plan
    from nonprehensile.planning.replay import replay
    from nonprehensile.planning.tasks.single_mode import load_task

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
    from nonprehensile.planning.hybrid.planner import plan_hybrid

    t0 = time.perf_counter()
    plan_hybrid("grasp-roll-8.3", seed=args.seed)  # the roll planner's kernels, the sequence planner's graph
    hybrid_compile = time.perf_counter() - t0
    import numpy as np

    from nonprehensile.control.execute import closed_loop
    from nonprehensile.model.state import flat_rest_state

    t0 = time.perf_counter()
    closed_loop(p, flat_rest_state(p), lambda t, z: np.zeros(3), 0.003, combination="FF")  # the sampled loop's path
    loop_compile = time.perf_counter() - t0
    print(f"0. compiled kernels (or loaded them from Numba's cache), kept out of every timing below: "
          f"simulator {sim_compile:.2f} s, planner {plan_compile:.2f} s, replay {replay_compile:.2f} s, "
          f"hybrid planner {hybrid_compile:.2f} s, closed loop {loop_compile:.2f} s")
    t_start = time.perf_counter()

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
    from nonprehensile.planning.plan import as_plan
    from nonprehensile.planning.plan_file import plan_to_json_dict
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
    # the one plan format, as `plan --out` writes it (with the task's settings)
    plan_json = plan_to_json_dict(as_plan(hybrid))
    write_text(out / "grasp-roll-8.3-plan.json", json.dumps(to_jsonable(plan_json), indent=1) + "\n", option="--out")
    save_figure_atomic(plot_hybrid_plan(hybrid), out / "grasp-roll-8.3.png")
    files = [out / "tip-over.png", out / "grasp-8.2-tree.png", out / "grasp-roll-8.3.png", out / "grasp-roll-8.3-plan.json"]
    if not hybrid.status:
        print("files: " + ", ".join(str(f) for f in files))
        import sys

        sys.stderr.write(f"nonprehensile: grasp-roll-8.3 not solved with seed {args.seed}: nothing to execute\n")
        import matplotlib.pyplot as plt

        plt.close("all")
        return EXIT_NOT_SOLVED

    # 5. The plan executed closed loop: noisy late camera, a drawn world.
    from nonprehensile.cli.execute import plot_execution, why_not_held
    from nonprehensile.control.execute import execute
    from nonprehensile.control.robustness import run_world
    from nonprehensile.control.sensors import Camera
    from nonprehensile.model.layout import Q_M, X_M, Y_M

    camera = Camera()
    world, camera_seed = run_world(hybrid.params, args.seed, 0)  # mu ±20 %, m ±10 %, uniform
    t0 = time.perf_counter()
    run = execute(hybrid, world=world, camera=camera, seed=camera_seed)
    exec_wall = time.perf_counter() - t0
    held = "held" if run.mode_sequence_held else f"NOT held ({why_not_held(run)})"
    trans = "never" if math.isnan(run.transition_time_s) else f"{run.transition_time_s:.3f} s (planned {jump.t:.3f} s)"
    drift = float(np.hypot(*(run.z[-1, [X_M, Y_M]] - run.z[0, [X_M, Y_M]])))
    print(f"5. closed loop on that plan (1 kHz, camera {camera.rate_hz:g} Hz, {camera.sigma_position_m * 1e3:g} mm / "
          f"{math.degrees(camera.sigma_angle_rad):g} deg, one frame late), world mu {world.mu:.3f} "
          f"(x{world.mu / hybrid.params.mu:.3f}), m {world.m * 1e3:.1f} g (x{world.m / hybrid.params.m:.3f}) "
          f"drawn with seed {args.seed} (as `execute PLAN --seed {args.seed} --run 0`): "
          f"{' -> '.join(run.mode_sequence)}: {held}")
    print(f"   transition to FN at {trans}; balanced {run.balance_time_s:.2f} s after it"
          f"{' (then fell)' if run.fell else ' (to the end)'}; tracking error max "
          f"{run.max_tracking_error_m * 1e3:.2f} mm (grasp and roll), final {run.final_error_m * 1e3:.2f} mm / "
          f"{math.degrees(run.final_angle_error_rad):.2f} deg; the palm ends {drift:.2f} m from its start; "
          f"{run.t[-1]:.2f} s simulated in {exec_wall:.2f} s")
    save_figure_atomic(plot_execution(hybrid, run, title=f"grasp-roll-8.3 (seed {args.seed}): planned vs closed loop"),
                       out / "grasp-roll-8.3-execution.png")

    # 6. The 3R arm: the plan's joint trajectory, and whether the arm can follow it.
    from nonprehensile.arm import ArmParams, follow, reach_margin, write_csv
    from nonprehensile.arm import write_json as write_arm_json

    arm = ArmParams()
    report = follow(hybrid, arm)
    tr = report.trajectory
    qd = ", ".join(f"{v:.2f}" for v in report.peak_qd)
    qdd = ", ".join(f"{v:.0f}" for v in report.peak_qdd)
    print(f"6. 3R arm (two {arm.l1 * 100:g} cm links, the palm as link 3): {report.message if not report.ok else 'follows the plan'}"
          f" (elbow {tr.branch:+d}, {tr.n} samples); peak joint speeds {qd} rad/s, accelerations {qdd} rad/s^2")
    margin = np.asarray(reach_margin(arm, run.z[:, Q_M]))  # the executed palm pose (x_m, y_m, th_m) in W
    outside = np.flatnonzero(margin < 0)
    print("   the executed palm path " + ("stays within the arm's reach" if outside.size == 0 else
          f"leaves the arm's reach at t = {run.t[outside[0]]:.2f} s (the balance tail's palm drift)"))
    write_csv(tr, out / "grasp-roll-8.3-joints.csv", "--out")
    write_arm_json(report, out / "grasp-roll-8.3-joints.json", "--out", plan="grasp-roll-8.3", arm=arm.to_dict())

    total = time.perf_counter() - t_start
    summary = {
        "seed": args.seed, "sequence": list(hybrid.sequence), "planned_transition_time_s": jump.t,
        "planning_time_s": hybrid.time_s, **run.summary(),
        "world": {"mu": world.mu, "m": world.m, "mu_scale": world.mu / hybrid.params.mu,
                  "m_scale": world.m / hybrid.params.m, "camera_seed": camera_seed},
        "camera": {"rate_hz": camera.rate_hz, "sigma_position_m": camera.sigma_position_m,
                   "sigma_angle_rad": camera.sigma_angle_rad, "latency_frames": camera.latency_frames},
        "palm_drift_m": drift, "execution_wall_s": exec_wall,
        "arm": {"ok": report.ok, "message": report.message, "branch": tr.branch, "peak_qd": report.peak_qd.tolist(),
                "peak_qdd": report.peak_qdd.tolist(),
                "executed_palm_leaves_reach_at_s": float(run.t[outside[0]]) if outside.size else None},
        "steps_wall_s": total,
    }
    write_text(out / "summary.json", json.dumps(to_jsonable(summary), indent=1) + "\n", option="--out")
    files += [out / "grasp-roll-8.3-execution.png", out / "grasp-roll-8.3-joints.csv",
              out / "grasp-roll-8.3-joints.json", out / "summary.json"]
    print("files: " + ", ".join(str(f) for f in files))
    print(f"steps 1-6 took {total:.1f} s (compilation apart)")
    import matplotlib.pyplot as plt

    plt.close("all")  # pyplot keeps the demo's figures open otherwise (a process running it twice)
    return 0


def register(sub: Any) -> None:
    p = sub.add_parser("demo", help="run the demonstration on embedded defaults",
                       description="Bouncing ball, tip-over simulation, a grasp plan, a grasp-then-roll plan "
                                   "(grasp-roll-8.3) executed closed loop with camera noise in a drawn world, and "
                                   "its joint trajectory on the 3R arm; pictures, the plan, the joint trajectory "
                                   "(CSV, JSON) and summary.json in the output folder. Exit status 1 when "
                                   "grasp-roll-8.3 is not solved with the seed.")
    p.add_argument("--out", "--out-dir", dest="out_dir", default="demo-output",
                   help="folder for the outputs, created if missing (default demo-output/)")
    p.add_argument("--seed", type=seed_int, default=0, help="planner seed, 0 <= seed < 2**63 (default 0)")
    p.set_defaults(func=_run, compile_notice=True)  # the first-run notice even when stderr is no terminal
