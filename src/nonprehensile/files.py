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

import re
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

__all__ = ["read_yaml", "format_validation_error"]


def read_yaml(path: str | Path) -> Any:
    """Parse a YAML file; a syntax error is a one-line ``ValueError`` naming file and line."""
    path = Path(path)
    try:
        return yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark is not None else ""
        raise ValueError(f"{path}: malformed YAML{where}") from None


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
