"""Goals of a planning query: a box, a switching surface, a union.

Every goal answers two questions: :meth:`contains` (is this node a goal? in Python) and
:meth:`compiled` (the same test for the compiled loop, as a small code and arrays that
:func:`goal_test` reads).  A goal may also name a ``target`` — a planning state that goal-biased
samples draw and that the closest-node distance is measured to; without one the planner draws
no goal samples.

* :class:`GoalRegion` — the box ``|s_i - goal_i| <= tolerance_i`` around a goal state
  (Appendix C's ``r``), on the planning coordinates of any dimension.
* :class:`SwitchingSurfaceGoal` — the states of a contact combination that lie on the guard of a
  named edge of the mode graph (:func:`nonprehensile.model.guards`) within a tolerance,
  ``|g(z, u)| <= tolerance``, with ``u`` the input held over the step into the node (what the
  multi-mode planner hands each segment).  The propagator's strict margins keep a step a
  margin away from every guard, so the tolerance must exceed that margin (for the default
  ``ModelPropagator``: 5e-3 N for a separation or a slip, 2e-3 m/s for a stick, 2e-4 m for an
  impact, 0.02 rad for a roll-over, 1e-3 m for a palm end).
* :class:`GoalUnion` — any of several goals; its target is the first member's that has one.
* :class:`GoalIntersection` — all of several goals (a surface and a box: a gentle landing).

Examples
--------
>>> import numpy as np
>>> box = GoalRegion([0.0, 1.0], [0.1, 0.1])
>>> box.contains(np.array([0.05, 1.0])), box.contains(np.array([0.2, 1.0]))
(True, False)
>>> GoalUnion((box, GoalRegion([3.0, 0.0], [0.1, 0.1]))).contains(np.array([3.0, 0.05]))
True
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, NamedTuple, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nonprehensile import checks
from nonprehensile.model import _kernels as K
from nonprehensile.model._kernels import cached_njit
from nonprehensile.model.layout import (
    CM_SIZE,
    GR_CORNER,
    GR_KIND,
    GR_SIGN,
    GUARD_ROW_SIZE,
    MG_CONE,
    MG_N,
    STATE_DIM,
    WS_CM,
    WS_MK,
    WS_MT,
    WS_MV,
)

__all__ = ["DEFAULT_TOLERANCE", "Goal", "CompiledGoal", "GoalRegion", "SwitchingSurfaceGoal", "GoalUnion",
           "GoalIntersection",
           "goal_test", "GOAL_BOX", "GOAL_SURFACE"]

DEFAULT_TOLERANCE: tuple[float, ...] = (0.05, 0.05, np.radians(10.0), 0.1, 0.1, np.radians(10.0))

#: Codes of a compiled goal's rows.
GOAL_BOX, GOAL_SURFACE = 0, 1
# int row: code, dimension (box) or combination, face, the guard row (kind, corner, sign), then
# whether the flow must approach the surface and under which input (a surface: APPROACH_*)
GI_CODE, GI_DIM, GI_COMB, GI_FACE, GI_GUARD = 0, 1, 1, 2, 3
GI_APPROACH = GI_GUARD + GUARD_ROW_SIZE
# the combination the approach must find consistent where it reaches the guard (-1: none)
GI_INTO = GI_APPROACH + 1
# rows of one group must all hold (an intersection); any group holding makes a goal node
GI_GROUP = GI_INTO + 1
GI_SIZE = GI_GROUP + 1
#: time step of the rate test of an approaching surface goal (s)
APPROACH_DT = 1e-4
#: most steps of that test: a 20 ms look-ahead, past which a node still approaching is taken
APPROACH_STEPS = 200
#: the input under which an approaching surface goal is tested: none (no approach test), the
#: palm coasting (zero acceleration), or the node's own input held
APPROACH_NONE, APPROACH_COAST, APPROACH_HOLD = 0, 1, 2
#: the inputs a SwitchingSurfaceGoal's ``approach`` names
APPROACH_INPUTS = {"coast": APPROACH_COAST, "hold": APPROACH_HOLD}
# float row of a box: the goal state, then the tolerances (2 * dim); of a surface: the
# tolerance, then the packed parameters (``Params.packed_array``, shape included, to the end)
GF_TOL, GF_PK = 0, 1


class CompiledGoal(NamedTuple):
    """A goal for the compiled loop: one row per member (any row satisfied: a goal node).

    ``ints`` (k, GI_SIZE) int64 and ``reals`` (k, width) float64, read by :func:`goal_test`.
    """

    ints: NDArray[np.int64]
    reals: NDArray[np.float64]


@runtime_checkable
class Goal(Protocol):
    """What the planner asks of a goal."""

    @property
    def target(self) -> NDArray[np.float64] | None:
        """Planning state drawn by goal-biased samples (None: no goal samples)."""

    def contains(self, state: NDArray[np.float64], u: NDArray[np.float64] | None = None) -> bool:
        """Whether a node (its full propagator state) reached with input ``u`` is a goal."""

    def compiled(self) -> CompiledGoal:
        """The same test, for the compiled loop."""


def _read_only(a: NDArray[Any]) -> NDArray[Any]:
    a = np.array(a)
    a.setflags(write=False)
    return a


def _vector(v: ArrayLike, name: str, dim: int | None = None) -> NDArray[np.float64]:
    from nonprehensile.planning.search.state_space import COMPONENTS, as_state6
    from nonprehensile.planning.search.state_space import _vector as finite_vector

    if dim == len(COMPONENTS) or (dim is None and np.size(v) == len(COMPONENTS)):
        return as_state6(v, name)  # the palm's messages name the component
    return finite_vector(v, name, dim)


@dataclass(frozen=True)
class GoalRegion:
    """Box ``|s_i - goal_i| <= tolerance_i`` around a goal state (read-only arrays).

    Parameters
    ----------
    goal : array_like (P,)
        The goal planning state (P = 6 for the palm).
    tolerance : array_like (P,)
        Half-widths of the box, each > 0 (default :data:`DEFAULT_TOLERANCE`, the palm's).
    """

    goal: NDArray[np.float64]
    tolerance: NDArray[np.float64] = field(default_factory=lambda: np.array(DEFAULT_TOLERANCE))

    def __post_init__(self) -> None:
        from nonprehensile.planning.search.state_space import COMPONENTS

        g = _vector(self.goal, "goal")
        t = _vector(self.tolerance, "tolerance", g.size)
        bad = np.flatnonzero(~(t > 0))
        if bad.size:
            what = COMPONENTS[bad[0]] if t.size == len(COMPONENTS) else f"component {bad[0]}"
            raise ValueError(f"tolerance: must be > 0 ({what} is {t[bad[0]]:g})")
        object.__setattr__(self, "goal", _read_only(g))
        object.__setattr__(self, "tolerance", _read_only(t))

    @property
    def target(self) -> NDArray[np.float64]:
        return self.goal

    def contains(self, s: NDArray[np.float64], u: NDArray[np.float64] | None = None) -> bool | NDArray[np.bool_]:
        """Whether state(s) lie in the region (vectorised over leading axes; the first P
        coordinates of each are the planning state)."""
        from nonprehensile.planning.search.state_space import _states

        s = _states(s, "s", min_dim=self.goal.size)[..., : self.goal.size]
        inside = np.all(np.abs(s - self.goal) <= self.tolerance, axis=-1)
        return bool(inside) if np.ndim(inside) == 0 else inside

    def compiled(self) -> CompiledGoal:
        d = self.goal.size
        ints = np.zeros((1, GI_SIZE), np.int64)
        ints[0, GI_CODE] = GOAL_BOX
        ints[0, GI_DIM] = d
        return CompiledGoal(ints, np.concatenate([self.goal, self.tolerance])[None, :])


@dataclass(frozen=True)
class SwitchingSurfaceGoal:
    """States of ``combination`` on the guard ``guard`` within ``tolerance``: ``|g(z, u)| <= tol``.

    Parameters
    ----------
    params : nonprehensile.model.Params
    combination : str
        The combination planned in (the edge's source).
    guard : str
        The guard's name (:func:`nonprehensile.model.guards`), e.g. ``"stick_AB"`` for the edge
        LL -> FF, or the name of the edge's target combination when one guard leads there.
    tolerance : float
        > 0, in the guard's unit (N, m/s, m or rad); above the propagator's margin.
    face : int
        The face index the propagator keeps (corner roles).
    target : array_like (6,), optional
        A planning state for goal-biased samples and the closest-node distance.
    approach : bool or {'coast', 'hold'}
        Also require the node to be headed into the jump set under the input the flow will
        then have: ``'coast'`` (or True) the palm coasting (zero palm acceleration), ``'hold'``
        the node's own input held.  Along that flow (explicit Euler steps of
        :data:`APPROACH_DT`, up to the guard or :data:`APPROACH_STEPS` steps) ``g`` falls at
        every step (a corner coming down to the palm, a slip slowing, not a corner that has
        just lifted off and lies on an impact guard's zero level), and the combination stays
        consistent: every normal force and every fixed corner's friction cone within the
        model's tolerances (the margins of :func:`nonprehensile.model._kernels.margins_into`).
        Where the look-ahead reaches the guard of a jump that keeps the velocities (not an
        impact), the guard's target combination (when it has one) holds its forces there,
        under that input and with the palm coasting (the dwell after a jump): a slide that
        stops where the grasp could not hold would go on into another combination.  So the
        flow reaches the guard in the combination it was planned in, not after another jump
        (e.g. LL, which with a steep palm holds only while the palm's rotation speeds up, must
        not be left to coast into its stick guard: a corner lifts first).

    Examples
    --------
    >>> from nonprehensile.model import Params
    >>> g = SwitchingSurfaceGoal(Params(), "LL", "FF", 0.01)
    >>> g.guard, g.targets
    ('stick_AB', ('FF',))
    """

    params: Any
    combination: str
    guard: str
    tolerance: float
    face: int = 0
    target: NDArray[np.float64] | None = None
    approach: bool | str = False
    targets: tuple[str, ...] = field(init=False)
    #: the guard is an impact's (its jump changes the velocities)
    impact: bool = field(init=False)

    def __post_init__(self) -> None:
        from nonprehensile.model import COMBINATIONS, Params, guards

        if not isinstance(self.params, Params):
            raise ValueError(f"params: expected a nonprehensile.model.Params, got {type(self.params).__name__}")
        if not isinstance(self.combination, str) or self.combination not in COMBINATIONS:
            raise ValueError(f"combination: expected one of {', '.join(COMBINATIONS)}, got {self.combination!r}")
        checks.face("face", self.face)
        gs = guards(self.params, self.combination, face=int(self.face))
        by_name = {g.name: g for g in gs}
        if self.guard in by_name:
            g = by_name[self.guard]
        else:
            leading = [g for g in gs if self.guard in g.targets]
            if len(leading) != 1:
                names = ", ".join(by_name)
                why = "several guards lead there" if leading else "no such guard or edge"
                raise ValueError(f"guard: {self.guard!r} of {self.combination}: {why} (guards: {names})")
            g = leading[0]
        tol = checks.number("tolerance", self.tolerance, low=0.0)
        object.__setattr__(self, "guard", g.name)
        object.__setattr__(self, "targets", g.targets)
        object.__setattr__(self, "impact", bool(g.impact))
        object.__setattr__(self, "tolerance", float(tol))
        object.__setattr__(self, "face", int(self.face))
        approach = self.approach
        if checks.is_flag(approach):
            approach = "coast" if approach else False
        elif approach not in APPROACH_INPUTS:
            raise ValueError(f"approach: must be False, True, 'coast' or 'hold' (got {self.approach!r})")
        object.__setattr__(self, "approach", approach)
        object.__setattr__(self, "_function", g.function)
        object.__setattr__(self, "_row", _guard_row(self.params, self.combination, int(self.face), g.name))
        if self.target is not None:
            object.__setattr__(self, "target", _read_only(_vector(self.target, "target", 6)))

    def value(self, z: ArrayLike, u: ArrayLike | None = None) -> float:
        """The guard's witness g(z, u) (positive inside the combination)."""
        z = np.asarray(z, dtype=float)
        return float(self._function(z, np.zeros(3) if u is None else np.asarray(u, dtype=float)))

    def contains(self, z: NDArray[np.float64], u: NDArray[np.float64] | None = None) -> bool:
        """Whether the full state ``z`` (12,) reached with input ``u`` lies on the surface (the
        compiled test itself, :func:`goal_test`)."""
        z = _vector(z, "z", STATE_DIM) if np.size(z) == STATE_DIM else np.asarray(z, dtype=float)
        uu = np.zeros(3) if u is None else np.ascontiguousarray(u, dtype=float)
        return bool(goal_test(self.compiled(), np.ascontiguousarray(z, dtype=float), uu))

    def compiled(self) -> CompiledGoal:
        from nonprehensile.model import COMBINATIONS

        ints = np.zeros((1, GI_SIZE), np.int64)
        ints[0, GI_CODE] = GOAL_SURFACE
        ints[0, GI_COMB] = COMBINATIONS.index(self.combination)
        ints[0, GI_FACE] = self.face
        ints[0, GI_GUARD:GI_GUARD + GUARD_ROW_SIZE] = self._row
        ints[0, GI_APPROACH] = APPROACH_INPUTS[self.approach] if self.approach else APPROACH_NONE
        # (an impact changes the velocities: the forces before it say nothing of the target's)
        ints[0, GI_INTO] = COMBINATIONS.index(self.targets[0]) if len(self.targets) == 1 and not self.impact else -1
        reals = np.concatenate([[self.tolerance], np.asarray(self.params.packed_array, dtype=float)])
        return CompiledGoal(ints, reals[None, :])


def _guard_row(params: Any, combination: str, face: int, name: str) -> NDArray[np.int64]:
    # the model's compiled guard row (kind, corner, sign) of one guard: its row of guard_spec,
    # which lists the guards in the order guards() gives them
    from nonprehensile.model import guards
    from nonprehensile.model.guards import guard_spec

    names = [g.name for g in guards(params, combination, face=face)]
    return np.array(guard_spec(combination)[names.index(name)], dtype=np.int64)


@dataclass(frozen=True)
class _Combined:
    """Several goals (at least one); the target is the first member's that has one."""

    goals: tuple[Any, ...]
    _members = "a goal (GoalRegion, SwitchingSurfaceGoal, GoalUnion, GoalIntersection)"

    def __post_init__(self) -> None:
        gs = tuple(self.goals) if isinstance(self.goals, (list, tuple)) else None
        if not gs:
            raise ValueError("goals: expected a non-empty sequence of goals")
        for i, g in enumerate(gs):
            if not self._admits(g):
                raise ValueError(f"goals[{i}]: expected {self._members}, got {type(g).__name__}")
        object.__setattr__(self, "goals", gs)

    @staticmethod
    def _admits(g: Any) -> bool:
        return isinstance(g, Goal)

    @property
    def target(self) -> NDArray[np.float64] | None:
        for g in self.goals:
            if g.target is not None:
                return g.target
        return None


@dataclass(frozen=True)
class GoalUnion(_Combined):
    """Any of ``goals`` (at least one); the target is the first member's that has one."""

    def contains(self, s: NDArray[np.float64], u: NDArray[np.float64] | None = None) -> bool:
        return any(bool(g.contains(s, u)) for g in self.goals)

    def compiled(self) -> CompiledGoal:
        return _stack([g.compiled() for g in self.goals], same_group=False)


def _stack(parts: list[CompiledGoal], same_group: bool) -> CompiledGoal:
    """Rows of several compiled goals: one group (an intersection) or one group per member's
    group (a union)."""
    width = max(p.reals.shape[1] for p in parts)
    rows = []
    offset = 0
    for p in parts:
        ints = p.ints.copy()
        ints[:, GI_GROUP] = 0 if same_group else ints[:, GI_GROUP] + offset
        offset = int(ints[:, GI_GROUP].max()) + 1
        rows.append(ints)
    ints = np.concatenate(rows)
    reals = np.concatenate([np.pad(p.reals, ((0, 0), (0, width - p.reals.shape[1]))) for p in parts])
    return CompiledGoal(ints, reals)


@dataclass(frozen=True)
class GoalIntersection(_Combined):
    """All of ``goals`` (at least one): e.g. a switching surface and a box on the velocities,
    a landing that is also gentle.  The target is the first member's that has one.

    Examples
    --------
    >>> import numpy as np
    >>> both = GoalIntersection((GoalRegion([0.0, 0.0], [1.0, 1.0]), GoalRegion([0.5, 0.0], [0.2, 5.0])))
    >>> both.contains(np.array([0.6, 0.0])), both.contains(np.array([0.1, 0.0]))
    (True, False)
    """

    _members = "a GoalRegion or a SwitchingSurfaceGoal"

    @staticmethod
    def _admits(g: Any) -> bool:
        return isinstance(g, (GoalRegion, SwitchingSurfaceGoal))

    def contains(self, s: NDArray[np.float64], u: NDArray[np.float64] | None = None) -> bool:
        return all(bool(g.contains(s, u)) for g in self.goals)

    def compiled(self) -> CompiledGoal:
        return _stack([g.compiled() for g in self.goals], same_group=True)


@cached_njit
def _row_holds(ints, reals, r, state, u):
    code = ints[r, GI_CODE]
    if code == GOAL_BOX:
        d = ints[r, GI_DIM]
        for i in range(d):
            if abs(state[i] - reals[r, i]) > reals[r, d + i]:
                return False
        return True
    if code == GOAL_SURFACE and state.shape[0] == STATE_DIM:
        pk = reals[r, GF_PK:]  # to the row's end: the shape's block says how long it is
        spec = np.empty((1, GUARD_ROW_SIZE), np.int64)
        spec[0, GR_KIND] = ints[r, GI_GUARD + GR_KIND]
        spec[0, GR_CORNER] = ints[r, GI_GUARD + GR_CORNER]
        spec[0, GR_SIGN] = ints[r, GI_GUARD + GR_SIGN]
        out = np.empty(1)
        ws = K.make_ws()
        comb, face = ints[r, GI_COMB], ints[r, GI_FACE]
        K.guard_values_into(pk, state, u, comb, face, spec, out, ws)
        if abs(out[0]) > reals[r, GF_TOL]:
            return False
        approach = ints[r, GI_APPROACH]
        if approach == APPROACH_NONE:
            return True
        # explicit Euler steps of the flow under the approach input, up to the guard (at most
        # APPROACH_STEPS): g falls at every step and the combination holds its forces
        v = u.copy() if approach == APPROACH_HOLD else np.zeros(u.shape[0])
        z = state.copy()
        dz = np.empty(STATE_DIM)
        g = np.empty(1)
        K.guard_values_into(pk, z, v, comb, face, spec, g, ws)
        for _ in range(APPROACH_STEPS):
            if not _forces_hold(pk, z, v, comb, face, ws):
                return False
            if g[0] <= 0.0:
                into = ints[r, GI_INTO]
                if into < 0:
                    return True
                return _forces_hold(pk, z, v, into, face, ws) and _forces_hold(pk, z, np.zeros(u.shape[0]), into,
                                                                              face, ws)
            K.derivative_into(pk, z, v, comb, face, dz, ws)
            z += APPROACH_DT * dz
            before = g[0]
            K.guard_values_into(pk, z, v, comb, face, spec, g, ws)
            if not g[0] < before:
                return False
        return True
    return False


@cached_njit
def _forces_hold(pk, state, u, comb, face, ws):
    # the combination's contact forces at (state, u): every normal force and fixed corner's
    # cone margin within its tolerance (slip and gap margins are the guards' business)
    K.common_into(pk, state, u, face, ws)
    cm = ws[WS_CM:WS_CM + CM_SIZE].copy()
    if not K.solve(comb, ws):
        return False
    n = K.margins_into(cm, comb, ws)
    for k in range(n):
        kind = int(ws[WS_MK + k])
        if (kind == MG_N or kind == MG_CONE) and ws[WS_MV + k] < -ws[WS_MT + k]:
            return False
    return True


@cached_njit
def goal_test(goal, state, u):
    """Whether ``state`` (a node, reached with input ``u``) meets a compiled goal: every row of
    some group (rows of a group are consecutive)."""
    ints, reals = goal
    n = ints.shape[0]
    r = 0
    while r < n:
        group = ints[r, GI_GROUP]
        holds = True
        while r < n and ints[r, GI_GROUP] == group:
            if holds and not _row_holds(ints, reals, r, state, u):
                holds = False
            r += 1
        if holds:
            return True
    return False
