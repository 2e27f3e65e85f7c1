"""Simulation of a hybrid system on the hybrid time domain (t, j).

Flows are integrated with SciPy's explicit Runge–Kutta steppers (``RK45``, ``DOP853``) driven
step by step, so that every watched function (the current mode's guards and flow-set
constraints) is checked on every step; each sign change is root-found on the step's dense
output with Brent's method, and the earliest crossing wins. We drive the stepper ourselves
instead of calling ``solve_ivp(events=...)`` because ``solve_ivp`` drops every crossing after
the first terminal one in a step: here all of them are located and reported
(:attr:`Jump.competing`), and ties are broken by declaration order.

Two optional, generic hooks let a mode supply compiled code (duck-typed attributes of the
mode object, e.g. on a :class:`Mode` subclass; the core knows nothing of what they compute):

``mode.witness_vector(t, x, u) -> array``
    All guard values at once, in ``mode.guards`` order (one call instead of one per guard
    where the simulator decides at a point).
``mode.look_ahead(t, x, u, k, options) -> float | None``
    The look-ahead of guard ``k`` (:func:`_look_ahead`) under the constant input ``u``; used
    only with a piecewise-constant input and no breakpoint within the longest horizon
    (1000 × ``lookahead``); ``None`` declines.
``mode.segment(t0, x0, u, t_stop, options) -> SegmentResult | None``
    Integrate one flow interval under the constant input ``u`` and locate its events with the
    semantics of the generic loop below (every accepted step checked, sign changes in each
    guard's direction root-found on the dense output to ``event_tol``, guards starting on
    their zero level watched for reaching the jump side). Used only when the input is
    piecewise constant, the mode has no flow-set constraints, the priority is
    :attr:`Priority.JUMP` and no dense sampling (``sample_dt``) is asked for; returning
    ``None`` declines, and the generic loop runs instead.
"""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import DOP853, RK23, RK45
from scipy.optimize import brentq

from nonprehensile.hybrid.inputs import Input, PiecewiseConstantInput, ZeroInput, as_input
from nonprehensile.hybrid.solution import Ambiguity, HybridSolution, Jump, Termination
from nonprehensile.hybrid.system import Guard, HybridSystem, Mode, Priority

__all__ = ["simulate", "SimulationOptions", "SegmentResult"]

_METHODS = {"RK45": RK45, "DOP853": DOP853, "RK23": RK23}


@dataclass(frozen=True)
class SimulationOptions:
    """Numerical settings of :func:`simulate` (see there)."""

    method: str = "DOP853"
    rtol: float = 1e-10
    atol: float = 1e-12
    max_step: float = np.inf
    first_step: float | None = None
    event_tol: float = 1e-13  # root-finding tolerance on t (s)
    guard_tol: float = 1e-10  # |g| below this counts as "on the boundary"
    # |g| within which a guard that starts a flow interval is watched from its boundary (for
    # reaching the jump side, g < -boundary_tol) rather than for a sign change: a guard may
    # start a hair beyond zero by the drift of a constraint the system holds (None: guard_tol)
    boundary_tol: float | None = None
    lookahead: float = 1e-6  # step (s) used to decide where a boundary point goes next
    ambiguity_tol: float = 1e-14
    zeno_jumps: int = 20
    zeno_window: float = 1e-6
    sample_dt: float | None = None

    @property
    def boundary_tolerance(self) -> float:
        """``boundary_tol``, or ``guard_tol`` where it is None."""
        return self.guard_tol if self.boundary_tol is None else float(self.boundary_tol)

    def __post_init__(self) -> None:
        if self.method not in _METHODS:
            raise ValueError(f"method: unknown integrator {self.method!r} (use {sorted(_METHODS)})")
        if self.boundary_tol is not None and not (np.isfinite(self.boundary_tol) and self.boundary_tol > 0):
            raise ValueError(f"boundary_tol: must be finite and > 0, or None (got {self.boundary_tol})")
        for name in ("rtol", "atol", "event_tol", "lookahead", "zeno_window"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name}: must be finite and > 0 (got {value})")
        if self.zeno_jumps < 2:
            raise ValueError(f"zeno_jumps: must be >= 2 (got {self.zeno_jumps})")
        if self.sample_dt is not None and not self.sample_dt > 0:
            raise ValueError(f"sample_dt: must be > 0 (got {self.sample_dt})")


@dataclass(frozen=True)
class SegmentResult:
    """What a mode's optional ``segment`` hook returns (see the module docstring).

    ``status``: ``"end"`` (reached ``t_stop``), ``"event"``, ``"failed"`` (the step size
    collapsed) or ``"nan"`` (non-finite flow). ``t`` (n,) and ``x`` (n, dim): the accepted
    steps (for an event, those before the step holding it). ``t_end``, ``x_end``: the state
    at ``t_stop`` or at the first event. ``roots``: for an event, every crossing located in
    that step as ``(time, guard index, guard value)``, sorted by time then index.
    """

    status: str
    t: NDArray[np.float64]
    x: NDArray[np.float64]
    t_end: float
    x_end: NDArray[np.float64]
    roots: tuple[tuple[float, int, float], ...] = ()
    message: str = ""


class _Watched(NamedTuple):
    """A function watched during a flow step: a guard or one flow-set constraint."""

    kind: str  # "guard" or "flowset"
    index: int  # its position in the mode's guards / flow set
    obj: object  # the Guard, or the flow-set function


class _Root(NamedTuple):
    """A zero crossing located in a step: when, of what, and the function's value there."""

    t: float
    item: _Watched
    value: float


class _Recorder:
    """Accumulates samples; turned into the immutable solution at the end."""

    def __init__(self) -> None:
        self.t: list[float] = []
        self.j: list[int] = []
        self.x: list[NDArray[np.float64]] = []
        self.q: list[Hashable] = []
        self.jumps: list[Jump] = []
        self.ambiguities: list[Ambiguity] = []

    def add(self, t: float, j: int, x: NDArray[np.float64], q: Hashable) -> None:
        self.t.append(float(t))
        self.j.append(int(j))
        self.x.append(np.array(x, dtype=float))
        self.q.append(q)

    def add_steps(self, t: NDArray[np.float64], j: int, x: NDArray[np.float64], q: Hashable) -> None:
        """The rows of ``x`` at the times ``t``, all at jump count ``j`` in mode ``q`` (a
        compiled segment's accepted steps: one block, not a copy per sample)."""
        n = len(t)
        if n:
            self.t.extend(np.asarray(t, dtype=float).tolist())
            self.j.extend([int(j)] * n)
            self.x.append(np.array(x, dtype=float).reshape(n, -1))
            self.q.extend([q] * n)

    def finish(self, termination: Termination, message: str = "") -> HybridSolution:
        x = np.vstack(self.x) if self.x else np.zeros((0, 0))  # single samples and blocks
        return HybridSolution(
            t=np.asarray(self.t, dtype=float),
            j=np.asarray(self.j, dtype=np.int64),
            x=x,
            modes=tuple(self.q),
            jumps=tuple(self.jumps),
            termination=termination,
            ambiguities=tuple(self.ambiguities),
            message=message,
        )


def _rk4(mode: Mode, u: Input, t: float, x: NDArray[np.float64], h: float) -> NDArray[np.float64]:
    """One classical RK4 step: the look-ahead that decides where a boundary point goes."""
    f = mode.flow
    k1 = f(t, x, u.right_limit(t, x))
    k2 = f(t + h / 2, x + h / 2 * k1, u(t + h / 2, x + h / 2 * k1))
    k3 = f(t + h / 2, x + h / 2 * k2, u(t + h / 2, x + h / 2 * k2))
    k4 = f(t + h, x + h * k3, u(t + h, x + h * k3))
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def _look_ahead(mode: Mode, guard: Guard, uin: Input, t: float, x: NDArray[np.float64],
                opts: SimulationOptions) -> float:
    """The guard's value a little later along the flow, at growing horizons.

    A guard that is still ~0 after ``lookahead`` may move at a higher order (a jerk or a
    snap, in the thesis's words): the horizon grows tenfold up to 1000 × ``lookahead``
    before the point is declared ambiguous.
    """
    ahead = 0.0
    for k in range(4):
        h = opts.lookahead * 10.0**k
        x_ahead = _rk4(mode, uin, t, x, h)
        ahead = float(guard.function(t + h, x_ahead, uin(t + h, x_ahead)))
        if abs(ahead) > opts.ambiguity_tol:
            return ahead
    return ahead


def simulate(
    system: HybridSystem,
    mode0: Hashable,
    x0: ArrayLike,
    t_final: float,
    u: object = None,
    *,
    t0: float = 0.0,
    max_jumps: int = 1000,
    options: SimulationOptions | None = None,
    **overrides: object,
) -> HybridSolution:
    """Simulate ``system`` from ``(t0, j=0, x0)`` in ``mode0`` until ``t_final``.

    Parameters
    ----------
    system
        The hybrid system (modes with flow maps, flow sets and guards).
    mode0, x0
        Initial mode and state.
    t_final
        End of the time horizon (s).
    u
        The input: ``None`` (autonomous), a callable ``u(t, x)`` or an :class:`Input` such as
        :class:`PiecewiseConstantInput`; integration restarts at its breakpoints.
    max_jumps
        Jump cap: the run ends with :attr:`Termination.JUMP_CAP` after this many jumps.
    options, overrides
        :class:`SimulationOptions`, or its fields as keyword arguments.

    Returns
    -------
    HybridSolution
        Samples on the hybrid time domain, the jumps and the termination cause.

    Notes
    -----
    A jump set is where a guard *crosses* zero in its direction. At the start of every flow
    interval (t0, after a jump, at an input breakpoint) each guard is examined: it fires if
    the input's jump at a breakpoint carried it across zero in its direction, or if it lies on
    its zero level (|g| ≤ ``guard_tol``) and a short RK4 look-ahead shows the flow crossing
    it; under :attr:`Priority.FLOW` either fires only when the state is outside C.  During
    the flow a guard that started it within ``boundary_tol`` of zero is watched for reaching
    the jump side beyond ``boundary_tol`` (it may come straight back within a step, or start
    a hair beyond zero by a held constraint's drift); the others for a sign change. A state
    outside C jumps through a guard on the far side of its zero level, or the run ends with
    :attr:`Termination.LEFT_DOMAIN`. When the look-ahead cannot tell (|g| stays ≤
    ``ambiguity_tol`` up to 1000 × ``lookahead``, e.g. the thesis's ball at u = −g,
    x = ẋ = 0) an :class:`Ambiguity` is recorded and the system's priority decides.

    Examples
    --------
    >>> import numpy as np
    >>> from nonprehensile.hybrid import Guard, Mode, HybridSystem
    >>> HEIGHT, SPEED = 0, 1  # the ball's state slots
    >>> fall = Mode("flight", lambda t, x, u: np.array([x[SPEED], -9.81]),
    ...             guards=(Guard("ground", lambda t, x, u: x[HEIGHT],
    ...                           lambda t, x, u: ("flight", np.array([0.0, -0.5 * x[SPEED]]))),))
    >>> sol = simulate(HybridSystem.from_modes(fall), "flight", [1.0, 0.0], 1.0)
    >>> round(sol.jumps[0].t, 9)  # sqrt(2 / 9.81)
    0.451523641
    """
    opts = options or SimulationOptions()
    if overrides:
        opts = SimulationOptions(**{**opts.__dict__, **overrides})  # type: ignore[arg-type]
    x = np.array(x0, dtype=float).reshape(-1)
    if not np.all(np.isfinite(x)):
        raise ValueError("x0: must be finite (NaN or inf found)")
    if not (np.isfinite(t_final) and t_final >= t0):
        raise ValueError(f"t_final: must be finite and >= t0 (got {t_final})")
    if max_jumps < 0:
        raise ValueError(f"max_jumps: must be >= 0 (got {max_jumps})")
    uin = as_input(u)
    q = mode0
    mode = system[q]
    rec = _Recorder()
    t = float(t0)
    j = 0
    rec.add(t, j, x, q)
    at_breakpoint = False
    stepper_cls = _METHODS[opts.method]

    def do_jump(guard: Guard, t_: float, x_: NDArray[np.float64], u_: NDArray[np.float64],
                value: float, competing: tuple[tuple[str, float], ...] = ()) -> Termination | None:
        nonlocal q, mode, x, j
        out = guard.jump(t_, x_, u_)
        if out is None:
            rec.jumps.append(Jump(t_, j, q, None, guard.name, value, competing))
            return Termination.TERMINAL_EVENT
        q_next, x_next = out
        mode_next = system[q_next]
        x_next = np.array(x_next, dtype=float).reshape(-1)
        rec.jumps.append(Jump(t_, j, q, q_next, guard.name, value, competing))
        q, mode, x, j = q_next, mode_next, x_next, j + 1
        rec.add(t_, j, x, q)
        if not np.all(np.isfinite(x)):
            return Termination.NAN_STATE
        if len(rec.jumps) >= opts.zeno_jumps:
            span = rec.jumps[-1].t - rec.jumps[-opts.zeno_jumps].t
            if span <= opts.zeno_window:
                return Termination.ZENO
        if j >= max_jumps:
            return Termination.JUMP_CAP
        return None

    def finish_event(t_ev: float, x_ev: NDArray[np.float64], u_ev: NDArray[np.float64],
                     roots: list[_Root],
                     ) -> tuple[Termination | None, str]:
        """The jump at a located event of the current mode: (termination or None, message)."""
        simultaneous = [r for r in roots if abs(r.t - t_ev) <= opts.event_tol]
        guard_hits = [r for r in simultaneous if r.item.kind == "guard"]
        # Other guards located in the same step (a flow-set boundary reached together with
        # a guard is the expected case, not a competitor).
        competing = tuple((r.item.obj.name, r.t) for r in roots  # type: ignore[attr-defined]
                          if r.item.kind == "guard" and r is not (guard_hits[0] if guard_hits else None))
        if guard_hits:
            first = guard_hits[0]
            return do_jump(first.item.obj, t_ev, x_ev, u_ev, first.value, competing), ""  # type: ignore[arg-type]
        # Leaving C: jump through a guard whose jump set holds the state, if any.
        candidates = [g for g in mode.guards
                      if g.in_jump_set(float(g.function(t_ev, x_ev, u_ev)))
                      or abs(float(g.function(t_ev, x_ev, u_ev))) <= opts.guard_tol]
        if not candidates:
            return Termination.LEFT_DOMAIN, f"mode {q!r} at t={t_ev:.9g}"
        return do_jump(candidates[0], t_ev, x_ev, u_ev, float(candidates[0].function(t_ev, x_ev, u_ev)),
                       competing), ""

    while True:
        if t >= t_final and len(rec.t) > 1:
            return rec.finish(Termination.END_TIME)
        # ---- 1. decide at a point: jump now, or flow? --------------------------------------
        u_plus = uin.right_limit(t, x)
        fired: tuple[Guard, float] | None = None
        in_c = mode.in_flow_set(t, x, u_plus, opts.guard_tol)
        wv = getattr(mode, "witness_vector", None)
        values = wv(t, x, u_plus) if wv is not None else None
        befores = wv(t, x, uin.left_limit(t, x)) if (wv is not None and at_breakpoint) else None
        for kg, guard in enumerate(mode.guards):
            value = float(values[kg]) if values is not None else float(guard.function(t, x, u_plus))
            if at_breakpoint:
                before = (float(befores[kg]) if befores is not None
                          else float(guard.function(t, x, uin.left_limit(t, x))))
                if guard.crossed(before, value) and abs(value) > opts.guard_tol:
                    if system.priority is Priority.JUMP or not in_c:
                        fired = (guard, value)
                        break
                    continue
            if abs(value) <= opts.guard_tol:
                # On the guard's zero level: does the flow cross it in its direction next?
                la = getattr(mode, "look_ahead", None)
                ahead = None
                if (la is not None and isinstance(uin, (PiecewiseConstantInput, ZeroInput))
                        and uin.breakpoints(t, t + 1000.0 * opts.lookahead * (1 + 1e-9)).size == 0):
                    ahead = la(t, x, u_plus, kg, opts)
                if ahead is None:
                    ahead = _look_ahead(mode, guard, uin, t, x, opts)
                if abs(ahead) <= opts.ambiguity_tol:
                    rule = ("jump priority: the jump is taken" if system.priority is Priority.JUMP
                            else f"flow priority: mode {q!r} is kept")
                    rec.ambiguities.append(Ambiguity(t, q, guard.name, rule))
                    if system.priority is Priority.JUMP:
                        fired = (guard, value)
                        break
                elif guard.in_jump_set(ahead) if guard.direction else abs(ahead) > opts.ambiguity_tol:
                    # From the zero level into the jump side: a crossing in its direction.
                    if system.priority is Priority.JUMP or not in_c:
                        fired = (guard, value)
                        break
        if fired is None and not in_c:
            # Outside C: the state must be in D, on the far side of one of the guards.
            for guard in mode.guards:
                value = float(guard.function(t, x, u_plus))
                if guard.in_jump_set(value) or abs(value) <= opts.guard_tol:
                    fired = (guard, value)
                    break
        if fired is not None:
            guard, value = fired
            cause = do_jump(guard, t, x, u_plus, value)
            if cause is not None:
                return rec.finish(cause)
            at_breakpoint = False
            continue
        if not in_c:
            return rec.finish(Termination.LEFT_DOMAIN, f"mode {q!r} at t={t:.9g}")
        at_breakpoint = False
        if t >= t_final:
            return rec.finish(Termination.END_TIME)

        # ---- 2. flow until the next breakpoint, t_final, or an event -----------------------
        bps = uin.breakpoints(t, t_final)
        t_stop = float(bps[0]) if bps.size else float(t_final)
        flow_q, flow_mode = q, mode

        def u_flow(tt: float, xx: NDArray[np.float64], _stop: float = t_stop) -> NDArray[np.float64]:
            # Inside [t, t_stop] the input is the one of this interval: at t_stop itself a
            # piecewise-constant input already holds its next value, which belongs to the
            # next interval.
            return uin(tt, xx) if tt < _stop else uin.left_limit(tt, xx)

        seg = getattr(flow_mode, "segment", None)
        if (seg is not None and opts.sample_dt is None and not flow_mode.flow_set
                and system.priority is Priority.JUMP
                and isinstance(uin, (PiecewiseConstantInput, ZeroInput))):
            res = seg(t, x, u_flow(t, x), t_stop, opts)
            if res is not None:
                rec.add_steps(res.t, j, res.x, flow_q)
                if res.status == "failed":
                    return rec.finish(Termination.SOLVER_FAILURE, res.message)
                if res.status == "nan":
                    return rec.finish(Termination.NAN_STATE,
                                      f"flow of mode {flow_q!r} near t={res.t_end:.9g}")
                if res.status == "end":
                    t, x = float(res.t_end), np.array(res.x_end, dtype=float)
                    at_breakpoint = t < t_final
                    continue
                t_ev = float(res.t_end)
                roots = [_Root(float(rt), _Watched("guard", int(k), flow_mode.guards[int(k)]), float(rv))
                         for rt, k, rv in res.roots]
                x_ev = np.array(res.x_end, dtype=float)
                rec.add(t_ev, j, x_ev, flow_q)
                t, x = t_ev, x_ev
                cause, message = finish_event(t, x, u_flow(t, x), roots)
                if cause is not None:
                    return rec.finish(cause, message)
                continue

        nonfinite = [False]

        def rhs(tt: float, xx: NDArray[np.float64]) -> NDArray[np.float64]:
            dx = np.asarray(flow_mode.flow(tt, xx, u_flow(tt, xx)), dtype=float)
            if not np.all(np.isfinite(dx)):
                nonfinite[0] = True
            return dx

        watched = [_Watched("guard", k, g) for k, g in enumerate(flow_mode.guards)]
        watched += [_Watched("flowset", k, c) for k, c in enumerate(flow_mode.flow_set)]

        def w_value(item: _Watched, tt: float, xx: NDArray[np.float64]) -> float:
            fn = item.obj.function if item.kind == "guard" else item.obj  # type: ignore[attr-defined]
            return float(fn(tt, xx, u_flow(tt, xx)))

        prev = [w_value(w, t, x) for w in watched]
        # Guards that start on their zero level (the look-ahead said: away from D) cannot
        # show a sign change if they come straight back within the first step; they are
        # watched for reaching the jump side instead until they leave the boundary.
        on_boundary = [kind == "guard" and abs(v) <= opts.boundary_tolerance and obj.direction != 0  # type: ignore[union-attr]
                       for (kind, _, obj), v in zip(watched, prev)]
        stepper = stepper_cls(rhs, t, x, t_stop, rtol=opts.rtol, atol=opts.atol,
                              max_step=opts.max_step,
                              first_step=None if opts.first_step is None
                              else min(opts.first_step, t_stop - t))
        event: tuple[float, list[_Root]] | None = None
        next_sample = (t + opts.sample_dt) if opts.sample_dt else None
        while stepper.status == "running":
            message = stepper.step()
            if stepper.status == "failed":
                if nonfinite[0]:
                    return rec.finish(Termination.NAN_STATE, f"flow of mode {flow_q!r} near t={stepper.t:.9g}")
                return rec.finish(Termination.SOLVER_FAILURE, str(message))
            t_new, x_new = stepper.t, stepper.y
            if not np.all(np.isfinite(x_new)):
                return rec.finish(Termination.NAN_STATE, f"flow of mode {flow_q!r} at t={t_new:.9g}")
            curr = [w_value(w, t_new, x_new) for w in watched]
            dense = None
            roots: list[_Root] = []
            for k, (item, before, after) in enumerate(zip(watched, prev, curr)):
                kind, _, obj = item
                t_lo, t_hi = stepper.t_old, t_new
                if on_boundary[k]:
                    if abs(after) > opts.boundary_tolerance:
                        on_boundary[k] = False
                    if not obj.in_jump_set(after, opts.boundary_tolerance):  # type: ignore[union-attr]
                        continue
                    # Left the boundary on the far side within the step: find where it was
                    # last on the allowed side, and bracket the crossing from there.
                    if dense is None:
                        dense = stepper.dense_output()
                    grid = np.linspace(t_lo, t_hi, 33)
                    vals = [w_value(item, s_, dense(s_)) for s_ in grid]
                    outside = [i for i, v in enumerate(vals) if not obj.in_jump_set(v) and abs(v) > 0.0  # type: ignore[union-attr]
                               and v * obj.direction < 0]  # type: ignore[union-attr]
                    if not outside:
                        roots.append(_Root(t_lo, item, vals[0]))
                        continue
                    i_last = outside[-1]
                    t_lo = float(grid[i_last])
                    crossing = True
                else:
                    crossing = (obj.crossed(before, after) if kind == "guard"  # type: ignore[union-attr]
                                else (before >= 0.0 > after))
                if not crossing:
                    continue
                if dense is None:
                    dense = stepper.dense_output()
                if after == 0.0:
                    root = t_hi
                else:
                    root = brentq(lambda s: w_value(item, s, dense(s)), t_lo, t_hi,
                                  xtol=opts.event_tol, rtol=4 * np.finfo(float).eps)
                roots.append(_Root(root, item, w_value(item, root, dense(root))))
            if roots:
                roots.sort(key=lambda r: (r.t, 0 if r.item.kind == "guard" else 1, r.item.index))
                if system.priority is Priority.FLOW:
                    # Flow priority: guards crossed while the state stays in C are passed
                    # (the state is then in C ∩ D); the event is the first exit from C.
                    exits = [r for r in roots if r.item.kind == "flowset"]
                    if exits:
                        event = (exits[0].t, roots)
                        break
                else:
                    event = (roots[0].t, roots)
                    break
            # Dense samples inside the step, for pictures.
            if next_sample is not None:
                if dense is None and next_sample < t_new:
                    dense = stepper.dense_output()
                while next_sample is not None and next_sample < t_new:
                    rec.add(next_sample, j, dense(next_sample), flow_q)
                    next_sample += opts.sample_dt  # type: ignore[operator]
            rec.add(t_new, j, x_new, flow_q)
            prev = curr

        if event is None:
            t, x = stepper.t, np.array(stepper.y)
            at_breakpoint = t < t_final
            continue

        t_ev, roots = event
        roots = [r for r in roots if r.t - t_ev <= opts.event_tol or r.item.kind == "guard"]
        dense = stepper.dense_output()
        x_ev = np.array(dense(t_ev))
        if next_sample is not None:
            while next_sample < t_ev:
                rec.add(next_sample, j, dense(next_sample), flow_q)
                next_sample += opts.sample_dt  # type: ignore[operator]
        rec.add(t_ev, j, x_ev, flow_q)
        t, x = float(t_ev), x_ev
        cause, message = finish_event(t, x, u_flow(t, x), roots)
        if cause is not None:
            return rec.finish(cause, message)
