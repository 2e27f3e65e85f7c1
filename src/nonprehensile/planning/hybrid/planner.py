"""The two-level hybrid planner (thesis chapter 7): mode sequences above, RG-RRT inside each mode.

For each mode sequence (lazily, cheapest first, from the sequence planner) the planner runs
the contact-mode planner (:class:`~nonprehensile.planning.palm.rrt.RRTPlanner`, RG-RRT by default)
segment after segment:

* a segment that ends in a transition is planned to a *transition candidate*
  (:mod:`~nonprehensile.planning.hybrid.transitions`): for an edge taken by the input (separation,
  slip) a box around a candidate state in the segment's frame; for an edge taken by the flow
  (impact, stick) the edge's switching surface, the candidate only biasing the samples, and the
  forward simulator then bridges the last stretch to the guard and applies the jump map (the
  combination must hold up to its guard: a bridge through a combination the edge does not name
  is refused, but for a landing's impacts);
* the segment after starts where the jump left the state; the last segment is planned to
  the task's goal box;
* a segment that fails is retried from the next candidate (``budget.candidates`` per
  transition, backtracking into the segment before), then the sequence is abandoned and the
  failure fed back to the sequence planner (the edge, or the goal mode, costs more), whose next
  sequences avoid it.

Every plan the planner reports as solved has been replayed open loop in the forward simulator
(:func:`~nonprehensile.planning.replay.replay`): same jumps, jump times within 1 ms, the object
within 1 mm; a stitched plan that does not replay is a failed attempt, recorded as such.

Seeds and budgets: every segment attempt draws its planner seed from ``SeedSequence([seed,
sequence, segment, candidate])``, and every budget is a count — tree nodes and draws per
segment attempt (each mode's ``max_samples`` and ``max_iterations``) and over the whole task
(``budget.max_samples``, ``budget.max_iterations``), sequences, candidates — so the same task
and seed give the same plan bit for bit (apart from the timings) on any machine, loaded or
not.  A segment whose start no step leaves (:data:`STALL_DRAWS` draws, every input
inconsistent) ends at once.  ``budget.time_s``, when a task gives it, is an outer wall-time
stop: a result it ends is ``time_limited`` and says so in its message.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from itertools import islice
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nonprehensile import checks
from nonprehensile.errors import InputError, PlanningFailure
from nonprehensile.model.layout import OBJECT, PALM, STATE_DIM, THD_M, THD_O, X_O, XD_O, YD_O
from nonprehensile.planning.hybrid.result import (
    HYBRID_FORMAT,
    HYBRID_SCHEMA_VERSION,
    Attempt,
    HybridPlanResult,
    HybridStatus,
    PlanJump,
    PlanSegment,
)
from nonprehensile.planning.hybrid.transitions import (
    EdgeKind,
    JumpKind,
    Transition,
    bridge,
    candidates,
    jump_kind,
    transition,
)
from nonprehensile.planning.palm.result import PlanPath
from nonprehensile.planning.replay import JUMP_TIME_TOL, replay
from nonprehensile.planning.search.goals import GoalIntersection, GoalRegion, SwitchingSurfaceGoal
from nonprehensile.planning.search.interface import Termination
from nonprehensile.planning.tasks.multi_mode import ITERATIONS_PER_SAMPLE, HybridTask

__all__ = ["HybridStatus", "PlanSegment", "PlanJump", "Attempt", "HybridPlanResult", "HybridPlanner",
           "plan_hybrid", "SURFACE_TOLERANCE", "HYBRID_SCHEMA_VERSION", "HYBRID_FORMAT"]

#: draws from a segment's start after which a tree of one node (no step from the start stays in
#: its combination) ends the attempt
STALL_DRAWS = 2000

#: tolerance of a switching-surface goal by guard kind (its unit), above the propagator's margin
SURFACE_TOLERANCE = {"impact": 2e-3, "stick": 1e-2, "flip": 0.05, "separation": 2e-2, "slip": 2e-2}


#: largest velocity of the block relative to the palm (m/s, m/s, rad/s) and angular speed of the
#: palm (rad/s) at a planned landing
LANDING_SPEED = (0.1, 0.1, 1.0, 0.5)


def _seed(*keys: int) -> int:
    # one planner seed per (task seed, sequence, segment, candidate): independent streams
    return int(np.random.SeedSequence(list(keys)).generate_state(1, np.uint64)[0] >> np.uint64(1))


@dataclass
class HybridPlanner:
    """Plan a :class:`~nonprehensile.planning.tasks.multi_mode.HybridTask` (module docstring).

    Parameters
    ----------
    task : HybridTask
    seed : int
        The same seed gives the same plan.
    sequences : iterable of tuples of combinations, optional
        Plan these sequences, in this order, instead of asking the sequence planner.
    feedback : bool
        Report each failed sequence's failing edge (or its goal mode) to the sequence planner,
        so that the next sequences avoid it (False: the plain cost order, for comparison).
    """

    task: HybridTask
    seed: int = 0
    sequences: Any = None
    feedback: bool = True
    _deadline: float = field(default=0.0, init=False, repr=False)
    _samples: int = field(default=0, init=False, repr=False)
    _iterations: int = field(default=0, init=False, repr=False)
    _timed_out: bool = field(default=False, init=False, repr=False)
    _compile: float = field(default=0.0, init=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.task, HybridTask):
            raise ValueError(f"task: expected a HybridTask (got {type(self.task).__name__})")
        if self.seed is None:
            raise InputError(f"seed: must be an integer in [0, 2**63) (got {self.seed!r})")
        checks.seed("seed", self.seed)
        checks.flag("feedback", self.feedback)

    # --- the two levels --------------------------------------------------------------------
    def solve(self) -> HybridPlanResult:
        task = self.task
        t0 = time.perf_counter()
        self._deadline = t0 + float(task.budget.time_s) if task.budget.time_s is not None else math.inf
        self._samples = 0
        self._iterations = 0
        self._timed_out = False
        self._compile = 0.0
        attempts: list[Attempt] = []
        tried: list[tuple[str, ...]] = []
        t_seq = 0.0
        source = self._sequence_source()
        status, message = HybridStatus.FAILED, ""
        k = 0
        while True:
            ts = time.perf_counter()
            seq = next(source, None)
            t_seq += time.perf_counter() - ts
            if seq is None:
                if not tried:
                    status, message = HybridStatus.NO_SEQUENCE, (
                        f"no mode sequence leads from {task.start.combination} to "
                        f"{'/'.join(task.goal.modes)} in the mode graph")
                else:
                    message = f"every mode sequence tried failed ({len(tried)})"
                break
            if k >= task.budget.max_sequences:
                message = f"budget: {k} sequences tried (budget.max_sequences)"
                break
            tried.append(tuple(seq))
            found, failed_at = self._plan_sequence(tuple(seq), k, attempts)
            if found is not None:
                segs, jumps = found
                result = self._result(HybridStatus.SOLVED, tuple(seq), segs, jumps, tried, attempts, t0, t_seq)
                rep = replay(result)
                if rep.ok:
                    return _with(result, replay=rep)
                attempts.append(Attempt(k, len(segs) - 1, -1, seq[-1], False, 0, 0.0,
                                        f"the stitched plan does not replay: {rep.reason}"))
                failed_at = ("node", seq[-1])
            self._feedback(failed_at)
            if self._out_of_budget():
                status, message = HybridStatus.BUDGET, self._budget_message()
                break
            k += 1
        return self._result(status, None, (), (), tried, attempts, t0, t_seq, message)

    def _sequence_source(self):
        if self.sequences is not None:
            self._feedback_to = None
            return iter([tuple(s) for s in self.sequences])
        from nonprehensile.planning.hybrid.sequences import SequencePlanner

        task = self.task
        sp = SequencePlanner(mode_weights=dict(task.mode_weights)) if task.mode_weights else SequencePlanner()
        self._feedback_to = sp
        # a sequence that misses a mode the task must pass through is no candidate (the
        # enumeration stays complete: it skips only those)
        return (s for s in sp.sequences(start=(task.start.combination,), goal=task.goal.modes) if task.admits(tuple(s)))

    def _feedback(self, failed_at: tuple[str, Any] | None) -> None:
        sp = getattr(self, "_feedback_to", None)
        if sp is None or failed_at is None or not self.feedback:
            return
        what, where = failed_at
        if what == "edge":
            sp.report_failure(edge=where)
        else:
            sp.report_failure(node=where)

    def _out_of_budget(self) -> bool:
        b = self.task.budget
        if self._samples >= b.max_samples or self._iterations >= b.max_iterations:
            return True
        if not self._timed_out and time.perf_counter() >= self._deadline:
            self._timed_out = True
        return self._timed_out

    def _budget_message(self) -> str:
        b = self.task.budget
        if self._samples >= b.max_samples:
            return f"budget: {self._samples:,} samples (budget.max_samples = {b.max_samples:,})"
        if self._iterations >= b.max_iterations:
            return f"budget: {self._iterations:,} draws (budget.max_iterations = {b.max_iterations:,})"
        return (f"budget: the wall-time stop, {b.time_s:g} s (budget.time_s), ended the search: this result "
                f"depends on the machine's speed")

    # --- one sequence ------------------------------------------------------------------------
    def _plan_sequence(self, seq: tuple[str, ...], k: int, attempts: list[Attempt]):
        """``((segments, jumps), None)`` or ``(None, failure)`` with failure ``("edge", (a, b))``
        or ``("node", c)``: where the sequence could not be continued."""
        z0 = np.asarray(self.task.start_z(), dtype=float)
        from nonprehensile.planning.tasks.shapes import contact_face

        worst: list[Any] = [None, -1]  # the deepest failure: (what, index)

        def go(i: int, z: NDArray[np.float64], t: float, entered: Transition | None, prefix: list, done_jumps: list,
               lead: tuple | None = None):
            comb = seq[i]
            # the face whose corners have the combination's contacts (tasks/shapes.py): the
            # nearest face but for a roll past the midway between two faces
            face = contact_face(self.task.physical_params, z, comb)
            last = i == len(seq) - 1
            try:
                edge = None if last else transition(self.task.physical_params, comb, seq[i + 1], face)
                prop, space = self._mode(comb, z, face, entered)
            except ValueError as exc:
                attempts.append(Attempt(k, i, -1, comb, False, 0, 0.0, str(exc)))
                _fail(i, comb, None if last else (comb, seq[i + 1]))
                return None
            for j, goal in enumerate(islice(self._goals(comb, prop, space, z, face, edge, (k, i)),
                                            self.task.budget.candidates)):
                if self._out_of_budget():
                    return None
                seg = self._segment(k, i, j, comb, face, prop, space, z, t, goal, attempts)
                if seg is None:
                    continue
                if lead is not None:  # the dwell after the jump into this segment comes first
                    seg = (_prepend(seg[0], lead, comb, self.task.physical_params, face),) + seg[1:]
                if last:
                    path, _, samples, seed, _, _ = seg
                    return [PlanSegment(comb, prop.mode, face, path, samples, seed)], []
                segment, out = self._jump(seg, edge, face, attempts, k, i, j, prefix, done_jumps)
                if out is None:
                    continue
                jumps, lead_next = out
                z_next, t_next = ((lead_next[3], lead_next[2]) if lead_next is not None
                                  else (jumps[-1].z_after, jumps[-1].t))
                rest = go(i + 1, z_next, t_next, edge, prefix + [segment], done_jumps + jumps, lead_next)
                if rest is not None:
                    return [segment] + rest[0], jumps + rest[1]
                if self._out_of_budget():
                    return None
            _fail(i, comb, None if last else (comb, seq[i + 1]))
            return None

        def _fail(i, comb, edge):
            if i > worst[1]:
                worst[0], worst[1] = (("edge", edge) if edge is not None else ("node", comb)), i

        found = go(0, z0, 0.0, None, [], [], None)
        return (found, None) if found is not None else (None, worst[0])

    def _mode(self, comb: str, z: NDArray[np.float64], face: int, entered: Transition | None):
        """The propagator and planning space of ``comb`` from state ``z``."""
        from nonprehensile.model import MODE_OF
        from nonprehensile.planning.tasks.mode_system import mode_system

        task = self.task
        mode = MODE_OF[comb]
        if mode == "grasp" and face != 0:
            # a valid task whose sequence reached grasp on another face: the plan cannot be made
            raise PlanningFailure(f"grasp on face {face}: the grasp planner holds the block on face 0")
        # a corner that has just separated starts at zero gap: it may be near the palm while it
        # moves away (the gap margin holds once it is reached)
        lift = mode != "grasp" and entered is not None and entered.kind is EdgeKind.INPUT
        space, prop = mode_system(mode, task.settings(mode), task.physical_params, task.margins, task.palm_limits,
                                  combination=comb, face=face, x_on_palm=float(z[X_O]), lift_off=lift)
        return prop, space

    def _goals(self, comb, prop, space, z, face, edge: Transition | None, key):
        """The segment's goals, candidate after candidate."""
        task = self.task
        if edge is None:
            yield GoalRegion(task.goal.state.array(), np.array(task.goal.tolerance))  # one goal: the task's
            return
        s = task.settings(prop.mode)
        lo, hi = s.workspace.bounds()
        seed = np.random.SeedSequence([self.seed, *key, 7])
        if edge.kind is EdgeKind.INPUT:
            via = task.via_region(edge.source, edge.target)
            if via is not None:
                c0, tol = via.state.array(), np.array(via.tolerance)
                lo, hi = np.maximum(lo, c0 - tol), np.minimum(hi, c0 + tol)
                first, tol = c0, np.array(via.tolerance)
            else:
                # without a region: first where the segment starts (the jump at once), then at
                # rest (relative to the frame) at poses spread over the workspace
                first, tol = prop.planning_state(z), np.array(s.tolerance)
                lo, hi = lo.copy(), hi.copy()
                lo[3:] = hi[3:] = 0.0
            for c in candidates(lo, hi, seed, first=first):
                yield GoalRegion(c, tol)
        else:
            kind = _guard_kind(task, comb, edge, face)
            tol = SURFACE_TOLERANCE[kind]
            for c in candidates(lo, hi, seed):
                surface = SwitchingSurfaceGoal(task.physical_params, comb, edge.guard, tol, face=face, target=c,
                                               approach=edge.bridge_input)
                if kind != "impact" or comb != "NN":
                    yield surface
                    continue
                # a catch is a gentle landing: the block slow relative to the palm, the palm
                # hardly turning (it coasts through the landing; a spinning palm keeps the block
                # rocking).  A roll lands from a pivot and needs no such box.
                calm = np.zeros(STATE_DIM)
                calm[:3] = c[:3]
                box = np.full(STATE_DIM, 1e3)
                box[[XD_O, YD_O, THD_O]] = LANDING_SPEED[:3]
                box[THD_M] = LANDING_SPEED[3]
                yield GoalIntersection((surface, GoalRegion(calm, box)))

    def _segment(self, k, i, j, comb, face, prop, space, z, t, goal, attempts) -> tuple | None:
        from nonprehensile.model import MODE_OF
        from nonprehensile.planning import registry
        from nonprehensile.planning.search.problem import PlanningProblem

        task = self.task
        s = task.settings(MODE_OF[comb])
        seed = _seed(self.seed, k, i, j)
        try:
            problem = PlanningProblem(space, prop.planning_state(z), goal, z)
        except ValueError as exc:
            attempts.append(Attempt(k, i, j, comb, False, 0, 0.0, str(exc)))
            return None
        b = task.budget
        cap = int(min(s.max_samples, max(1, b.max_samples - self._samples)))
        draws = int(s.max_iterations if s.max_iterations is not None else ITERATIONS_PER_SAMPLE * s.max_samples)
        draws = int(min(draws, max(1, b.max_iterations - self._iterations)))
        planner = registry.build(task.planner, problem, prop, registry.PlannerOptions(
            seed=seed, max_samples=cap, goal_bias=s.goal_bias, keep_tree=False, task=task.name, cost=task.cost))

        def run(samples: int, iterations: int):
            left = self._deadline - time.perf_counter()
            term = Termination(max_samples=samples, max_iterations=iterations,
                               time_s=max(1e-3, left) if math.isfinite(left) else None)
            res = planner.solve(term)
            compiled = float(res.compile_time_s or 0.0)
            self._compile += compiled
            self._deadline += compiled  # the budget is for planning, not for compiling kernels
            return res

        # a start no step leaves (every input of STALL_DRAWS draws inconsistent with the
        # combination, or out of its workspace) fails at once, instead of drawing the whole
        # budget from a tree of one node: the probe is the search's own first draws (same seed)
        # stopped at the first node it adds
        probe = run(min(2, cap), min(STALL_DRAWS, draws)) if cap > 1 else None
        if probe is not None and probe.samples < 2 and not probe.status and probe.iterations >= min(STALL_DRAWS, draws):
            r, stalled = probe, True
        else:
            r, stalled = run(cap, draws), False
        timed = not r.status and time.perf_counter() >= self._deadline
        self._timed_out = self._timed_out or timed
        self._samples += int(r.samples)
        self._iterations += int(r.iterations)  # a probe's draws are the search's first: counted once
        if r.status:
            why = ""
        elif stalled:
            why = (f"no step from the segment's start stays in {comb}: {r.iterations:,} draws of "
                   f"{s.num_inputs} inputs each, none consistent within the workspace")
        elif timed:
            why = f"the wall-time stop (budget.time_s) after {r.samples} samples, {r.iterations:,} draws"
        elif r.iterations >= draws:
            why = f"{r.status.value} after {r.samples} samples: {r.iterations:,} draws (the attempt's cap)"
        else:
            why = f"{r.status.value} after {r.samples} samples"
        attempts.append(Attempt(k, i, j, comb, bool(r.status), int(r.samples), float(r.time_s), why,
                                int(r.iterations)))
        if not r.status:
            return None
        path = r.path
        return (PlanPath(times=path.times + t, object_world=path.object_world, object_palm=path.object_palm,
                         palm=path.palm, palm_accel=path.palm_accel, contact_forces=path.contact_forces,
                         combinations=path.combinations), prop, int(r.samples), seed, comb, face)

    def _jump(self, seg, edge: Transition, face: int, attempts, k, i, j, prefix, done_jumps):
        """The segment (with its bridge, for a flow edge) and the jump at its end."""
        path, prop, samples, seed, comb, _ = seg
        z_end = np.asarray(path.z[-1], dtype=float)
        t_end = float(path.times[-1])
        if edge.kind is EdgeKind.INPUT:
            # the next segment's first input sets the jump off; the state is unchanged
            kind = jump_kind(edge.source, edge.target, edge.guard, False)
            jump = PlanJump(t_end, edge.source, edge.target, edge.guard, kind, False, z_end, z_end, None)
            return PlanSegment(comb, prop.mode, face, path, samples, seed), ([jump], None)
        times = np.concatenate([*(sg.path.times[:-1] for sg in prefix), path.times[:-1]])
        values = np.vstack([*(sg.path.palm_accel for sg in prefix), path.palm_accel]).reshape(-1, 3)
        first = prefix[0] if prefix else None
        b = bridge(self.task.physical_params, self.task.start_z(), first.combination if first else comb,
                   first.face if first else face, times, values, t_end, edge)
        planned = [(jp.source, jp.target) for jp in done_jumps]
        if [(jb.source, jb.target) for jb in b.prefix_jumps] != planned or any(
                abs(jb.t - jp.t) > JUMP_TIME_TOL for jb, jp in zip(b.prefix_jumps, done_jumps)):
            attempts.append(Attempt(k, i, j, comb, False, samples, 0.0,
                                    "the plan so far does not replay through its jumps"))
            return None, None
        if not b.ok:
            attempts.append(Attempt(k, i, j, comb, False, samples, 0.0, f"bridge: {b.reason}"))
            return None, None
        from nonprehensile.planning.palm.propagators import object_world_state

        p = self.task.physical_params
        # one step per stretch of constant input, each ending just before a jump
        # the coasting step ends where the block settles in the target (its last jump)
        ends = [b.jumps[-1]]
        zs = [np.asarray(jb.z_before) for jb in ends]
        combs = [comb]
        # its contact forces: the model's contact solve where it starts (the segment's last
        # node, in its combination, under the bridge's input), as every planned step records them
        starts = [z_end]
        forces = [step_forces(p, zk, np.asarray(v, dtype=float), comb, face) for zk, (_, v) in zip(starts, b.inputs)]
        bridged = PlanPath(times=np.append(path.times, [t_end + j.t for j in ends]),
                           object_world=np.vstack([path.object_world, *[object_world_state(z) for z in zs]]),
                           object_palm=np.vstack([path.object_palm, *[z[OBJECT] for z in zs]]),
                           palm=np.vstack([path.palm, *[z[PALM] for z in zs]]),
                           palm_accel=np.vstack([path.palm_accel, *[np.asarray(v) for _, v in b.inputs]]),
                           contact_forces=np.vstack([path.contact_forces, *forces]),
                           combinations=path.combinations + tuple(combs))
        jumps = []
        for bj in b.jumps:
            zb, za = np.asarray(bj.z_before), np.asarray(bj.z_after)
            dv = object_world_state(za)[3:] - object_world_state(zb)[3:]
            impulse = np.array([p.m * dv[0], p.m * dv[1], p.shape.inertia * dv[2]]) if bj.impact else None
            kind = JumpKind(bj.kind) if bj.kind else jump_kind(bj.source, bj.target, bj.guard, bj.impact)
            jumps.append(PlanJump(t_end + bj.t, bj.source, bj.target, bj.guard, kind, bj.impact, zb, za, impulse))
        lead = (jumps[-1].t, np.asarray(b.jumps[-1].z_after), jumps[-1].t + b.dwell, np.asarray(b.z_dwell))
        return PlanSegment(comb, prop.mode, face, bridged, samples, seed, bridged=True), (jumps, lead)

    def _result(self, status, seq, segs, jumps, tried, attempts, t0, t_seq, message="") -> HybridPlanResult:
        total = time.perf_counter() - t0 - self._compile
        t_segments = float(sum(a.time_s for a in attempts))
        return HybridPlanResult(status=status, task=self.task.name, seed=int(self.seed), planner=self.task.planner,
                                sequence=seq, segments=tuple(segs), jumps=tuple(jumps),
                                start_z=np.asarray(self.task.start_z(), dtype=float),
                                params=self.task.physical_params, sequences_tried=tuple(tried),
                                attempts=tuple(attempts), time_s=total, time_sequence_s=t_seq,
                                time_segments_s=t_segments, message=message, compile_time_s=self._compile,
                                time_limited=bool(self._timed_out and status is not HybridStatus.SOLVED))


def step_forces(params: Any, z: NDArray[np.float64], u: NDArray[np.float64], comb: str, face: int) -> NDArray[np.float64]:
    """The contact forces ``(f_A, N_A, f_B, N_B)`` (in M, N) a step records: the model's contact
    solve of ``comb`` at the step's start state ``z`` and input ``u``
    (:func:`~nonprehensile.model.dynamics.contact_dynamics`), as the planners' kernels do."""
    from nonprehensile.model.dynamics import contact_dynamics

    f = contact_dynamics(params, np.asarray(z, dtype=float), np.asarray(u, dtype=float), comb, int(face)).forces
    return np.array([f["A"][0], f["A"][1], f["B"][0], f["B"][1]], dtype=float)


def _prepend(path: PlanPath, lead: tuple, comb: str, params: Any, face: int) -> PlanPath:
    """``path`` with the coasting step of the dwell after a jump in front: from the state after
    the jump at its time to the state where ``path`` starts (its forces: the contact solve of
    ``comb`` there, the palm coasting)."""
    from nonprehensile.planning.palm.propagators import object_world_state

    t_jump, z_after = lead[0], np.asarray(lead[1])
    return PlanPath(times=np.insert(path.times, 0, t_jump),
                    object_world=np.vstack([object_world_state(z_after), path.object_world]),
                    object_palm=np.vstack([z_after[OBJECT], path.object_palm]),
                    palm=np.vstack([z_after[PALM], path.palm]),
                    palm_accel=np.vstack([np.zeros(3), path.palm_accel]),
                    contact_forces=np.vstack([step_forces(params, z_after, np.zeros(3), comb, face),
                                              path.contact_forces]),
                    combinations=(comb,) + path.combinations)


def _guard_kind(task: HybridTask, comb: str, edge: Transition, face: int) -> str:
    from nonprehensile.model import guards

    return next(g.kind for g in guards(task.physical_params, comb, face=face) if g.name == edge.guard)


def _with(result: HybridPlanResult, **changes: Any) -> HybridPlanResult:
    from dataclasses import replace

    return replace(result, **changes)


def plan_hybrid(task: Any, *, seed: int = 0) -> HybridPlanResult:
    """Plan a multi-mode task (a :class:`HybridTask`, a built-in name or a YAML path)."""
    from nonprehensile.planning.tasks.multi_mode import load_hybrid_task

    if not isinstance(task, HybridTask):
        task = load_hybrid_task(task)
    from dataclasses import replace

    from nonprehensile.planning.plan import PlanSettings

    # the task's settings travel with the plan (a user's task file has no name to reload)
    return replace(HybridPlanner(task, seed=seed).solve(), settings=PlanSettings.from_task(task))
