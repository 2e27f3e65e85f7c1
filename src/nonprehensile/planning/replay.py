"""Open-loop replay of a plan in the forward simulator (``nonprehensile.model.simulator``).

The plan's palm accelerations, held over each Δt, are fed to the simulator from the plan's
start state; the simulated object trajectory (in W) and combinations are compared with the
planned ones at the plan's node times.  That is what makes a plan executable.

Every plan is replayed the same way: its steps as one input profile through every segment
(a single-mode plan is one segment and no jump).  A replay *matches* (``ReplayReport.ok``) when
the simulation runs the whole plan, crosses the plan's jumps — the same ones, in the same
order, and no other — each within :data:`JUMP_TIME_TOL` (1 ms) of the planned time, and the
object stays within :data:`POSITION_TOL` (1 mm) and :data:`ANGLE_TOL` (0.01 rad) of the planned
object pose at every node.  Otherwise ``reason`` says, in one line, what diverged first.  The
report says so per segment too: each segment's object deviations, and the time error of the
jump that ends it (the last of a bridge's chain of rocking impacts).  A node at a jump is
compared with the simulated state on its own side of the jump (a segment's last node with the
state just before the simulated jump, the next segment's first node with the state just after
it).

An unsolved plan (a multi-mode result that is not solved holds no plan; a plan with no step
that did not reach its goal) is not ``ok``: there is nothing to replay, and the reason
says so.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from nonprehensile.planning.palm.propagators import object_world_state
from nonprehensile.planning.palm.result import PlanStatus
from nonprehensile.planning.plan import Plan, as_plan

__all__ = ["POSITION_TOL", "ANGLE_TOL", "JUMP_TIME_TOL", "EMPTY_PLAN", "ReplayReport", "SegmentReplay", "replay"]

#: Largest position deviation of the object's centre (m, in W) for a replay to match.
POSITION_TOL = 1e-3
#: Largest deviation of the object's angle (rad) for a replay to match.
ANGLE_TOL = 1e-2
#: Largest error of a jump's time (s) for a replay to match.
JUMP_TIME_TOL = 1e-3
#: ``termination`` of an empty plan's report in JSON (nothing was simulated).
EMPTY_PLAN = "empty plan"


@dataclass(frozen=True)
class ReplayReport:
    """Replay outcome: deviations at the node times and whether the modes were reproduced.

    ``ok`` is True when the plan was reproduced (see the module docstring); ``reason`` is
    None then, and otherwise one line saying what diverged first, e.g.
    ``the simulation jumped FN->NN at t = 0.123 s (step 12, lift-off); the plan has no jump``.
    ``termination`` is why the simulation stopped (:class:`nonprehensile.hybrid.Termination`),
    None for an empty plan (nothing simulated; the JSON says ``"empty plan"``).
    """

    max_object_deviation_m: float
    max_angle_deviation_rad: float
    max_velocity_deviation: float
    combinations_match: bool
    planned_combinations: tuple[str, ...]
    simulated_combinations: tuple[str, ...]
    n_events: int
    termination: Any  # nonprehensile.hybrid.Termination, or None: nothing simulated
    duration_s: float
    ok: bool = True
    reason: str | None = None
    jumps_match: bool = True
    max_jump_time_error_s: float | None = 0.0  # None: the jumps differ
    planned_jumps: tuple[str, ...] = ()
    simulated_jumps: tuple[str, ...] = ()
    segments: tuple["SegmentReplay", ...] = ()

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "ok": self.ok, "reason": self.reason,
            "jumps_match": self.jumps_match, "max_jump_time_error_s": self.max_jump_time_error_s,
            "planned_jumps": list(self.planned_jumps), "simulated_jumps": list(self.simulated_jumps),
            "segments": [s.to_json_dict() for s in self.segments],
            "max_object_deviation_m": self.max_object_deviation_m,
            "max_angle_deviation_rad": self.max_angle_deviation_rad,
            "max_velocity_deviation": self.max_velocity_deviation,
            "combinations_match": self.combinations_match,
            "planned_combinations": list(self.planned_combinations),
            "simulated_combinations": list(self.simulated_combinations),
            "n_events": self.n_events,
            "termination": EMPTY_PLAN if self.termination is None else self.termination.value,
            "duration_s": self.duration_s,
        }


@dataclass(frozen=True)
class SegmentReplay:
    """One segment of a replayed multi-mode plan: its combination, the object's largest
    deviation (m) and angle deviation (rad) at its nodes, and whether the jump that ends it
    came at the planned time (``jump_time_error_s``; None for the last segment)."""

    combination: str
    max_object_deviation_m: float
    max_angle_deviation_rad: float
    jump_time_error_s: float | None

    def to_json_dict(self) -> dict[str, Any]:
        return {"combination": self.combination, "max_object_deviation_m": self.max_object_deviation_m,
                "max_angle_deviation_rad": self.max_angle_deviation_rad,
                "jump_time_error_s": self.jump_time_error_s}


def _jump_label(source: str, target: str | None, t: float) -> str:
    return f"{source}->{target} at {t:.4f} s"


def _distinct(seq) -> tuple[str, ...]:
    out: list[str] = []
    for c in seq:
        if c not in out:
            out.append(str(c))
    return tuple(out)


def _nothing(ok: bool, reason: str | None, planned: tuple[str, ...] = (), match: bool = False,
             **kw: Any) -> ReplayReport:
    """The report of a replay that simulated nothing."""
    return ReplayReport(max_object_deviation_m=0.0, max_angle_deviation_rad=0.0, max_velocity_deviation=0.0,
                        combinations_match=match, planned_combinations=planned, simulated_combinations=(), n_events=0,
                        termination=None, duration_s=0.0, ok=ok, reason=reason, **kw)


def replay(plan: Any, params: Any = None) -> ReplayReport:
    """Re-simulate ``plan`` open loop; see :class:`ReplayReport`.

    Parameters
    ----------
    plan : Plan
        (or a planner's result, read as its :class:`~nonprehensile.planning.plan.Plan`)
    params : nonprehensile.model.Params, optional
        Default: the plan's own (``plan.params``).

    Examples
    --------
    >>> try:
    ...     replay({"path": []})
    ... except ValueError as exc:
    ...     print(exc)
    plan: expected a Plan (got dict); read plan files with planning.plan_file.load_plan
    """
    from nonprehensile.model import Params

    plan = as_plan(plan)
    if params is None:
        params = plan.params
    elif not isinstance(params, Params):
        raise ValueError(f"params: expected a nonprehensile.model.Params (got {type(params).__name__})")
    return _replay(plan, params)


def _segment_jumps(plan: Any) -> list[int]:
    """Index into ``plan.jumps`` of the jump that ends each segment but the last: the last jump
    at or before the segment's end (a bridge's chain of rocking impacts ends with it)."""
    t = np.array([j.t for j in plan.jumps], dtype=float)
    out = []
    for seg in plan.segments[:-1]:
        k = int(np.searchsorted(t, float(seg.path.times[-1]) + 1e-9, side="right")) - 1
        out.append(k)
    return out


def _states_at(traj: Any, times: Any, events: Any, before: int | None, after: int | None) -> Any:
    """``traj.state_at(times)``, except that the last time is read just before the simulated
    jump ``events[before]`` and the first just after ``events[after]`` when those are given
    (``events`` None: the jumps differ and each node is read where it is)."""
    z = np.array(traj.state_at(times), dtype=float)
    if events is None or len(times) == 0:
        return z
    t = np.asarray(traj.t)
    if before is not None and 0 <= before < len(events):
        at = np.flatnonzero(t == events[before].t)
        if at.size:
            z[-1] = _left_state(traj, min(float(times[-1]), float(events[before].t)), int(at[0]))
    if after is not None and 0 <= after < len(events):
        at = np.flatnonzero(t == events[after].t)
        if at.size and float(times[0]) <= float(events[after].t):
            z[0] = traj.z[at[-1]]
    return z


def _left_state(traj: Any, tk: float, first: int) -> Any:
    """The state at ``tk`` on the flow interval that ends at sample ``first`` (the left limit
    there when ``tk`` is the interval's end)."""
    t, z = np.asarray(traj.t), np.asarray(traj.z)
    if first == 0 or t[first] <= t[first - 1]:
        return z[first]
    w = (tk - t[first - 1]) / (t[first] - t[first - 1])
    w = min(max(w, 0.0), 1.0)
    return (1 - w) * z[first - 1] + w * z[first]


def _first_step_problem(params: Any, z0: Any, u0: Any, combination: str, face: int) -> str | None:
    """Why the plan's first input is not consistent with its first combination in ``params``
    (the simulator starts in the combination it is given and checks it only at events)."""
    from nonprehensile.model.dynamics import contact_dynamics

    sol = contact_dynamics(params, np.asarray(z0, dtype=float), np.asarray(u0, dtype=float), combination, face)
    if sol.consistent:
        return None
    return f"the first input is not consistent with {combination} in these parameters (t = 0 s)"


#: the statuses whose steps are a path to replay
_HOLDS_A_PATH = (PlanStatus.SOLVED, PlanStatus.APPROXIMATE)


def _replay(plan: Plan, params: Any) -> ReplayReport:
    """:func:`replay` of any plan: its steps as one input profile through every segment and
    jump (module docstring); a single-mode plan is one segment and no jump."""
    from nonprehensile.hybrid import PiecewiseConstantInput
    from nonprehensile.model.simulator import simulate

    times, accel = np.asarray(plan.step_times), np.asarray(plan.palm_accel)
    planned_jumps = tuple(_jump_label(j.source, j.target, j.t) for j in plan.jumps)
    planned_combinations = _distinct(plan.combinations)
    if times.size == 0 and plan.status:  # no step: a start already in its goal is reproduced
        return _nothing(True, None, match=True)
    if times.size == 0 or plan.status not in _HOLDS_A_PATH:
        # an unsolved multi-mode result holds no plan (the search's path to its closest node, an
        # approximate single-mode plan, is replayed)
        what = "empty" if times.size == 0 else "not solved"
        message = plan.diagnostics.message
        return _nothing(False, f"the plan is {what} (status {plan.status.value}"
                        + (f": {message}" if message else "") + "): nothing to replay",
                        jumps_match=not plan.jumps, max_jump_time_error_s=0.0, planned_jumps=planned_jumps)
    # steps of zero length (a jump at a step boundary) hold no input
    keep = np.append(np.diff(times) > 0, True)
    u = PiecewiseConstantInput(times[keep], accel[keep])
    t_final = plan.duration
    first = plan.segments[0]
    problem = _first_step_problem(params, plan.start_z, accel[keep][0], first.combination, first.face)
    if problem is not None:  # the simulator would start in the first combination regardless
        return _nothing(False, problem, planned_combinations, jumps_match=False, max_jump_time_error_s=None,
                        planned_jumps=planned_jumps)
    traj = simulate(params, plan.start_z, u, t_final, combination=first.combination, face=first.face,
                    max_jumps=max(200, 4 * len(plan.jumps) + 10))
    t_end = float(traj.t[-1])
    ends = t_end >= t_final - 1e-9
    events = list(traj.events)
    sim_jumps = tuple(_jump_label(e.source, e.target, e.t) for e in events)
    same = [(e.source, e.target) for e in events] == [(j.source, j.target) for j in plan.jumps]
    errors = [abs(e.t - j.t) for e, j in zip(events, plan.jumps)] if same else []
    jt_err = float(max(errors)) if errors else (0.0 if same else None)
    jumps_ok = same and jt_err is not None and jt_err <= JUMP_TIME_TOL

    # what diverged first: (time, order among simultaneous findings, message)
    found: list[tuple[float, int, str]] = []
    if not same:
        found.append(_first_jump_difference(events, plan.jumps, times))
    elif not jumps_ok:
        i = int(np.argmax(errors))
        found.append((float(plan.jumps[i].t), 1, f"jump {i} ({planned_jumps[i]}) came {errors[i] * 1e3:.3g} ms "
                                                  f"from its planned time (tolerance {JUMP_TIME_TOL * 1e3:g} ms)"))
    segs, devs, angs, vels = [], [], [], []
    seg_ends = _segment_jumps(plan)
    several = len(plan.segments) > 1
    for n, seg in enumerate(plan.segments):
        pt = np.asarray(seg.path.times)
        ran = pt <= t_end + 1e-9  # deviations only where the simulation ran
        # each node against the simulated state on its side of a jump: a segment's last node
        # before the jump that ends it (the left limit at the simulated jump), the first node
        # of the segment after it past the jump (the right limit)
        before = seg_ends[n] if n < len(seg_ends) else None
        after = seg_ends[n - 1] if 0 < n <= len(seg_ends) else None
        sim = (object_world_state(_states_at(traj, pt[ran], events if same else None, before, after))
               if ran.any() else np.zeros((0, 6)))
        ref = np.asarray(seg.path.object_world)[ran]
        dev = np.linalg.norm(sim[:, :2] - ref[:, :2], axis=1) if len(ref) else np.zeros(1)
        ang = np.abs(sim[:, 2] - ref[:, 2]) if len(ref) else np.zeros(1)
        devs.append(dev.max())
        angs.append(ang.max())
        vels.append(np.abs(sim[:, 3:] - ref[:, 3:]).max() if len(ref) else 0.0)
        # the time error of the jump that ends the segment (the last of a bridge's chain)
        err = errors[before] if before is not None and before < len(errors) else None
        segs.append(SegmentReplay(seg.combination, float(dev.max()), float(ang.max()),
                                  None if err is None else float(err)))
        far = np.flatnonzero((dev > POSITION_TOL) | (ang > ANGLE_TOL)) if len(ref) else np.zeros(0, dtype=int)
        if far.size:
            j = int(far[0])
            what = (f"position by {dev[j] * 1e3:.3g} mm (tolerance {POSITION_TOL * 1e3:g} mm)"
                    if dev[j] > POSITION_TOL else f"angle by {ang[j]:.3g} rad (tolerance {ANGLE_TOL:g} rad)")
            where = f"segment {n} ({seg.combination}): " if several else ""
            found.append((float(pt[j]), 2, f"{where}the object deviates from the plan at node {j} "
                                           f"(t = {pt[j]:.3f} s): {what}"))
    if not ends:  # the simulation broke down or stopped before the plan's end
        found.append((t_end, 3, f"the simulation stopped at t = {t_end:.3f} s of {t_final:.3f} s "
                                f"({traj.termination.value}" + (f": {traj.message}" if traj.message else "") + ")"))
    reason = min(found)[2].splitlines()[0] if found else None
    return ReplayReport(max_object_deviation_m=float(max(devs)), max_angle_deviation_rad=float(max(angs)),
                        max_velocity_deviation=float(max(vels)), combinations_match=bool(same and ends),
                        planned_combinations=planned_combinations,
                        simulated_combinations=_distinct(traj.combinations), n_events=len(events),
                        termination=traj.termination, duration_s=t_end, ok=reason is None, reason=reason,
                        jumps_match=bool(jumps_ok), max_jump_time_error_s=jt_err, planned_jumps=planned_jumps,
                        simulated_jumps=sim_jumps, segments=tuple(segs))


def _first_jump_difference(events: Any, jumps: Any, step_times: Any) -> tuple[float, int, str]:
    """The first place where the simulator's jumps and the plan's part: (time, order, message)."""
    i = 0
    while i < min(len(events), len(jumps)) and (events[i].source, events[i].target) == (jumps[i].source,
                                                                                       jumps[i].target):
        i += 1
    if i < len(events):
        e = events[i]
        step = max(int(np.searchsorted(step_times, e.t, side="right")) - 1, 0)
        if i < len(jumps):
            plan_has = f"the plan's jump {i} is {_jump_label(jumps[i].source, jumps[i].target, jumps[i].t)}"
        else:
            plan_has = "the plan has no jump there" if jumps else "the plan has no jump"
        return (float(e.t), 1, f"the simulation jumped {e.source}->{e.target or 'end'} at t = {e.t:.3f} s "
                               f"(step {step}, {e.guard}); {plan_has}")
    j = jumps[i]
    return (float(j.t), 1, f"the simulation did not make the plan's jump {i} "
                           f"({_jump_label(j.source, j.target, j.t)})")
