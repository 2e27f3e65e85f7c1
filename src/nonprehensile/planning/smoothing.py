"""Smoothing: a plan's palm input made smooth on its fixed contact mode (issue 21, item 3).

A plan from RG-RRT (or SST) holds a box-sampled palm acceleration for every 10 ms step: its
input jumps at every step and its jerk is a train of impulses.  :func:`smooth` keeps the plan's
combination, face, start state and goal, and replaces the input by a **piecewise-linear
function of time** (knots ``knot_spacing`` apart, at most ``max_knots`` per axis) optimised for
the plan's cost terms:

    minimise   effort / effort_raw + λ jerk / jerk_raw   (the terms of :mod:`~.cost`, weights W)

(λ = ``jerk_weight``, default 10: with 1 the slides kept 11–20× less jerk, with 10 13–24×, at
the same effort)
subject to, at every instant checked, the combination's contact conditions with the task's
margins (normal-force floor, the fixed contacts' friction reserve, slip direction and speed,
free-corner gaps, the palm's ends), the task's palm limits, and the end state inside the goal
region.  Shooting: the input's knots are the variables, the state follows from the start by
the model's own dynamics (the propagator's step).

Representation.  The replay (:mod:`~.replay`) and closed-loop execution
(:mod:`nonprehensile.control`) read a plan's steps as piecewise-constant inputs
(``step_times``, ``palm_accel``), so the smoothed plan is an ordinary :class:`~.plan.Plan`
whose steps are ``substeps`` times finer (default 4: 2.5 ms) and hold the piecewise-linear
input's value at each step's middle.  Its jerk as :func:`~.cost.plan_cost` measures it (the
input made piecewise linear between step midpoints) is that function's jerk.

Checks.  The optimiser sees smooth surrogates of the conditions (the model's contact forces and
corner kinematics, :func:`~nonprehensile.planning.palm._mode_kernel.forces_at`, and in grasp the
model's closed-form grasp wrench, :mod:`nonprehensile.model.grasp_flow`) at both ends of every
fine step, with an extra ``safety`` on every floor.  The result is then accepted only by the
planner's own checks: the mode's propagator (:func:`~.palm.propagators.make_propagator`, built
with the task's margins and palm limits, as the planners build it) steps the fine input and
tests the model's consistency of the claimed combination and the strict margins at
``n_check`` (default 8) instants of every fine step, and the open-loop replay must go through
the plan's modes.  When the check fails the surrogate's safety is raised and the problem solved
again (from the last solution), up to ``attempts`` times; then :class:`SmoothingFailure`.

Solver.  SciPy's SLSQP (``scipy.optimize.minimize(method="SLSQP")``): the problem is small
(at most ``3 max_knots`` = 48 variables) and dense, the objective a quadratic with an exact
gradient, the constraints (hundreds to a few thousand inequalities) smooth where the plan is
feasible and evaluated by one forward simulation each; SLSQP's quasi-Newton SQP converges in
tens of iterations on such problems and accepts an infeasible start (the raw input fitted by
the spline).  ``trust-constr`` was slower here (its interior point re-factorises the full
constraint Jacobian at every iteration) for the same result.  The constraint Jacobian is
taken by SciPy's finite differences (one rollout per variable).

Shortcutting.  A plan's duration is the horizon of the shooting problem; given ``shortcut``
(off by default) and where the task's objective is ``duration``, :func:`smooth` first tries the
horizon ``shortcut`` times shorter and keeps it when it passes the checks, else the plan's own
horizon.  Off by default because a shorter horizon buys duration with jerk: on roll-balance
seeds 2 and 3, 0.9 left the jerk RMS 7.4× and 8.7× below the raw plan's, the plan's own
horizon 10.6× and 11.9×.  For the other objectives a shorter horizon only raises effort and
jerk and is not tried.  Single-mode plans only.

Multi-mode plans are smoothed segment after segment on their fixed mode sequence.  A segment
that ends in a jump taken by an input (e.g. grasp → roll, ``separation_B``) ends within
``transition_tolerance`` (a tenth) of the planning tolerance of the raw plan's transition state,
in its planning frame; the next segment starts from the smoothed segment's actual end and is
checked by its propagator with the hybrid planner's lift-off rule (the released corner starts
at zero gap and must move away).  The released corner ends the grasp lightly loaded (at most
the floor plus :data:`RELEASE_LOAD` of the weight) and the next segment's jerk counts the step
from the previous segment's last input, so the input's step across the jump stays small.  The
last segment ends in the task's goal box (the built-in or file task of the plan's name; else
the raw plan's end within the transition tolerance).  A segment ending in the simulator's
bridge to a jump the flow takes (an impact chain, a stick) is not smoothed
(:class:`SmoothingFailure`).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nonprehensile.errors import InputError, PlanningFailure

__all__ = ["SmoothingFailure", "SmoothingReport", "smooth", "smooth_with_report", "check_plan_steps"]


class SmoothingFailure(PlanningFailure):
    """The plan was valid but no smoothed input passed the checks (one line saying why)."""


@dataclass(frozen=True)
class SmoothingReport:
    """What :func:`smooth_with_report` did: the raw and smoothed costs (``PlanCost``), the
    solver's iterations over every attempt, the safety of the accepted attempt, whether the
    horizon was shortened, the time (s) and the smoothed plan's replay report."""

    before: Any
    after: Any
    iterations: int
    attempts: int
    safety: float
    shortened: bool
    time_s: float
    replay: Any

    def to_json_dict(self) -> dict[str, Any]:
        return {"before": self.before.to_json_dict(), "after": self.after.to_json_dict(),
                "jerk_rms_ratio": _ratio(self.before.jerk_rms, self.after.jerk_rms),
                "effort_ratio": _ratio(self.before.effort, self.after.effort),
                "iterations": self.iterations, "attempts": self.attempts, "safety": self.safety,
                "shortened": self.shortened, "time_s": self.time_s, "replay": self.replay.to_json_dict()}


def _ratio(a: float, b: float) -> float | None:
    return float(a / b) if b > 0 else None


# --------------------------------------------------------------------------- the problem

#: In a grasp that ends as a corner is let go by an input, that corner's normal force at the
#: segment's end at most the floor plus this fraction of the weight.
RELEASE_LOAD = 0.02


@dataclass
class _Problem:
    """One segment's shooting problem (built by :func:`_problem`)."""

    plan: Any
    params: Any
    combination: str
    mode: str
    face: int
    grasp: bool
    prop: Any  # the checking propagator (fine step, n_check instants)
    z0: NDArray[np.float64]  # the segment's start, the model's state (12,)
    start: NDArray[np.float64]  # the propagator's start node (grasp: object in W; else z)
    goal: NDArray[np.float64]
    tolerance: NDArray[np.float64]
    h: float  # fine step
    n_fine: int
    knots: NDArray[np.float64]  # knot times
    basis: NDArray[np.float64]  # (n_fine, n_knots): the input at each fine step's middle
    scale: NDArray[np.float64]  # u = scale * v (v: weighted units, effort = h Σ |v|²)
    margins: Any
    limits: Any
    floor: float  # normal-force floor (N)
    mu_fixed: float  # μ of a contact that must not slip (less the friction margin)
    e0: float
    j0: float  # the raw segment's jerk over the jerk weight
    lift_off: bool = False  # a segment entered as a contact breaks: its free corner starts at zero gap
    lift_t: float = 0.0  # lift-off: the time the raw segment's free corner reached the gap margin
    index: int = 0  # the segment's index in the plan
    u_prev: NDArray[np.float64] | None = None  # the input before the segment's start (weighted units)
    release: tuple[int, ...] = ()  # corners (0: A, 1: B) an input jump at the segment's end lets go


def _problem(plan: Any, substeps: int, n_check: int, knot_spacing: float, max_knots: int,
             horizon_steps: int | None = None, jerk_weight: float = 1.0, *, index: int = 0,
             z0: NDArray[np.float64] | None = None, goal: NDArray[np.float64] | None = None,
             tolerance: NDArray[np.float64] | None = None, lift_off: bool = False) -> _Problem:
    """Segment ``index``'s problem from model state ``z0`` (default: the plan's start) to the
    box ``goal`` ± ``tolerance`` in the segment's planning frame (default: the plan's goal)."""
    from nonprehensile.planning.cost import plan_cost
    from nonprehensile.planning.palm.propagators import (
        GraspPropagator,
        make_propagator,
        margin_arguments,
    )

    seg = plan.segments[index]
    params = plan.params
    margins, limits = plan.settings.margins, plan.settings.palm_limits
    grasp = seg.mode == "grasp"
    dt = float(seg.dt)
    k_raw = seg.path.n_steps
    k = k_raw if horizon_steps is None else horizon_steps
    h = dt / substeps
    n_fine = k * substeps
    args = margin_arguments(seg.mode, params, margins, limits)
    z0 = np.asarray(plan.start_z if z0 is None else z0, dtype=float)
    if grasp:
        from nonprehensile.model.layout import X_O

        prop = GraspPropagator(params, dt=h, n_check=n_check, x_on_palm=float(z0[X_O]), **args)
        start = prop.planning_state(z0)
        floor = prop.margin * params.m * params.g
    else:
        prop = make_propagator(seg.mode, params, combination=seg.combination, dt=h, n_sub=n_check,
                               face=seg.face, lift_off=lift_off, **args)
        start = z0
        floor = prop.n_min
    w = np.array((plan.settings.cost.weights(params.l_m)), dtype=float)
    scale = 1.0 / np.sqrt(np.where(w > 0, w, 1.0))
    duration = k * dt
    n_knots = int(min(max(round(duration / knot_spacing) + 1, 4), max_knots))
    knots = np.linspace(0.0, duration, n_knots)
    mid = (np.arange(n_fine) + 0.5) * h
    basis = np.zeros((n_fine, n_knots))
    idx = np.clip(np.searchsorted(knots, mid, side="right") - 1, 0, n_knots - 2)
    a = (mid - knots[idx]) / (knots[idx + 1] - knots[idx])
    basis[np.arange(n_fine), idx] = 1.0 - a
    basis[np.arange(n_fine), idx + 1] = a
    raw = plan_cost(plan if len(plan.segments) == 1 else dataclasses.replace(plan, segments=(seg,), jumps=()))
    if goal is None:
        goal, tolerance = plan.diagnostics.goal, plan.diagnostics.tolerance
    pb = _Problem(plan, params, seg.combination, seg.mode, int(seg.face), grasp, prop, z0,
                  np.asarray(start, dtype=float),
                  np.asarray(goal, dtype=float), np.asarray(tolerance, dtype=float),
                  h, n_fine, knots, basis, scale, margins, limits, float(floor),
                  float(params.mu * (1.0 - margins.friction)), max(raw.effort, 1e-9), max(raw.jerk, 1e-9) / jerk_weight,
                  lift_off and not grasp, 0.0, index)
    if pb.lift_off:
        pb.lift_t = _lift_time(pb, seg)
    return pb


def _lift_time(pb: _Problem, seg: Any) -> float:
    """When the raw segment's free corners are all at the gap margin (its duration if never)."""
    from nonprehensile.model import _kernels as K
    from nonprehensile.model.layout import CM_GAP_A, CM_GAP_B, WS_CM
    from nonprehensile.planning.palm import _mode_kernel as mk

    ws, forces = np.empty(K.WS_SIZE), np.empty(4)
    free = [i for i, c in enumerate(pb.combination) if c == "N"]
    t = np.asarray(seg.path.times, dtype=float) - float(seg.path.times[0])
    for k in range(seg.path.n_steps):
        z = np.ascontiguousarray(seg.path.z[k], dtype=float)
        u = np.ascontiguousarray(seg.path.palm_accel[k], dtype=float)
        if mk.forces_at(pb.prop.pk, z, u, pb.prop.comb_id, pb.face, ws, forces) and all(
                ws[WS_CM + (CM_GAP_A if i == 0 else CM_GAP_B)] >= 2.0 * pb.prop.gap_min for i in free):
            return float(max(t[k], 2 * pb.h))
    return float(t[-1])


def _inputs(pb: _Problem, v: NDArray[np.float64]) -> NDArray[np.float64]:
    """The fine steps' palm accelerations (n_fine, 3) of knot values ``v`` (weighted units)."""
    return (pb.basis @ v.reshape(-1, 3)) * pb.scale


def _objective(pb: _Problem, v: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
    """effort / effort_raw + λ jerk / jerk_raw of the fine input, and its gradient.  The terms are
    :mod:`~.cost`'s (``effort = Σ h uᵀWu``, ``jerk = Σ δuᵀWδu / τ``, τ = h on equal steps), in
    weighted units where W is the identity; ``tests/planning/test_smoothing.py`` checks them
    against :func:`~.cost.plan_cost`."""
    V = v.reshape(-1, 3)
    U = pb.basis @ V
    D = np.diff(U, axis=0)
    effort = pb.h * float(np.sum(U * U))
    jerk = float(np.sum(D * D)) / pb.h
    gU = (2.0 * pb.h / pb.e0) * U
    gD = (2.0 / (pb.h * pb.j0)) * D
    gU[:-1] -= gD
    gU[1:] += gD
    if pb.u_prev is not None:  # the step into the segment (across an input jump) counts too
        d0 = U[0] - pb.u_prev
        jerk += float(d0 @ d0) / pb.h
        gU[0] += (2.0 / (pb.h * pb.j0)) * d0
    return effort / pb.e0 + jerk / pb.j0, (pb.basis.T @ gU).ravel()


# ------------------------------------------------------------------- rollout and surrogate

def _rollout(pb: _Problem, U: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Nodes (n_fine + 1, state) and each step's check (the propagator's, n_check instants)."""
    nodes = np.empty((pb.n_fine + 1, pb.start.size))
    ok = np.zeros(pb.n_fine, dtype=bool)
    nodes[0] = pb.start
    for j in range(pb.n_fine):
        new, good = pb.prop.step(nodes[j], U[j])
        nodes[j + 1] = new
        ok[j] = bool(good)
        if not np.all(np.isfinite(new)):
            nodes[j + 1:] = np.nan
            break
    return nodes, ok


def _goal_slack(pb: _Problem, last_planning_state: NDArray[np.float64], shrink: float) -> NDArray[np.float64]:
    d = (last_planning_state - pb.goal) / pb.tolerance
    return np.concatenate([shrink - d, shrink + d])


def _limit_slack(lim: float, value: NDArray[np.float64]) -> NDArray[np.float64]:
    return 1.0 - (value / lim) ** 2


def _palm_slacks(pb: _Problem, palm: NDArray[np.float64], U: NDArray[np.float64], safety: float) -> list[Any]:
    """Palm limits at the nodes (speed, turn rate) and steps (accelerations), as 1 − (x/lim)²."""
    from nonprehensile.model.layout import THD_M, XD_M, YD_M

    L, s = pb.limits, 1.0 + 0.02 * safety
    out = []
    z = np.zeros((palm.shape[0], 12))
    z[:, 6:] = palm
    if math.isfinite(L.speed):
        out.append(_limit_slack(L.speed / s, np.hypot(z[:, XD_M], z[:, YD_M])))
    if math.isfinite(L.angular_speed):
        out.append(_limit_slack(L.angular_speed / s, z[:, THD_M]))
    if math.isfinite(L.accel):
        out.append(_limit_slack(L.accel / s, np.hypot(U[:, 0], U[:, 1])))
    if math.isfinite(L.angular_accel):
        out.append(_limit_slack(L.angular_accel / s, U[:, 2]))
    return out


def _grasp_slacks(pb: _Problem, U: NDArray[np.float64], safety: float) -> NDArray[np.float64]:
    """The grasp's surrogate: the model's closed-form holding wrench and corner normals
    (:mod:`nonprehensile.model.grasp_flow`) at both ends of every fine step, the palm's motion
    exact under the piecewise-constant input; and the goal."""
    from nonprehensile.model import grasp_flow as gf
    from nonprehensile.model.layout import GF_AX, GF_BX, GF_CX, GF_CY, GF_G, GF_H, GF_I, GF_M

    gp = pb.prop.phys
    s0 = pb.start
    x0, y0, vx0, vy0 = gf.palm_of_block(gp, s0)
    th0, om0 = s0[2], s0[5]
    h = pb.h
    # the palm under piecewise-constant accelerations: velocities and poses at the nodes
    vel = np.vstack([np.zeros(3), np.cumsum(U * h, axis=0)]) + np.array([vx0, vy0, om0])
    pos = np.vstack([np.zeros(3), np.cumsum(vel[:-1] * h + 0.5 * U * h * h, axis=0)]) + np.array([x0, y0, th0])
    mg = gp[GF_M] * gp[GF_G]
    floor = pb.floor * (1.0 + safety) + 1e-3 * safety * mg
    out = []
    for node in (slice(0, -1), slice(1, None)):  # each step's start and end, under its input
        th, om = pos[node, 2], vel[node, 2]
        f, n = gf.body_wrench(gp[GF_M], gp[GF_G], gp[GF_CX], gp[GF_CY], np.cos(th), np.sin(th), om,
                              U[:, 0], U[:, 1], U[:, 2])
        na, nb = gf.ff_normals(gp[GF_AX], gp[GF_BX], gp[GF_H], f, n, gp[GF_I] * U[:, 2])
        cone = pb.mu_fixed * (na + nb) - floor
        out += [(na - floor) / mg, (nb - floor) / mg, (cone - f) / mg, (cone + f) / mg]
        if node.start == 1 and pb.release:
            # a corner the next segment's first input lets go ends lightly loaded, so that the
            # input's jump at the transition is small
            out += [np.array([(floor + RELEASE_LOAD * mg - (na, nb)[i][-1]) / mg for i in pb.release])]
    palm = np.hstack([pos, vel])
    out += _palm_slacks(pb, palm, U, safety)
    # the block's world state at the end (the palm's, carried to the block's centre)
    end = _block_of_palm(pb, palm[-1])
    out.append(_goal_slack(pb, end, 1.0 - 0.1 * (1.0 + safety)))
    return np.concatenate(out)


def _block_of_palm(pb: _Problem, palm: NDArray[np.float64]) -> NDArray[np.float64]:
    from nonprehensile.planning.palm.propagators import object_world_state

    z = np.zeros(12)
    z[:6] = pb.z0[:6]  # the grasped block keeps its place on the palm
    z[6:] = palm
    return object_world_state(z)


def _mode_slacks(pb: _Problem, U: NDArray[np.float64], safety: float) -> NDArray[np.float64]:
    """A contact mode's surrogate: the model's contact forces and corner kinematics
    (:func:`~nonprehensile.planning.palm._mode_kernel.forces_at`) at both ends of every fine
    step, the states by the propagator's step; and the goal."""
    from nonprehensile.model import _kernels as K
    from nonprehensile.model.layout import (
        CM_GAP_A,
        CM_GAP_B,
        CM_RAX,
        CM_RAY,
        CM_RBX,
        CM_THD,
        CM_VAX,
        CM_VBX,
        F_A,
        F_B,
        N_A,
        N_B,
        SOL_AT,
        SOL_AY,
        STATE_DIM,
        WS_CM,
        WS_SOL,
        X_O,
    )
    from nonprehensile.planning.palm import _mode_kernel as mk

    prop = pb.prop
    pk, mg_ = prop.pk, prop.margins
    cid, face = prop.comb_id, pb.face
    ws = np.empty(K.WS_SIZE)
    forces = np.empty(4)
    out_z = np.empty(STATE_DIM)
    weight = pb.params.m * pb.params.g
    floor = pb.floor * (1.0 + safety) + 1e-3 * safety * weight
    v_min = prop.v_min * (1.0 + safety)
    gap_min = prop.gap_min * (1.0 + safety)
    palm_min = prop.palm_min * (1.0 + safety)
    l_m = pb.params.l_m
    letters = pb.combination
    z = np.array(pb.start, dtype=float)
    rows: list[list[float]] = []
    extra: list[float] = []
    nodes = [z.copy()]
    big = 10.0  # a slack for a point the solve could not give (a singular or non-finite state)
    for j in range(pb.n_fine):
        u = np.ascontiguousarray(U[j])
        zn = z
        for end in range(2):
            if end == 1:
                if not mk.step(pk, z, u, cid, face, pb.h, prop.n_sub, mg_, ws, out_z, False):
                    out_z[:] = np.nan
                zn = out_z.copy()
            row: list[float] = []
            if not (np.all(np.isfinite(zn)) and mk.forces_at(pk, zn, u, cid, face, ws, forces)):
                rows.append([-big])
                if pb.lift_off and j == 0 and end == 0:
                    extra += [-big] * letters.count("N")
                continue
            for i, letter in enumerate(letters):
                fi, ni = (forces[F_A], forces[N_A]) if i == 0 else (forces[F_B], forces[N_B])
                if letter == "N":
                    gap = ws[WS_CM + (CM_GAP_A if i == 0 else CM_GAP_B)]
                    if pb.lift_off:
                        # the corner starts at zero gap and must move away: the gap margin is
                        # reached by a quadratic ramp over the raw segment's lift time, and at
                        # the start its normal acceleration relative to the palm is positive
                        ramp = min(1.0, (j + end) * pb.h / pb.lift_t) ** 2
                        row.append((gap - gap_min * ramp) / 1e-3)
                        if j == 0 and end == 0:
                            rx, ry = ws[WS_CM + CM_RAX + 2 * i], ws[WS_CM + CM_RAY + 2 * i]
                            an = ws[WS_SOL + SOL_AY] + ws[WS_SOL + SOL_AT] * rx - ws[WS_CM + CM_THD] ** 2 * ry
                            extra.append(an / pb.params.g - 0.01 * (1.0 + safety))
                    else:
                        row.append((gap - gap_min) / 1e-3)
                    continue
                row.append((ni - floor) / weight)
                if letter == "F":
                    cone = pb.mu_fixed * ni - floor
                    row += [(cone - fi) / weight, (cone + fi) / weight]
                else:
                    v = ws[WS_CM + (CM_VAX if i == 0 else CM_VBX)]
                    row.append(((-v if letter == "L" else v) - v_min) / 1e-2)
                r = ws[WS_CM + (CM_RAX if i == 0 else CM_RBX)]
                row.append((l_m - abs(zn[X_O] + r) - palm_min) / 1e-2)
            rows.append(row)
        z = zn
        nodes.append(z.copy())
    width = max(len(r) for r in rows)
    flat = np.array([r if len(r) == width else [r[0]] * width for r in rows], dtype=float).ravel()
    Z = np.array(nodes)
    out = [flat, np.array(extra, dtype=float)] + _palm_slacks(pb, Z[:, 6:], U, safety)
    last = Z[-1, :6] if np.all(np.isfinite(Z[-1])) else np.full(6, 1e3)
    out.append(_goal_slack(pb, last, 1.0 - 0.1 * (1.0 + safety)))
    return np.nan_to_num(np.concatenate(out), nan=-big, posinf=big, neginf=-big)


def _slacks(pb: _Problem, v: NDArray[np.float64], safety: float) -> NDArray[np.float64]:
    U = _inputs(pb, v)
    return _grasp_slacks(pb, U, safety) if pb.grasp else _mode_slacks(pb, U, safety)


# -------------------------------------------------------------------------- the plan

def _segment_of(pb: _Problem, U: NDArray[np.float64], nodes: NDArray[np.float64], t0: float) -> Any:
    """The smoothed segment: the fine steps from ``t0`` (the plan's clock), their nodes, inputs
    and the model's contact forces at each step's start."""
    from nonprehensile.model.dynamics import contact_dynamics
    from nonprehensile.planning.palm.result import PlanPath
    from nonprehensile.planning.plan import Segment

    seg = pb.plan.segments[pb.index]
    world, z = pb.prop.path_states(nodes)
    forces = np.empty((pb.n_fine, 4))
    for j in range(pb.n_fine):
        f = contact_dynamics(pb.params, z[j], U[j], pb.combination, pb.face).forces
        forces[j] = (f["A"][0], f["A"][1], f["B"][0], f["B"][1])
    times = t0 + np.arange(pb.n_fine + 1) * pb.h
    path = PlanPath(times, world, z[:, :6], z[:, 6:], U, forces, (pb.combination,) * pb.n_fine)
    return Segment(seg.combination, seg.mode, seg.face, path, pb.h, seg.samples, seg.iterations, seg.seed,
                   False, seg.stats, None)


def _plan_of(plan: Any, segments: list[Any], message: str) -> Any:
    """The smoothed plan of ``segments``; each input jump at its segment's new end (the state
    unchanged across it, as the hybrid planner records such a jump)."""
    from nonprehensile.planning.plan import Plan

    jumps = []
    for seg, jump in zip(segments[:-1], plan.jumps, strict=False):
        z_end = np.asarray(seg.path.z[-1], dtype=float)
        jumps.append(dataclasses.replace(jump, t=float(seg.path.times[-1]), z_before=z_end, z_after=z_end))
    diag = dataclasses.replace(plan.diagnostics, goal_distance=None, message=message)
    return Plan(plan.status, plan.planner, plan.task, plan.seed, plan.params, plan.settings, plan.start_z,
                tuple(segments), tuple(jumps), diag, plan.level, plan.sequence, None)


def _goal_distance(pb: _Problem, nodes: NDArray[np.float64]) -> float:
    last = nodes[-1] if pb.grasp else nodes[-1, :6]
    return float(np.max(np.abs(last - pb.goal) / pb.tolerance))


def _entered_by_input(plan: Any, index: int) -> bool:
    """Whether segment ``index`` starts as a contact breaks by an input (the hybrid planner's
    lift-off rule: its free corner starts at zero gap)."""
    from nonprehensile.planning.hybrid.transitions import EdgeKind

    if index == 0 or plan.segments[index].mode == "grasp" or index - 1 >= len(plan.jumps):
        return False
    return plan.jumps[index - 1].taken_by is EdgeKind.INPUT


def check_plan_steps(plan: Any, n_check: int = 8, node_tol: float = 1e-6) -> tuple[bool, str | None]:
    """Whether every step of every segment of ``plan`` passes its mode's propagator check (the
    model's consistency of the claimed combination and the task's margins and palm limits at
    ``n_check`` instants of the step; a segment entered as a contact breaks by the lift-off
    rule the hybrid planner plans it with), stepping from the plan's own nodes, and reaches
    the next node within ``node_tol`` (each component of the planning state); and the first
    failure, one line.  The check :func:`smooth` accepts its result by."""
    from nonprehensile.model.layout import X_O
    from nonprehensile.planning.palm.propagators import GraspPropagator, make_propagator, margin_arguments

    p = plan.params
    for n, seg in enumerate(plan.segments):
        args = margin_arguments(seg.mode, p, plan.settings.margins, plan.settings.palm_limits)
        path = seg.path
        dts = np.diff(np.asarray(path.times))
        lift = _entered_by_input(plan, n)
        where = f"segment {n} ({seg.combination}) " if len(plan.segments) > 1 else ""
        for k in range(path.n_steps):
            if dts[k] <= 0.0:
                continue
            if seg.mode == "grasp":
                prop = GraspPropagator(p, dt=float(dts[k]), n_check=n_check, x_on_palm=float(path.z[0][X_O]), **args)
                new, ok = prop.step(path.object_world[k], path.palm_accel[k])
                target = path.object_world[k + 1]
            else:
                prop = make_propagator(seg.mode, p, combination=seg.combination, dt=float(dts[k]), n_sub=n_check,
                                       face=seg.face, lift_off=lift, **args)
                new, ok = prop.step(path.z[k], path.palm_accel[k])
                target = path.z[k + 1]
            if not ok:
                return False, f"{where}step {k} (t = {path.times[k]:.4f} s) fails the {seg.combination} check"
            gap = float(np.max(np.abs(np.asarray(new) - np.asarray(target))))
            if not gap <= node_tol:
                return False, (f"{where}step {k} (t = {path.times[k]:.4f} s) ends {gap:.2g} from the plan's "
                               f"next node (tolerance {node_tol:g})")
    return True, None


# ------------------------------------------------------------------------------ smooth

def _validate(plan: Any) -> Any:
    from nonprehensile.planning.plan import as_plan

    try:
        plan = as_plan(plan)
    except ValueError as exc:
        raise InputError(str(exc)) from None
    if not plan.solved:
        raise InputError(f"plan: only a solved plan is smoothed (status {plan.status.value})")
    if plan.settings is None:
        raise InputError("plan: the file records no task settings (margins, palm limits); plan it again")
    if not plan.segments:
        raise InputError("plan: no segment")
    if len(plan.segments) == 1 and (plan.diagnostics.goal is None or plan.diagnostics.tolerance is None):
        raise InputError("plan: no goal recorded")
    for n, seg in enumerate(plan.segments):
        if seg.bridged:
            raise SmoothingFailure(f"plan: segment {n} ({seg.combination}) ends in the simulator's bridge to a "
                                   f"jump the flow takes ({plan.jumps[min(n, len(plan.jumps) - 1)].guard}); "
                                   "only jumps taken by an input are smoothed")
        t = np.asarray(seg.path.times)
        if seg.path.n_steps < 2 or not np.allclose(np.diff(t), seg.dt, rtol=0, atol=1e-9):
            raise SmoothingFailure(f"plan: segment {n} ({seg.combination}) has fewer than two steps or steps of "
                                   "unequal length; not smoothed")
    if len(plan.jumps) != len(plan.segments) - 1:
        raise SmoothingFailure(f"plan: {len(plan.jumps)} jumps between {len(plan.segments)} segments "
                               "(a chain of jumps); not smoothed")
    return plan


def _solve(pb: _Problem, v0: NDArray[np.float64], safety: float, max_iter: int) -> tuple[NDArray[np.float64], int]:
    from scipy.optimize import minimize

    res = minimize(lambda v: _objective(pb, v), v0, jac=True, method="SLSQP",
                   constraints=[{"type": "ineq", "fun": lambda v: _slacks(pb, v, safety)}],
                   options={"maxiter": max_iter, "ftol": 1e-7})
    return np.asarray(res.x, dtype=float), int(res.nit)


def _attempt(pb: _Problem, v0: NDArray[np.float64], safeties: tuple[float, ...], max_iter: int,
             counters: dict[str, int], accept: Any) -> tuple[Any, float] | None:
    """SLSQP at each safety in turn (from the last solution) until the rollout passes the
    propagator's check at every fine step, ends in the box and ``accept(U, nodes, safety)``
    gives a result (not None): that result and the safety."""
    v = v0
    for safety in safeties:
        counters["attempts"] += 1
        v, nit = _solve(pb, v, safety, max_iter)
        counters["iterations"] += nit
        U = _inputs(pb, v)
        nodes, ok = _rollout(pb, U)
        if not ok.all():
            continue
        last = nodes[-1] if pb.grasp else nodes[-1, :6]
        if not np.all(np.abs(last - pb.goal) <= pb.tolerance):
            continue
        out = accept(U, nodes, safety)
        if out is not None:
            return out, safety
    return None


def _initial(pb: _Problem, substeps: int) -> NDArray[np.float64]:
    """The knot values fitting the raw segment's input (least squares)."""
    raw_fine = np.repeat(np.asarray(pb.plan.segments[pb.index].path.palm_accel, dtype=float), substeps, axis=0)
    raw_fine = raw_fine[:pb.n_fine] / pb.scale
    return np.linalg.lstsq(pb.basis, raw_fine, rcond=None)[0].ravel()


def _replayed(plan: Any) -> Any:
    from nonprehensile.planning.replay import replay

    rep = replay(plan)
    return dataclasses.replace(plan, replay=rep) if rep.ok else None


def _smooth_single(plan: Any, opts: dict[str, Any], counters: dict[str, int]) -> tuple[Any, float, bool]:
    k_raw = plan.segments[0].path.n_steps
    horizons = [k_raw]
    if opts["shortcut"] is not None and plan.settings.cost.objective == "duration":
        k_short = int(math.floor(opts["shortcut"] * k_raw))
        if 2 <= k_short < k_raw:
            horizons.insert(0, k_short)
    for k in horizons:
        pb = _problem(plan, opts["substeps"], opts["n_check"], opts["knot_spacing"], opts["max_knots"], k,
                      opts["jerk_weight"])

        def accept(U: Any, nodes: Any, safety: float, pb: _Problem = pb) -> Any:
            message = (f"smoothed (SLSQP, {counters['iterations']} iterations, safety {safety:g}); "
                       f"goal at {_goal_distance(pb, nodes):.2f} of its tolerance")
            return _replayed(_plan_of(plan, [_segment_of(pb, U, nodes, 0.0)], message))

        found = _attempt(pb, _initial(pb, opts["substeps"]), opts["safeties"], opts["max_iter"], counters, accept)
        if found is not None:
            return found[0], found[1], k < k_raw
    raise SmoothingFailure(f"plan: no smoothed input passed the {plan.segments[0].combination} checks "
                           f"({counters['attempts']} attempts, {counters['iterations']} SLSQP iterations)")


def _task_goal(plan: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """A multi-mode plan's goal box (the task's, by the plan's task name), None where the task
    does not load."""
    from nonprehensile.planning.tasks.multi_mode import load_hybrid_task

    try:
        task = load_hybrid_task(plan.task)
    except (ValueError, OSError, TypeError):
        return None
    return np.asarray(task.goal.state.array(), dtype=float), np.asarray(task.goal.tolerance, dtype=float)


def _smooth_segments(plan: Any, opts: dict[str, Any], counters: dict[str, int]) -> tuple[Any, float]:
    """A multi-mode plan, segment after segment on its mode sequence (module docstring)."""
    from nonprehensile.planning.search.goals import DEFAULT_TOLERANCE

    goal = _task_goal(plan)
    z0 = np.asarray(plan.start_z, dtype=float)
    t0 = 0.0
    done: list[Any] = []
    worst = 0.0
    last = len(plan.segments) - 1
    for n, seg in enumerate(plan.segments):
        if n < last or goal is None:
            # the transition state (the plan's last node of the segment) within a tenth of the
            # planning tolerance, in the segment's planning frame
            end = np.asarray(seg.path.object_world[-1] if seg.mode == "grasp" else seg.path.z[-1][:6], dtype=float)
            box = (end, opts["transition_tolerance"] * np.asarray(DEFAULT_TOLERANCE, dtype=float))
        else:
            box = goal
        pb = _problem(plan, opts["substeps"], opts["n_check"], opts["knot_spacing"], opts["max_knots"], None,
                      opts["jerk_weight"], index=n, z0=z0, goal=box[0], tolerance=box[1],
                      lift_off=_entered_by_input(plan, n))
        if done:
            pb.u_prev = np.asarray(done[-1].path.palm_accel[-1], dtype=float) / pb.scale
        if n < last and seg.mode == "grasp":
            nxt = plan.segments[n + 1].combination
            pb.release = tuple(i for i in range(2) if nxt[i] == "N")

        def accept(U: Any, nodes: Any, safety: float, pb: _Problem = pb, n: int = n, t0: float = t0) -> Any:
            segment = _segment_of(pb, U, nodes, t0)
            if n < last:
                return segment
            message = (f"smoothed per segment on {'-'.join(plan.sequence or ())} (SLSQP, {counters['iterations']} "
                       f"iterations); goal at {_goal_distance(pb, nodes):.2f} of its tolerance")
            return _replayed(_plan_of(plan, done + [segment], message))

        found = _attempt(pb, _initial(pb, opts["substeps"]), opts["safeties"], opts["max_iter"], counters, accept)
        if found is None:
            raise SmoothingFailure(f"plan: no smoothed input of segment {n} passed the {seg.combination} checks"
                                   + (" and the replay" if n == last else "")
                                   + f" ({counters['attempts']} attempts, {counters['iterations']} SLSQP iterations)")
        out, safety = found
        worst = max(worst, safety)
        if n == last:
            return out, worst
        done.append(out)
        z0 = np.asarray(out.path.z[-1], dtype=float)
        t0 = float(out.path.times[-1])
    raise AssertionError("unreachable")


def smooth_with_report(plan: Any, *, substeps: int = 4, n_check: int = 8, knot_spacing: float = 0.03,
                       max_knots: int = 16, max_iter: int = 150, shortcut: float | None = None,
                       safeties: tuple[float, ...] = (0.2, 0.6, 1.5),
                       jerk_weight: float = 10.0, transition_tolerance: float = 0.1) -> tuple[Any, SmoothingReport]:
    """:func:`smooth`, and its :class:`SmoothingReport`."""
    from nonprehensile import checks
    from nonprehensile.planning.cost import plan_cost

    checks.integer("substeps", substeps, 1, 100)
    checks.integer("n_check", n_check, 1, 1000)
    checks.number("knot_spacing", knot_spacing, low=0.0)
    checks.integer("max_knots", max_knots, 2, 200)
    checks.integer("max_iter", max_iter, 1, 100_000)
    checks.number("jerk_weight", jerk_weight, low=0.0)
    checks.number("transition_tolerance", transition_tolerance, low=0.0)
    if shortcut is not None:
        checks.number("shortcut", shortcut, low=0.0)
        if not shortcut < 1.0:
            raise InputError(f"shortcut: expected a fraction in (0, 1) (got {shortcut!r})")
    plan = _validate(plan)
    opts = {"substeps": substeps, "n_check": n_check, "knot_spacing": knot_spacing, "max_knots": max_knots,
            "max_iter": max_iter, "shortcut": shortcut, "safeties": tuple(safeties), "jerk_weight": jerk_weight,
            "transition_tolerance": transition_tolerance}
    t0 = time.perf_counter()
    before = plan_cost(plan)
    counters = {"attempts": 0, "iterations": 0}
    if len(plan.segments) == 1:
        new, safety, shortened = _smooth_single(plan, opts, counters)
    else:
        (new, safety), shortened = _smooth_segments(plan, opts, counters), False
    report = SmoothingReport(before, plan_cost(new), counters["iterations"], counters["attempts"], safety,
                             shortened, time.perf_counter() - t0, new.replay)
    return new, report


def smooth(plan: Any, **options: Any) -> Any:
    """The plan with its palm input smoothed (module docstring): a :class:`~.plan.Plan` on the
    same combination, start and goal, with ``substeps`` times finer steps.

    Parameters
    ----------
    plan : Plan
        A solved plan (or a planner's result) with its task settings; a multi-mode plan whose
        jumps are all taken by inputs.
    substeps : int
        Fine steps per step of the plan (default 4).
    n_check : int
        Instants of every fine step at which the propagator checks the combination (default 8).
    knot_spacing : float
        Spacing of the input's knots (s, default 0.03), at most ``max_knots`` (16) per axis.
    max_iter : int
        SLSQP's iterations per attempt (default 150).
    shortcut : float or None
        Where the objective is ``duration``: first try a horizon this much shorter, e.g. 0.9
        (default None: never; module docstring).
    safeties : tuple of float
        The surrogate's extra safety on every floor, one attempt each until the checks pass.
    jerk_weight : float
        λ of the objective (module docstring), default 10.
    transition_tolerance : float
        A multi-mode plan's transition states kept within this fraction of the planning
        tolerance (default 0.1).

    Raises
    ------
    InputError
        The plan is not a solved plan with its settings and goal.
    SmoothingFailure
        No attempt passed the checks, or a segment ends in a jump the flow takes.

    Examples
    --------
    >>> try:
    ...     smooth({"path": []})
    ... except ValueError as exc:
    ...     print(exc)
    plan: expected a Plan (got dict); read plan files with planning.plan_file.load_plan
    """
    return smooth_with_report(plan, **options)[0]
