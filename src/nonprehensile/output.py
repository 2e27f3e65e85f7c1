"""One way to write output files, for the library and the command line.

Every output (JSON, text, pictures) goes through :func:`check_output` and :func:`open_output`:

* ``-`` means standard output; ``""`` and paths with a NUL byte are refused.
* A directory, or a special file (FIFO, device, socket), is refused: writing a plan into
  ``/dev/sda`` or blocking on a FIFO nobody reads is never what was meant.
* A symbolic link is **followed**: the link stays and its target is replaced, as a shell's
  ``>`` would write through it.  (Replacing the link itself by a plain file would silently
  break the user's arrangement of files.)
* A new file gets mode ``0o666 & ~umask`` (``tempfile.mkstemp`` alone gives 0600); a file
  that already exists keeps its permission bits, as with ``>``.
* Writing is atomic: a temporary file in the target's own directory (same file system),
  flushed and synced, then ``os.replace``.  On any failure, the temporary file is removed
  and the old target, if any, is untouched.
* A command's output folder appears only with its files (:func:`output_folder`: a temporary
  sibling renamed into place, removed on failure), never empty after a full disk.
* The checks can be run on their own, before long work starts (:func:`check_output`): the
  directory must exist and accept a new file (tried with a probe file, because ``os.access``
  says yes to root on read-only or virtual file systems such as ``/sys``), and a picture's
  format must be one matplotlib writes.

A path the user got wrong raises :class:`OutputError` (a ``ValueError`` whose message starts
with the option or field name); a failure while writing (disk full, I/O error) raises
:class:`OutputWriteError` (an ``OSError`` with the ``errno`` kept and the same kind of
one-line message).

Examples
--------
>>> import json, os, tempfile
>>> d = tempfile.mkdtemp()
>>> write_json(os.path.join(d, "a.json"), {"x": 1.5, "y": float("nan")})
>>> json.load(open(os.path.join(d, "a.json")))
{'x': 1.5, 'y': None}
>>> sorted(os.listdir(d))                      # no temporary file left behind
['a.json']
>>> try:
...     check_output(d, "--out")
... except OutputError as exc:
...     print(str(exc).replace(d, "DIR"))
--out: DIR is a directory
>>> check_output("-", "--out").is_stdout
True
"""

from __future__ import annotations

import errno as _errno
import io
import json
import math
import os
import stat
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

import numpy as np

__all__ = [
    "STDOUT",
    "OutputError",
    "OutputWriteError",
    "OutputTarget",
    "check_output",
    "figure_formats",
    "open_output",
    "output_folder",
    "write_text",
    "write_bytes",
    "write_json",
    "save_figure",
    "to_jsonable",
    "new_file_mode",
]

#: The path that means standard output.
STDOUT = "-"

# Picture formats when matplotlib cannot be asked (it always can when a figure exists).
_FALLBACK_FORMATS = ("eps", "jpeg", "jpg", "pdf", "pgf", "png", "ps", "raw", "rgba", "svg", "svgz",
                     "tif", "tiff", "webp")


class OutputError(ValueError):
    """An output path that cannot be used (bad input): one line naming the option."""


class OutputWriteError(OSError):
    """Writing an accepted output failed (disk full, I/O error, ...); ``errno`` is kept."""

    def __init__(self, err: int | None, message: str) -> None:
        super().__init__(err, message)
        self.message = message

    def __str__(self) -> str:
        return self.message


@dataclass(frozen=True)
class OutputTarget:
    """A checked output: ``path`` is the file to replace (a symlink's target), ``None`` for
    standard output; ``given`` is what the user wrote; ``format`` a picture's format."""

    given: str
    option: str
    path: Path | None
    format: str | None = None

    @property
    def is_stdout(self) -> bool:
        return self.path is None


def figure_formats() -> tuple[str, ...]:
    """File suffixes (without the dot) that matplotlib can write."""
    try:
        from matplotlib.backend_bases import FigureCanvasBase
    except ImportError:  # pragma: no cover - matplotlib is a dependency
        return _FALLBACK_FORMATS
    return tuple(sorted(FigureCanvasBase.get_supported_filetypes()))


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def _not_dir(path: Path) -> Path:
    """The first ancestor of ``path`` that exists and is not a directory (for messages)."""
    for parent in reversed(path.parents):
        if parent.exists() and not parent.is_dir():
            return parent
    return path.parent


def _why(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


def check_output(path: str | os.PathLike[str] | OutputTarget, option: str = "--out", *,
                 figure: bool = False, allow_stdout: bool = True) -> OutputTarget:
    """Check an output path before any work is done; raise a one-line :class:`OutputError`.

    ``figure=True`` also checks the picture format from the suffix (no suffix: PNG).
    The check creates and removes a probe file in the target's directory.
    """
    if isinstance(path, OutputTarget):
        return path
    if not isinstance(path, (str, os.PathLike)):
        raise OutputError(f"{option}: expected a path, got {type(path).__name__}")
    given = os.fspath(path)
    if isinstance(given, bytes):  # pragma: no cover - PathLike returning bytes
        given = os.fsdecode(given)
    if given == "":
        raise OutputError(f"{option}: empty path (use '-' for standard output)")
    if "\0" in given:
        raise OutputError(f"{option}: path contains a NUL byte")
    fmt = None
    if figure:
        suffix = "" if given == STDOUT else Path(given).suffix.lower().lstrip(".")
        fmt = suffix or "png"
        formats = figure_formats()
        if fmt not in formats:
            raise OutputError(f"{option}: unsupported picture format '.{fmt}' "
                              f"(supported: {', '.join(formats)})")
    if given == STDOUT:
        if not allow_stdout:
            raise OutputError(f"{option}: '-' (standard output) is not accepted here")
        return OutputTarget(given, option, None, fmt)

    # Follow a symlink (chains too) to the file that will be replaced.
    target = Path(os.path.realpath(given)) if os.path.islink(given) else Path(given)
    try:
        st = os.stat(target)
    except FileNotFoundError:
        st = None
    except OSError as exc:
        if exc.errno == _errno.ENOTDIR:
            raise OutputError(f"{option}: {given}: {_not_dir(target)} is not a directory") from None
        if exc.errno == _errno.ELOOP:
            raise OutputError(f"{option}: {given}: too many levels of symbolic links") from None
        raise OutputError(f"{option}: cannot use {given} ({_why(exc)})") from None
    if st is not None:
        if stat.S_ISDIR(st.st_mode):
            raise OutputError(f"{option}: {given} is a directory")
        if not stat.S_ISREG(st.st_mode):
            raise OutputError(f"{option}: {given} is {_kind(st.st_mode)}, not a regular file")
    parent = target.parent
    try:
        pst = os.stat(parent)
    except FileNotFoundError:
        raise OutputError(f"{option}: {given}: directory {parent} does not exist") from None
    except OSError as exc:
        if exc.errno == _errno.ENOTDIR:
            raise OutputError(f"{option}: {given}: {_not_dir(target)} is not a directory") from None
        raise OutputError(f"{option}: {given}: cannot use directory {parent} ({_why(exc)})") from None
    if not stat.S_ISDIR(pst.st_mode):
        raise OutputError(f"{option}: {given}: {parent} is not a directory")
    # os.access answers yes to root on /sys or a read-only mount: try it for real.
    try:
        fd, probe = tempfile.mkstemp(dir=parent, prefix=f".{target.name}.", suffix=".tmp")
    except OSError as exc:
        raise OutputError(f"{option}: cannot write {given} ({_why(exc)})") from None
    os.close(fd)
    try:
        os.unlink(probe)
    except OSError:  # pragma: no cover - removed by someone else
        pass
    return OutputTarget(given, option, target, fmt)


def new_file_mode() -> int:
    """Permission bits of a new file under the current umask (``0o666 & ~umask``)."""
    # os.umask is the only portable way to read it: set, then restore at once.
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


@contextmanager
def open_output(path: str | os.PathLike[str] | OutputTarget, option: str = "--out", *,
                binary: bool = False) -> Iterator[IO[Any]]:
    """A file object to write one output into, atomically (see the module docstring).

    On standard output it yields ``sys.stdout`` (``sys.stdout.buffer`` when ``binary``),
    flushed at the end and never closed.
    """
    target = check_output(path, option)
    if target.path is None:
        stream: IO[Any] = sys.stdout.buffer if binary else sys.stdout
        yield stream
        stream.flush()
        return
    dest = target.path
    try:
        mode = stat.S_IMODE(os.stat(dest).st_mode)
    except OSError:
        mode = new_file_mode()
    try:
        fd, tmp = tempfile.mkstemp(dir=dest.parent, prefix=f".{dest.name}.", suffix=".tmp")
    except OSError as exc:
        raise OutputWriteError(exc.errno, f"{option}: cannot write {target.given} ({_why(exc)})") from None
    try:
        try:
            with os.fdopen(fd, "wb" if binary else "w", **({} if binary else {"encoding": "utf-8"})) as fh:
                yield fh
                fh.flush()
                os.fsync(fh.fileno())  # the data is on disk before the name points at it
            os.chmod(tmp, mode)
            os.replace(tmp, dest)
        except OSError as exc:
            if isinstance(exc, OutputWriteError):
                raise
            raise OutputWriteError(exc.errno, f"{option}: cannot write {target.given} ({_why(exc)})") from None
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def _new_dir_mode() -> int:
    """Permission bits of a new folder under the current umask (``0o777 & ~umask``)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o777 & ~mask


@contextmanager
def output_folder(path: str | os.PathLike[str], option: str = "--out", *, staged: bool = True) -> Iterator[Path]:
    """A folder for a command's files that appears only with them (never empty, never half
    filled, after a failure such as a full disk or Ctrl-C).

    An existing folder is yielded as it is (each file written into it atomically).  A new one:

    * ``staged=True``: a hidden temporary sibling (``.NAME.XXXX.tmp``, same file system) is
      yielded and renamed to ``path`` when the block ends; on any failure it is removed with
      what was written into it, and nothing appears.  Messages of :class:`OutputWriteError`
      raised in the block name ``path``, not the temporary folder.  (``path``'s parent must
      exist: :func:`check_output` of ``path`` says so before the work.)
    * ``staged=False``: ``path`` is made at once (with its missing parents) and yielded, for
      a command that writes its files as it goes; on a failure the folders made here are
      removed with what was written into them.

    Folders get mode ``0o777 & ~umask``. Failing to make the folder raises
    :class:`OutputWriteError` (``errno`` kept: a full disk is not a bad path).

    Examples
    --------
    >>> import tempfile
    >>> d = Path(tempfile.mkdtemp())
    >>> with output_folder(d / "run") as where:
    ...     write_text(where / "a.txt", "x")
    ...     sorted(p.name for p in d.iterdir()) != ["run"]   # not there yet
    True
    >>> sorted(p.name for p in (d / "run").iterdir()), sorted(p.name for p in d.iterdir())
    (['a.txt'], ['run'])
    """
    import shutil

    path = Path(path)
    if path.is_dir():
        yield path
        return
    mode = _new_dir_mode()
    if not staged:
        top = path
        while not top.parent.exists() and top.parent != top:
            top = top.parent
        try:
            path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OutputWriteError(exc.errno, f"{option}: cannot create {path} ({_why(exc)})") from None
        try:
            yield path
        except BaseException:
            shutil.rmtree(top, ignore_errors=True)
            raise
        return
    try:
        tmp = Path(tempfile.mkdtemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp"))
    except OSError as exc:
        raise OutputWriteError(exc.errno, f"{option}: cannot create {path} ({_why(exc)})") from None
    try:
        try:
            os.chmod(tmp, mode)
            yield tmp
        except OutputWriteError as exc:  # name the folder the user asked for
            raise OutputWriteError(exc.errno, exc.message.replace(str(tmp), str(path))) from None
        try:
            os.rename(tmp, path)
        except OSError as exc:
            if not path.is_dir():
                raise OutputWriteError(exc.errno, f"{option}: cannot create {path} ({_why(exc)})") from None
            for f in tmp.iterdir():  # made meanwhile by someone else: our files go into it
                os.replace(f, path / f.name)
            os.rmdir(tmp)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def write_bytes(path: str | os.PathLike[str] | OutputTarget, data: bytes, option: str = "--out") -> None:
    """Write ``data`` atomically to ``path`` (``-``: standard output)."""
    with open_output(path, option, binary=True) as fh:
        fh.write(data)


def write_text(path: str | os.PathLike[str] | OutputTarget, text: str, option: str = "--out") -> None:
    """Write ``text`` (UTF-8) atomically to ``path`` (``-``: standard output)."""
    with open_output(path, option) as fh:
        fh.write(text)


def to_jsonable(obj: Any) -> Any:
    """Convert NumPy scalars/arrays, tuples and enums for ``json``; non-finite floats become
    ``null`` (JSON has no NaN).

    Examples
    --------
    >>> to_jsonable({"a": np.arange(2), "b": (np.float64(0.5), float("inf"))})
    {'a': [0, 1], 'b': [0.5, None]}
    """
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return to_jsonable(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if hasattr(obj, "value") and hasattr(obj, "name") and not isinstance(obj, (int, float, str)):
        return obj.value  # enums
    return obj


def write_json(path: str | os.PathLike[str] | OutputTarget, obj: Any, option: str = "--out") -> None:
    """Write ``obj`` as indented JSON atomically (``-``: standard output).

    The text is built first, so an object that cannot be serialised leaves no file at all.
    """
    text = json.dumps(to_jsonable(obj), indent=2, allow_nan=False) + "\n"
    write_text(path, text, option)


def save_figure(fig: Any, path: str | os.PathLike[str] | OutputTarget, option: str = "--plot", *,
                dpi: int = 120) -> None:
    """Save a matplotlib figure atomically; the format is the suffix's (no suffix: PNG).

    The picture is rendered in memory first, so a rendering error leaves no file.
    """
    target = check_output(path, option, figure=True)
    fmt = target.format or "png"
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=dpi, bbox_inches="tight")
    write_bytes(target, buf.getvalue(), option)
