"""``nonprehensile bouncing-ball``: the chapter-2 example on the hybrid core."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from nonprehensile.cli.common import (
    EXIT_STATUS_EPILOG,
    CLIError,
    bounded_float,
    bounded_int,
    check_outputs,
    print_json,
    report_stream,
    save_figure_atomic,
    unit_interval_open,
)

if TYPE_CHECKING:  # the hybrid core (scipy) is imported by the command, not by the parser
    from nonprehensile.hybrid import HybridSolution, PiecewiseConstantInput

__all__ = ["register", "parse_palm_profile", "ball_report", "MAX_BOUNCES", "MAX_PROFILE_ROWS"]

#: Cap on --bounces: the impacts accumulate at the Zeno time, and past ~10^3 of them the
#: flights are shorter than the integrator's resolution anyway.
MAX_BOUNCES = 10_000
#: Horizon with --palm-accel when --duration is not given, s.
DEFAULT_DURATION_S = 2.0
#: Cap on --duration with --palm-accel (sampled every 0.1 ms: 10^6 samples).
MAX_DURATION_S = 100.0
#: Caps on the physical options (m, m/s^2): beyond them the example means nothing.
MAX_HEIGHT_M = 1000.0
GRAVITY_RANGE = (1e-3, 1000.0)
#: Cap on the palm profile: rows, and |u| in m/s^2 (10^4 is about 1000 g).
MAX_PROFILE_ROWS = 100_000
MAX_PALM_ACCEL = 1e4
#: Impacts listed in the text summary (--json lists all).
LISTED = 10


def _row(fields: list[str], where: str, text: str) -> tuple[float, float]:
    if len(fields) != 2:
        raise CLIError(f"--palm-accel: {where}: expected 2 values (t, u), got {len(fields)} in {text!r}")
    try:
        t, u = float(fields[0]), float(fields[1])
    except ValueError:
        raise CLIError(f"--palm-accel: {where}: not a number in {text!r}") from None
    if not (math.isfinite(t) and math.isfinite(u)):
        raise CLIError(f"--palm-accel: {where}: values must be finite (got {text!r})")
    if abs(u) > MAX_PALM_ACCEL:
        raise CLIError(f"--palm-accel: {where}: |u| must be <= {MAX_PALM_ACCEL:g} m/s² (got {u:g})")
    return t, u


def _rows_from_file(path: Path) -> list[tuple[float, float]]:
    from nonprehensile.files import read_json, read_text

    if path.suffix.lower() == ".json":
        try:
            data = read_json(path)
        except ValueError as exc:
            raise CLIError(f"--palm-accel: {exc}") from None
        if not isinstance(data, list):
            raise CLIError(f"--palm-accel: {path}: expected a JSON list of [t, u] rows")
        rows = []
        for k, item in enumerate(data, 1):
            if not isinstance(item, list) or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                     for v in item):
                raise CLIError(f"--palm-accel: {path} row {k}: expected [t, u] numbers, got {item!r}"[:200])
            rows.append(_row([repr(v) for v in item], f"{path} row {k}", repr(item)))
        return rows
    try:
        body = read_text(path)
    except ValueError as exc:
        raise CLIError(f"--palm-accel: {exc}") from None
    rows = []
    for n, line in enumerate(body.splitlines(), 1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        fields = [f.strip() for f in stripped.replace(";", ",").split(",")] if ("," in stripped or ";" in stripped) \
            else stripped.split()
        rows.append(_row(fields, f"{path} line {n}", stripped))
        if len(rows) > MAX_PROFILE_ROWS:
            break
    return rows


def parse_palm_profile(text: str) -> PiecewiseConstantInput:
    """A palm acceleration profile: ``"t0:u0,t1:u1,..."`` or a JSON/CSV file of (t, u) rows.

    Each value holds from its time until the next one (piecewise constant).  A file row
    must hold exactly two numbers (``t,u``, ``t;u`` or ``t u``); a JSON file is a list of
    ``[t, u]``.  Errors name ``--palm-accel`` and the line or item.

    Examples
    --------
    >>> parse_palm_profile("0:0,0.1:-19.62,0.2:0").values.ravel().tolist()
    [0.0, -19.62, 0.0]
    >>> try:
    ...     parse_palm_profile("0:0,0.1")
    ... except CLIError as exc:
    ...     print(exc)
    --palm-accel: item 2: expected 2 values (t, u), got 1 in '0.1'
    """
    if not text.strip():
        raise CLIError("--palm-accel: empty profile")
    path = Path(text)
    if path.is_file() or (":" not in text and text.strip() != ""):
        if not path.exists():
            raise CLIError(f"--palm-accel: {text}: no such file (or give 't0:u0,t1:u1,...')")
        rows = _rows_from_file(path)
    else:
        rows = [_row(item.split(":"), f"item {k}", item.strip())
                for k, item in enumerate(text.split(","), 1) if k <= MAX_PROFILE_ROWS + 1]
    if not rows:
        raise CLIError("--palm-accel: empty profile")
    if len(rows) > MAX_PROFILE_ROWS:
        raise CLIError(f"--palm-accel: more than {MAX_PROFILE_ROWS:,} rows")
    times = [r[0] for r in rows]
    for k, (a, b) in enumerate(zip(times, times[1:]), 2):
        if b <= a:
            raise CLIError(f"--palm-accel: times must be strictly increasing (row {k}: {b:g} after {a:g})")
    from nonprehensile.hybrid import PiecewiseConstantInput

    return PiecewiseConstantInput(times, [[r[1]] for r in rows])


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
    from nonprehensile.bouncing_ball import (apex_heights, ground_ball_closed_form, impact_times,
                                             simulate_ground_ball, simulate_palm_ball)

    if args.palm_accel is None:
        sol = simulate_ground_ball(args.height, args.restitution, args.gravity, args.bounces,
                                   sample_dt=2e-3 if args.plot else None)
        times = impact_times(sol)
        # Closed form only for the impacts simulated (the run may stop at the Zeno time first).
        cf = ground_ball_closed_form(args.height, args.restitution, args.gravity, max(len(times), 1))
        report: dict[str, Any] = {
            "system": "ball over fixed ground",
            "impact_times": times,
            "apex_heights": apex_heights(sol, args.gravity),
            "impacts": len(times),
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
        sol = simulate_palm_ball(profile, DEFAULT_DURATION_S if args.duration is None else args.duration, height=args.height if args.height_given else 0.0,
                                 restitution=args.restitution, gravity=args.gravity,
                                 max_jumps=args.bounces + 1, sample_dt=1e-4)
        times = impact_times(sol)
        report = {
            "system": "ball on a palm (vertical acceleration input)",
            "impact_times": times,
            "apex_heights": _flight_apexes(sol),
            "impacts": len(times),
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


def _print_text(report: dict[str, Any], out: Any) -> None:
    n = report["impacts"]
    jumps = report["jumps"]
    extra = "" if jumps == n else f" ({jumps} jump{'s' if jumps != 1 else ''} with the mode changes)"
    print(f"{report['system']}: {n} impact{'s' if n != 1 else ''}{extra}, "
          f"termination: {report['termination']}", file=out)
    if n > LISTED:
        print(f"  first {LISTED} of {n} impacts listed (--json lists all)", file=out)
    for k, t in enumerate(report["impact_times"][:LISTED], 1):
        apex = report["apex_heights"][k - 1] if k - 1 < len(report["apex_heights"]) else float("nan")
        print(f"  impact {k:2d} at t = {t:.7f} s, next apex {apex:.6f} m", file=out)
    if "closed_form" in report:
        err = report["max_impact_time_error"]
        print(f"  Zeno time (closed form) t_inf = {report['closed_form']['zeno_time']:.7f} s; "
              f"max |impact time error| = {err:.2e} s" if err is not None else "", file=out)
    for a in report["ambiguities"]:
        print(f"  ambiguous at t = {a['t']:.6g} s in {a['mode']} ({a['guard']}): {a['rule']}", file=out)


def _run(args: argparse.Namespace) -> int:
    targets = check_outputs(json_stdout=args.json, plot=args.plot)
    if args.palm_accel is None and args.duration is not None:
        raise CLIError("--duration: only with --palm-accel (the ball over fixed ground runs for its --bounces impacts)")
    if args.palm_accel is not None:
        parse_palm_profile(args.palm_accel)  # bad input is refused before the simulation
    report, sol = ball_report(args)
    if targets["--plot"] is not None:
        from nonprehensile.viz.ball import plot_ball_state_space

        save_figure_atomic(plot_ball_state_space(sol), targets["--plot"])
    if args.json:
        print_json(report)
    else:
        _print_text(report, report_stream(targets))
    return 0


class _HeightAction(argparse.Action):
    def __call__(self, parser, namespace, values, option_string=None):  # noqa: D102
        setattr(namespace, self.dest, values)
        namespace.height_given = True


def register(sub: Any) -> None:
    p = sub.add_parser(
        "bouncing-ball", help="the bouncing ball of chapter 2 (fixed ground or palm)",
        description="Simulate the bouncing ball of the thesis's chapter 2 on the hybrid core: dropped "
                    "over fixed ground (compared with the closed form), or held on a palm driven by a "
                    "piecewise-constant vertical acceleration (--palm-accel).",
        epilog=f"caps: --bounces <= {MAX_BOUNCES:,}, --duration <= {MAX_DURATION_S:g} s, "
               f"--height <= {MAX_HEIGHT_M:g} m,\n      --gravity in [{GRAVITY_RANGE[0]:g}, "
               f"{GRAVITY_RANGE[1]:g}] m/s², --palm-accel <= {MAX_PROFILE_ROWS:,} rows with "
               f"|u| <= {MAX_PALM_ACCEL:g} m/s²\n" + EXIT_STATUS_EPILOG)
    p.add_argument("--restitution", type=unit_interval_open, default=0.8,
                   help="coefficient of restitution λ in (0, 1)")
    p.add_argument("--height", type=bounded_float(0.0, MAX_HEIGHT_M), default=0.5, action=_HeightAction,
                   help="drop height in m (default: 0.5); with --palm-accel, the initial gap (default: 0)")
    p.add_argument("--gravity", type=bounded_float(*GRAVITY_RANGE, low_open=False), default=9.81,
                   help="g in m/s²")
    p.add_argument("--bounces", type=bounded_int(1, MAX_BOUNCES), default=10,
                   help=f"number of impacts to simulate, 1 to {MAX_BOUNCES:,} (with --palm-accel, "
                        "jumps allowed = this + 1)")
    p.add_argument("--palm-accel", metavar="PROFILE", default=None,
                   help="palm acceleration, piecewise constant: 't0:u0,t1:u1,...' or a file of t,u rows "
                        "(CSV, or JSON [[t, u], ...])")
    p.add_argument("--duration", type=bounded_float(0.0, MAX_DURATION_S), default=None,
                   help=f"horizon in s, only with --palm-accel (default: {DEFAULT_DURATION_S:g})")
    p.add_argument("--json", action="store_true", help="print one JSON object (all impacts)")
    p.add_argument("--plot", metavar="FILE.png", default=None,
                   help="write the state-space picture (fig. 2.4); format from the suffix, '-' for stdout (PNG)")
    p.set_defaults(func=_run, height_given=False)
