"""``nonprehensile demo``: the main job on embedded defaults."""

from __future__ import annotations

import argparse
from typing import Any

from nonprehensile.bouncing_ball import ground_ball_closed_form, impact_times, simulate_ground_ball

__all__ = ["register"]


def _run(args: argparse.Namespace) -> int:
    h, lam, g, n = 0.5, 0.8, 9.81, 10
    sol = simulate_ground_ball(h, lam, g, n)
    cf = ground_ball_closed_form(h, lam, g, n)
    times = impact_times(sol)
    err = max(abs(a - b) for a, b in zip(times, cf.impact_times))
    print("nonprehensile demo — the hybrid core on the bouncing ball of chapter 2")
    print(f"  drop from {h} m, restitution {lam}: {len(sol.jumps)} impacts, termination: {sol.termination}")
    print("  first impacts (s): " + ", ".join(f"{t:.7f}" for t in times[:3]))
    print(f"  max |error| against the closed form: {err:.1e} s; Zeno time t_inf = {cf.zeno_time:.6f} s")
    return 0


def register(sub: Any) -> None:
    p = sub.add_parser("demo", help="run the demonstration on embedded defaults")
    p.set_defaults(func=_run)
