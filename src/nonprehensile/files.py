"""Reading the project's user files (parameters, scenarios, tasks): one-line errors.

Examples
--------
>>> import tempfile, pathlib
>>> f = pathlib.Path(tempfile.mkdtemp()) / "bad.yaml"
>>> _ = f.write_text("name: [unclosed\\n")
>>> try:
...     read_yaml(f)
... except ValueError as exc:
...     print(str(exc).split(": ", 1)[1])
malformed YAML (line 2)
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

__all__ = ["read_yaml", "read_json", "read_text", "format_validation_error", "MAX_FILE_BYTES"]

#: Largest user file read (a plan of 10^5 steps is ~60 MB of JSON).
MAX_FILE_BYTES = 512 * 2**20


def read_text(path: str | Path) -> str:
    """A user file's text; missing, a directory, unreadable, too large or not UTF-8 is a
    one-line ``ValueError`` naming the file."""
    path = Path(path)
    try:
        if not path.exists():
            raise ValueError(f"{path}: no such file")
        if not path.is_file():
            raise ValueError(f"{path}: not a regular file")
        if path.stat().st_size > MAX_FILE_BYTES:
            raise ValueError(f"{path}: larger than {MAX_FILE_BYTES // 2**20} MiB")
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not UTF-8 text") from None
    except OSError as exc:
        raise ValueError(f"{path}: cannot read ({exc.strerror or type(exc).__name__})") from None


def read_yaml(path: str | Path) -> Any:
    """Parse a YAML file; a syntax error is a one-line ``ValueError`` naming file and line."""
    path = Path(path)
    text = read_text(path)
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark is not None else ""
        raise ValueError(f"{path}: malformed YAML{where}") from None
    except RecursionError:
        raise ValueError(f"{path}: nested too deeply") from None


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
