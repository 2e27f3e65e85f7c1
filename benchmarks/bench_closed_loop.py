"""Closed-loop execution under noise and parameter error: issue 10's must-show figures.

(a) ``grasp-roll-8.3`` (``plan_hybrid``, ``--plan-seed``) executed closed loop with the default
    camera (1 mm / 1°, 250 Hz, one frame late) in worlds drawn by ``draw_world`` (μ ± 20 %,
    m ± 10 %, uniform, generator ``default_rng([plan seed, run])``): balanced on the corner for
    at least 2 s after the transition; the open loop (``feedback=False``) on the same draws.
    The plans of ``--other-seeds`` are run the same way with ``--other-runs`` draws each.
(b) a ``slide-5cm`` plan (``planning.registry.plan``, ``--plan-seed``) held by its controller
    (``SlideTracking``: the contact forces set, the place along the palm tracked; the slide's
    model-based estimator) under the same noise and draws: it ends within 5 mm of its planned
    end (the block's place on the palm at the plan's end); open loop on the same draws, and
    the TVLQR along the planned palm motion (``slide_control="tvlqr"``) for comparison.
(c) the same slide plan with feedback under μ ± 5 % (m exact): it keeps its combination
    throughout (also open loop, the TVLQR, and with the controller reading the true state).

Per run: the draws, the outcome (mode sequence, whether it was held, balance time, final
error, the palm's drift and speed at the end).  Prints the rates and writes
``benchmarks/results/closed_loop.json``.

    python benchmarks/bench_closed_loop.py [--runs 100] [--plan-seed 0] [--other-seeds 1,2,3,4]
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def _run_row(run, world, r: int, plan_end_palm) -> dict:
    zf = run.z[-1]
    return {
        "run": r, "mu": world.mu, "m": world.m,
        "mode_sequence": list(run.mode_sequence), "mode_sequence_held": run.mode_sequence_held,
        "balance_time_s": run.balance_time_s, "transition_time_s": None if math.isnan(run.transition_time_s)
        else run.transition_time_s, "fell": run.fell, "t_end_s": float(run.t[-1]),
        "final_error_m": run.final_error_m, "max_tracking_error_m": run.max_tracking_error_m,
        "palm_drift_m": float(np.hypot(*(zf[6:8] - plan_end_palm))), "palm_speed_end_m_s": float(np.hypot(*zf[9:11])),
        "palm_rate_end_rad_s": float(zf[11]), "palm_rate_max_rad_s": float(np.max(np.abs(run.z[:, 11]))),
    }


def _roll_study(plan_seed: int, runs: int, open_loop: bool, log) -> dict:
    from nonprehensile.control.controllers import plan_controller
    from nonprehensile.control.execute import draw_world, execute
    from nonprehensile.planning.hybrid.planner import plan_hybrid

    t0 = time.perf_counter()
    plan = plan_hybrid("grasp-roll-8.3", seed=plan_seed)
    t_plan = time.perf_counter() - t0
    if not getattr(plan, "segments", None):
        # the planner's wall-clock budget: under load a plan may come back without segments
        raise SystemExit(f"grasp-roll-8.3 seed {plan_seed}: no plan ({getattr(plan, 'status', plan)!r}); rerun on a quieter machine")
    end_palm = np.asarray(plan.segments[-1].path.palm)[-1, :2]
    ctrl = plan_controller(plan)
    closed, opened = [], []
    for r in range(runs):
        world = draw_world(plan.params, np.random.default_rng([plan_seed, r]))
        run = execute(plan, world=world, seed=r, controller=ctrl)
        closed.append(_run_row(run, world, r, end_palm))
        if open_loop:
            run = execute(plan, world=world, seed=r, feedback=False)
            opened.append(_run_row(run, world, r, end_palm))
        log(f"roll seed {plan_seed} run {r}: mu {world.mu:.3f} balanced {closed[-1]['balance_time_s']:.2f} s"
            + (f" (open loop {opened[-1]['balance_time_s']:.2f} s)" if open_loop else ""))
    ok = sum(row["balance_time_s"] >= 2.0 for row in closed)
    from nonprehensile.model.layout import TH_M, THD_M, XD_M, YD_M

    zf = np.asarray(plan.segments[-1].path.z)[-1]
    # where the plan leaves the palm (the balance tail starts from there)
    plan_end = {"t_s": float(plan.segments[-1].path.times[-1]), "theta_m_rad": float(zf[TH_M]),
                "thetad_m_rad_s": float(zf[THD_M]), "palm_speed_m_s": float(np.hypot(zf[XD_M], zf[YD_M]))}
    out = {"plan_seed": plan_seed, "plan_time_s": t_plan, "plan_end": plan_end, "runs": runs,
           "closed_loop_balanced_2s": ok, "closed_loop": closed}
    if open_loop:
        out["open_loop_balanced_2s"] = sum(row["balance_time_s"] >= 2.0 for row in opened)
        out["open_loop"] = opened
    return out


def _slide_study(plan_seed: int, runs: int, log) -> dict:
    from nonprehensile.control.controllers import plan_controller
    from nonprehensile.control.execute import draw_world, execute
    from nonprehensile.planning.registry import plan as rrt_plan

    plan = rrt_plan("slide-5cm", seed=plan_seed)
    end_palm = np.asarray(plan.path.palm)[-1, :2]
    ctrl = plan_controller(plan)
    tvlqr = plan_controller(plan, slide_control="tvlqr")
    out: dict = {"plan_seed": plan_seed, "runs": runs, "combination": str(plan.path.combinations[0]),
                 "plan_palm_rate_range_rad_s": [float(np.min(plan.path.z[:, 11])), float(np.max(plan.path.z[:, 11]))],
                 "plan_samples": int(plan.samples), "plan_duration_s": float(plan.path.times[-1])}
    from nonprehensile.control.sensors import Camera

    # the "exact_state" studies: the same draws with the controller reading the true state (no
    # camera), which tells the camera's part from the model error's
    for key, mu_error, m_error, open_loop, camera, c in (("noise_mu20_m10", 0.2, 0.1, True, Camera(), ctrl),
                                                         ("mu5", 0.05, 0.0, True, Camera(), ctrl),
                                                         ("noise_mu20_m10_tvlqr", 0.2, 0.1, False, Camera(), tvlqr),
                                                         ("mu5_tvlqr", 0.05, 0.0, False, Camera(), tvlqr),
                                                         ("mu5_exact_state", 0.05, 0.0, False, None, ctrl),
                                                         ("noise_mu20_m10_exact_state", 0.2, 0.1, False, None, ctrl)):
        closed, opened = [], []
        for r in range(runs):
            world = draw_world(plan.params, np.random.default_rng([plan_seed, r]), mu_error=mu_error, m_error=m_error)
            run = execute(plan, world=world, seed=r, controller=c, hold_s=0.0, camera=camera)
            closed.append(_run_row(run, world, r, end_palm))
            if open_loop:
                run = execute(plan, world=world, seed=r, feedback=False, hold_s=0.0)
                opened.append(_run_row(run, world, r, end_palm))
            log(f"slide {key} run {r}: mu {world.mu:.3f} final error {closed[-1]['final_error_m'] * 1e3:.1f} mm "
                f"held {closed[-1]['mode_sequence_held']}")
        study = {"mu_error": mu_error, "m_error": m_error, "camera": camera is not None,
                 "closed_loop_within_5mm": sum(row["final_error_m"] < 5e-3 and row["t_end_s"] >= plan.path.times[-1] - 1e-9
                                               for row in closed),
                 "closed_loop_held": sum(row["mode_sequence_held"] for row in closed), "closed_loop": closed}
        if open_loop:
            study["open_loop_within_5mm"] = sum(row["final_error_m"] < 5e-3 and row["t_end_s"] >= plan.path.times[-1] - 1e-9
                                                for row in opened)
            study["open_loop_held"] = sum(row["mode_sequence_held"] for row in opened)
            study["open_loop"] = opened
        out[key] = study
    return out


def _slide_other_seed(plan_seed: int, runs: int) -> dict:
    """Another slide-5cm plan seed: (b)'s and (c)'s draws with the default controller and camera."""
    from nonprehensile.control.execute import draw_world, execute
    from nonprehensile.planning.registry import plan as rrt_plan

    plan = rrt_plan("slide-5cm", seed=plan_seed)
    out = {"plan_seed": plan_seed, "runs": runs, "plan_duration_s": float(plan.path.times[-1])}
    for key, mu_error, m_error in (("noise_mu20_m10", 0.2, 0.1), ("mu5", 0.05, 0.0)):
        rows = []
        for r in range(runs):
            world = draw_world(plan.params, np.random.default_rng([plan_seed, r]), mu_error=mu_error, m_error=m_error)
            run = execute(plan, world=world, seed=r, hold_s=0.0)
            rows.append(run.mode_sequence_held and run.final_error_m < 5e-3)
        out[key + "_held_within_5mm"] = int(sum(rows))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--plan-seed", type=int, default=0)
    ap.add_argument("--other-seeds", default="1,2,3,4", help="grasp-roll-8.3 plan seeds also checked ('' for none)")
    ap.add_argument("--other-runs", type=int, default=5)
    ap.add_argument("--other-slide-seeds", default="1,2,3", help="slide-5cm plan seeds also checked ('' for none)")
    ap.add_argument("--other-slide-runs", type=int, default=10)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "closed_loop.json"))
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args()
    if a.runs < 1 or a.other_runs < 0:
        raise SystemExit("--runs must be >= 1 and --other-runs >= 0")
    log = (lambda s: None) if a.quiet else (lambda s: print(s, flush=True))
    t0 = time.perf_counter()
    roll = _roll_study(a.plan_seed, a.runs, True, log)
    others = [_roll_study(int(s), a.other_runs, False, log) for s in a.other_seeds.split(",") if s.strip()] \
        if a.other_runs else []
    slide = _slide_study(a.plan_seed, a.runs, log)
    slide["other_seeds"] = [_slide_other_seed(int(s), a.other_slide_runs) for s in a.other_slide_seeds.split(",")
                            if s.strip()] if a.other_slide_runs else []
    res = {"machine": platform.platform(), "python": platform.python_version(), "wall_s": time.perf_counter() - t0,
           "grasp_roll_8_3": roll, "grasp_roll_8_3_other_seeds": others, "slide_5cm": slide}
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(res, indent=1, default=lambda o: o.item() if hasattr(o, "item") else str(o)))
    n = a.runs
    print(f"(a) grasp-roll-8.3 seed {a.plan_seed}: balanced >= 2 s after the transition, closed loop "
          f"{roll['closed_loop_balanced_2s']}/{n}, open loop {roll['open_loop_balanced_2s']}/{n} (target >= 95/100); "
          f"the plan leaves the palm at {roll['plan_end']['theta_m_rad']:.2f} rad, {roll['plan_end']['thetad_m_rad_s']:.2f} rad/s")
    for o in others:
        print(f"    seed {o['plan_seed']}: closed loop {o['closed_loop_balanced_2s']}/{o['runs']}")
    s20, s5 = slide["noise_mu20_m10"], slide["mu5"]
    print(f"(b) slide-5cm seed {a.plan_seed}: within 5 mm of its planned end, closed loop {s20['closed_loop_within_5mm']}/{n}, "
          f"open loop {s20['open_loop_within_5mm']}/{n}, TVLQR {slide['noise_mu20_m10_tvlqr']['closed_loop_within_5mm']}/{n}; "
          f"with the true state "
          f"{slide['noise_mu20_m10_exact_state']['closed_loop_within_5mm']}/{n} (target >= 90/100)")
    print(f"(c) slide-5cm with feedback under mu +-5 %: kept {slide['combination']} throughout in {s5['closed_loop_held']}/{n} "
          f"(open loop {s5['open_loop_held']}/{n}, TVLQR {slide['mu5_tvlqr']['closed_loop_held']}/{n}; "
          f"with the true state instead of the camera "
          f"{slide['mu5_exact_state']['closed_loop_held']}/{n})")
    for o in slide["other_seeds"]:
        print(f"    slide seed {o['plan_seed']}: within 5 mm (mu +-20 %, m +-10 %) {o['noise_mu20_m10_held_within_5mm']}/{o['runs']}, "
              f"(mu +-5 %) {o['mu5_held_within_5mm']}/{o['runs']}")
    print(f"wrote {a.out} ({res['wall_s']:.0f} s)")


if __name__ == "__main__":
    main()
