"""The planners, by name: the one list of them, read by the command line, the task files, the
experiments and the plan files.

An entry (:class:`PlannerSpec`) is a planner's name, a one-line summary (``plan --help``
shows it), the :class:`~nonprehensile.planning.search.interface.Strategy` it runs our tree search with
(None for a planner with its own search, such as OMPL's), the optional extra it needs, and its
factory: ``factory(problem, propagator, options)`` builds the planner from a
:class:`~nonprehensile.planning.search.problem.PlanningProblem`, its propagator and the
:class:`PlannerOptions`; the planner has ``name`` and ``solve(termination=None)``, which
returns a :class:`~nonprehensile.planning.palm.result.PlanResult`.  A tree planner needs no factory:
its strategy runs in :class:`~nonprehensile.planning.palm.rrt.RRTPlanner`, in one segment as in
every segment of a multi-mode plan.

Built in, in this order (the order of ``--help`` and of the studies' tables): ours, RG-RRT,
RRT and SST (anytime, minimising the task's cost; single-mode tasks), then
OMPL's control planners (``pip install 'nonprehensile[compare]'``).  :func:`register`
adds a planner for the rest of the process and :func:`registered` for a ``with`` block
(``docs/planning.md``, "Adding a planner"); a study's workers in other processes see only what
their own imports register.

Examples
--------
>>> names()
('rg-rrt', 'rrt', 'sst', 'ompl-rrt', 'ompl-kpiece1', 'ompl-est')
>>> names(tree=True), DEFAULT_PLANNER
(('rg-rrt', 'rrt'), 'rg-rrt')
>>> get("ompl-kpiece1").extra, get("rrt").strategy.reach
('compare', False)
>>> try:
...     get("prm")
... except ValueError as exc:
...     print(exc)
planner: expected one of rg-rrt, rrt, sst, ompl-rrt, ompl-kpiece1, ompl-est, got 'prm'
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from nonprehensile import checks
from nonprehensile.errors import InputError, PlannerUnavailable
from nonprehensile.planning.palm.ompl_planners import OMPL_EXTRA, OMPLPlanner, import_ompl
from nonprehensile.planning.palm.result import PlanResult
from nonprehensile.planning.palm.rrt import RRTPlanner
from nonprehensile.planning.palm.sst import SST_NAME, SSTPlanner
from nonprehensile.planning.search.interface import MAX_SAMPLES, NEAREST_METHODS, RG_RRT, RRT, Strategy, check_count
from nonprehensile.planning.search.state_space import DEFAULT_GOAL_BIAS

__all__ = ["PlannerSpec", "PlannerOptions", "PlannerUnavailable", "register", "unregister", "registered", "get",
           "names", "build", "expected", "plan", "DEFAULT_PLANNER", "OMPL_EXTRA"]

#: The planner of a single-mode task unless asked otherwise (a multi-mode task names its own).
DEFAULT_PLANNER = RG_RRT.name


@dataclass(frozen=True)
class PlannerOptions:
    """What every planner is built with (each takes what applies to it and checks it).

    Parameters
    ----------
    seed : int or None
        The same seed gives the same plan.
    max_samples : int
        Tree-size cap (a termination's ``max_samples`` replaces it).
    goal_bias : float
        Probability of sampling the goal (the task's).
    max_iterations : int or None
        Cap on samples drawn (ours) or propagations (OMPL's); None: ``50 * max_samples``.
    nearest : {"grid", "brute", "kdtree"}
        Our tree search's nearest-neighbour method (all exact: the same plan).
    keep_tree : bool
        Attach the tree to the result.
    task : str or None
        The task's name, recorded in the result.
    cost : CostSpec or None
        The task's cost (read by the planners that minimise one: SST); None: duration.
    """

    seed: int | None = None
    max_samples: int = 10_000
    goal_bias: float = DEFAULT_GOAL_BIAS
    max_iterations: int | None = None
    nearest: str = "grid"
    keep_tree: bool = True
    task: str | None = None
    cost: Any = None


def _tree_factory(strategy: Strategy) -> Callable[[Any, Any, PlannerOptions], Any]:
    """The factory of a tree planner: our search with ``strategy``."""

    def factory(problem: Any, propagator: Any, options: PlannerOptions) -> Any:
        return RRTPlanner(problem, propagator, strategy=strategy, max_samples=options.max_samples, seed=options.seed,
                          goal_bias=options.goal_bias, max_iterations=options.max_iterations,
                          nearest=options.nearest, keep_tree=options.keep_tree, task=options.task)

    return factory


@dataclass(frozen=True)
class PlannerSpec:
    """One registered planner (module docstring).

    Parameters
    ----------
    name : str
        The name ``--planner``, task files, plan files and studies use.
    summary : str
        One line for ``--help``.
    strategy : Strategy or None
        The strategy of a planner that runs our tree search (its name must be ``name``);
        None for a planner with its own search (then ``factory`` is needed).
    factory : callable or None
        ``factory(problem, propagator, options) -> planner``; None: our tree search with
        ``strategy``.
    extra : str or None
        The optional extra it needs (``pip install 'nonprehensile[EXTRA]'``).
    requires : callable or None
        Called before the planner is built; raises :class:`PlannerUnavailable` (an
        ``ImportError``) when what it needs is missing.
    multi_mode : bool or None
        Whether the multi-mode planner may run it in every segment; None: whether it is a tree
        planner (``strategy`` given).
    """

    name: str
    summary: str
    strategy: Strategy | None = None
    factory: Callable[[Any, Any, PlannerOptions], Any] | None = None
    extra: str | None = None
    requires: Callable[[], Any] | None = None
    multi_mode: bool | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name or not self.name.isprintable() \
                or any(c in self.name for c in " ,:"):
            raise ValueError(f"name: expected a name without spaces, commas or colons (got {self.name!r})")
        if not isinstance(self.summary, str) or not self.summary or "\n" in self.summary:
            raise ValueError(f"summary: expected one line of text (got {self.summary!r})")
        if self.strategy is not None:
            if not isinstance(self.strategy, Strategy):
                raise ValueError(f"strategy: expected a Strategy or None (got {type(self.strategy).__name__})")
            if self.strategy.name != self.name:  # the plan records the strategy's name
                raise ValueError(f"strategy: its name {self.strategy.name!r} differs from the planner's {self.name!r}")
        if self.factory is None:
            if self.strategy is None:
                raise ValueError(f"{self.name}: give a strategy (our tree search) or a factory")
            object.__setattr__(self, "factory", _tree_factory(self.strategy))
        elif not callable(self.factory):
            raise ValueError(f"factory: expected a callable (got {type(self.factory).__name__})")
        if self.requires is not None and not callable(self.requires):
            raise ValueError(f"requires: expected a callable or None (got {type(self.requires).__name__})")
        if self.multi_mode is None:
            object.__setattr__(self, "multi_mode", self.strategy is not None)

    @property
    def tree(self) -> bool:
        """Whether it runs our tree search (a strategy)."""
        return self.strategy is not None

    def check(self) -> None:
        """Raise :class:`PlannerUnavailable` (one line) when what it needs is not installed."""
        if self.requires is not None:
            self.requires()

    def available(self) -> bool:
        """Whether it can run here (what it needs is installed)."""
        try:
            self.check()
        except PlannerUnavailable:
            return False
        return True

    def build(self, problem: Any, propagator: Any, options: PlannerOptions | None = None) -> Any:
        """The planner for ``problem`` (:class:`PlannerUnavailable` when it cannot run here)."""
        opts = PlannerOptions() if options is None else options
        if not isinstance(opts, PlannerOptions):
            raise ValueError(f"options: expected PlannerOptions (got {type(opts).__name__})")
        self.check()
        factory = self.factory
        if factory is None:  # never: __post_init__ sets it
            raise RuntimeError(f"{self.name}: no factory")
        return factory(problem, propagator, opts)


_PLANNERS: dict[str, PlannerSpec] = {}


def register(spec: PlannerSpec, *, replace: bool = False) -> PlannerSpec:
    """Add ``spec`` to the planners (after the others); a name taken is refused unless ``replace``."""
    if not isinstance(spec, PlannerSpec):
        raise ValueError(f"spec: expected a PlannerSpec (got {type(spec).__name__})")
    if spec.name in _PLANNERS and not replace:
        raise ValueError(f"planner {spec.name!r} is registered already")
    _PLANNERS[spec.name] = spec
    return spec


def unregister(name: str) -> PlannerSpec:
    """Remove the planner ``name`` (and return it)."""
    spec = get(name)
    del _PLANNERS[name]
    return spec


@contextlib.contextmanager
def registered(spec: PlannerSpec) -> Iterator[PlannerSpec]:
    """``with registered(spec):`` the planner is registered inside the block only (a test's).

    Examples
    --------
    >>> from nonprehensile.planning.search.interface import Strategy, RRT
    >>> fewer = Strategy("rrt-1", RRT.select, RRT.variant, inputs=1)   # RRT trying one input
    >>> with registered(PlannerSpec("rrt-1", "RRT, one input an extension", strategy=fewer)):
    ...     names(tree=True)
    ('rg-rrt', 'rrt', 'rrt-1')
    >>> "rrt-1" in names()
    False
    """
    register(spec)
    try:
        yield spec
    finally:
        if _PLANNERS.get(spec.name) is spec:
            del _PLANNERS[spec.name]


def get(name: str) -> PlannerSpec:
    """The planner ``name``, or a one-line ``ValueError`` listing the names."""
    spec = _PLANNERS.get(name) if isinstance(name, str) else None
    if spec is None:
        raise ValueError(f"planner: expected one of {', '.join(names())}, got {name!r}")
    return spec


def names(*, tree: bool | None = None, multi_mode: bool | None = None) -> tuple[str, ...]:
    """The planners' names in registration order; ``tree`` / ``multi_mode`` keep those that do
    (True) or do not (False) run our tree search / run in a multi-mode plan's segments."""
    return tuple(n for n, s in _PLANNERS.items()
                 if (tree is None or s.tree == tree) and (multi_mode is None or s.multi_mode == multi_mode))


def build(name: str, problem: Any, propagator: Any, options: PlannerOptions | None = None) -> Any:
    """The planner ``name`` for ``problem``: ``get(name).build(problem, propagator, options)``."""
    return get(name).build(problem, propagator, options)


def expected(choices: Iterable[str]) -> str:
    """The message of a name outside ``choices``, worded as pydantic words its literals.

    Examples
    --------
    >>> expected(("rg-rrt", "rrt", "ompl-est"))
    "Input should be 'rg-rrt', 'rrt' or 'ompl-est'"
    """
    quoted = [repr(c) for c in choices]
    if len(quoted) <= 1:
        return f"Input should be {''.join(quoted) or 'a registered planner'}"
    return f"Input should be {', '.join(quoted[:-1])} or {quoted[-1]}"


def _sst_factory(problem: Any, propagator: Any, options: PlannerOptions) -> Any:
    """SST's factory: its budget is ``max_samples`` samples drawn, minimising the task's cost."""
    return SSTPlanner(problem, propagator, cost=options.cost, max_samples=options.max_samples, seed=options.seed,
                      goal_bias=options.goal_bias, keep_tree=options.keep_tree, task=options.task)


def _ompl_bindings() -> None:
    import_ompl()  # OMPLUnavailable, a PlannerUnavailable, when missing


def _ompl_factory(kind: str) -> Callable[[Any, Any, PlannerOptions], Any]:
    """The factory of OMPL's control planner ``kind`` (``rrt``, ``kpiece1``, ``est``)."""

    def factory(problem: Any, propagator: Any, options: PlannerOptions) -> Any:
        return OMPLPlanner(problem, propagator, planner=kind, max_samples=options.max_samples, seed=options.seed,
                           goal_bias=options.goal_bias, max_iterations=options.max_iterations,
                           keep_tree=options.keep_tree, task=options.task)

    return factory


def _ompl(kind: str, summary: str) -> PlannerSpec:
    return PlannerSpec(f"ompl-{kind}", summary, factory=_ompl_factory(kind), extra=OMPL_EXTRA,
                       requires=_ompl_bindings)


# The built-in planners: this is the one place their names are listed.
for _spec in (
        PlannerSpec(RG_RRT.name, "ours: reachability-guided RRT (thesis 7.3)", strategy=RG_RRT),
        PlannerSpec(RRT.name, "ours: RRT, the best of the mode's inputs from the nearest node", strategy=RRT),
        PlannerSpec(SST_NAME, "ours: SST, anytime and near-optimal for the task's cost, to the sample budget",
                    factory=_sst_factory, multi_mode=True),
        _ompl("rrt", "OMPL's control RRT, one uniform control an extension"),
        _ompl("kpiece1", "OMPL's KPIECE1 on the (x, y) projection"),
        _ompl("est", "OMPL's EST on the (x, y) projection")):
    register(_spec)
del _spec


def plan(task: Any, *, planner: str = DEFAULT_PLANNER, seed: int | None = 0, max_samples: int | None = None,
         nearest: str = "grid", keep_tree: bool = True) -> PlanResult:
    """Plan a single-mode :class:`~nonprehensile.planning.tasks.single_mode.Task` (or a task name / YAML
    path) with a tree planner of the registry (``names(tree=True)``: RG-RRT, RRT, ...).

    ``max_samples`` None means the task's own cap; otherwise an integer in
    [1, :data:`~nonprehensile.planning.search.interface.MAX_SAMPLES`].  Bad arguments are one-line
    :class:`~nonprehensile.errors.InputError` s naming them.

    Examples
    --------
    >>> try:
    ...     plan("grasp-8.1", max_samples=0)
    ... except ValueError as exc:
    ...     print(exc)
    max_samples: must be between 1 and 5,000,000 (got 0)
    """
    from nonprehensile.planning.tasks.single_mode import Task, load_task

    # the cheap checks first: a bad argument is reported before any task is read
    checks.choice("planner", planner, names(tree=True))
    checks.seed("seed", seed)
    if max_samples is not None:
        check_count("max_samples", max_samples, 1, MAX_SAMPLES)
    checks.choice("nearest", nearest, NEAREST_METHODS)
    checks.flag("keep_tree", keep_tree)
    if not isinstance(task, Task):
        if not isinstance(task, (str, Path)):
            raise InputError(f"task: expected a Task, a built-in task name or a YAML path "
                                    f"(got {type(task).__name__})")
        task = load_task(task)
    problem, prop = task.build()
    options = PlannerOptions(seed=seed, max_samples=task.max_samples if max_samples is None else max_samples,
                             goal_bias=task.goal_bias, nearest=nearest, keep_tree=keep_tree, task=task.name)
    from dataclasses import replace

    from nonprehensile.planning.plan import PlanSettings

    # the task's settings travel with the plan (a user's task file has no name to reload)
    return replace(build(planner, problem, prop, options).solve(), settings=PlanSettings.from_task(task))
