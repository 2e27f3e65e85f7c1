"""``nonprehensile animate``: a plan, an execution or a simulation as a GIF or an MP4 (issue 11
item 3).

The frames are drawn from the file's data only (:mod:`nonprehensile.viz.animation`): palm,
block (its own outline, any convex polygon), the friction cones at the corners in contact, the
model's contact forces, the combination, the mode and the time.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from nonprehensile.cli.common import CLIError, bounded_float, bounded_int

__all__ = ["register", "ANIMATION_SUFFIXES", "check_animation_output"]

#: the formats written (viz.animation.ANIMATION_FORMATS, restated: the parser imports no library)
ANIMATION_SUFFIXES = (".gif", ".mp4")
#: viz.animation's cap, restated for the same reason (a test holds them equal)
MAX_FRAMES = 600


def check_animation_output(given: str, option: str = "--out") -> Any:
    """The checked target of an animation (``.gif`` / ``.mp4``, a writable file path)."""
    from nonprehensile.output import check_output

    if given == "-":
        raise CLIError(f"{option}: '-' (standard output) is not accepted here: give a .gif or .mp4 file")
    suffix = Path(given).suffix.lower()
    if suffix not in ANIMATION_SUFFIXES:
        raise CLIError(f"{option}: unsupported animation format {suffix or '(none)'!r} in {given} "
                       f"(supported: {', '.join(ANIMATION_SUFFIXES)})")
    return check_output(given, option, allow_stdout=False)


def _cmd_animate(args: argparse.Namespace) -> int:
    target = check_animation_output(args.out)
    from nonprehensile.viz.animation import (GIF_MIN_DELAY_S, PLAY_FPS, animation_timing, auto_timing, load_motion,
                                             save_animation)

    motion, _ = load_motion(args.plan, plan_path=args.with_plan)
    fps, speed = auto_timing(motion.duration)
    if args.speed is not None:
        speed = args.speed
        fps = PLAY_FPS / speed  # as --help says: played at 30 frames a second
    fps = fps if args.fps is None else args.fps
    fmt = Path(args.out).suffix.lower().lstrip(".")
    try:
        timing = animation_timing(motion, fps=fps, speed=speed, max_frames=args.max_frames, fmt=fmt)
    except ValueError as exc:
        # fps: ... (a frame shown longer than a GIF's longest delay): one line naming the option
        raise CLIError("--" + str(exc).replace("fps x speed", "--fps x --speed")) from None
    n = save_animation(motion, target, fps=fps, speed=speed, max_frames=args.max_frames, dpi=args.dpi)
    why = ""
    if timing.dropped:  # the truth: the frames made and the speed the file plays at
        why = (f": fewer than --fps {fps:g}, as a GIF plays at most {1 / GIF_MIN_DELAY_S:g} frames a second "
               f"(delays under 20 ms show as 100 ms);")
    sys.stdout.write(f"{args.plan}: {motion.kind}, {motion.duration:.3f} s; wrote {n} frames ({timing.rate:.3g} per "
                     f"second of the motion{why or ','} played at {timing.played_speed:.3g} x real time) "
                     f"to {args.out}\n")
    return 0


def register(sub: Any) -> None:
    p = sub.add_parser(
        "animate", help="animate a plan, an execution or a simulation (GIF or MP4)",
        description="Animate a plan file (`plan --out`, single- or multi-mode), an execution file "
                    "(`execute --out DIR` writes DIR/execution.json) or a simulation file (`simulate "
                    "SCENARIO --out FILE.json`): the palm, the block (its own outline), the friction "
                    "cone's edges at each corner in contact, the contact forces from the model's contact "
                    "solve, the combination, the mode and the time, with a mode timeline. The frames are "
                    "drawn from the file's data only, resampled every 1/--fps seconds of the motion's "
                    "time (at most --max-frames frames) and played --speed times real time (by default "
                    "30 frames a second, a motion under 2 s slowed down to last 2 s). The format "
                    "comes from the suffix of --out: .gif (Pillow) or .mp4 (H.264, imageio-ffmpeg's "
                    "ffmpeg). The file is written whole or not at all.")
    p.add_argument("plan", metavar="FILE.json",
                   help="a plan file, an execution file (execution.json) or a simulation file (simulate --out)")
    p.add_argument("--out", required=True, metavar="FILE.gif|FILE.mp4", help="the animation to write")
    p.add_argument("--fps", type=bounded_float(0.0, 1000.0), default=None, metavar="N",
                   help="frames per second of the motion's time, in (0, 1000] (default: 30 / --speed: "
                        "played at 30 frames a second); a GIF plays at most 50 frames a second (its delays "
                        "are whole centiseconds, and browsers show one under 20 ms as 100 ms): above "
                        "--fps x --speed = 50 frames are dropped to keep the speed; a frame is shown at "
                        "most 655.35 s (a GIF's longest delay), so --fps x --speed >= 0.00153")
    p.add_argument("--speed", type=bounded_float(0.0, 100.0), default=None, metavar="F",
                   help="playback speed, in (0, 100]: 1 real time, 0.25 four times slower (default: 1, "
                        "or slower for a motion under 2 s, so that it plays for 2 s)")
    p.add_argument("--max-frames", type=bounded_int(2, 5000), default=MAX_FRAMES, metavar="N",
                   help="at most this many frames (a longer motion is sampled more sparsely), in [2, 5000]")
    p.add_argument("--dpi", type=bounded_int(30, 300), default=80, metavar="N",
                   help="resolution: the frame is 6.4 in wide, in [30, 300]")
    p.add_argument("--plan", dest="with_plan", metavar="PLAN.json", default=None,
                   help="for an execution file: the plan it executed (default: the file its `plan` field "
                        "names, relative to the execution file's folder; refused when its task, seed or SHA-256 is "
                        "not the recorded one)")
    p.set_defaults(func=_cmd_animate)
