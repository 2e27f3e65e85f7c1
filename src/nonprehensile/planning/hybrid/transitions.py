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
  node near the guard (a :class:`~nonprehensile.planning.search.goals.SwitchingSurfaceGoal`), and the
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

from nonprehensile.planning.palm.result import frozen_array

__all__ = ["EdgeKind", "JumpKind", "jump_kind", "Transition", "transition", "candidates", "Bridge", "BridgeJump", "bridge", "INPUT_KINDS",
           "FLOW_KINDS", "HOLD_KINDS", "BRIDGE_HORIZON_S", "SETTLE_HORIZON_S", "DWELL_S"]

#: guard kinds whose jump an input sets off at a step boundary
INPUT_KINDS = ("separation", "slip")
#: guard kinds reached by the flow (the simulator bridges the last stretch)
FLOW_KINDS = ("impact", "stick", "flip", "turn")
#: flow kinds whose bridge holds the segment's last input up to the jump instead of coasting:
#: a sliding block's combination may hold only under the palm acceleration that keeps both
#: corners down (LL on a steep palm needs the palm's rotation to speed up), so coasting into a
#: stick would lift a corner first
HOLD_KINDS = ("stick",)
#: longest bridge from a segment's last node to its guard (s)
BRIDGE_HORIZON_S = 0.05
#: coasting after a bridge's last jump before the next segment's first input (s)
DWELL_S = 2e-3
#: longest a block may rock after an impact before it settles in the planned combination (s)
SETTLE_HORIZON_S = 0.5
#: largest difference (s) of a bridge's jump times between its search and its check (the replay allows 1 ms)
JUMP_CHECK_TOL = 1e-6


class EdgeKind(enum.Enum):
    """How an edge of the mode graph is taken (module docstring)."""

    INPUT = "input"
    FLOW = "flow"


class JumpKind(str, enum.Enum):
    """What a jump of a plan is: its guard's kind (the model's guard table,
    :func:`nonprehensile.model.guards.guard_table`, as the simulator's events name it), or
    ``contact`` for a change of combination that no guard of the source names (a corner
    coming into contact without an impact).  A ``str``: ``JumpKind.IMPACT == "impact"``."""

    SEPARATION = "separation"
    SLIP = "slip"
    STICK = "stick"
    IMPACT = "impact"
    FLIP = "flip"
    PALM_END = "palm-end"
    TURN = "turn"  # in flight, onto the next face (the model's turn_over_X; NN stays NN)
    CONTACT = "contact"

    @property
    def taken_by(self) -> EdgeKind:
        """Whether an input sets such a jump off at a step boundary, or the flow reaches it."""
        return EdgeKind.INPUT if self.value in INPUT_KINDS else EdgeKind.FLOW


def jump_kind(source: str, target: str | None, guard: str, impact: bool = False) -> JumpKind:
    """The kind of the jump ``source -> target`` through ``guard``: the guard's row of the
    model's guard table, else (a name the simulator gave the change of combination, e.g.
    ``separation_A+slip_onset_B_left``) the kind of that change, else ``impact`` for an impact.

    Examples
    --------
    >>> jump_kind("FF", "FN", "separation_B").value, jump_kind("FN", "FF", "impact_B").value
    ('separation', 'impact')
    >>> jump_kind("FF", "NL", "separation_A+slip_onset_B_left").value
    'separation'
    """
    from nonprehensile.model import COMBINATIONS
    from nonprehensile.model.guards import guard_table
    from nonprehensile.model.simulator import transition_name

    if source in COMBINATIONS:
        for row in guard_table(source):
            if row.name == guard:
                return JumpKind(row.kind)
    if impact:
        return JumpKind.IMPACT
    if source in COMBINATIONS and target in COMBINATIONS and target != source:
        kind = transition_name(source, target)[1]
        if kind in JumpKind._value2member_map_:
            return JumpKind(kind)
    raise ValueError(f"guard: {guard!r} is no guard of {source} and names no change {source} -> {target}")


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
    guard_kind : str
        The guard's kind in the model's guard table (``"stick"``, ``"impact"``...).
    """

    source: str
    target: str
    guard: str
    kind: EdgeKind
    impact: bool
    guard_kind: str = ""

    @property
    def bridge_input(self) -> str:
        """The input over a flow edge's bridge up to its first jump: ``"hold"`` (the segment's
        last input) for the kinds in :data:`HOLD_KINDS`, else ``"coast"`` (zero)."""
        return "hold" if self.guard_kind in HOLD_KINDS else "coast"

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
    return Transition(source, target, g.name, kind, bool(g.impact), g.kind)


def candidates(low: NDArray[np.float64], high: NDArray[np.float64], seed: int | np.random.SeedSequence,
               first: NDArray[np.float64] | None = None) -> Iterator[NDArray[np.float64]]:
    """Transition candidates in the box ``[low, high]``, in an order that covers it.

    A scrambled Halton sequence (``scipy.stats.qmc``), seeded: its first n points are spread
    evenly over the box for every n, and they become dense as n grows, so every open subset of
    the box eventually holds a candidate.  ``first``, when given, comes first, as it is (e.g. the
    centre of a region a task names, or where the segment starts).  Each candidate is a read-only array.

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
        yield frozen_array(np.asarray(first, dtype=float))
    ss = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(int(seed))
    halton = qmc.Halton(d=low.size, scramble=True, seed=np.random.default_rng(ss))
    while True:
        for p in halton.random(64):
            yield frozen_array(low + p * (high - low))


@dataclass(frozen=True)
class BridgeJump:
    """One jump the simulator crossed on a bridge: time from the bridge's start (s), the
    combinations, the guard and its kind (the simulator's event: ``"impact"``,
    ``"separation"``, ``"stick"``...), whether it was an impact, and the state before and after."""

    t: float
    source: str
    target: str
    guard: str
    impact: bool
    z_before: NDArray[np.float64]
    z_after: NDArray[np.float64]
    kind: str = ""


@dataclass(frozen=True)
class Bridge:
    """The forward simulator's last stretch of a segment up to its guard, and the jumps there.

    Attributes
    ----------
    ok : bool
        The planned combination was reached within the horizon.
    reason : str
        Why not, in one line ('' when ``ok``).
    duration : float
        Time from the segment's last node to the last jump (s).
    inputs : tuple of (float, ndarray)
        ``(start time, palm acceleration)`` of each stretch of constant input, times from the
        bridge's start: the bridge's input (:attr:`Transition.bridge_input`).
    jumps : tuple of BridgeJump
        One jump, or — when the impact leaves the block rocking (a plastic impact at one
        corner makes it pivot on that corner) — the rocking impacts until it settles in the
        planned combination.
    """

    ok: bool
    reason: str
    duration: float
    inputs: tuple[tuple[float, NDArray[np.float64]], ...]
    jumps: tuple[BridgeJump, ...]
    prefix_jumps: tuple[BridgeJump, ...] = ()
    dwell: float = 0.0
    z_dwell: NDArray[np.float64] | None = None

    @property
    def z_after(self) -> NDArray[np.float64]:
        return self.jumps[-1].z_after


def bridge(params: Any, z0: NDArray[np.float64], combination: str, face: int, times: NDArray[np.float64],
           values: NDArray[np.float64], t_end: float, edge: Transition,
           horizon: float = SETTLE_HORIZON_S, dwell: float = DWELL_S) -> Bridge:
    """Let the flow carry the block from the end of a planned input profile into ``edge.target``.

    The whole profile so far (``times``, ``values``: the start time and palm acceleration of
    every planned step, from ``z0`` in ``combination`` on ``face``) is run in the forward
    simulator (:func:`nonprehensile.model.simulator.simulate`), then, from ``t_end``, the
    bridge's input (:attr:`Transition.bridge_input`: the palm coasting, or for a stick the
    segment's last input held, then for at most :data:`BRIDGE_HORIZON_S`) for up to ``horizon``: the simulator locates the guard and applies
    the jump map.  The bridge ends at the first jump into ``edge.target``, which must come
    straight from ``edge.source`` — the combination the segment was planned in stays
    consistent up to its guard — except for a landing: an impact edge's chain of impacts (a
    block landing on its face pivots on the corner that hit, and rocks until it settles), each
    recorded as an impact.  Any other chain (a corner lifting before a stick, a slip before a
    landing) is refused.  The palm coasts for ``dwell`` seconds after the jump (``z_dwell``),
    so that the next segment's first input never comes at the instant of a jump, where the
    order of the two would be a matter of round-off; the block must stay in the target there.
    The chain is then checked against the very computation an open-loop replay of the finished
    plan makes up to ``t_jump + dwell`` (the plan's input breakpoints: the bridge's step from
    ``t_end``, the dwell's from the jump, the end at the next input): a grazing contact that
    one step sequence finds and the other misses is refused (``ok`` False), so the plan and its
    replay cross the same jumps at the same times.

    ``prefix_jumps`` of the result are the jumps the simulator crossed before ``t_end``: the
    caller checks them against the plan's.
    """
    from nonprehensile.hybrid import PiecewiseConstantInput
    from nonprehensile.model.simulator import simulate

    times = np.asarray(times, dtype=float)
    values = np.asarray(values, dtype=float).reshape(-1, 3)
    zero = np.zeros(3)
    held = edge.bridge_input == "hold" and len(values) > 0
    u_bridge = frozen_array(values[-1].copy() if held else zero)
    if held:
        # an input held past the segment: only up to the guard the goal test saw coming (a
        # stick settles in one jump), never long enough to spin the palm up
        horizon = min(float(horizon), BRIDGE_HORIZON_S)
    t_all = np.append(times, float(t_end))
    v_all = np.vstack([values, u_bridge])
    keep = np.append(np.diff(t_all) > 0, True)  # a zero-length step holds no input
    traj = simulate(params, z0, PiecewiseConstantInput(t_all[keep], v_all[keep]), float(t_end) + float(horizon),
                    combination=combination, face=int(face), max_jumps=1000)
    jumps = _jumps(traj, 0.0)
    eps = 1e-12
    prefix = tuple(j for j in jumps if j.t < t_end - eps)
    after = [BridgeJump(j.t - t_end, j.source, j.target, j.guard, j.impact, j.z_before, j.z_after, j.kind)
             for j in jumps if j.t >= t_end - eps]
    inputs = ((0.0, u_bridge),)
    into = [k for k, j in enumerate(after) if j.target == edge.target]
    if into:
        chain = tuple(after[: into[0] + 1])
        t_jump = t_end + chain[-1].t
        landing = edge.impact and all(j.impact for j in chain)
        if chain[0].source != edge.source or (len(chain) > 1 and not landing):
            went = " -> ".join([chain[0].source, *(j.target for j in chain)])
            others = sorted({j.target for j in chain[:-1]} - {edge.source, edge.target})
            return Bridge(False, f"the block went {went} ({', '.join(j.guard for j in chain)}): through "
                                 f"{', '.join(others) or 'a jump'} that the edge {edge.source}->{edge.target} does not "
                                 f"name, and no landing's impacts", chain[-1].t, inputs, chain, prefix)
        # dwell: the next segment's first input comes a little after the jump, never with it
        if not held and len(after) > into[0] + 1 and after[into[0] + 1].t + t_end <= t_jump + dwell:
            return Bridge(False, f"the block left {edge.target} again within {dwell:g} s "
                                 f"({after[into[0] + 1].guard})", chain[-1].t, inputs, chain, prefix)
        if float(traj.t[-1]) < t_jump + dwell and not held:
            return Bridge(False, f"the simulation stopped at the jump ({traj.termination.value})", chain[-1].t,
                          inputs, chain, prefix)
        # The replay of the finished plan integrates this stretch with the plan's input
        # breakpoints: the bridge's step from t_end, the dwell's from the jump, the next
        # segment's first input at t_jump + dwell, where its integrator stops.  A grazing
        # contact (a sub-millimetre bounce at the end of a rocking chain) is found or missed
        # by the integrator's steps, so the chain is taken only if that very computation
        # crosses the same jumps: then the plan and its replay agree by construction.
        check = _replay_stretch(params, z0, combination, face, times, values, t_end, u_bridge, t_jump, dwell)
        seen = [j for j in _jumps(check, 0.0) if j.t >= t_end - eps]
        if held and len(seen) > len(chain) and [(j.source, j.target) for j in seen[:len(chain)]] == \
                [(j.source, j.target) for j in chain]:
            # a held bridge's dwell (the palm coasting after the jump) is only in the check
            return Bridge(False, f"the block left {edge.target} again within {dwell:g} s "
                                 f"({seen[len(chain)].guard})", chain[-1].t, inputs, chain, prefix)
        same = [(j.source, j.target) for j in seen] == [(j.source, j.target) for j in chain] and all(
            abs(j.t - t_end - c.t) <= JUMP_CHECK_TOL for j, c in zip(seen, chain))
        if not same or float(check.t[-1]) < t_jump + dwell - eps:
            got = ", ".join(f"{j.source}->{j.target} at {j.t:.4f} s" for j in seen) or "none"
            return Bridge(False, f"the block's chain of jumps depends on the integrator's steps (a grazing contact): "
                                 f"{len(chain)} jumps to {edge.target}, and {len(seen)} ({got}) with the plan's "
                                 f"input breakpoints", chain[-1].t, inputs, chain, prefix)
        # (the state where the next segment starts: the search's, as before the check, so that a
        # plan the check lets through is the plan it was; the check's own final state differs
        # from it by the interpolation between the simulator's samples.  A held bridge's search
        # held the input past the jump: there the dwell is the check's.)
        source = check if held else traj
        z_dwell = frozen_array(np.asarray(source.state_at([t_jump + dwell])[0], dtype=float))
        return Bridge(True, "", chain[-1].t, inputs, chain, prefix, dwell, z_dwell)
    if not after:
        why = f"no jump within {horizon:g} s of the bridge's input ({edge.bridge_input}; {traj.termination.value})"
    else:
        why = (f"under the bridge's input ({edge.bridge_input}), the block went {after[0].source}->{after[0].target} "
               f"({after[0].guard}) and did not settle in {edge.target} within {horizon:g} s ({len(after)} jumps; "
               f"{traj.termination.value})")
    return Bridge(False, why, float(traj.t[-1]) - t_end, inputs, tuple(after), prefix)


def _replay_stretch(params: Any, z0: NDArray[np.float64], combination: str, face: int, times: NDArray[np.float64],
                    values: NDArray[np.float64], t_end: float, u_bridge: NDArray[np.float64], t_jump: float,
                    dwell: float) -> Any:
    """The forward simulation of a plan's input profile up to ``t_jump + dwell`` as the replay
    of the finished plan makes it: the planned steps, the bridge's step from ``t_end`` (input
    ``u_bridge``) and the dwell's from ``t_jump`` (the palm coasting), ending where the next
    segment's first input comes."""
    from nonprehensile.hybrid import PiecewiseConstantInput
    from nonprehensile.model.simulator import simulate

    t = np.concatenate([np.asarray(times, dtype=float), [float(t_end), float(t_jump)]])
    v = np.vstack([np.asarray(values, dtype=float).reshape(-1, 3), np.asarray(u_bridge, dtype=float), np.zeros(3)])
    keep = np.append(np.diff(t) > 0, True)  # a zero-length step holds no input
    return simulate(params, z0, PiecewiseConstantInput(t[keep], v[keep]), float(t_jump) + float(dwell),
                    combination=combination, face=int(face), max_jumps=1000)


def _jumps(traj: Any, t0: float) -> list[BridgeJump]:
    out = []
    t = np.asarray(traj.t)
    for e in traj.events:
        if e.target is None:
            break
        at = np.flatnonzero(t == e.t)
        zb = np.asarray(traj.z[at[0]], dtype=float)
        za = np.asarray(traj.z[at[-1]], dtype=float)
        out.append(BridgeJump(t0 + float(e.t), e.source, e.target, e.guard, bool(e.impact), frozen_array(zb),
                              frozen_array(za), str(e.kind)))
    return out
