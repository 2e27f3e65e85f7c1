"""Shared CLI plumbing: one-line errors and exit statuses, option types with caps, outputs.

Exit statuses (also in the README and every ``--help``):

==== ==================================================================================
0    done (plan solved, replay matched)
1    ran but did not succeed (plan not solved within its budget, replay diverged, or an
     output could not be written, e.g. disk full); the reason is one line on stderr
2    bad input (an option, an input file or an output path); one line naming it
70   internal error: a bug, reported in one line; ``NONPREHENSILE_DEBUG=1`` shows the
     traceback (70 is ``EX_SOFTWARE`` of sysexits.h, so a crash never reads as "not solved")
130  interrupted (Ctrl-C)
141  standard output was closed early (``| head``): ends quietly, as a shell reports SIGPIPE
143  terminated (SIGTERM): stopped in order, one line, nothing half-written
==== ==================================================================================

Ctrl-C and SIGTERM stop a command within about a second, the compiled planning loop included
(it runs in chunks of ~50 ms); whatever the command had not written yet is not written.
"""

from __future__ import annotations

import argparse
import contextlib
import errno
import json
import math
import os
import signal
import sys
import textwrap
import threading
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from nonprehensile.errors import PlanningFailure
from nonprehensile.output import (
    STDOUT,
    OutputError,
    OutputTarget,
    OutputWriteError,
    check_output,
    save_figure,
    to_jsonable,
    write_json,
)

__all__ = [
    "ArgumentParser",
    "HelpFormatter",
    "CLIError",
    "EXIT_OK",
    "EXIT_NOT_SOLVED",
    "EXIT_BAD_INPUT",
    "EXIT_INTERNAL",
    "EXIT_INTERRUPTED",
    "EXIT_BROKEN_PIPE",
    "EXIT_TERMINATED",
    "EXIT_STATUS_EPILOG",
    "Terminated",
    "sigterm_raises",
    "watching_compilation",
    "compile_notice",
    "MAX_SAMPLES",
    "MAX_SEED",
    "run_command",
    "STUDY_FLAGS",
    "as_flags",
    "silence_stdout",
    "positive_float",
    "positive_int",
    "nonnegative_int",
    "finite_float",
    "unit_interval_open",
    "bounded_int",
    "bounded_float",
    "seed_int",
    "check_outputs",
    "report_stream",
    "STDOUT",
    "OutputError",
    "OutputTarget",
    "check_output_path",
    "write_json_atomic",
    "save_figure_atomic",
    "print_json",
    "to_jsonable",
]

EXIT_OK = 0
EXIT_NOT_SOLVED = 1
EXIT_BAD_INPUT = 2
EXIT_INTERNAL = 70
EXIT_INTERRUPTED = 130
EXIT_BROKEN_PIPE = 141
EXIT_TERMINATED = 143  # 128 + SIGTERM, as a shell reports a process SIGTERM ended

#: Same cap as ``max_samples`` in task files (nonprehensile.planning.tasks.single_mode.Task).
MAX_SAMPLES = 5_000_000
#: Seeds are NumPy/Numba 64-bit signed integers: 0 <= seed < 2**63.
MAX_SEED = 2**63 - 1

EXIT_STATUS_EPILOG = """\
exit status:
  0    done (plan solved, replay matched)
  1    ran but did not succeed (plan not solved, replay diverged, output not written);
       the reason is one line on stderr
  2    bad input (option, input file or output path); one line on stderr naming it
  70   internal error (a bug: please report; NONPREHENSILE_DEBUG=1 shows the traceback)
  130  interrupted
  141  standard output closed early (broken pipe, e.g. `| head`); ends quietly
  143  terminated (SIGTERM); one line on stderr, nothing half-written
outputs: '-' is standard output; files are written atomically (temporary file + rename),
follow the umask, and a symlink is written through (its target is replaced)."""

# errno values meaning "the path given is wrong" (bad input) rather than "writing failed".
_BAD_PATH_ERRNOS = frozenset({errno.EACCES, errno.EPERM, errno.EROFS, errno.ENOENT, errno.ENOTDIR,
                              errno.EISDIR, errno.ENAMETOOLONG, errno.ELOOP, errno.EEXIST,
                              errno.EINVAL, errno.ENXIO, errno.ENODEV, errno.ETXTBSY})


class CLIError(Exception):
    """A user error: printed as one line ``nonprehensile: error: ...``, exit status 2."""


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread by :func:`sigterm_raises`'s handler.

    A ``KeyboardInterrupt`` (every orderly stop written for Ctrl-C stops for it too: the
    atomic writers remove their temporary file, a study or a robustness run keeps its finished
    runs); the CLI reports it as ``nonprehensile: terminated``, exit status 143.
    """


@contextlib.contextmanager
def sigterm_raises():  # type: ignore[no-untyped-def]
    """While inside: SIGTERM raises :class:`Terminated` in the main thread (elsewhere: nothing
    changes); the previous handler is put back on leaving.

    A process forked meanwhile (a worker pool) that receives SIGTERM ends as SIGTERM's default
    does: the handler sees another process id, restores the default and sends it again.  Code
    that installs its own SIGTERM handler (the study runner) keeps it while it runs.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pid = os.getpid()

    def _on_term(signum: int, frame: Any) -> None:
        if os.getpid() != pid:  # a forked child: SIGTERM's default, as before the fork
            signal.signal(signal.SIGTERM, signal.SIG_DFL)
            os.kill(os.getpid(), signal.SIGTERM)
            return
        raise Terminated()

    previous = signal.signal(signal.SIGTERM, _on_term)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous if previous is not None else signal.SIG_DFL)


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Keeps epilogs as written and appends ``(default: ...)`` to every option's help."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if "(default" in text or action.default is argparse.SUPPRESS or not action.option_strings:
            return text
        if isinstance(action, (argparse._HelpAction, argparse._VersionAction)):
            return text
        if isinstance(action, argparse._StoreTrueAction):
            shown = "off"
        elif action.default is None:
            shown = "none"
        else:
            shown = "%(default)s"
        return f"{text} (default: {shown})"


class ArgumentParser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump), defaults in the help, the exit-status
    epilog, and an epilog that may be a callable (computed only when help is shown)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        kwargs.setdefault("epilog", EXIT_STATUS_EPILOG)
        if isinstance(kwargs.get("description"), str):  # the formatter keeps text raw: wrap here
            kwargs["description"] = "\n\n".join(textwrap.fill(par, 88) for par in kwargs["description"].split("\n\n"))
        super().__init__(*args, **kwargs)

    def format_help(self) -> str:
        epilog = self.epilog
        if callable(epilog):
            self.epilog = epilog()
            try:
                return super().format_help()
            finally:
                self.epilog = epilog
        return super().format_help()

    def _get_values(self, action: argparse.Action, arg_strings: list[str]) -> Any:
        # argparse drops a lone '--' value and hands the option an empty list, bypassing its
        # type check; '--' is never a value of ours.
        if action.option_strings and arg_strings == ["--"]:
            self.error(f"argument {'/'.join(action.option_strings)}: expected a value, got '--'")
        return super()._get_values(action, arg_strings)

    def _print_message(self, message: str, file: Any = None) -> None:
        # argparse swallows OSError here; a closed stdout (`--help | false`) must be seen.
        if not message:
            return
        file = file or sys.stderr
        if file is sys.stdout:
            file.write(message)
            file.flush()
            return
        try:
            file.write(message)
        except OSError:
            pass

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(EXIT_BAD_INPUT)


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def silence_stdout() -> None:
    """After a broken pipe: point stdout at /dev/null so that the interpreter's final flush
    does not print a second BrokenPipeError (the recipe of Python's signal docs)."""
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # replaced stdout (tests): nothing to do
        return
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, fd)
        os.close(devnull)
    except OSError:  # pragma: no cover
        pass


def _debug() -> bool:
    return os.environ.get("NONPREHENSILE_DEBUG", "") not in ("", "0")


def _error(message: str) -> None:
    sys.stderr.write(f"nonprehensile: error: {message}\n")


def _quick_exit(status: int) -> int:
    """``status``, after arranging a quick interpreter exit for an interrupted command: the
    garbage collector's final passes over every object (~0.5 s once Numba's compiled modules
    are loaded) are skipped by freezing the heap first, at exit (``atexit``: a caller in the
    same process sees no change until it exits).  Only objects in reference cycles are then
    left unfinalised; the command's files are closed already (each written atomically, or
    not at all).  Not with OMPL's bindings loaded: nanobind reports every object it still
    sees at exit as a leak, dozens of lines."""
    import atexit

    if not _FREEZE_AT_EXIT:
        _FREEZE_AT_EXIT.append(True)
        atexit.register(_freeze_heap)
    return status


_FREEZE_AT_EXIT: list[bool] = []


def _freeze_heap() -> None:
    import gc

    if "ompl" not in sys.modules:
        gc.freeze()


# ---------------------------------------------------------------------------------------
# The first-run notice: Numba compiles the kernels on their first use (minutes, once; later
# runs load them from its on-disk cache in about a second).

#: What compiles, by the name of the compiled function that Python called (module and
#: name: a prefix), and roughly how long it takes cold (wall seconds on a busy 2-core x86-64
#: machine, measured for issue 17; less once the simulator's kernels, which the planners
#: share, are compiled; None: a few seconds).
COMPILE_PARTS: tuple[tuple[str, str, float | None], ...] = (
    ("nonprehensile.planning.search._loop.grow:grasp", "the grasp planner (RG-RRT in grasp)", 30),
    ("nonprehensile.planning.search._loop.grow", "the contact-mode planner (RG-RRT in the other modes)", 45),
    ("nonprehensile.model.simulator._model_", "the simulator's integrator", 30),
    ("nonprehensile.model._kernels.jump_map", "the simulator's jump map", 15),
    ("nonprehensile", "numerical kernels", None))
#: Seconds a compilation runs before its notice is printed (a small new specialisation of a
#: cached kernel takes less, and is not announced); a part of no known length waits longer.
COMPILE_NOTICE_AFTER_S = (1.0, 3.0)
COMPILE_NOTICE_ENV = "NONPREHENSILE_COMPILE_NOTICE"


def compile_notice(part: str, seconds: float | None) -> str:
    """The notice's one line.

    Examples
    --------
    >>> compile_notice("the simulator's integrator", 30)
    "nonprehensile: compiling the simulator's integrator for this machine, first run only (about 30 s; later runs load it from the cache)"
    """
    how_long = f"about {seconds:.0f} s" if seconds is not None else "a few seconds"
    return (f"nonprehensile: compiling {part} for this machine, first run only ({how_long}; "
            "later runs load it from the cache)")


def _part(dispatcher: Any) -> tuple[str, float | None] | None:
    """(part, seconds) of a compiled function of the package; None for any other."""
    py = getattr(dispatcher, "py_func", None)
    name = f"{getattr(py, '__module__', '') or ''}.{getattr(py, '__qualname__', '') or ''}"
    if name.startswith("nonprehensile.planning.search._loop.grow"):  # a copy of the loop: whose propagator?
        step = getattr(py, "__globals__", {}).get("_step")
        if "_grasp_kernel" in (getattr(getattr(step, "py_func", step), "__module__", "") or ""):
            name = "nonprehensile.planning.search._loop.grow:grasp"
    for prefix, part, seconds in COMPILE_PARTS:
        if name.startswith(prefix):
            return part, seconds
    return None


class _CompileWatch:
    """A Numba ``numba:compile`` listener: when a compilation Python asked for (not one nested
    in it) still runs after :data:`COMPILE_NOTICE_AFTER_S`, one line on stderr says what
    compiles and roughly how long it takes; each part once a process."""

    def __init__(self, stream: Any) -> None:
        self.stream = stream
        self.depth = 0
        self.timer: threading.Timer | None = None
        self.said: set[str] = set()

    def start(self, dispatcher: Any) -> None:
        self.depth += 1
        if self.depth != 1:
            return
        found = _part(dispatcher)
        if found is None or found[0] in self.said:
            return
        after = COMPILE_NOTICE_AFTER_S[found[1] is None]
        self.timer = threading.Timer(after, self._say, found)
        self.timer.daemon = True
        self.timer.start()

    def end(self) -> None:
        self.depth = max(0, self.depth - 1)
        if self.depth == 0 and self.timer is not None:
            self.timer.cancel()
            self.timer = None

    def _say(self, part: str, seconds: float | None) -> None:
        if part in self.said:
            return
        self.said.add(part)
        try:
            self.stream.write(compile_notice(part, seconds) + "\n")
            self.stream.flush()
        except (OSError, ValueError):  # stderr closed: nothing to say it on
            pass


def _listener(watch: _CompileWatch) -> Any:
    from numba.core import event

    class Listener(event.Listener):
        def on_start(self, ev: Any) -> None:
            watch.start(ev.data.get("dispatcher"))

        def on_end(self, ev: Any) -> None:
            watch.end()

    return Listener()


class _AfterImport:
    """A ``sys.meta_path`` finder that runs ``then(module)`` once ``name`` has been imported
    (and removes itself): the listener is registered only if a command imports Numba."""

    def __init__(self, name: str, then: Callable[[Any], None]) -> None:
        self.name, self.then = name, then

    def find_spec(self, fullname: str, path: Any = None, target: Any = None) -> Any:
        if fullname != self.name:
            return None
        with contextlib.suppress(ValueError):
            sys.meta_path.remove(self)
        from importlib.machinery import PathFinder

        spec = PathFinder.find_spec(fullname, path, target)
        loader = getattr(spec, "loader", None)
        if loader is None or not hasattr(loader, "exec_module"):
            return spec
        run = loader.exec_module

        def exec_module(module: Any) -> None:
            run(module)
            self.then(module)

        loader.exec_module = exec_module
        return spec


@contextlib.contextmanager
def watching_compilation(always: bool = False):  # type: ignore[no-untyped-def]
    """While inside: Numba compiling a kernel for more than a second prints the first-run
    notice on stderr (:func:`compile_notice`), where stderr is a terminal, ``always``, or the
    environment sets ``NONPREHENSILE_COMPILE_NOTICE=1`` (``0``: never).  Loading kernels from
    the cache prints nothing (Numba reports only compilations)."""
    setting = os.environ.get(COMPILE_NOTICE_ENV, "")
    try:
        tty = sys.stderr.isatty()
    except (AttributeError, ValueError):
        tty = False
    if setting == "0" or not (always or tty or setting == "1") or os.environ.get("NUMBA_DISABLE_JIT", "0") != "0":
        yield
        return
    watch = _CompileWatch(sys.stderr)
    registered: list[Any] = []

    def register(_module: Any = None) -> None:
        from numba.core import event

        listener = _listener(watch)
        event.register("numba:compile", listener)
        registered.append((event, listener))

    finder = None
    if "numba.core.event" in sys.modules:
        register()
    else:
        finder = _AfterImport("numba.core.event", register)
        sys.meta_path.insert(0, finder)
    try:
        yield
    finally:
        if finder is not None:
            with contextlib.suppress(ValueError):
                sys.meta_path.remove(finder)
        for event, listener in registered:
            with contextlib.suppress(Exception):
                event.unregister("numba:compile", listener)
        if watch.timer is not None:
            watch.timer.cancel()


#: the studies' arguments as their commands' flags: a library message names its argument
#: (``"scheduler: cannot reach ..."``), the command line the flag the user typed.  A command
#: opts in with ``set_defaults(library_flags=STUDY_FLAGS)``.
STUDY_FLAGS = {"scheduler": "--scheduler", "path": "--results", "name": "--study", "planners": "--planners",
               "time_limit_s": "--time-limit", "param": "--param", "values": "--values", "planner": "--planner"}


def as_flags(message: str, flags: Mapping[str, str] | None) -> str:
    """``message`` with its leading argument name (``"name: ..."``) replaced by its flag.

    Examples
    --------
    >>> as_flags("time_limit_s: seconds per run (got 0)", STUDY_FLAGS)
    '--time-limit: seconds per run (got 0)'
    >>> as_flags("grasp-8.2.yaml: mu: must be > 0", STUDY_FLAGS)
    'grasp-8.2.yaml: mu: must be > 0'
    """
    head, sep, rest = message.partition(": ")
    if sep and flags and head in flags:
        return f"{flags[head]}: {rest}"
    return message


def run_command(func: Callable[[argparse.Namespace], int | None], args: argparse.Namespace) -> int:
    """Run a sub-command; map every failure to one line on stderr and an exit status.

    User errors never show a traceback.  An unexpected exception is a bug: one line with
    "(internal error; please report)" and status 70, or the traceback itself when
    ``NONPREHENSILE_DEBUG=1`` (so that tests and developers see it).
    """
    try:
        with watching_compilation(always=bool(getattr(args, "compile_notice", False))):
            status = func(args)
        sys.stdout.flush()  # a closed pipe shows here, not at interpreter exit
    except BrokenPipeError:
        silence_stdout()
        return EXIT_BROKEN_PIPE
    except Terminated:
        sys.stderr.write("nonprehensile: terminated\n")
        return _quick_exit(EXIT_TERMINATED)
    except KeyboardInterrupt:
        sys.stderr.write("nonprehensile: interrupted\n")
        return _quick_exit(EXIT_INTERRUPTED)
    except PlanningFailure as exc:  # valid input, but the plan could not be made: not the user's error
        _error(_first_line(exc))
        return EXIT_NOT_SOLVED
    except (CLIError, ValueError) as exc:  # InputError, OutputError and pydantic's errors included
        _error(_first_line(exc) if isinstance(exc, CLIError) else
               as_flags(_first_line(exc), getattr(args, "library_flags", None)))
        return EXIT_BAD_INPUT
    except OutputWriteError as exc:
        _error(_first_line(exc))
        return EXIT_BAD_INPUT if exc.errno in _BAD_PATH_ERRNOS else EXIT_NOT_SOLVED
    except OSError as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        _error(f"{where}{exc.strerror or _first_line(exc)}")
        return EXIT_BAD_INPUT if exc.errno in _BAD_PATH_ERRNOS else EXIT_NOT_SOLVED
    except RecursionError:
        if _debug():
            raise
        _error("input nested too deeply")
        return EXIT_BAD_INPUT
    except MemoryError:
        if _debug():
            raise
        _error("out of memory (an input too large?)")
        return EXIT_BAD_INPUT
    except Exception as exc:
        if _debug():
            raise
        _error(f"{type(exc).__name__}: {_first_line(exc)} (internal error; please report; "
               "NONPREHENSILE_DEBUG=1 shows the traceback)")
        return EXIT_INTERNAL
    return EXIT_OK if status is None else int(status)


# ---------------------------------------------------------------------------------------
# Option types: finite numbers with ranges and caps (argparse names the option on error).

def _number(kind: Callable[[str], Any], text: str) -> Any:
    try:
        value = kind(text.strip())
    except (ValueError, OverflowError):
        raise argparse.ArgumentTypeError(f"invalid {kind.__name__} value: {text!r}") from None
    if isinstance(value, float) and not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be finite (got {text!r})")
    return value


def finite_float(text: str) -> float:
    return _number(float, text)


def positive_float(text: str) -> float:
    value = _number(float, text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0 (got {text})")
    return value


def positive_int(text: str) -> int:
    value = _number(int, text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive integer (got {text})")
    return value


def nonnegative_int(text: str) -> int:
    value = _number(int, text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0 (got {text})")
    return value


def unit_interval_open(text: str) -> float:
    value = _number(float, text)
    if not 0.0 < value < 1.0:
        raise argparse.ArgumentTypeError(f"must be in (0, 1) (got {text})")
    return value


def bounded_int(low: int, high: int) -> Callable[[str], int]:
    """An integer option in ``[low, high]``."""

    def parse(text: str) -> int:
        value = _number(int, text)
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"must be between {low:,} and {high:,} (got {text})")
        return value

    parse.__name__ = "int"
    return parse


def bounded_float(low: float, high: float, *, low_open: bool = True) -> Callable[[str], float]:
    """A finite float option in ``(low, high]`` (``[low, high]`` when not ``low_open``)."""

    def parse(text: str) -> float:
        value = _number(float, text)
        if (value <= low if low_open else value < low) or value > high:
            bracket = "(" if low_open else "["
            raise argparse.ArgumentTypeError(f"must be in {bracket}{low:g}, {high:g}] (got {text})")
        return value

    parse.__name__ = "float"
    return parse


def seed_int(text: str) -> int:
    """A seed: 0 <= seed < 2**63."""
    value = _number(int, text)
    if not 0 <= value <= MAX_SEED:
        raise argparse.ArgumentTypeError(f"must be in [0, 2**63) (got {text})")
    return value


# ---------------------------------------------------------------------------------------
# Outputs: one writer (nonprehensile.output); these names are kept for the commands.

def check_outputs(*, json_stdout: bool = False, figures: tuple[str, ...] = ("--plot",),
                  **by_option: str | None) -> dict[str, OutputTarget | None]:
    """Check every output option of a command before any work starts.

    Keys are option names with ``_`` for ``-`` after the leading ``--`` (``out="x.json"``
    checks ``--out``).  At most one output may be ``-``, and none when ``json_stdout`` (the
    command already prints JSON there).  Returns the checked targets, ``None`` for unset.
    """
    targets: dict[str, OutputTarget | None] = {}
    on_stdout: list[str] = []
    for key, value in by_option.items():
        option = "--" + key.replace("_", "-")
        if value is None:
            targets[option] = None
            continue
        target = check_output(value, option, figure=option in figures)
        if target.is_stdout:
            on_stdout.append(option)
        targets[option] = target
    if len(on_stdout) > 1:
        raise CLIError(f"{on_stdout[1]}: standard output ('-') is already taken by {on_stdout[0]}")
    if on_stdout and json_stdout:
        raise CLIError(f"{on_stdout[0]}: standard output ('-') is already taken by --json")
    return targets


def report_stream(targets: dict[str, OutputTarget | None]) -> Any:
    """Where a command's human-readable summary goes: stderr when a file streams to stdout."""
    return sys.stderr if any(t is not None and t.is_stdout for t in targets.values()) else sys.stdout


def print_json(obj: Any) -> None:
    json.dump(to_jsonable(obj), sys.stdout, indent=2)
    sys.stdout.write("\n")


def check_output_path(path: str | os.PathLike[str], option: str = "--out") -> Path:
    """The file an output will replace, refused early (one line) if it cannot be written.

    Kept for the commands that check a single file path (``-`` is not accepted here).
    """
    target = check_output(path, option, allow_stdout=False)
    assert target.path is not None
    return target.path


def write_json_atomic(path: str | os.PathLike[str] | OutputTarget, obj: Any, option: str = "--out") -> None:
    """Write JSON atomically through :func:`nonprehensile.output.write_json`."""
    write_json(path, obj, option)


def save_figure_atomic(fig: Any, path: str | os.PathLike[str] | OutputTarget, option: str = "--plot") -> None:
    """Save a matplotlib figure atomically (format from the suffix of ``path``)."""
    save_figure(fig, path, option)

