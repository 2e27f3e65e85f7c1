"""``nonprehensile sequences``: mode sequences over the mode graph (the sequence planner, §7.2)."""

from __future__ import annotations

import argparse
import itertools
import re
import sys
from typing import Any

from nonprehensile.cli.common import EXIT_NOT_SOLVED, EXIT_STATUS_EPILOG, CLIError, bounded_int, print_json

__all__ = ["register", "MAX_COUNT", "MAX_VISITS"]

#: Cap on ``--count`` (10,000 sequences take ~2 s).
MAX_COUNT = 10_000
#: Cap on ``--max-visits`` (the thesis allows 2; more makes sequences long and many).
MAX_VISITS = 4

_NAMES = ("modes: grasp, slide, roll, slide-roll, free-flight; combinations: FF, LL, RR, FN, NF, "
          "LN, NL, RN, NR, NN")


def _weight(text: str) -> tuple[str, float]:
    mode, sep, value = text.partition("=")
    if not sep:
        raise argparse.ArgumentTypeError(f"expected MODE=WEIGHT (got {text!r})")
    try:
        return mode.strip(), float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid weight {value!r} in {text!r}") from None


def _names(text: str) -> list[str]:
    return [part.strip() for part in text.split(",")]


def register(sub: Any) -> None:
    p = sub.add_parser(
        "sequences", help="mode sequences from a start to a goal over the mode graph, cheapest first",
        description="The sequence planner (thesis §7.2): sequences of contact combinations along the "
                    "mode graph from --start to --goal, cheapest first. Cost: the sum over the jumps "
                    "of |Δdim| (constraints switched) plus a weight per visited combination's mode "
                    "(slide and slide-roll 2 by default, others 0); ties go to fewer jumps, then to "
                    "the names in alphabetical order. Each mode is entered at most --max-visits "
                    "times. --start and --goal take a mode or combination name, or several separated "
                    "by commas. In --json, \"modes\" lists the combinations of each sequence and "
                    "\"mode_names\" their modes. Exit status 1 when no sequence reaches the goal.",
        epilog=f"{_NAMES}\ncaps: --count <= {MAX_COUNT:,}, --max-visits <= {MAX_VISITS}\n" + EXIT_STATUS_EPILOG)
    p.add_argument("--start", required=True, type=_names, metavar="NAME[,NAME...]",
                   help="start mode(s) or combination(s), e.g. FF or grasp (default: none, required)")
    p.add_argument("--goal", required=True, type=_names, metavar="NAME[,NAME...]",
                   help="goal mode(s) or combination(s), e.g. FN or roll (default: none, required)")
    p.add_argument("--count", type=bounded_int(1, MAX_COUNT), default=10, metavar="K",
                   help=f"how many sequences to list, 1 to {MAX_COUNT:,}")
    p.add_argument("--max-visits", type=bounded_int(1, MAX_VISITS), default=2, metavar="N",
                   help="how many times a mode may be entered in one sequence")
    p.add_argument("--weight", type=_weight, action="append", default=None, metavar="MODE=W",
                   help="weight per visit of a mode, e.g. slide=5; repeatable (default: slide=2, "
                        "slide-roll=2, others 0)")
    p.add_argument("--json", action="store_true",
                   help='print {"sequences": [{"modes": [combinations], "mode_names": [...], "cost", '
                        '"jumps", "edges"}, ...]} in the order produced')
    p.set_defaults(func=_cmd_sequences)


def _cmd_sequences(args: argparse.Namespace) -> int:
    from nonprehensile.planning.hybrid.sequences import SequenceConfig, SequencePlanner

    try:
        config = SequenceConfig(mode_weights=dict(args.weight or ()), max_visits=args.max_visits)
    except ValueError as exc:  # name the option, not the config's field
        raise CLIError(re.sub(r"^mode_weights(?:\['([^']*)'\])?", lambda m: "--weight" + (f" {m[1]}" if m[1] else ""),
                              str(exc))) from None
    planner = SequencePlanner(config)
    search = planner.sequences(planner.resolve(args.start, "--start"), planner.resolve(args.goal, "--goal"))
    found = list(itertools.islice(search, args.count))
    start, goal = ",".join(args.start), ",".join(args.goal)
    if args.json:
        print_json({"start": sorted(search.start), "goal": sorted(search.goal),
                    "sequences": [s.to_json_dict() for s in found]})
    elif found:
        weights = ", ".join(f"{m} {w:g}" for m, w in config.mode_weights.items() if w)
        print(f"mode sequences {start} -> {goal} (cost = sum |Δdim| + mode weights: {weights or 'none'}; "
              f"each mode at most {config.max_visits} times)")
        width = max(len(str(s)) for s in found)
        print(f"{'#':>4}  {'cost':>6}  {'jumps':>5}  {'combinations':<{width}}  modes")
        for i, s in enumerate(found, 1):
            print(f"{i:>4}  {s.cost:>6g}  {s.jumps:>5d}  {str(s):<{width}}  {' -> '.join(s.modes)}")
    if not found:
        sys.stderr.write(f"nonprehensile: no mode sequence from {start} to {goal} "
                         f"(each mode at most {config.max_visits} times)\n")
        return EXIT_NOT_SOLVED
    return 0
