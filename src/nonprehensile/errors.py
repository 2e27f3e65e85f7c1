"""What went wrong, as a type: bad input apart from a plan that could not be made.

Both are :class:`ValueError` subclasses, so code that caught ``ValueError`` before still
catches them; the command line tells them apart (:data:`nonprehensile.cli.common.EXIT_BAD_INPUT`
for an :class:`InputError`, :data:`~nonprehensile.cli.common.EXIT_NOT_SOLVED` for a
:class:`PlanningFailure`).  A plain ``ValueError`` (pydantic's validation errors, NumPy's)
still counts as bad input.

Examples
--------
>>> from nonprehensile.errors import InputError, PlanningFailure
>>> try:
...     raise InputError("mass: must be > 0 (got -1)")
... except ValueError as exc:
...     print(type(exc).__name__, exc)
InputError mass: must be > 0 (got -1)
>>> issubclass(PlanningFailure, ValueError) and not issubclass(PlanningFailure, InputError)
True
"""

from __future__ import annotations

__all__ = ["InputError", "PlanningFailure", "PlannerUnavailable", "PlantUnavailable"]


class InputError(ValueError):
    """An argument, field or file the caller gave is not valid; the message starts with its name
    (``"field: what is wrong (got value)"``), one line."""


class PlanningFailure(ValueError):
    """The input was valid but the planner met a state it cannot go on from (e.g. a segment
    that would have to start on a face its planner cannot hold); the message says why, one line.
    A planner that merely runs out of its budget does not raise: its result's status says so."""


class PlannerUnavailable(ImportError):
    """A registered planner cannot run here: what it needs is not installed (one line naming it,
    e.g. the extra that installs OMPL); the command line exits 2."""


class PlantUnavailable(ImportError):
    """A plant asked for by name cannot run here: what it needs is not installed (one line
    naming it, e.g. the extra that installs MuJoCo); the command line exits 2."""
