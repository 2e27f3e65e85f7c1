"""Shared CLI plumbing: one-line errors, atomic output files, JSON printing."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "ArgumentParser",
    "CLIError",
    "run_command",
    "positive_float",
    "positive_int",
    "nonnegative_int",
    "finite_float",
    "unit_interval_open",
    "check_output_path",
    "write_json_atomic",
    "save_figure_atomic",
    "print_json",
    "to_jsonable",
]


class CLIError(Exception):
    """A user error: printed as one line ``nonprehensile: error: ...``, exit status 2."""


class ArgumentParser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump) so that scripts can parse them."""

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(2)


def run_command(func: Callable[[argparse.Namespace], int | None], args: argparse.Namespace) -> int:
    """Run a sub-command, mapping user errors to one line on stderr and exit status 2."""
    try:
        status = func(args)
    except (CLIError, ValueError, FileNotFoundError, IsADirectoryError) as exc:
        message = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        sys.stderr.write(f"nonprehensile: error: {message}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("nonprehensile: interrupted\n")
        return 130
    return 0 if status is None else int(status)


def _number(kind: Callable[[str], Any], text: str) -> Any:
    try:
        value = kind(text)
    except ValueError:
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


def to_jsonable(obj: Any) -> Any:
    """Convert NumPy scalars/arrays, tuples, enums and dataclass-like objects for ``json``."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if hasattr(obj, "value") and hasattr(obj, "name") and not isinstance(obj, (int, float, str)):
        return obj.value  # enums
    return obj


def print_json(obj: Any) -> None:
    json.dump(to_jsonable(obj), sys.stdout, indent=2)
    sys.stdout.write("\n")


def check_output_path(path: str | os.PathLike[str]) -> Path:
    """The target of an output file, refused early (one line) if it cannot be written."""
    target = Path(path)
    if target.is_dir():
        raise CLIError(f"{target}: is a directory")
    parent = target.parent if str(target.parent) else Path(".")
    if not parent.exists():
        raise CLIError(f"{target}: directory {parent} does not exist")
    return target


def write_json_atomic(path: str | os.PathLike[str], obj: Any) -> None:
    """Write JSON through a temporary file and rename, so a failure leaves no half file."""
    target = check_output_path(path)
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as fh:
            json.dump(to_jsonable(obj), fh, indent=2)
            fh.write("\n")
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def save_figure_atomic(fig: Any, path: str | os.PathLike[str]) -> None:
    """Save a matplotlib figure atomically (format from the suffix of ``path``)."""
    target = check_output_path(path)
    suffix = target.suffix or ".png"
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=suffix)
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=120, bbox_inches="tight")
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
