"""Command-line interface: ``nonprehensile <command> ...``.

Each area registers its sub-commands from its own module (``ball``, ``model``, ``plan``);
this module only assembles the parser and turns failures into one-line messages and the
exit statuses listed in :mod:`nonprehensile.cli.common` (0 done, 1 did not succeed, 2 bad
input, 70 internal error, 130 interrupted, 141 broken pipe, 143 terminated: SIGTERM, which
:func:`main` turns into an orderly stop). Nothing in the library imports this package.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from nonprehensile.cli.common import (
    EXIT_BROKEN_PIPE,
    EXIT_INTERRUPTED,
    EXIT_TERMINATED,
    ArgumentParser,
    CLIError,
    Terminated,
    _quick_exit,
    run_command,
    sigterm_raises,
    silence_stdout,
)

__all__ = ["main", "build_parser", "CLIError"]


class _VersionAction(argparse.Action):
    """``--version``: looks the version up only when asked (see ``nonprehensile.__getattr__``)."""

    def __init__(self, option_strings: Sequence[str], dest: str = argparse.SUPPRESS, **kwargs: object) -> None:
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS,
                         help="show program's version number and exit")

    def __call__(self, parser, namespace, values, option_string=None):  # noqa: D102
        import nonprehensile

        parser._print_message(f"nonprehensile {nonprehensile.__version__}\n", sys.stdout)
        parser.exit()


def build_parser() -> ArgumentParser:
    parser = ArgumentParser(
        prog="nonprehensile",
        description="Hybrid dynamic nonprehensile manipulation with a 3-dof palm: the hybrid core "
                    "(bouncing ball), the palm-object model (modes, simulate) and contact-mode "
                    "planning (plan, replay, experiment). `nonprehensile COMMAND --help` for each.",
    )
    parser.add_argument("--version", action=_VersionAction)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=ArgumentParser)
    sub.required = True
    # Imported here so that a broken optional area cannot stop `--version` from working.
    from nonprehensile.cli import ball, demo

    for module in (demo, ball):
        module.register(sub)
    for name in ("model", "plan", "sequences", "arm", "execute", "experiment", "plot", "animate", "report", "smooth"):
        try:
            module = __import__(f"nonprehensile.cli.{name}", fromlist=["register"])
        except ModuleNotFoundError as exc:  # an area not built yet
            if exc.name and exc.name.startswith("nonprehensile"):
                continue
            raise
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run one command; returns its exit status (argparse's own errors exit with 2).

    SIGTERM raises :class:`~nonprehensile.cli.common.Terminated` meanwhile (exit 143, one
    line), as Ctrl-C raises ``KeyboardInterrupt`` (exit 130, one line).
    """
    try:
        with sigterm_raises():
            parser = build_parser()
            args = parser.parse_args(argv)
            return run_command(args.func, args)
    except BrokenPipeError:  # e.g. `--help | false`
        silence_stdout()
        return EXIT_BROKEN_PIPE
    except Terminated:
        sys.stderr.write("nonprehensile: terminated\n")
        return _quick_exit(EXIT_TERMINATED)
    except KeyboardInterrupt:
        sys.stderr.write("nonprehensile: interrupted\n")
        return _quick_exit(EXIT_INTERRUPTED)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
