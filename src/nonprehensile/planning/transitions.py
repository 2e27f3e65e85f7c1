"""Transitions between contact modes: the edges of the mode graph as the hybrid planner uses them.

An edge ``i -> j`` of the mode graph (:func:`nonprehensile.model.graph.mode_graph`) is taken
in one of two ways, decided by what its guard watches (thesis tables 5.1–5.5):

* **by the input** (:attr:`EdgeKind.INPUT`: separation, slip onset) — the guard is a contact
  force, which the palm's acceleration sets at once.  Any state of combination *i* from which
  combination *j* can start is a transition state: the jump happens at a step boundary when the
  next segment's first input pushes the force past its limit (a normal force below zero, a
  friction force outside the cone).  No time passes in the jump and the state is unchanged;
  only its label changes.
* **by the flow** (:attr:`EdgeKind.FLOW`: impact, stick, roll-over) — the guard is a gap, a
  slip speed or an angle, which only the motion changes.  The segment in *i* is planned to a
  node near the guard (a :class:`~nonprehensile.planning.goals.SwitchingSurfaceGoal`), and the
  last stretch up to the guard is *bridged* by the forward simulator under the segment's last
  input (:func:`bridge`): it locates the event exactly and applies the jump map (the plastic
  impact where the edge is an impact), so the plan and an open-loop replay cross the same jump
  at the same time by construction.

Transition candidates (:func:`candidates`) are the states the planner hands a segment as its
goal (input edges) or as the goal-biased target on the switching surface (flow edges): a
scrambled Halton sequence over a region, seeded, whose points fill the region densely as
their number grows — an order that eventually covers the transition set.
"""

from __future__ import annotations

import enum
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nonprehensile.planning.result import frozen_array

__all__ = ["EdgeKind", "Transition", "transition", "candidates", "Bridge", "bridge", "INPUT_KINDS",
           "FLOW_KINDS", "BRIDGE_HORIZON_S"]

#: guard kinds whose jump an input sets off at a step boundary
INPUT_KINDS = ("separation", "slip")
#: guard kinds reached by the flow (the simulator bridges the last stretch)
FLOW_KINDS = ("impact", "stick", "flip")
#: longest bridge from a segment's last node to its guard (s)
BRIDGE_HORIZON_S = 0.05


class EdgeKind(enum.Enum):
    """How an edge of the mode graph is taken (module docstring)."""

    INPUT = "input"
    FLOW = "flow"


@dataclass(frozen=True)
class Transition:
    """One edge of the mode graph, as the hybrid planner takes it.

    Attributes
    ----------
    source, target : str
        The combinations.
    guard : str
        The guard that leads there (the first of the edge's guards of the taken kind).
    kind : EdgeKind
    impact : bool
        Whether the jump map is the plastic impact.
    """

    source: str
    target: str
    guard: str
    kind: EdgeKind
    impact: bool

    def to_json_dict(self) -> dict[str, Any]:
        return {"source": self.source, "target": self.target, "guard": self.guard, "kind": self.kind.value,
                "impact": self.impact}


def transition(params: Any, source: str, target: str, face: int = 0) -> Transition:
    """The edge ``source -> target`` of the mode graph of ``params``.

    Raises a one-line ``ValueError`` when the graph has no such edge.  Where both a flow and an
    input guard lead there, the flow guard (an impact) is taken only when it is the edge's sole
    kind: e.g. FN -> FF is the impact of the free corner (its roll-over guard lands the
    *next* face, which a flat block does not).

    Examples
    --------
    >>> from nonprehensile.model import Params
    >>> t = transition(Params(), "FF", "FN")
    >>> t.guard, t.kind.value, t.impact
    ('separation_B', 'input', False)
    >>> transition(Params(), "FN", "FF").guard
    'impact_B'
    """
    from nonprehensile.model import COMBINATIONS, guards

    for name, c in (("source", source), ("target", target)):
        if c not in COMBINATIONS:
            raise ValueError(f"{name}: unknown combination {c!r} (known: {', '.join(COMBINATIONS)})")
    leading = [g for g in guards(params, source, face=face) if target in g.targets]
    if not leading:
        raise ValueError(f"edge: the mode graph has no edge {source} -> {target}")
    # an impact reaches a flat block's face; a roll-over reaches the next face
    g = next((g for g in leading if g.kind != "flip"), leading[0])
    kind = EdgeKind.INPUT if g.kind in INPUT_KINDS else EdgeKind.FLOW
    return Transition(source, target, g.name, kind, bool(g.impact))


def candidates(low: NDArray[np.float64], high: NDArray[np.float64], seed: int | np.random.SeedSequence,
               first: NDArray[np.float64] | None = None) -> Iterator[NDArray[np.float64]]:
    """Transition candidates in the box ``[low, high]``, in an order that covers it.

    A scrambled Halton sequence (``scipy.stats.qmc``), seeded: its first n points are spread
    evenly over the box for every n, and they become dense as n grows, so every open subset of
    the box eventually holds a candidate.  ``first``, when given, comes first (e.g. the centre
    of a region a task names).  Each candidate is a read-only array.

    Examples
    --------
    >>> it = candidates(np.zeros(2), np.ones(2), seed=0, first=np.array([0.5, 0.5]))
    >>> [c.round(3).tolist() for c in (next(it), next(it))][0]
    [0.5, 0.5]
    """
    from scipy.stats import qmc

    low = np.asarray(low, dtype=float)
    high = np.asarray(high, dtype=float)
    if first is not None:
        yield frozen_array(np.clip(np.asarray(first, dtype=float), low, high))
    ss = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(int(seed))
    halton = qmc.Halton(d=low.size, scramble=True, seed=np.random.default_rng(ss))
    while True:
        for p in halton.random(64):
            yield frozen_array(low + p * (high - low))


@dataclass(frozen=True)
class Bridge:
    """The forward simulator's last stretch of a segment up to its guard, and the jump there.

    Attributes
    ----------
    ok : bool
        The jump was reached within the horizon and led to the planned combination.
    reason : str
        Why not, in one line ('' when ``ok``).
    duration : float
        Time from the segment's last node to the jump (s).
    z_before, z_after : ndarray (12,)
        The state at the jump, before and after the jump map (read-only).
    guard : str
        The guard the simulator crossed.
    impact : bool
    target : str or None
        The combination after the jump.
    """

    ok: bool
    reason: str
    duration: float
    z_before: NDArray[np.float64]
    z_after: NDArray[np.float64]
    guard: str
    impact: bool
    target: str | None


def bridge(params: Any, z: NDArray[np.float64], u: NDArray[np.float64], edge: Transition, face: int,
           horizon: float = BRIDGE_HORIZON_S) -> Bridge:
    """Flow from ``z`` in ``edge.source`` under the constant input ``u`` to the first jump.

    The simulator (:func:`nonprehensile.model.simulator.simulate`, one jump at most) locates
    the event and applies the jump map, exactly as an open-loop replay of the plan will.
    The bridge is ``ok`` when the first jump is ``edge``'s (its target, within ``horizon``).
    """
    from nonprehensile.hybrid import PiecewiseConstantInput, Termination
    from nonprehensile.model.simulator import simulate

    u = np.asarray(u, dtype=float).reshape(1, 3)
    traj = simulate(params, z, PiecewiseConstantInput([0.0], u), float(horizon), combination=edge.source,
                    face=int(face), max_jumps=1)
    zf = np.asarray(traj.z[-1], dtype=float)
    if not traj.events:
        why = (f"the simulation stopped ({traj.termination.value})" if traj.termination is not Termination.END_TIME
               else f"no jump within {horizon:g} s")
        return Bridge(False, why, float(traj.t[-1]), frozen_array(zf), frozen_array(zf), "", False, None)
    e = traj.events[0]
    # the sample before the jump and the one after it share the event's time
    at = np.flatnonzero(np.asarray(traj.t) == e.t)
    zb = np.asarray(traj.z[at[0]], dtype=float) if at.size else zf
    za = np.asarray(traj.z[at[-1]], dtype=float) if at.size else zf
    ok = e.target == edge.target
    why = "" if ok else f"the simulator jumped to {e.target} through {e.guard}, not to {edge.target}"
    return Bridge(ok, why, float(e.t), frozen_array(zb), frozen_array(za), e.guard, bool(e.impact), e.target)
