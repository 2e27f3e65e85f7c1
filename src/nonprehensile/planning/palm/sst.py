"""SST for one contact mode of the palm: the anytime planner of the registry's ``sst``.

:class:`SSTPlanner` is the palm's front end to
:class:`~nonprehensile.planning.search.sst.SSTSearch`, as
:class:`~nonprehensile.planning.palm.rrt.RRTPlanner` is to the RRT search: the same problem and
propagator, the task's cost (:class:`~nonprehensile.planning.cost.CostSpec`: the objective picks
which of the four terms SST sums, with the task's input weights), and a result that is a
:class:`~nonprehensile.planning.palm.result.PlanResult` like any other, with the anytime curve
attached (``result.anytime``).  The robustness term reads each step's contact forces through the
propagator's compiled margin (:mod:`._margin_kernel`), and each term is the one formula
:func:`~nonprehensile.planning.cost.plan_cost` sums: the plan's reported cost is the cost SST
minimised.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from nonprehensile import checks
from nonprehensile.planning.palm.rrt import plan_result
from nonprehensile.planning.search._cost_kernel import TERMS
from nonprehensile.planning.search.interface import MAX_SAMPLES, Termination, check_count
from nonprehensile.planning.search.problem import PlanningProblem
from nonprehensile.planning.search.sst import SSTSearch, SSTSettings
from nonprehensile.planning.search.state_space import DEFAULT_GOAL_BIAS

__all__ = ["SSTPlanner", "SST_NAME", "objective_weights"]

#: The registry's name of the planner.
SST_NAME = "sst"


def objective_weights(objective: str) -> tuple[float, ...]:
    """The SST loop's weights of the four cost terms for an objective of
    :data:`~nonprehensile.planning.cost.OBJECTIVES`.

    >>> objective_weights("effort")
    (0.0, 1.0, 0.0, 0.0)
    """
    from nonprehensile.planning.cost import OBJECTIVES

    checks.choice("objective", objective, OBJECTIVES)
    return tuple(1.0 if k == OBJECTIVES.index(objective) else 0.0 for k in range(TERMS))


@dataclass
class SSTPlanner:
    """SST for one contact mode of the palm.

    Parameters
    ----------
    problem : PlanningProblem
    propagator : GraspPropagator or ModelPropagator
    cost : CostSpec or None
        The objective and its input weights (None: duration).
    settings : SSTSettings
    max_samples : int
        Samples drawn (the budget; a termination's ``max_iterations`` or ``max_samples``
        replaces it).
    seed, goal_bias, keep_tree, task
        As :class:`~nonprehensile.planning.palm.rrt.RRTPlanner`'s.
    """

    problem: Any
    propagator: Any
    cost: Any = None
    settings: SSTSettings = SSTSettings()
    max_samples: int = 10_000
    seed: int | None = None
    goal_bias: float = DEFAULT_GOAL_BIAS
    keep_tree: bool = True
    task: str | None = None

    name = SST_NAME

    def __post_init__(self) -> None:
        from nonprehensile.planning.cost import CostSpec

        if not isinstance(self.problem, PlanningProblem):
            raise ValueError(f"problem: expected a PlanningProblem (got {type(self.problem).__name__})")
        if self.cost is None:
            self.cost = CostSpec()
        if not isinstance(self.cost, CostSpec):
            raise ValueError(f"cost: expected a CostSpec (got {type(self.cost).__name__})")
        check_count("max_samples", self.max_samples, 1, MAX_SAMPLES)
        checks.seed("seed", self.seed)
        checks.flag("keep_tree", self.keep_tree)

    def search(self) -> SSTSearch:
        pb = self.problem
        return SSTSearch(pb.space, self.propagator, self.propagator.initial_node(pb), pb.goal, seed=self.seed,
                         goal_bias=float(self.goal_bias), objective=objective_weights(self.cost.objective),
                         input_weights=self.cost.weights(self.propagator.params.l_m), settings=self.settings,
                         max_samples=int(self.max_samples))

    def solve(self, termination: Termination | None = None) -> Any:
        """Plan until the budget; a :class:`~nonprehensile.planning.palm.result.PlanResult` with
        the best solution (``anytime``: the best cost each time it improved)."""
        sr = self.search().solve(termination)
        return plan_result(self.problem, self.propagator, sr, planner=self.name, seed=self.seed, task=self.task,
                           keep_tree=self.keep_tree,
                           stats={"dead_ends": sr.rg_rejections, "propagations": sr.propagations,
                                  "invalid_propagations": sr.inconsistent, "witnesses": sr.witnesses,
                                  "pruned": sr.pruned},
                           anytime=sr.anytime)
