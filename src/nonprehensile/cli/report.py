"""``nonprehensile report``: one self-contained HTML page of a plan or an execution (issue 11
item 3): the summary, the animation under a time slider, the mode timeline and the plots; or
of a study's results store: its summary, plots and runs (:mod:`nonprehensile.viz.report`)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from nonprehensile.cli.common import CLIError, bounded_int

__all__ = ["register"]

#: viz.report's defaults, restated so that building the parser imports no library
REPORT_MAX_FRAMES = 90
REPORT_DPI = 80


def _cmd_report(args: argparse.Namespace) -> int:
    from nonprehensile.output import check_output, write_text

    if args.out != "-" and Path(args.out).suffix.lower() not in (".html", ".htm"):
        raise CLIError(f"--out: expected an .html file (got {args.out})")
    target = check_output(args.out, "--out")
    from nonprehensile.viz.report import build_report

    rep = build_report(args.source, plan_path=args.with_plan, max_frames=args.max_frames, dpi=args.dpi)
    write_text(target, rep.html, "--out")
    stream = sys.stderr if target.is_stdout else sys.stdout
    stream.write(f"{args.source}: {rep.kind} report, {rep.n_frames} frames, {len(rep.html.encode()) / 1e6:.2f} MB; "
                 f"wrote {args.out}\n")
    return 0


def register(sub: Any) -> None:
    p = sub.add_parser(
        "report", help="one self-contained HTML page of a plan, an execution or a study",
        description="Write one HTML page that needs nothing but a browser (pictures inline as data URIs, "
                    "no network): the summary (task, planner, modes, times, the contact margins, the "
                    "outcome), the animation (as `animate` draws it) under a time slider with play/pause, "
                    "the mode timeline, and the plots the file has (a multi-mode plan's paths by mode, a "
                    "plan's tree). The input is a plan file (`plan --out`), an execution file "
                    "(`execute --out DIR` writes DIR/execution.json) or a simulation file (`simulate "
                    "SCENARIO --out FILE.json`: its summary and animation); or a results store (`experiment ... "
                    "--results FILE.sqlite`): then each study's definition, summary, plots and runs, from "
                    "the store alone.")
    p.add_argument("source", metavar="FILE.json|FILE.sqlite",
                   help="a plan file, an execution file, a simulation file or a results store")
    p.add_argument("--out", required=True, metavar="report.html", help="the page to write ('-': stdout)")
    p.add_argument("--max-frames", type=bounded_int(2, 1000), default=REPORT_MAX_FRAMES, metavar="N",
                   help="the animation's frames: as many as this over the motion, 30 to 240 per second of "
                        "its time (played at most 30 a second: a short plan in slow motion), in [2, 1000]")
    p.add_argument("--dpi", type=bounded_int(30, 200), default=REPORT_DPI, metavar="N",
                   help="resolution of the frames and plots, in [30, 200]")
    p.add_argument("--plan", dest="with_plan", metavar="PLAN.json", default=None,
                   help="for an execution file: the plan it executed (default: the file its `plan` field "
                        "names, relative to the execution file's folder; refused when its task, seed or SHA-256 is "
                        "not the recorded one)")
    p.set_defaults(func=_cmd_report)
