"""``nonprehensile bouncing-ball``: the chapter-2 example on the hybrid core."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from nonprehensile.bouncing_ball import (
    apex_heights,
    ground_ball_closed_form,
    impact_times,
    simulate_ground_ball,
    simulate_palm_ball,
)
from nonprehensile.cli.common import (
    CLIError,
    check_output_path,
    finite_float,
    positive_float,
    positive_int,
    print_json,
    save_figure_atomic,
    unit_interval_open,
)
from nonprehensile.hybrid import HybridSolution, PiecewiseConstantInput

__all__ = ["register", "parse_palm_profile", "ball_report"]


def parse_palm_profile(text: str) -> PiecewiseConstantInput:
    """A palm acceleration profile: ``"t0:u0,t1:u1,..."`` or a JSON/CSV file of (t, u) rows.

    Each value holds from its time until the next one (piecewise constant).

    Examples
    --------
    >>> parse_palm_profile("0:0,0.1:-19.62,0.2:0").values.ravel().tolist()
    [0.0, -19.62, 0.0]
    """
    path = Path(text)
    rows: list[tuple[float, float]]
    try:
        if path.is_file():
            body = path.read_text()
            if path.suffix.lower() == ".json":
                data = json.loads(body)
                rows = [(float(r[0]), float(r[1])) for r in data]
            else:
                rows = [tuple(float(v) for v in line.replace(";", ",").split(",")[:2])  # type: ignore[misc]
                        for line in body.splitlines() if line.strip() and not line.startswith("#")]
        else:
            rows = []
            for item in text.split(","):
                t_s, u_s = item.split(":")
                rows.append((float(t_s), float(u_s)))
    except (ValueError, TypeError, IndexError, json.JSONDecodeError):
        raise CLIError(f"--palm-accel: cannot parse {text!r} (expected 't0:u0,t1:u1,...' or a file of t,u rows)") from None
    if not rows:
        raise CLIError("--palm-accel: empty profile")
    times = [r[0] for r in rows]
    values = [[r[1]] for r in rows]
    if not all(math.isfinite(v) for r in rows for v in r):
        raise CLIError("--palm-accel: values must be finite")
    if any(b <= a for a, b in zip(times, times[1:])):
        raise CLIError("--palm-accel: times must be strictly increasing")
    return PiecewiseConstantInput(times, values)


def _flight_apexes(solution: HybridSolution) -> list[float]:
    """Highest gap reached after each impact (palm form), from the dense samples."""
    out = []
    for jp in solution.jumps:
        if not jp.guard.startswith("impact"):
            continue
        sel = solution.j == jp.j + 1
        if np.any(sel):
            out.append(float(np.max(solution.x[sel, 0])))
    return out


def ball_report(args: argparse.Namespace) -> tuple[dict[str, Any], HybridSolution]:
    """Run the simulation the options describe and build the JSON report."""
    if args.palm_accel is None:
        sol = simulate_ground_ball(args.height, args.restitution, args.gravity, args.bounces,
                                   sample_dt=2e-3 if args.plot else None)
        cf = ground_ball_closed_form(args.height, args.restitution, args.gravity, args.bounces)
        times = impact_times(sol)
        report: dict[str, Any] = {
            "system": "ball over fixed ground",
            "impact_times": times,
            "apex_heights": apex_heights(sol, args.gravity),
            "jumps": len(sol.jumps),
            "termination": str(sol.termination),
            "final_time": sol.final_time,
            "closed_form": {
                "impact_times": list(cf.impact_times[: len(times)]),
                "apex_heights": list(cf.apex_heights[: len(times)]),
                "zeno_time": cf.zeno_time,
            },
            "max_impact_time_error": float(np.max(np.abs(np.subtract(times, cf.impact_times[: len(times)]))))
            if times else None,
        }
    else:
        profile = parse_palm_profile(args.palm_accel)
        horizon = args.duration
        sol = simulate_palm_ball(profile, horizon, height=args.height if args.height_given else 0.0,
                                 restitution=args.restitution, gravity=args.gravity,
                                 max_jumps=args.bounces + 1, sample_dt=1e-4)
        report = {
            "system": "ball on a palm (vertical acceleration input)",
            "impact_times": impact_times(sol),
            "apex_heights": _flight_apexes(sol),
            "jumps": len(sol.jumps),
            "termination": str(sol.termination),
            "final_time": sol.final_time,
            "final_mode": sol.final_mode,
            "mode_changes": [{"t": jp.t, "from": jp.source, "to": jp.target, "guard": jp.guard}
                             for jp in sol.jumps if jp.source != jp.target],
        }
    report["ambiguities"] = [{"t": a.t, "mode": a.mode, "guard": a.guard, "rule": a.rule}
                             for a in sol.ambiguities]
    return report, sol


def _run(args: argparse.Namespace) -> int:
    if args.plot:
        check_output_path(args.plot)
    report, sol = ball_report(args)
    if args.plot:
        from nonprehensile.viz.ball import plot_ball_state_space

        save_figure_atomic(plot_ball_state_space(sol), args.plot)
    if args.json:
        print_json(report)
    else:
        print(f"{report['system']}: {report['jumps']} jumps, termination: {report['termination']}")
        for k, t in enumerate(report["impact_times"][:10], 1):
            apex = report["apex_heights"][k - 1] if k - 1 < len(report["apex_heights"]) else float("nan")
            print(f"  impact {k:2d} at t = {t:.7f} s, next apex {apex:.6f} m")
        if "closed_form" in report:
            print(f"  Zeno time (closed form) t_inf = {report['closed_form']['zeno_time']:.7f} s; "
                  f"max |impact time error| = {report['max_impact_time_error']:.2e} s")
        for a in report["ambiguities"]:
            print(f"  ambiguous at t = {a['t']:.6g} s in {a['mode']} ({a['guard']}): {a['rule']}")
    return 0


class _HeightAction(argparse.Action):
    def __call__(self, parser, namespace, values, option_string=None):  # noqa: D102
        setattr(namespace, self.dest, values)
        namespace.height_given = True


def register(sub: Any) -> None:
    p = sub.add_parser("bouncing-ball", help="the bouncing ball of chapter 2 (fixed ground or palm)",
                       description="Simulate the bouncing ball of the thesis's chapter 2 on the hybrid core.")
    p.add_argument("--restitution", type=unit_interval_open, default=0.8, help="λ in (0, 1) (default 0.8)")
    p.add_argument("--height", type=positive_float, default=0.5, action=_HeightAction,
                   help="drop height in m (default 0.5); with --palm-accel, the initial gap")
    p.add_argument("--gravity", type=positive_float, default=9.81, help="g in m/s² (default 9.81)")
    p.add_argument("--bounces", type=positive_int, default=10, help="number of impacts (default 10)")
    p.add_argument("--palm-accel", metavar="PROFILE", default=None,
                   help="palm acceleration, piecewise constant: 't0:u0,t1:u1,...' or a file of t,u rows")
    p.add_argument("--duration", type=positive_float, default=2.0,
                   help="horizon in s with --palm-accel (default 2)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--plot", metavar="FILE.png", default=None, help="write the state-space picture (fig. 2.4)")
    p.set_defaults(func=_run, height_given=False)
