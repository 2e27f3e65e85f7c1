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
import math
import re
from pathlib import Path
from typing import Annotated, Any

import yaml
from pydantic import AfterValidator, BeforeValidator, ValidationError

__all__ = ["NameText", "DescriptionText", "read_yaml", "read_json", "read_text", "format_validation_error", "MAX_FILE_BYTES",
           "MAX_YAML_BYTES", "MAX_YAML_DEPTH", "MAX_YAML_NODES", "Number", "bounded", "as_number",
           "as_count", "counted",
           "refuse_nulls", "one_line_text"]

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
# a plain decimal number (what YAML 1.1 leaves as text when the exponent has no dot)
_DECIMAL = re.compile(r"^\s*[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?\s*$")


#: the first bytes of every SQLite database file (a study's ``--results`` store)
SQLITE_HEADER = b"SQLite format 3\x00"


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
    if data.startswith(SQLITE_HEADER):  # e.g. a study's --results store given to plot
        return _fail(path, "an SQLite database (a study's results store?), not a text file: `nonprehensile report "
                           "FILE.sqlite --out page.html` and `nonprehensile experiment summary FILE.sqlite` read "
                           "a results store")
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


class _NonFinite:
    """A ``NaN`` / ``Infinity`` literal, or a float beyond the float range, as parsed: kept in
    place so that the error can say where it is."""

    __slots__ = ("text",)

    def __init__(self, text: str) -> None:
        self.text = text


def _first_non_finite(data: Any) -> tuple[str, str] | None:
    """``(field, literal)`` of the first :class:`_NonFinite` in document order, the field
    written as the validation errors write it (``segments.1.path.object_world.12.3``)."""
    stack: list[tuple[Any, tuple[str, ...]]] = [(data, ())]
    while stack:
        node, where = stack.pop()
        if isinstance(node, _NonFinite):
            return ".".join(where), node.text
        if isinstance(node, dict):
            stack.extend((v, (*where, str(k))) for k, v in reversed(list(node.items())))
        elif isinstance(node, list):
            stack.extend((v, (*where, str(i))) for i, v in reversed(list(enumerate(node))))
    return None


#: a JSON string, or a number-like token outside one
_JSON_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|(NaN|-?Infinity|-?\d+(?:\.\d+)?(?:[eE][+-]?\d+)?)')


_MAYBE_OVERFLOW = re.compile(r"[eE]\+?\d{3}|\d{309}")


def _non_finite_position(text: str) -> tuple[int, int] | None:
    """(line, column), from 1, of the first non-finite number literal outside a string."""
    for m in _JSON_TOKEN.finditer(text):
        token = m.group(1)
        if token is None or (token[-1].isdigit() and math.isfinite(float(token))):
            continue
        line = text.count("\n", 0, m.start()) + 1
        return line, m.start() - (text.rfind("\n", 0, m.start()) + 1) + 1
    return None


def read_json(path: str | Path) -> Any:
    """Parse a JSON file strictly: ``NaN``/``Infinity`` literals (and numbers beyond the float
    range), syntax errors and absurd nesting are one-line ``ValueError`` s naming the file, and
    a non-finite number names its field and its line and column.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "plan.json"
    >>> _ = f.write_text('{"dt": 0.01,\\n "path": {"times": [0, 1e999]}}')
    >>> try:
    ...     read_json(f)
    ... except ValueError as exc:
    ...     print(str(exc).split(": ", 1)[1])
    path.times.1: non-finite number 1e999, not valid JSON (line 2, column 24)
    """
    path = Path(path)
    text = read_text(path)
    found: list[_NonFinite] = []

    def constant(token: str) -> _NonFinite:
        found.append(_NonFinite(token))
        return found[-1]

    def number(token: str) -> float | _NonFinite:
        x = float(token)
        return x if math.isfinite(x) else constant(token)

    # a float can only overflow with a 3-digit exponent or 309 digits: otherwise json's own fast float
    overflow = _MAYBE_OVERFLOW.search(text) is not None
    try:
        data = json.loads(text, parse_constant=constant, parse_float=number if overflow else float)
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON (line {exc.lineno})") from None
    except RecursionError:
        raise ValueError(f"{path}: not valid JSON (nested too deeply)") from None
    except ValueError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from None
    if found:
        try:
            first = _first_non_finite(data)
        except RecursionError:  # pragma: no cover - json.loads refuses deeper nesting first
            first = None
        where, token = first if first is not None else ("", found[0].text)
        at = _non_finite_position(text)
        position = f" (line {at[0]}, column {at[1]})" if at else ""
        raise ValueError(f"{path}: {where + ': ' if where else ''}non-finite number {token}, not valid JSON{position}")
    return data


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


# ------------------------------------------------------------------ field vocabulary
def as_number(value: Any, low: float = -math.inf, high: float = math.inf, *,
              low_open: bool = False) -> float:
    """``value`` as a finite float within ``[low, high]`` (``(low, high]`` when ``low_open``);
    otherwise a ``ValueError`` without the field name (pydantic adds the location).

    Booleans, ``None``, containers and words are refused: a YAML ``true`` is never a physical
    quantity.  A string is taken only when it is a plain decimal number such as ``"1e4"``:
    YAML 1.1 reads an exponent without a dot (``1e4``) as text, and users write it so.

    Examples
    --------
    >>> as_number(3)
    3.0
    >>> for bad in (float("nan"), True, "1e308"):
    ...     try:
    ...         as_number(bad, high=1e4)
    ...     except ValueError as exc:
    ...         print(exc)
    must be finite (got nan)
    must be a number (got True)
    must be <= 10000 (got 1e+308)
    >>> as_number("1e3")
    1000.0
    """
    if isinstance(value, str) and _DECIMAL.match(value):
        value = float(value)  # may be inf ("1e400"): refused below
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        if type(value).__module__ == "numpy" and hasattr(value, "dtype") and value.dtype.kind in "iuf":
            value = value.item()  # a numpy scalar from Python callers
        else:
            text = repr(value)
            raise ValueError(f"must be a number (got {text if len(text) <= 40 else text[:37] + '...'})")
    try:
        x = float(value)
    except OverflowError:  # an int beyond the float range
        raise ValueError("must be finite (got an integer beyond the float range)") from None
    if not math.isfinite(x):
        raise ValueError(f"must be finite (got {x})")
    if low_open and not x > low:
        raise ValueError(f"must be > {low:g} (got {x:g})")
    if not x >= low:
        raise ValueError(f"must be >= {low:g} (got {x:g})")
    if not x <= high:
        raise ValueError(f"must be <= {high:g} (got {x:g})")
    return x


def as_count(value: Any, low: int, high: int) -> int:
    """``value`` as an integer in ``[low, high]``: an int, or a float or decimal string with
    no fractional part (``1e5``); ``1.5``, booleans and words are refused.

    Examples
    --------
    >>> as_count("1e5", 1, 10**6), as_count(3.0, 1, 10)
    (100000, 3)
    """
    if isinstance(value, bool):
        raise ValueError(f"must be a whole number (got {value!r})")
    if isinstance(value, int) or (type(value).__module__ == "numpy" and getattr(value, "dtype", None) is not None
                                  and value.dtype.kind in "iu"):
        n = int(value)
    else:
        x = as_number(value)
        if x != math.floor(x):
            raise ValueError(f"must be a whole number (got {x:g})")
        n = int(x)
    if not low <= n <= high:
        raise ValueError(f"must be in [{low:,}, {high:,}] (got {n:,})" if abs(n) < 10**30 else
                         f"must be in [{low:,}, {high:,}]")
    return n


def counted(low: int, high: int) -> Any:
    """A pydantic field type: an integer in ``[low, high]`` (see :func:`as_count`)."""
    return Annotated[int, BeforeValidator(lambda v: as_count(v, low, high))]


def bounded(low: float = -math.inf, high: float = math.inf, *, low_open: bool = False) -> Any:
    """A pydantic field type: a finite float in ``[low, high]`` (see :func:`as_number`)."""
    return Annotated[float, BeforeValidator(lambda v: as_number(v, low, high, low_open=low_open))]


#: A pydantic field type: any finite float (no bool, no string).
Number = bounded()


def refuse_nulls(data: Any) -> Any:
    """For a model's ``mode="before"`` validator: an explicit ``null`` is an error naming the
    key, never "use the default" (a file cut off after ``goal:`` must not run on defaults)."""
    if isinstance(data, dict):
        for key, value in data.items():
            if value is None:
                raise ValueError(f"{key}: empty value (null); give a value, or leave the key out for the default")
    return data


def one_line_text(value: Any, max_chars: int) -> str:
    """``value`` as one line of printable text of at most ``max_chars`` characters."""
    if not isinstance(value, str):
        raise ValueError(f"must be text (got {type(value).__name__})")
    if len(value) > max_chars:
        raise ValueError(f"longer than {max_chars} characters")
    if not value.isprintable():
        raise ValueError("must be one line of printable text")
    return value


def _name_text(value: str) -> str:
    value = one_line_text(value, 200)
    if not value.strip():
        raise ValueError("must not be empty")
    return value


def _description_text(value: str) -> str:
    if len(value) > 10_000:
        raise ValueError("must be text of at most 10000 characters")
    return value


#: A file's ``name`` field: one printable line, not empty, at most 200 characters.
NameText = Annotated[str, AfterValidator(_name_text)]
#: A file's ``description`` field: text of at most 10,000 characters.
DescriptionText = Annotated[str, AfterValidator(_description_text)]
