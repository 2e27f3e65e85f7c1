"""Command-line interface: ``nonprehensile <command> ...``.

Each area registers its sub-commands from its own module (``ball``, ``model``, ``plan``);
this module only assembles the parser and turns user errors into one-line messages with a
non-zero exit status. Nothing in the library imports this package.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

from nonprehensile import __version__
from nonprehensile.cli.common import CLIError, ArgumentParser, run_command

__all__ = ["main", "build_parser"]


def build_parser() -> ArgumentParser:
    parser = ArgumentParser(
        prog="nonprehensile",
        description="Hybrid dynamic nonprehensile manipulation with a 3-dof palm.",
    )
    parser.add_argument("--version", action="version", version=f"nonprehensile {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=ArgumentParser)
    sub.required = True
    # Imported here so that a broken optional area cannot stop `--version` from working.
    from nonprehensile.cli import ball, demo

    for module in (demo, ball):
        module.register(sub)
    for name in ("model", "plan"):
        try:
            module = __import__(f"nonprehensile.cli.{name}", fromlist=["register"])
        except ModuleNotFoundError as exc:  # an area not built yet
            if exc.name and exc.name.startswith("nonprehensile"):
                continue
            raise
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    return run_command(args.func, args)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
