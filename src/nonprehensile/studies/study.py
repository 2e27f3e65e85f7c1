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
"""

from __future__ import annotations

import importlib
import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from nonprehensile.studies.store import canonical_json

__all__ = ["RunSpec", "Study", "KINDS", "summarize", "plot_study", "summary_lines"]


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
        One of :data:`KINDS` (how the store's rows are summarised and drawn).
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
            raise ValueError(f"kind: one of {', '.join(KINDS)} (got {self.kind!r})")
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


#: study kind -> (summary, text lines, figure) functions as "module:function"; each takes
#: (study entry of :meth:`.store.ResultsStore.study`, rows) (the text: also the summary)
KINDS: dict[str, tuple[str, str, str]] = {
    "rrt-vs-rgrrt": ("nonprehensile.experiments.rrt_vs_rgrrt:summary_from_rows",
                     "nonprehensile.experiments.rrt_vs_rgrrt:summary_text",
                     "nonprehensile.experiments.rrt_vs_rgrrt:plot_from_rows"),
    "planners": ("nonprehensile.experiments.planners:summary_from_rows",
                 "nonprehensile.experiments.planners:summary_text",
                 "nonprehensile.experiments.planners:plot_from_rows"),
    "sweep": ("nonprehensile.experiments.sweep:summary_from_rows", "nonprehensile.experiments.sweep:summary_text",
              "nonprehensile.experiments.sweep:plot_from_rows"),
    "demo": ("nonprehensile.studies.demo:summary_from_rows", "nonprehensile.studies.demo:summary_text",
             "nonprehensile.studies.demo:plot_from_rows"),
    "robustness": ("nonprehensile.control.robustness:summary_from_rows",
                   "nonprehensile.control.robustness:summary_text",
                   "nonprehensile.control.robustness:plot_from_rows"),
}


def _resolve(path: str) -> Callable[..., Any]:
    module, name = path.split(":")
    return getattr(importlib.import_module(module), name)


def _kind(entry: Mapping[str, Any]) -> tuple[str, str, str]:
    kind = entry["kind"]
    if kind not in KINDS:
        raise ValueError(f"--results: study {entry['name']!r} has an unknown kind {kind!r}")
    return KINDS[kind]


def summarize(entry: Mapping[str, Any], rows: list[dict[str, Any]]) -> dict[str, Any]:
    """A study's summary from its stored rows (by kind); ``entry`` is
    :meth:`.store.ResultsStore.study`'s dict."""
    return {"study": entry["name"], "kind": entry["kind"], **_resolve(_kind(entry)[0])(entry, rows)}


def summary_lines(entry: Mapping[str, Any], rows: list[dict[str, Any]]) -> list[str]:
    """The summary as text lines (by kind)."""
    return _resolve(_kind(entry)[1])(entry, summarize(entry, rows))


def plot_study(entry: Mapping[str, Any], rows: list[dict[str, Any]]) -> Any:
    """The study's figure (a matplotlib Figure) from its stored rows (by kind)."""
    return _resolve(_kind(entry)[2])(entry, rows)
