"""Reading the project's user files (parameters, scenarios, tasks, plans): one-line errors.

Every failure is a ``ValueError`` whose message is one line starting with the file's path:
a missing file, a directory or other non-regular file, an unreadable one, one larger than
the cap, bytes that are not UTF-8, malformed YAML or JSON, nesting deeper than the cap,
duplicate mapping keys and YAML aliases that would expand past a node budget ("billion
laughs").

Examples
--------
>>> import tempfile, pathlib
>>> f = pathlib.Path(tempfile.mkdtemp()) / "bad.yaml"
>>> _ = f.write_text("name: [unclosed\\n")
>>> try:
...     read_yaml(f)
... except ValueError as exc:
...     print(str(exc).split(": ", 1)[1][:22])   # then the parser's words
malformed YAML (line 2
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

__all__ = ["read_yaml", "read_json", "read_text", "format_validation_error", "MAX_FILE_BYTES",
           "MAX_YAML_BYTES", "MAX_YAML_DEPTH", "MAX_YAML_NODES"]

#: Largest user file read (a plan of 10^5 steps is ~60 MB of JSON).
MAX_FILE_BYTES = 512 * 2**20
#: Largest YAML file read: tasks and scenarios are hand-written (a scenario of 100 000 input
#: rows is ~4 MB); YAML parsing is slow, so the cap is far below ``MAX_FILE_BYTES``.
MAX_YAML_BYTES = 16 * 2**20
#: Deepest nesting of YAML collections accepted (the project's files use 3 levels).
MAX_YAML_DEPTH = 64
#: Most YAML nodes a document may hold once its aliases are expanded: anchors and aliases
#: are allowed, but a "billion laughs" document (aliases of aliases) is refused before it is
#: built rather than expanded by validation.
MAX_YAML_NODES = 1_000_000

_YAML_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def read_text(path: str | Path, *, max_bytes: int = MAX_FILE_BYTES) -> str:
    """A user file's text; missing, a directory or other special file, unreadable, larger
    than ``max_bytes`` or not UTF-8 is a one-line ``ValueError`` naming the file.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> try:
    ...     read_text(d)
    ... except ValueError as exc:
    ...     print(str(exc).split(": ", 1)[1])
    not a regular file
    """
    path = Path(path)
    problem, data = _read_bytes(path, max_bytes)
    if problem:
        _fail(path, problem)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        return _fail(path, f"not UTF-8 text (byte {exc.start})")


def _read_bytes(path: Path, max_bytes: int) -> tuple[str, bytes]:
    # (what is wrong or "", the bytes)
    try:
        if not path.exists():
            return "no such file", b""
        if not path.is_file():  # a directory, FIFO, device: never read (a FIFO would block)
            return "not a regular file", b""
        with path.open("rb") as fh:
            # One byte past the cap: the size is judged on what was read, not on a stat()
            # that a growing file could outrun.
            data = fh.read(max_bytes + 1)
    except OSError as exc:
        return f"cannot read ({exc.strerror or type(exc).__name__})", b""
    except ValueError as exc:  # e.g. an embedded NUL byte in the name
        return f"cannot read ({exc})", b""
    if len(data) > max_bytes:
        return f"larger than {_size(max_bytes)}", b""
    return "", data


def _size(n: int) -> str:
    return f"{n // 2**20} MiB" if n >= 2**20 and n % 2**20 == 0 else f"{n} bytes"


def _fail(path: Path, what: str) -> Any:
    # repr-free, one line: a file name holding a newline must not split the message
    name = str(path).replace("\n", "\\n").replace("\r", "\\r")
    raise ValueError(f"{name}: {what}")


def _check_yaml_events(path: Path, text: str) -> None:
    """Walk the YAML event stream (no objects built) and refuse nesting deeper than
    ``MAX_YAML_DEPTH``, duplicate keys in a mapping, and a document whose aliases expand to
    more than ``MAX_YAML_NODES`` nodes."""
    # One frame per open collection: [anchor, size of its children, is a mapping, keys seen,
    # next node is a key?]
    stack: list[list[Any]] = []
    sizes: dict[str, int] = {}  # anchor -> expanded node count of the anchored node
    total = 0

    def line(event: Any) -> int:
        return event.start_mark.line + 1 if event.start_mark is not None else 0

    def count(n: int, event: Any) -> None:
        nonlocal total
        total += n
        if total > MAX_YAML_NODES:
            _fail(path, f"too many YAML nodes once aliases are expanded (more than {MAX_YAML_NODES:,}, "
                        f"line {line(event)})")
        if stack:
            stack[-1][1] += n

    def mapping_slot(key: str | None, event: Any) -> None:
        # In a mapping, node events alternate key, value; scalar keys are compared.
        if not stack or not stack[-1][2]:
            return
        frame = stack[-1]
        if frame[4] and key is not None and key != "<<":
            if key in frame[3]:
                _fail(path, f"duplicate key {key!r} (line {line(event)})")
            frame[3].add(key)
        frame[4] = not frame[4]

    for event in yaml.parse(text, Loader=_YAML_LOADER):
        if isinstance(event, yaml.ScalarEvent):
            mapping_slot(event.value, event)
            count(1, event)
            if event.anchor:
                sizes[event.anchor] = 1
        elif isinstance(event, yaml.AliasEvent):
            mapping_slot(None, event)
            if any(frame[0] == event.anchor for frame in stack):  # a cycle: never validated
                _fail(path, f"recursive YAML alias *{event.anchor} (line {line(event)})")
            count(sizes.get(event.anchor, 1), event)
        elif isinstance(event, (yaml.SequenceStartEvent, yaml.MappingStartEvent)):
            mapping_slot(None, event)
            if len(stack) >= MAX_YAML_DEPTH:
                _fail(path, f"nested too deeply (more than {MAX_YAML_DEPTH} levels, line {line(event)})")
            count(1, event)
            stack.append([event.anchor, 0, isinstance(event, yaml.MappingStartEvent), set(), True])
        elif isinstance(event, (yaml.SequenceEndEvent, yaml.MappingEndEvent)):
            anchor, children = stack.pop()[:2]
            if stack:  # the parent's share of this collection's children
                stack[-1][1] += children
            if anchor:
                sizes[anchor] = 1 + children


def read_yaml(path: str | Path) -> Any:
    """Parse a YAML file safely; every failure is a one-line ``ValueError`` naming the file
    (and the line where the parser knows it).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "twice.yaml"
    >>> _ = f.write_text("goal: {x: 1}\\ngoal: {x: 2}\\n")
    >>> try:
    ...     read_yaml(f)
    ... except ValueError as exc:
    ...     print(str(exc).split(": ", 1)[1])
    duplicate key 'goal' (line 2)
    """
    path = Path(path)
    text = read_text(path, max_bytes=MAX_YAML_BYTES)
    try:
        _check_yaml_events(path, text)
        return yaml.load(text, Loader=_YAML_LOADER)  # a safe loader (CSafeLoader or SafeLoader)
    except yaml.reader.ReaderError as exc:  # a control character or similar
        ch = exc.character if isinstance(exc.character, int) else ord(exc.character)
        return _fail(path, f"malformed YAML (character U+{ch:04X} not allowed, at position {exc.position})")
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        problem = " ".join(str(getattr(exc, "problem", None) or "").split())
        where = [f"line {mark.line + 1}"] if mark is not None else []
        where += [problem] if problem else []
        return _fail(path, "malformed YAML" + (f" ({': '.join(where)})" if where else ""))
    except RecursionError:
        return _fail(path, "nested too deeply")


def _no_constant(name: str) -> Any:
    raise ValueError(f"non-finite number {name}")


def read_json(path: str | Path) -> Any:
    """Parse a JSON file strictly: ``NaN``/``Infinity`` literals, syntax errors and absurd
    nesting are one-line ``ValueError`` s naming the file.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "plan.json"
    >>> _ = f.write_text('{"dt": NaN}')
    >>> try:
    ...     read_json(f)
    ... except ValueError as exc:
    ...     print(str(exc).split(": ", 1)[1])
    not valid JSON (non-finite number NaN)
    """
    path = Path(path)
    text = read_text(path)
    try:
        return json.loads(text, parse_constant=_no_constant)
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON (line {exc.lineno})") from None
    except RecursionError:
        raise ValueError(f"{path}: not valid JSON (nested too deeply)") from None
    except ValueError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from None


def format_validation_error(exc: ValidationError, prefix: str = "") -> str:
    """The first pydantic error as one line: ``field.path: message``.

    A nested validator's own ``"name: message"`` (e.g. from ``Params``) is joined to the
    path: ``params.m: must be > 0``.

    Examples
    --------
    >>> from pydantic import BaseModel
    >>> class Inputs(BaseModel):
    ...     values: list[tuple[float, float, float]]
    >>> try:
    ...     Inputs(values=[(0.0, 0.0)])
    ... except ValidationError as exc:
    ...     print(format_validation_error(exc))
    values.0.2: Field required
    """
    err = exc.errors()[0]
    loc = ".".join(str(p) for p in err.get("loc", ()))
    msg = str(err.get("msg", "invalid"))
    for head in ("Value error, ", "Assertion failed, "):
        msg = msg.removeprefix(head)
    msg = msg.splitlines()[0] if msg else "invalid"
    if not loc:  # a model-level check: its message already names the field
        return f"{prefix}{msg}"
    if re.match(r"^[A-Za-z_][\w.]*: ", msg):
        return f"{prefix}{loc}.{msg}"
    return f"{prefix}{loc}: {msg}"
