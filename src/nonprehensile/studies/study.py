"""Frozen descriptions of a study and its runs, and the registry of study kinds.

A study is a list of independent runs.  Each run is a :class:`RunSpec` (study name, task,
planner, seed, parameters: hashable, with a stable :attr:`RunSpec.key`) that a pure,
module-level run function turns into a result row; a :class:`Study` holds the runs, the
run function, the definition the store checks (task, samples, ...; not the number of runs,
so a study may be extended) and a context shipped once to every worker (the task or the
plan as JSON, so that a remote worker needs no file of ours).

A run function has the signature ``run(context, spec) -> dict`` with the keys ``status``
(str), ``metrics`` (a JSON-able dict), ``time_s`` and ``compile_s`` (seconds; compilation
apart); the runner adds the wall time, the worker and the product's version.

A study's *kind* (:class:`StudyKind`: its summary, text and figure functions) says how the
store's rows are summarised and drawn, from the rows alone.  Kinds are registered by name
(:func:`register_kind`, :data:`KINDS`); the built-in ones by :mod:`nonprehensile.studies.kinds`
(loaded with the package), which sits above the experiments and the robustness study: this
module, the store and the runner import neither.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from nonprehensile.studies.canonical import canonical_json

__all__ = ["RunSpec", "Study", "StudyKind", "KINDS", "register_kind", "summarize", "plot_study", "summary_lines"]


@dataclass(frozen=True)
class RunSpec:
    """One run of a study (immutable, hashable).

    Parameters
    ----------
    study : str
        The study's name.
    task : str
        The task's name.
    planner : str or None
        The planner (None where the study has none, e.g. a robustness study).
    seed : int
        The run's seed (a robustness study: the run index k of ``SeedSequence([seed, k])``).
    params : tuple of (name, value)
        Further parameters (a swept value, the sample cap), sorted by name.

    Examples
    --------
    >>> s = RunSpec("sweep-mu", "grasp-8.2", "rg-rrt", 3, (("mu", 1.25),))
    >>> s.key
    'sweep-mu:grasp-8.2:rg-rrt:3:mu=1.25'
    >>> s.param("mu"), s.to_dict()["params"]
    (1.25, {'mu': 1.25})
    """

    study: str
    task: str
    planner: str | None
    seed: int
    params: tuple[tuple[str, Any], ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.study, str) or not self.study or ":" in self.study:
            raise ValueError(f"study: a non-empty name without ':' (got {self.study!r})")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"seed: a non-negative integer (got {self.seed!r})")
        object.__setattr__(self, "params", tuple(sorted((str(k), v) for k, v in self.params)))
        json.dumps(dict(self.params), allow_nan=False)  # a parameter must be plain JSON

    @property
    def key(self) -> str:
        """The stable key: ``study:task:planner:seed`` and ``:name=value`` for each parameter
        (values in canonical JSON); the store's primary key."""
        tail = "".join(f":{k}={canonical_json(v)}" for k, v in self.params)
        return f"{self.study}:{self.task}:{self.planner or '-'}:{self.seed}{tail}"

    def param(self, name: str, default: Any = None) -> Any:
        return dict(self.params).get(name, default)

    def to_dict(self) -> dict[str, Any]:
        return {"key": self.key, "study": self.study, "task": self.task, "planner": self.planner,
                "seed": self.seed, "params": dict(self.params)}


@dataclass(frozen=True)
class Study:
    """A study: its runs, its run function and what the store checks.

    Parameters
    ----------
    name : str
        The study's name in the store.
    kind : str
        A registered kind, one of :data:`KINDS` (how the store's rows are summarised and
        drawn).
    definition : Mapping
        What makes two studies the same (task, samples, ...), JSON-able; the store refuses a
        study of the same name with another definition.  Kept as canonical JSON.
    runs : tuple of RunSpec
        Every run, in the order they are submitted.
    run : callable
        A module-level ``run(context, spec) -> dict`` (picklable by reference).
    context : any
        Data every run needs, shipped once to each worker (JSON-able or picklable).
    """

    name: str
    kind: str
    definition: Mapping[str, Any]
    runs: tuple[RunSpec, ...]
    run: Callable[[Any, RunSpec], dict[str, Any]] = field(compare=False)
    context: Any = field(default=None, compare=False, hash=False, repr=False)

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"kind: one of {', '.join(sorted(KINDS))} (got {self.kind!r})")
        object.__setattr__(self, "definition", json.loads(canonical_json(dict(self.definition))))
        object.__setattr__(self, "runs", tuple(self.runs))
        keys = [r.key for r in self.runs]
        if len(set(keys)) != len(keys):
            raise ValueError(f"runs: two runs share a key ({_first_duplicate(keys)})")
        if any(r.study != self.name for r in self.runs):
            raise ValueError(f"runs: every run must name study {self.name!r}")
        if not callable(self.run) or "<locals>" in getattr(self.run, "__qualname__", "<locals>"):
            raise ValueError("run: expected a module-level function (picklable by reference)")

    def __hash__(self) -> int:
        return hash((self.name, self.kind, canonical_json(self.definition), self.runs))


def _first_duplicate(keys: list[str]) -> str:
    seen: set[str] = set()
    for k in keys:
        if k in seen:
            return k
        seen.add(k)
    return ""


@dataclass(frozen=True)
class StudyKind:
    """How the store's rows of one kind of study are summarised and drawn: the kind's name and
    its three functions, each taking the study's entry (:meth:`.store.ResultsStore.study`'s
    dict) first.

    Parameters
    ----------
    name : str
        The kind's name (a :attr:`Study.kind`, kept in the store).
    summary : callable
        ``summary(entry, rows) -> dict``: the summary, from the stored rows alone.
    text : callable
        ``text(entry, summary) -> list of str``: the summary as text lines.
    figure : callable
        ``figure(entry, rows) -> matplotlib Figure``.

    Examples
    --------
    >>> k = StudyKind("count", lambda e, rows: {"runs": len(rows)}, lambda e, s: [f"{s['runs']} runs"],
    ...               lambda e, rows: None)
    >>> k.text({}, k.summary({}, [{}, {}]))
    ['2 runs']
    """

    name: str
    summary: Callable[[Mapping[str, Any], list[dict[str, Any]]], dict[str, Any]] = field(compare=False)
    text: Callable[[Mapping[str, Any], dict[str, Any]], list[str]] = field(compare=False)
    figure: Callable[[Mapping[str, Any], list[dict[str, Any]]], Any] = field(compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name or ":" in self.name:
            raise ValueError(f"name: a non-empty kind name without ':' (got {self.name!r})")
        for what in ("summary", "text", "figure"):
            if not callable(getattr(self, what)):
                raise ValueError(f"{what}: expected a function (got {type(getattr(self, what)).__name__})")


_KINDS: dict[str, StudyKind] = {}
#: the registered study kinds by name (read-only; :func:`register_kind` adds one).  The
#: built-in kinds are registered by :mod:`nonprehensile.studies.kinds`, which importing any
#: part of :mod:`nonprehensile.studies` loads.
KINDS: Mapping[str, StudyKind] = MappingProxyType(_KINDS)


def register_kind(kind: StudyKind) -> StudyKind:
    """Register a study kind (a study of that kind can be made, and its stored rows summarised
    and drawn); returns it.  A kind's name is registered once: registering the same name again
    is refused, but for a kind of the same functions (its module imported again), which
    replaces it.

    Examples
    --------
    >>> sorted(KINDS)[:3]
    ['demo', 'planners', 'robustness']
    >>> register_kind(KINDS["demo"]).name
    'demo'
    """
    if not isinstance(kind, StudyKind):
        raise ValueError(f"kind: expected a StudyKind (got {type(kind).__name__})")
    old = _KINDS.get(kind.name)
    if old is not None and _functions(old) != _functions(kind):  # the same functions: a module imported again
        raise ValueError(f"kind: a study kind named {kind.name!r} is registered already")
    _KINDS[kind.name] = kind
    return kind


def _functions(kind: StudyKind) -> tuple[tuple[str, str], ...]:
    return tuple((getattr(f, "__module__", "") or "", getattr(f, "__qualname__", "") or "")
                 for f in (kind.summary, kind.text, kind.figure))


def _kind(entry: Mapping[str, Any]) -> StudyKind:
    kind = entry["kind"]
    if kind not in _KINDS:
        raise ValueError(f"entry: study {entry['name']!r} has an unknown kind {kind!r} "
                         f"(registered: {', '.join(sorted(_KINDS))})")
    return _KINDS[kind]


def summarize(entry: Mapping[str, Any], rows: list[dict[str, Any]]) -> dict[str, Any]:
    """A study's summary from its stored rows (by kind); ``entry`` is
    :meth:`.store.ResultsStore.study`'s dict."""
    return {"study": entry["name"], "kind": entry["kind"], **_kind(entry).summary(entry, rows)}


def summary_lines(entry: Mapping[str, Any], rows: list[dict[str, Any]]) -> list[str]:
    """The summary as text lines (by kind)."""
    return _kind(entry).text(entry, summarize(entry, rows))


def plot_study(entry: Mapping[str, Any], rows: list[dict[str, Any]]) -> Any:
    """The study's figure (a matplotlib Figure) from its stored rows (by kind)."""
    return _kind(entry).figure(entry, rows)
