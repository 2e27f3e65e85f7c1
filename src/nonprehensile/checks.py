"""The argument checks shared by the library: one line naming the argument, as an
:class:`~nonprehensile.errors.InputError`.

Each check returns the value converted (``float``, ``int``, ``bool``, ``str``, an array) so a
caller can write ``n = checks.integer("n_inputs", n_inputs, 1, 10**6)``.  ``bool`` (and
``np.bool_``) is never taken for a number or a count, though Python counts ``True`` as 1: a
flag passed where a count was meant is a mistake worth a message.

Examples
--------
>>> from nonprehensile import checks
>>> checks.number("dt", 0.01, low=0.0)
0.01
>>> checks.integer("seed", 3, 0, 2**63 - 1)
3
>>> checks.number("dt", True)
Traceback (most recent call last):
    ...
nonprehensile.errors.InputError: dt: expected a number, got True
>>> checks.integer("n_check", 0, 1, 10**6)
Traceback (most recent call last):
    ...
nonprehensile.errors.InputError: n_check: expected an integer in [1, 1,000,000], got 0
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nonprehensile.errors import InputError

__all__ = ["is_number", "is_integer", "is_flag", "number", "integer", "seed", "flag", "choice", "fraction", "face",
           "vector"]


def is_number(v: Any) -> bool:
    """A real number (Python or NumPy), not a bool."""
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))


def is_integer(v: Any) -> bool:
    """An integer (Python or NumPy), not a bool."""
    return isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_))


def is_flag(v: Any) -> bool:
    """True or False (Python's or NumPy's)."""
    return isinstance(v, (bool, np.bool_))


def number(name: str, v: Any, *, low: float | None = None, high: float | None = None,
           strict: bool = True) -> float:
    """``v`` as a finite float; above ``low`` and below ``high`` when given (``strict``: the
    bounds themselves excluded)."""
    if not is_number(v):
        raise InputError(f"{name}: expected a number, got {v!r}")
    if not math.isfinite(v):
        raise InputError(f"{name}: must be finite (got {v})")
    if low is not None and (v <= low if strict else v < low):
        raise InputError(f"{name}: must be {'>' if strict else '>='} {low:g} (got {v})")
    if high is not None and (v >= high if strict else v > high):
        raise InputError(f"{name}: must be {'<' if strict else '<='} {high:g} (got {v})")
    return float(v)


def integer(name: str, v: Any, low: int, high: int) -> int:
    """``v`` as an int in ``[low, high]``."""
    if not is_integer(v) or not low <= v <= high:
        raise InputError(f"{name}: expected an integer in [{low:,}, {high:,}], got {v!r}")
    return int(v)


def seed(name: str, v: Any) -> int | None:
    """A random seed: an integer in [0, 2**63) (what NumPy's generators take), or ``None``.

    >>> seed("seed", None), seed("seed", 7)
    (None, 7)
    """
    if v is None:
        return None
    if not is_integer(v) or not 0 <= v < 2**63:
        raise InputError(f"{name}: must be an integer in [0, 2**63) or None (got {v!r})")
    return int(v)


def flag(name: str, v: Any) -> bool:
    """``v`` as a bool; only ``True`` or ``False`` (or NumPy's) are taken."""
    if not isinstance(v, (bool, np.bool_)):
        raise InputError(f"{name}: must be True or False (got {v!r})")
    return bool(v)


def choice(name: str, v: Any, choices: Sequence[str]) -> str:
    """``v``, one of the strings ``choices``."""
    if not isinstance(v, str) or v not in choices:
        raise InputError(f"{name}: expected one of {', '.join(choices)}, got {v!r}")
    return v


def fraction(name: str, v: Any) -> float:
    """``v`` in ``[0, 1)`` (a margin, an error as a share)."""
    x = number(name, v, low=0.0, strict=False)
    if not x < 1.0:
        raise InputError(f"{name}: must be < 1 (got {v!r})")
    return x


def face(name: str, v: Any, *, allow_none: bool = False) -> int | None:
    """A face index (any integer: faces repeat with the block's turns), or ``None`` when allowed."""
    if v is None and allow_none:
        return None
    if not is_integer(v):
        what = "an integer face index or None" if allow_none else "an integer face index"
        raise InputError(f"{name}: expected {what}, got {v!r}")
    return int(v)


def vector(name: str, v: Any, size: int, *, positive: bool = False) -> NDArray[np.float64]:
    """``v`` as a float array of ``size`` finite numbers (each > 0 if ``positive``)."""
    if isinstance(v, (str, bytes)):
        raise InputError(f"{name}: expected {size} finite numbers, got {v!r}")
    try:
        a = np.asarray(v, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected {size} numbers") from None
    if a.shape != (size,) or not np.all(np.isfinite(a)):
        raise InputError(f"{name}: expected {size} finite numbers, got {v!r}")
    if positive and np.any(a <= 0):
        raise InputError(f"{name}: every component must be > 0 (got {v!r})")
    return a
