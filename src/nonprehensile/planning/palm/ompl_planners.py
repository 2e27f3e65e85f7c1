"""OMPL's control planners on our model: the palm as an OMPL control space and state propagator.

OMPL (``pip install 'nonprehensile[compare]'``) is an optional extra: nothing imports this
module at package import time, and building a planner without OMPL raises
:class:`OMPLUnavailable`, one line naming the extra.

What OMPL sees (one source of the dynamics, the goal and the budget: ours):

* **state** — our propagator's node, same layout: a compound space of one 1-D real-vector
  subspace per planning coordinate, bounded by the task's :class:`StateSpace` and weighted by
  its normalised weights (OMPL's compound distance ``Σ wᵢ dᵢ`` is then exactly our weighted L1
  metric), then, for a contact mode's 12-slot node, the palm's six slots with weight 0 (they
  ride along, as in ours, outside the metric);
* **control** — the palm acceleration (ẍ_m, ÿ_m, θ̈_m) in a box (:func:`control_bounds`),
  sampled uniformly by OMPL's default control sampler, one control per extension, held for
  exactly one step Δt (``setMinMaxControlDuration(1, 1)``, propagation step Δt);
* **propagation and validity** — the propagator's own compiled ``step``
  (:meth:`~nonprehensile.planning.search.interface.Propagator.compiled`: the very function our loop
  calls); a step our checks refuse (it leaves the combination, breaks a margin or a palm
  limit) or that leaves the state space gives an invalid state, so OMPL drops it;
* **goal** — the task's goal box (``contains``), with our metric to its target as OMPL's
  ``distanceGoal`` (the approximate solution is the node closest to the target, as ours),
  sampleable (the target) so that goal-biased planners bias as ours do;
* **budget** — a termination condition counting tree nodes (valid propagations), attempted
  propagations (our iteration cap) and wall time, so runs compare at the same sample cap and
  time budget.

What differs from ours, by OMPL's design: one uniform control per extension (ours: the best of
``n_inputs`` inputs drawn in the contact-force cone), no reachability-guided test, and every
propagation is a Python callback (:func:`propagation_cost_s` measures it).  OMPL's RNG is
seeded per solve (``ompl.util.RNG.setSeed`` then every OMPL object built afresh), so the same
seed gives the same plan in one process and across processes.

The registry (:mod:`nonprehensile.planning.registry`) offers each class this module builds as
a planner, under the names :data:`OMPL_PLANNERS`, needing the extra :data:`OMPL_EXTRA`.

Examples
--------
>>> OMPL_PLANNERS
('ompl-rrt', 'ompl-kpiece1', 'ompl-est')
>>> planner_kind("ompl-kpiece1")
'kpiece1'
"""

from __future__ import annotations

import gc
import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nonprehensile import checks
from nonprehensile.errors import PlannerUnavailable
from nonprehensile.model.layout import INPUT_DIM, OBJECT, PALM
from nonprehensile.planning.palm.result import PlanPath, PlanResult, PlanStatus, PlanTree
from nonprehensile.planning.search.goals import GoalIntersection, GoalRegion, GoalUnion
from nonprehensile.planning.search.interface import MAX_ITERATIONS, MAX_SAMPLES, Propagator, Termination, check_count
from nonprehensile.planning.search.problem import PlanningProblem
from nonprehensile.planning.search.state_space import DEFAULT_GOAL_BIAS

__all__ = ["OMPL_EXTRA", "OMPL_PLANNERS", "OMPLUnavailable", "OMPLPlanner", "control_bounds", "planner_kind",
           "import_ompl", "plan_ompl", "propagation_cost_s"]

# The OMPL control classes this adapter builds (short name -> class of ompl.control): those
# the bindings (2.x) let Python build.  oc.SST and oc.PDST are bound without a constructor in
# ompl 2.0.1, so they cannot be offered.
_CLASSES = {"rrt": "RRT", "kpiece1": "KPIECE1", "est": "EST"}
#: The optional extra that installs OMPL.
OMPL_EXTRA = "compare"
#: The names the registry offers this adapter's planners under (``ompl-`` and the class's short name).
OMPL_PLANNERS = tuple(f"ompl-{kind}" for kind in _CLASSES)
# the palm slots of a contact mode's node: bounds wide enough never to bind (weight 0, unchecked)
_FREE_BOUND = 1e4
# grasp control box: draws of our sampler at the start, widened about their centre (module doc)
_GRASP_BOX_DRAWS = 4096
_GRASP_BOX_WIDEN = 1.25
# a user condition is asked once per this many propagations (ours: once per chunk)
_CONDITION_EVERY = 1024
# OMPL's goal threshold: our distanceGoal is 0 inside the box and at least twice this outside
_GOAL_THRESHOLD = 1e-12


class OMPLUnavailable(PlannerUnavailable):
    """OMPL's Python bindings cannot be imported (the ``compare`` extra is not installed)."""


def import_ompl() -> tuple[Any, Any, Any]:
    """``(ompl.base, ompl.control, ompl.util)``, or :class:`OMPLUnavailable` in one line."""
    try:
        from ompl import base as ob
        from ompl import control as oc
        from ompl import util as ou
    except ImportError as exc:  # the bindings or their shared library
        raise OMPLUnavailable(f"the OMPL planners need OMPL's Python bindings (ompl >= 2.0): "
                              f"pip install 'nonprehensile[{OMPL_EXTRA}]' ({exc})") from None
    return ob, oc, ou


def planner_kind(name: str) -> str:
    """The short planner name of ``"ompl-rrt"`` & co. (``"rrt"``), or a one-line ``ValueError``."""
    short = name[len("ompl-"):] if isinstance(name, str) and name.startswith("ompl-") else name
    if not isinstance(short, str) or short not in _CLASSES:
        raise ValueError(f"planner: expected one of {', '.join(OMPL_PLANNERS)} (or {', '.join(_CLASSES)}), "
                         f"got {name!r}")
    return short


def _box_goal(goal: Any) -> bool:
    # goals whose test reads the node alone (a surface goal also needs the input into it)
    if isinstance(goal, GoalRegion):
        return True
    if isinstance(goal, (GoalUnion, GoalIntersection)):
        return all(_box_goal(g) for g in goal.goals)
    return False


def control_bounds(propagator: Any, node: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The box OMPL samples palm accelerations in: (low, high), each (3,).

    A contact mode's propagator has its own box, ``accel_center ± accel_bounds``.  The grasp's
    inputs are the accelerations that realise wrenches of its contact cone, so the box is the
    componentwise range of 4096 of our sampler's draws at ``node`` (a fixed generator),
    widened by 25 % about its centre for the states the tree reaches.

    Examples
    --------
    >>> from nonprehensile.planning.tasks.single_mode import load_task
    >>> problem, prop = load_task("slide-5cm").build()
    >>> [b.tolist() for b in control_bounds(prop, problem.start_z)]
    [[-10.0, -10.0, -50.0], [10.0, 10.0, 50.0]]
    """
    if hasattr(propagator, "accel_bounds") and hasattr(propagator, "accel_center"):
        c = np.asarray(propagator.accel_center, dtype=float)
        b = np.asarray(propagator.accel_bounds, dtype=float)
        return c - b, c + b
    u = np.asarray(propagator.sample_inputs(np.asarray(node, dtype=float), np.random.default_rng(0),
                                            _GRASP_BOX_DRAWS), dtype=float)
    u = u[np.all(np.isfinite(u), axis=1)]
    if u.shape[0] == 0:
        raise ValueError("propagator: no admissible input could be drawn at the start (no control box)")
    lo, hi = u.min(axis=0), u.max(axis=0)
    mid, half = 0.5 * (lo + hi), 0.5 * _GRASP_BOX_WIDEN * np.maximum(hi - lo, 1e-9)
    return mid - half, mid + half


def _ompl_seed(seed: int | None) -> int:
    # OMPL's seeds are nonzero 32-bit integers (0 means "pick one"): spread ours over them
    state = np.random.SeedSequence(seed).generate_state(1, dtype=np.uint32)[0]
    return int(state) or 1


@dataclass
class _Counts:
    """Propagations the callbacks saw (the budget's counters)."""

    calls: int = 0
    valid: int = 0


class _Model:
    """Our problem and propagator as OMPL objects (built afresh per solve, after seeding)."""

    def __init__(self, ob: Any, oc: Any, problem: PlanningProblem, prop: Any, planner: str, goal_bias: float,
                 bounds: tuple[NDArray[np.float64], NDArray[np.float64]]) -> None:
        sp = problem.space
        cp = prop.compiled()
        self.cp = cp
        self.dim = dim = sp.dim
        self.node_dim = nd = int(cp.state_dim)
        self.dt = float(prop.dt)
        self.counts = _Counts()
        self.node = np.empty(nd)
        self.u = np.empty(int(cp.input_dim))
        self.out = np.empty(nd)
        self.low, self.high = np.asarray(sp.low), np.asarray(sp.high)
        space = ob.CompoundStateSpace()
        wn = sp.normalized_weights
        for i in range(dim):
            sub = ob.RealVectorStateSpace(1)
            b = ob.RealVectorBounds(1)
            b.setLow(float(sp.low[i]))
            b.setHigh(float(sp.high[i]))
            sub.setBounds(b)
            space.addSubspace(sub, float(wn[i]))
        if nd > dim:
            rest = ob.RealVectorStateSpace(nd - dim)
            b = ob.RealVectorBounds(nd - dim)
            b.setLow(-_FREE_BOUND)
            b.setHigh(_FREE_BOUND)
            rest.setBounds(b)
            space.addSubspace(rest, 0.0)
        cs = oc.RealVectorControlSpace(space, int(cp.input_dim))
        cb = ob.RealVectorBounds(int(cp.input_dim))
        for j in range(int(cp.input_dim)):
            cb.setLow(j, float(bounds[0][j]))
            cb.setHigh(j, float(bounds[1][j]))
        cs.setBounds(cb)
        si = oc.SpaceInformation(space, cs)
        si.setStatePropagator(self.propagate)
        si.setStateValidityChecker(self.valid)
        si.setPropagationStepSize(self.dt)
        si.setMinMaxControlDuration(1, 1)  # one control held one step: our tree's edges
        proj = None
        if planner in ("kpiece1", "est"):  # both discretise a projection: (x, y), the metric's bulk
            proj = _projection(ob, space, sp)
            space.registerDefaultProjection(proj)
        si.setup()
        pdef = ob.ProblemDefinition(si)
        start = si.allocState()
        self.write(start, np.asarray(prop.initial_node(problem), dtype=float))
        pdef.addStartState(start)
        goal = _goal(ob, si, self, problem, prop)
        pdef.setGoal(goal)
        pl = getattr(oc, _CLASSES[planner])(si)
        if planner == "rrt":
            pl.setGoalBias(float(goal_bias))
        pl.setProblemDefinition(pdef)
        pl.setup()
        # nanobind keeps Python objects alive only while referenced: hold every one here
        self.space, self.cs, self.si, self.pdef, self.start, self.goal, self.planner, self.proj = (
            space, cs, si, pdef, start, goal, pl, proj)

    def close(self) -> None:
        """Break the cycles through C++ (OMPL holds our callbacks, which hold this model), so
        that OMPL's objects are freed with the model instead of leaking to the exit."""
        self.si.setStatePropagator(_inert_propagator)
        self.si.setStateValidityChecker(_inert_validity)
        self.pdef.clearGoal()
        self.planner.clear()

    # --- state <-> node ----------------------------------------------------------------------
    def read(self, st: Any, out: NDArray[np.float64]) -> NDArray[np.float64]:
        d = self.dim
        for i in range(d):
            out[i] = st[i][0]
        if self.node_dim > d:
            rest = st[d]
            for j in range(self.node_dim - d):
                out[d + j] = rest[j]
        return out

    def write(self, st: Any, v: NDArray[np.float64]) -> None:
        d = self.dim
        for i in range(d):
            st[i][0] = float(v[i])
        if self.node_dim > d:
            rest = st[d]
            for j in range(self.node_dim - d):
                rest[j] = float(v[d + j])

    # --- the callbacks -----------------------------------------------------------------------
    def propagate(self, start: Any, control: Any, duration: float, result: Any) -> None:
        """OMPL's state propagator: our compiled step, ``duration / Δt`` times (1 here)."""
        cp, node, out, u = self.cp, self.node, self.out, self.u
        self.read(start, node)
        for j in range(u.shape[0]):
            u[j] = control[j]
        self.counts.calls += 1
        ok = True
        for _ in range(max(1, int(round(duration / self.dt)))):
            if not cp.step(cp.params, cp.scratch, node, u, out):
                ok = False
                break
            node[:] = out
        # our loop keeps a candidate only inside the space's bounds (planning coordinates)
        if ok and np.all(np.isfinite(out)) and np.all(out[: self.dim] >= self.low) \
                and np.all(out[: self.dim] <= self.high):
            self.counts.valid += 1
            self.write(result, out)
        else:  # the validity checker reads NaN as "our checks refused this step"
            result[0][0] = math.nan

    @staticmethod
    def valid(st: Any) -> bool:
        """OMPL's validity checker: the propagator marked a refused step with NaN."""
        return not math.isnan(st[0][0])


def _inert_propagator(start: Any, control: Any, duration: float, result: Any) -> None:
    """What a closed model leaves OMPL (never called: the solve is over)."""


def _inert_validity(st: Any) -> bool:
    return False


def _projection(ob: Any, space: Any, sp: Any) -> Any:
    class _XY(ob.ProjectionEvaluator):
        """KPIECE1's and EST's grid: the planning (x, y), 20 cells a side."""

        def __init__(self, space_: Any) -> None:
            super().__init__(space_)
            self.cells = [float(sp.high[k] - sp.low[k]) / 20.0 for k in range(2)]

        def getDimension(self) -> int:  # noqa: N802 - OMPL's name
            return 2

        def defaultCellSizes(self) -> None:  # noqa: N802
            self.cellSizes_ = self.cells

        def project(self, st: Any, out: Any) -> None:
            out[0] = st[0][0]
            out[1] = st[1][0]

    return _XY(space)


def _goal(ob: Any, si: Any, model: _Model, problem: PlanningProblem, prop: Any) -> Any:
    goal = problem.goal
    space = problem.space
    target = np.asarray(goal.target, dtype=float) if goal.target is not None else None
    start = np.asarray(prop.initial_node(problem), dtype=float)
    buf = np.empty(model.node_dim)

    class _Box(ob.GoalSampleableRegion):
        """The task's goal: distance 0 inside its box, our metric to its target outside."""

        def __init__(self, si_: Any) -> None:
            super().__init__(si_)
            self.setThreshold(_GOAL_THRESHOLD)

        def distanceGoal(self, st: Any) -> float:  # noqa: N802
            v = model.read(st, buf)
            if goal.contains(v):
                return 0.0
            if target is None:
                return 1.0
            return max(float(space.distance(v[: space.dim], target)), 2 * _GOAL_THRESHOLD)

        def sampleGoal(self, st: Any) -> None:  # noqa: N802
            v = start.copy()  # the palm slots of a goal sample do not enter the metric
            v[: space.dim] = target
            model.write(st, v)

        def maxSampleCount(self) -> int:  # noqa: N802
            return 1 if target is not None else 0

    return _Box(si)


def _check_choice(planner: Any) -> str:
    return planner_kind(planner)


@dataclass
class OMPLPlanner:
    """An OMPL control planner on a palm problem, with the shape of :class:`RRTPlanner`.

    Parameters
    ----------
    problem : PlanningProblem
    propagator : GraspPropagator or ModelPropagator
        Its compiled ``step`` is OMPL's propagation; its ``initial_node``, ``path_states``,
        ``mode``, ``combination``, ``params`` and ``dt`` make the plan.
    planner : {"rrt", "kpiece1", "est"} (or "ompl-rrt", ...)
    max_samples : int
        Tree-size cap (nodes, the root included), as ours.
    seed : int or None
        Seeds OMPL's RNG for the solve; the same seed gives the same plan.
    goal_bias : float
        RRT's goal bias (ours: the task's); KPIECE1 and EST keep OMPL's own (the bindings do
        not expose their parameters).
    time_limit_s : float or None
        Wall-time budget of the solve (a termination's ``time_s`` replaces it).
    max_iterations : int or None
        Cap on propagations attempted (ours: samples drawn); default ``50 * max_samples``.
    keep_tree : bool
        Attach OMPL's tree (its planner data) to the result.
    task : str or None
        Task name recorded in the result.
    control_bounds : (low, high) or None
        The control box (default :func:`control_bounds`).
    """

    problem: PlanningProblem
    propagator: Any
    planner: str = "rrt"
    max_samples: int = 10_000
    seed: int | None = None
    goal_bias: float = DEFAULT_GOAL_BIAS
    time_limit_s: float | None = None
    max_iterations: int | None = None
    keep_tree: bool = True
    task: str | None = None
    control_bounds: Any = None

    @property
    def name(self) -> str:
        return f"ompl-{planner_kind(self.planner)}"

    def __post_init__(self) -> None:
        self._validate()

    def _validate(self) -> None:
        if not isinstance(self.problem, PlanningProblem):
            raise ValueError(f"problem: expected a PlanningProblem (got {type(self.problem).__name__})")
        if not isinstance(self.propagator, Propagator) or not all(
                hasattr(self.propagator, a) for a in ("initial_node", "path_states", "mode", "combination")):
            raise ValueError(f"propagator: expected a GraspPropagator or ModelPropagator "
                             f"(got {type(self.propagator).__name__})")
        planner_kind(self.planner)
        check_count("max_samples", self.max_samples, 2, MAX_SAMPLES)
        s = self.seed
        if s is not None and (not checks.is_integer(s)
                              or not 0 <= s < 2**63):
            raise ValueError(f"seed: must be an integer in [0, 2**63) or None (got {s!r})")
        gb = self.goal_bias
        if not checks.is_number(gb) \
                or not 0.0 <= gb < 1.0:
            raise ValueError(f"goal_bias: must be a number in [0, 1) (got {gb!r})")
        t = self.time_limit_s
        if t is not None and (not checks.is_number(t)
                              or not (math.isfinite(t) and t > 0)):
            raise ValueError(f"time_limit_s: must be a finite number of seconds > 0 or None (got {t!r})")
        if self.max_iterations is not None:
            check_count("max_iterations", self.max_iterations, 1, MAX_ITERATIONS)
        if not checks.is_flag(self.keep_tree):
            raise ValueError(f"keep_tree: must be True or False (got {self.keep_tree!r})")
        if self.task is not None and not isinstance(self.task, str):
            raise ValueError(f"task: must be a name or None (got {type(self.task).__name__})")
        if not _box_goal(self.problem.goal):
            raise ValueError(f"goal: the OMPL planners take box goals (GoalRegion and unions of them), "
                             f"got {type(self.problem.goal).__name__}")
        if self.control_bounds is not None:
            try:
                lo, hi = (np.asarray(b, dtype=float).reshape(INPUT_DIM) for b in self.control_bounds)
            except (TypeError, ValueError):
                raise ValueError("control_bounds: expected (low, high), 3 numbers each") from None
            if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(hi > lo)):
                raise ValueError("control_bounds: expected finite bounds with high > low")

    def bounds(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The control box this planner samples in."""
        if self.control_bounds is not None:
            lo, hi = (np.asarray(b, dtype=float).reshape(INPUT_DIM) for b in self.control_bounds)
            return lo, hi
        return control_bounds(self.propagator, self.propagator.initial_node(self.problem))

    def solve(self, termination: Termination | None = None) -> PlanResult:
        """Plan until the goal, the sample cap, the propagation cap, the time budget or the
        termination's condition; a :class:`PlanResult` as :meth:`RRTPlanner.solve` gives.

        ``termination.stop_at_goal=False`` is refused: OMPL's planners stop at the goal.
        """
        self._validate()
        term = Termination() if termination is None else termination
        if not isinstance(term, Termination):
            raise ValueError(f"termination: expected a Termination (got {type(term).__name__})")
        if not term.stop_at_goal:
            raise ValueError("termination: stop_at_goal=False is not possible with OMPL's planners (they stop "
                             "at the goal)")
        ob, oc, ou = import_ompl()
        kind = planner_kind(self.planner)
        cap = int(term.max_samples if term.max_samples is not None else self.max_samples)
        max_it = term.max_iterations if term.max_iterations is not None else self.max_iterations
        max_it = min(int(max_it) if max_it is not None else 50 * cap, MAX_ITERATIONS)
        time_s = term.time_s if term.time_s is not None else self.time_limit_s
        bounds = self.bounds()
        prop, pb = self.propagator, self.problem
        compile_s = _warm_up(prop, pb)
        level = ou.getLogLevel()
        ou.setLogLevel(ou.LOG_NONE)  # reseeding later in a process is deliberate: every RNG is new
        try:
            ou.RNG.setSeed(_ompl_seed(self.seed))
            model = _Model(ob, oc, pb, prop, kind, float(self.goal_bias), bounds)
            try:
                result = self._run(ob, model, term.condition, cap, max_it, time_s, compile_s)
            finally:
                model.close()  # also when a callback raised (a KeyboardInterrupt included)
        finally:
            ou.setLogLevel(level)
        del model
        gc.collect()  # free OMPL's objects now, not at the exit
        return result

    def _run(self, ob: Any, model: _Model, cond: Any, cap: int, max_it: int, time_s: float | None,
             compile_s: float) -> PlanResult:
        counts = model.counts
        t0 = time.perf_counter()
        deadline = t0 + time_s if time_s is not None else math.inf
        asked = [0]

        def stop() -> bool:  # OMPL asks once per iteration
            if counts.valid + 1 >= cap or counts.calls >= max_it or time.perf_counter() >= deadline:
                return True
            if cond is not None and counts.calls >= asked[0] + _CONDITION_EVERY:
                asked[0] = counts.calls
                return bool(cond())
            return False

        model.planner.solve(ob.PlannerTerminationCondition(stop))
        elapsed = time.perf_counter() - t0
        return self._result(ob, model, elapsed, compile_s)

    def _result(self, ob: Any, model: _Model, elapsed: float, compile_s: float) -> PlanResult:
        prop, pb = self.propagator, self.problem
        pdef = model.pdef
        exact = bool(pdef.hasExactSolution())
        nodes, controls = _solution(model, pdef)
        tree_nodes, parent = _tree(ob, model)
        samples = int(tree_nodes.shape[0])
        if exact:
            st = PlanStatus.SOLVED
        elif nodes.shape[0] > 1:
            st = PlanStatus.APPROXIMATE
        else:
            st = PlanStatus.FAILED
        if nodes.shape[0] == 0:  # no path at all: the root alone
            nodes = np.asarray(prop.initial_node(pb), dtype=float)[None, :]
            controls = np.zeros((0, INPUT_DIM))
        world, z = prop.path_states(nodes)
        forces = _edge_forces(prop, nodes[:-1], controls)
        path = PlanPath(times=np.arange(nodes.shape[0]) * prop.dt, object_world=world, object_palm=z[:, OBJECT],
                        palm=z[:, PALM], palm_accel=controls, contact_forces=forces,
                        combinations=tuple(prop.combination for _ in range(controls.shape[0])))
        goal = pb.goal
        target = goal.target if goal.target is not None else np.full(6, np.nan)
        tol = np.asarray(getattr(goal, "tolerance", np.nan), dtype=float)
        tol = tol.copy() if tol.shape == (6,) else np.full(6, np.nan)
        dist = float(pb.space.distance(nodes[-1, : pb.space.dim], target)) if goal.target is not None else math.nan
        tree = PlanTree(tree_nodes[:, : pb.space.dim].copy(), parent) if self.keep_tree else None
        from nonprehensile.model import Params

        params = prop.params if isinstance(prop.params, Params) else None
        c = model.counts
        return PlanResult(status=st, planner=self.name, mode=prop.mode, seed=self.seed, samples=samples,
                          iterations=int(c.calls), time_s=float(elapsed), goal_distance=dist, dt=float(prop.dt),
                          goal=np.array(target, dtype=float), tolerance=tol, start_z=pb.start_z.copy(), path=path,
                          task=self.task, params=params,
                          stats={"propagations": int(c.calls), "invalid_propagations": int(c.calls - c.valid)},
                          tree=tree, compile_time_s=float(compile_s))


def _warm_up(prop: Any, problem: PlanningProblem) -> float:
    """Seconds to compile (or load) the propagator's step before the clock starts: one step
    from the start with zero input (its result is thrown away)."""
    cp = prop.compiled()
    node = np.asarray(prop.initial_node(problem), dtype=float).copy()
    t0 = time.perf_counter()
    cp.step(cp.params, cp.scratch, node, np.zeros(int(cp.input_dim)), np.empty(int(cp.state_dim)))
    return time.perf_counter() - t0


def _solution(model: _Model, pdef: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The solution path's nodes (K, node_dim) and controls (K - 1, 3); empty without one."""
    if not pdef.hasSolution():
        return np.zeros((0, model.node_dim)), np.zeros((0, INPUT_DIM))
    path = pdef.getSolutionPath()
    k = int(path.getStateCount())
    nodes = np.empty((k, model.node_dim))
    for i in range(k):
        model.read(path.getState(i), nodes[i])
    m = int(path.getControlCount())
    controls = np.empty((m, INPUT_DIM))
    for i in range(m):
        c = path.getControl(i)
        for j in range(INPUT_DIM):
            controls[i, j] = c[j]
        d = float(path.getControlDuration(i))
        if abs(d - model.dt) > 1e-9 * max(1.0, model.dt):  # min = max duration: never
            raise RuntimeError(f"OMPL returned a control held {d} s, not one step of {model.dt} s")
    return nodes, controls


def _tree(ob: Any, model: _Model) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """OMPL's tree as nodes and parents, the root first and every parent before its children."""
    pd = ob.PlannerData(model.si)
    model.planner.getPlannerData(pd)
    n = int(pd.numVertices())
    states = np.empty((n, model.node_dim))
    for i in range(n):
        model.read(pd.getVertex(i).getState(), states[i])
    par = np.full(n, -1, dtype=np.int64)
    for i in range(n):
        for j in pd.getEdges(i):  # i -> j: i is j's parent
            par[int(j)] = i
    root = int(pd.getStartIndex(0)) if pd.numStartVertices() else 0
    order = [root]
    children: dict[int, list[int]] = {}
    for j in range(n):
        if par[j] >= 0:
            children.setdefault(int(par[j]), []).append(j)
    k = 0
    while k < len(order):  # breadth first: parents before children
        order.extend(children.get(order[k], ()))
        k += 1
    pos = {v: i for i, v in enumerate(order)}
    parent = np.array([-1] + [pos[int(par[v])] for v in order[1:]], dtype=np.int64)
    return states[order], parent


def _edge_forces(prop: Any, nodes: NDArray[np.float64], controls: NDArray[np.float64]) -> NDArray[np.float64]:
    """The contact forces (f_A, N_A, f_B, N_B) at each edge's start: the model's contact solve
    of the planned combination at (z, u) (what our ModelPropagator records; in grasp our
    sampler records the forces it drew, which OMPL's uniform controls do not have)."""
    from nonprehensile.model import contact_dynamics

    _, z = prop.path_states(nodes) if nodes.shape[0] else (None, np.zeros((0, 12)))
    face = int(getattr(prop, "face", 0))
    out = np.zeros((controls.shape[0], 4))
    for i in range(controls.shape[0]):
        sol = contact_dynamics(prop.params, z[i], controls[i], prop.combination, face=face)
        fa = sol.forces.get("A", (0.0, 0.0))
        fb = sol.forces.get("B", (0.0, 0.0))
        out[i] = (fa[0], fa[1], fb[0], fb[1])
    return out


def plan_ompl(task: Any, *, planner: str = "ompl-rrt", seed: int | None = 0, max_samples: int | None = None,
              time_limit_s: float | None = None, keep_tree: bool = True) -> PlanResult:
    """Plan a single-mode :class:`~nonprehensile.planning.tasks.single_mode.Task` (or a name / YAML path)
    with an OMPL planner: the task's goal, sample cap and goal bias, as :func:`registry.plan`.

    Examples
    --------
    >>> try:
    ...     plan_ompl("grasp-8.2", planner="ompl-sst")
    ... except ValueError as exc:
    ...     print(exc)
    planner: expected one of ompl-rrt, ompl-kpiece1, ompl-est (or rrt, kpiece1, est), got 'ompl-sst'
    """
    from pathlib import Path

    from nonprehensile.planning.tasks.single_mode import Task, load_task

    kind = planner_kind(planner)
    if max_samples is not None:
        check_count("max_samples", max_samples, 2, MAX_SAMPLES)
    if not isinstance(task, Task):
        if not isinstance(task, (str, Path)):
            raise ValueError(f"task: expected a Task, a built-in task name or a YAML path (got {type(task).__name__})")
        task = load_task(task)
    problem, prop = task.build()
    return OMPLPlanner(problem, prop, planner=kind, seed=seed,
                       max_samples=task.max_samples if max_samples is None else max_samples,
                       goal_bias=task.goal_bias, time_limit_s=time_limit_s, keep_tree=keep_tree,
                       task=task.name).solve()


def propagation_cost_s(propagator: Any, problem: PlanningProblem, n: int = 2000) -> dict[str, float]:
    """Seconds per propagation: our compiled step called directly from Python, and the same
    step through OMPL's propagator and validity callbacks (``si.propagate`` and ``isValid`` of a
    fresh model), each the mean of ``n`` calls from the start under draws of our sampler."""
    ob, oc, ou = import_ompl()
    check_count("n", n, 1, 10**7)
    model = _Model(ob, oc, problem, propagator, "rrt", DEFAULT_GOAL_BIAS,
                   control_bounds(propagator, propagator.initial_node(problem)))
    node = np.asarray(propagator.initial_node(problem), dtype=float)
    us = np.asarray(propagator.sample_inputs(node, np.random.default_rng(0), n), dtype=float)
    us = np.where(np.isfinite(us), us, 0.0)
    cp = propagator.compiled()
    out = np.empty(int(cp.state_dim))
    t0 = time.perf_counter()
    for u in us:
        cp.step(cp.params, cp.scratch, node, u, out)
    direct = (time.perf_counter() - t0) / n
    si = model.si
    start, res = si.allocState(), si.allocState()
    model.write(start, node)
    ctrl = si.allocControl()
    t0 = time.perf_counter()
    for u in us:
        for j in range(INPUT_DIM):
            ctrl[j] = float(u[j])
        si.propagate(start, ctrl, 1, res)
        si.isValid(res)
    through = (time.perf_counter() - t0) / n
    model.close()
    del model, start, res, ctrl  # the bindings own what allocState gives: never freeState it
    gc.collect()
    return {"direct_s": direct, "ompl_callback_s": through}
