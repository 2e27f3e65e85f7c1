"""Time plots of a plan or an execution: its states, its palm inputs, and its contact forces
against the friction-cone limits, drawn from result data only.

Every function takes a *source*: a :class:`~nonprehensile.planning.plan.Plan` (or either
planner's result), a :class:`~nonprehensile.control.execute.ExecutionResult`, or the path of a plan file
(``nonprehensile plan --out``) or an execution file (``nonprehensile execute --out``,
``execution.json``).  :func:`time_series` turns it into one :class:`TimeSeries` (nodes, the
inputs held over each step, the combination of each step, the jumps, and what the task asks
of the plan: its margins, palm limits and sampled input box, where the task is known);
:func:`contact_forces` evaluates the model's contact solve
(:func:`nonprehensile.model.dynamics.contact_dynamics`, the one physics source) on the
series's own states and inputs, at the same points and with the same sticking contacts as
:func:`nonprehensile.planning.margins.plan_margins`; :func:`plot_states`,
:func:`plot_inputs` and :func:`plot_forces` draw them and return a matplotlib
:class:`~matplotlib.figure.Figure` (not registered with pyplot: nothing to close).

Conventions of the pictures: the steps of each combination are shaded in the colour of its
mode (:data:`nonprehensile.viz.hybrid_plan.MODE_COLORS`) and labelled with the combination;
a jump is a vertical line (solid: an impact, dashed: a jump without one).  A panel whose values
are constant up to rounding (a grasp's θ at 1e-14) is drawn over a fixed minimum span
(:data:`MIN_SPAN`) about its value, never over autoscaled noise.

Examples
--------
>>> from nonprehensile.planning.registry import plan
>>> result = plan("grasp-8.2", seed=0, keep_tree=False)
>>> series = time_series(result)
>>> series.frame, series.z.shape[0] == series.u.shape[0] + 1, series.margins.friction
('W', True, 0.2)
>>> forces = contact_forces(series)
>>> bool(np.all(forces.stick_f <= forces.mu_plan * forces.stick_n + 1e-9))
True
>>> [ax.get_ylabel() for ax in plot_forces(forces).axes]
['normal force N (N)', 'friction |f| (N)']
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nonprehensile.model.layout import Q_M, TH_O, THD_M, UTH, UX, UY, X_O, XD_M, Y_O, YD_M
from nonprehensile.viz.data import (corner_forces, execution_plan, execution_samples, first_face, freeze_fields,
                                    read_trajectory)
from nonprehensile.viz.data import segment_starts, world_params

__all__ = ["TimeSeries", "ForceSeries", "JumpMark", "MIN_SPAN", "time_series", "contact_forces",
           "plot_states", "plot_inputs", "plot_forces"]

#: The smallest y-span of a panel, by unit: a constant series is drawn over this span about
#: its value (so 1e-14 of rounding reads as a flat line, not as a signal).
MIN_SPAN = {"m": 0.01, "rad": 0.05, "m/s": 0.02, "rad/s": 0.1, "m/s²": 0.5, "rad/s²": 5.0, "N": 0.05}


@dataclass(frozen=True)
class JumpMark:
    """A jump of the series: its time, the combinations before and after, and whether it was an
    impact (``None`` where the data does not say: an execution records combinations only)."""

    t: float
    source: str
    target: str
    impact: bool | None


@dataclass(frozen=True)
class TimeSeries:
    """A plan or an execution as time series (read-only arrays).

    Attributes
    ----------
    kind : str
        ``"plan"``, ``"multi-mode plan"`` or ``"execution"``.
    title : str
        What the series is, in words (task, planner, seed).
    t, z : (N,), (N, 12)
        The nodes (a multi-mode plan's segments one after the other: a jump repeats its time).
    t0, t1, u : (K,), (K,), (K, 3)
        Each step's start and end time and the palm acceleration held over it (in W).
    combinations : tuple of str, (K,)
        The combination held over each step.
    faces, segment : (K,) int
        Each step's face index (the model's corner roles) and segment (0 for a single-mode plan).
    node_segment : (N,) int
        Each node's segment (a jump: the last node of one, the first of the next).
    jumps : tuple of JumpMark
    frame : str
        The frame of the object's planning state: ``"W"`` (a grasp's) or ``"M"`` (relative to
        the palm, every other mode's); a multi-mode plan and an execution say ``"W"``.
    params : Params or None
        The physical parameters of the plan (of the simulated world for an execution);
        ``None`` where the data does not hold them.
    margins, palm_limits : Margins or PalmLimits or None
        The task's, where the task is known.
    input_lo, input_hi : (K, 3)
        The box the planner samples its inputs from over each step (NaN where unknown).
    planned : TimeSeries or None
        For an execution, the plan it ran (where known): :func:`plot_states` draws it dashed.
    """

    kind: str
    title: str
    t: NDArray[np.float64]
    z: NDArray[np.float64]
    t0: NDArray[np.float64]
    t1: NDArray[np.float64]
    u: NDArray[np.float64]
    combinations: tuple[str, ...]
    faces: NDArray[np.int64]
    segment: NDArray[np.int64]
    node_segment: NDArray[np.int64]
    jumps: tuple[JumpMark, ...]
    frame: str
    params: Any
    margins: Any
    palm_limits: Any
    input_lo: NDArray[np.float64]
    input_hi: NDArray[np.float64]
    planned: TimeSeries | None = None

    def __post_init__(self) -> None:
        freeze_fields(self, floats=("t", "z", "t0", "t1", "u", "input_lo", "input_hi"),
                      ints=("faces", "segment", "node_segment"), tuples=("combinations", "jumps"))

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0]) if self.t.size else 0.0


@dataclass(frozen=True)
class ForceSeries:
    """The contact forces of a series, from the model's contact solve (read-only arrays).

    Points are the two ends of every step of positive length, ``(z_k, u_k, c_k)`` and
    ``(z_{k+1}, u_k, c_k)``, as :func:`~nonprehensile.planning.margins.plan_margins` takes them
    (an execution: each sample with the input held from it).

    Attributes
    ----------
    t : (n,)
        The time of each point.
    step, segment : (n,) int
    combinations : tuple of str, (n,)
    normal, tangential : (n, 2)
        ``N`` and ``f`` of corners A and B in M (NaN for a corner out of contact).
    stick_corner : tuple of str, (n,)
        The contact that must not slip at each point: ``"AB"`` the grasp's total cone (the model
        states the FF cone on the totals), ``"A"`` / ``"B"`` a roll's pivot, ``""`` none.
    stick_f, stick_n : (n,)
        ``|f|`` and ``N`` of that contact (NaN where there is none).
    consistent : (n,) bool
        The model's consistency test at the point.
    mu : float
        The friction coefficient of the parameters the forces were computed in.
    mu_plan : float or None
        The μ the planner kept its sticking contacts within, μ (1 − ``margins.friction``).
    floor_N : float or None
        The planner's normal-force floor, ``margins.normal_floor`` m g (N).
    weight_N : float
        ``m g`` (in-plane gravity), N.
    jumps : tuple of JumpMark
    shading : tuple of (t0, t1, combination)
        The runs of one combination (what the plot shades).
    """

    t: NDArray[np.float64]
    step: NDArray[np.int64]
    segment: NDArray[np.int64]
    combinations: tuple[str, ...]
    normal: NDArray[np.float64]
    tangential: NDArray[np.float64]
    stick_corner: tuple[str, ...]
    stick_f: NDArray[np.float64]
    stick_n: NDArray[np.float64]
    consistent: NDArray[np.bool_]
    mu: float
    mu_plan: float | None
    floor_N: float | None
    weight_N: float
    jumps: tuple[JumpMark, ...] = ()
    shading: tuple[tuple[float, float, str], ...] = ()
    title: str = ""

    def __post_init__(self) -> None:
        freeze_fields(self, floats=("t", "normal", "tangential", "stick_f", "stick_n"), ints=("step", "segment"),
                      bools=("consistent",), tuples=("combinations", "stick_corner", "jumps", "shading"))


# ------------------------------------------------------------------------------ sources
def _settings(plan: Any, task: Any) -> Any:
    """The settings to draw a plan's limits with: the task's when one is given, else the
    plan's own snapshot (:class:`~nonprehensile.planning.plan.PlanSettings`; None in a plan
    file written before it was recorded: no limits drawn)."""
    from nonprehensile.planning.plan import PlanSettings

    if task is not None:
        return PlanSettings.from_task(task)
    if plan is None or plan.settings is not None:
        return None if plan is None else plan.settings
    # a version-1 plan file records no settings: the built-in task it names, if it is one
    from nonprehensile.planning.tasks.multi_mode import builtin_hybrid_task_names, load_hybrid_task
    from nonprehensile.planning.tasks.single_mode import builtin_task_names, load_task

    names, load = ((builtin_hybrid_task_names(), load_hybrid_task) if plan.multi_mode
                   else (builtin_task_names(), load_task))
    return PlanSettings.from_task(load(plan.task)) if plan.task in names else None


def _input_box(settings: Any, modes: list[str]) -> tuple[np.ndarray, np.ndarray]:
    """Per-step (lo, hi) of the sampled input box, for steps of the given modes."""
    lo = np.full((len(modes), 3), np.nan)
    hi = np.full((len(modes), 3), np.nan)
    if settings is None:
        return lo, hi
    for k, mode in enumerate(modes):
        box = settings.box(mode)
        if box is not None:
            lo[k], hi[k] = box.input_lo, box.input_hi
    return lo, hi


def _from_plan(plan: Any, task: Any) -> TimeSeries:
    from nonprehensile.model.constants import MODE_OF

    if not plan.segments:
        raise ValueError(f"plan: the plan has no segments (status {plan.status.value}): nothing to draw")
    settings = _settings(plan, task)
    t, z, t0, t1, u, combs, faces, seg, nseg, modes = [], [], [], [], [], [], [], [], [], []
    for i, s in enumerate(plan.segments):
        times = np.asarray(s.path.times, float)
        n = s.path.n_steps
        t.append(times)
        z.append(np.asarray(s.path.z))
        t0.append(times[:-1])
        t1.append(times[1:])
        u.append(np.asarray(s.path.palm_accel).reshape(n, 3))
        combs += list(s.path.combinations)
        faces += [int(s.face)] * n
        seg += [i] * n
        nseg += [i] * (n + 1)
        modes += [MODE_OF[c] for c in s.path.combinations]
    lo, hi = _input_box(settings, modes)
    jumps = tuple(JumpMark(float(j.t), j.source, j.target, bool(j.impact)) for j in plan.jumps)
    seq = ", " + " → ".join(plan.sequence) if plan.sequence else ""
    # a single-mode plan out of the grasp is drawn in the palm's frame
    frame = "W" if plan.multi_mode or plan.segments[0].mode == "grasp" else "M"
    kind = "multi-mode plan" if plan.multi_mode else "plan"
    task_name = plan.task or ""
    return TimeSeries(
        kind=kind, title=f"{plan.planner} {task_name} (seed {plan.seed}): {plan.status.value}{seq}",
        t=np.concatenate(t), z=np.vstack(z), t0=np.concatenate(t0), t1=np.concatenate(t1), u=np.vstack(u),
        combinations=combs, faces=faces, segment=seg, node_segment=nseg, jumps=jumps, frame=frame,
        params=plan.params, margins=None if settings is None else settings.margins,
        palm_limits=None if settings is None else settings.palm_limits, input_lo=lo, input_hi=hi)


def _from_execution_samples(x: Any, params: Any, title: str, plan: Any, task: Any, source: str = "") -> TimeSeries:
    from nonprehensile.model.constants import MODE_OF

    t, z, combinations = x.t, x.z, x.combinations
    n = t.shape[0]
    if n < 2:
        raise ValueError(f"{source}trajectory.t: expected at least two finite samples")
    from nonprehensile.planning.plan import as_plan

    plan = None if plan is None else as_plan(plan)
    settings = _settings(plan, task)
    steps = combinations[:-1]
    lo, hi = _input_box(settings, [MODE_OF[c] for c in steps])
    jumps = tuple(JumpMark(float(t[k + 1]), combinations[k], combinations[k + 1], None)
                  for k in range(n - 1) if combinations[k + 1] != combinations[k])
    planned = None
    if plan is not None and plan.segments:
        planned = time_series(plan, task=task)
    return TimeSeries(
        kind="execution", title=title, t=t, z=z, t0=t[:-1], t1=t[1:], u=x.u[:-1], combinations=steps,
        faces=x.faces[:-1], segment=np.zeros(n - 1), node_segment=np.zeros(n),
        jumps=jumps, frame="W", params=params, margins=None if settings is None else settings.margins,
        palm_limits=None if settings is None else settings.palm_limits, input_lo=lo, input_hi=hi, planned=planned)


def _from_execution_file(data: dict, path: str, task: Any, plan_path: Any = None) -> TimeSeries:
    source = f"{path}: "
    plan_name = data.get("plan")
    # the plan the execution ran (its parameters and its task), beside the execution file; an
    # older file whose plan is not there is drawn without it
    plan, _ = execution_plan(data, path, plan_path, required=False)
    # an older file has no faces
    samples = read_trajectory(data, source, face0=first_face(plan), params=getattr(plan, "params", None))
    try:
        params = None if plan is None else world_params(plan.params, data.get("world"))
    except ValueError:
        params = None  # drawn without the world's parameters: contact_forces asks for them
    held = "held" if data.get("mode_sequence_held") else "not held"
    seq = " → ".join(data.get("mode_sequence") or [])
    loop = "closed loop" if data.get("feedback", True) else "open loop"
    title = f"execution of {Path(plan_name).name if isinstance(plan_name, str) else 'a plan'} ({loop}): {seq}, {held}"
    return _from_execution_samples(samples, params, title, plan, task, source)


def time_series(source: Any, *, task: Any = None, plan: Any = None,
                plan_path: str | os.PathLike[str] | None = None) -> TimeSeries:
    """The time series of a plan, a multi-mode plan, an execution, or a file of one.

    Parameters
    ----------
    source : Plan (or a planner's result), ExecutionResult, TimeSeries, str or Path
        A file is a plan file or an execution file (``execution.json``: its ``plan`` entry is
        read, where the file is there, for the block's parameters and the task).
    task : Task or HybridTask, optional
        The task the plan was made for (margins, palm limits, input box); default the plan's
        settings snapshot, else (a version-1 plan file) the built-in task the plan names, or none.
    plan : Plan (or a planner's result), optional
        For an :class:`ExecutionResult`: the plan it ran (its task's limits; drawn dashed by
        :func:`plot_states`).  An execution file names its own, relative to its folder, with its
        task, seed and SHA-256 (:func:`~nonprehensile.viz.data.execution_plan`: another plan
        found there is refused).
    plan_path : path, optional
        For an execution file: the plan file it ran, instead of the one it names (``--plan``).

    Returns
    -------
    TimeSeries

    Raises
    ------
    ValueError
        One line naming the file or the field when the source is not one of these.

    Examples
    --------
    >>> try:
    ...     time_series(42)
    ... except ValueError as exc:
    ...     print(exc)
    source: expected a plan, a multi-mode plan, an execution or a file of one (got int)
    """
    from nonprehensile.control.execute import ExecutionResult
    from nonprehensile.planning.plan import as_plan, is_plan_source

    if isinstance(source, TimeSeries):
        return source
    if is_plan_source(source):
        return _from_plan(as_plan(source), task)
    if isinstance(source, ExecutionResult):
        seq = " → ".join(source.mode_sequence)
        samples = execution_samples(source.t, source.z, source.u, source.combinations, source.faces,
                                    params=source.world)
        return _from_execution_samples(samples, source.world, f"execution (seed {source.seed}): {seq}",
                                       None if plan is None else as_plan(plan), task)
    if isinstance(source, (str, Path)):
        from nonprehensile.files import read_json
        from nonprehensile.planning.plan_file import load_plan

        data = read_json(source)  # one ValueError line naming the file
        if isinstance(data, dict) and "trajectory" in data:
            return _from_execution_file(data, str(source), task, plan_path)
        if plan_path is not None:
            raise ValueError(f"{source}: --plan is only for an execution file (this is a plan)")
        return time_series(load_plan(source), task=task)
    raise ValueError("source: expected a plan, a multi-mode plan, an execution or a file of one "
                     f"(got {type(source).__name__})")


# ------------------------------------------------------------------------------ forces
def contact_forces(source: Any, *, params: Any = None, task: Any = None) -> ForceSeries:
    """The contact forces along ``source`` from the model's contact solve (:class:`ForceSeries`).

    Parameters
    ----------
    source : anything :func:`time_series` takes, or a TimeSeries
    params : Params, optional
        The parameters to compute the forces in; default the series's own.
    task : Task or HybridTask, optional
        As in :func:`time_series` (the margins' μ (1 − e) and normal floor).

    Raises
    ------
    ValueError
        ``params`` when the source holds none and none is given (an execution file whose plan
        file cannot be read).
    """
    from nonprehensile.model import Params

    s = time_series(source, task=task)
    p = params if params is not None else s.params
    if not isinstance(p, Params):
        raise ValueError("params: the forces need the block's parameters, and the source holds none "
                         "(an execution file whose plan file cannot be read): give params")
    z, u = s.z, s.u
    # node index of each step's start: steps of one segment follow its nodes, and each
    # segment has one node more than steps (its last node, then the next segment's first)
    starts = np.arange(len(s.combinations)) + np.cumsum(np.r_[0, np.diff(s.segment) != 0])
    rows: dict[str, list] = {name: [] for name in ("t", "step", "seg", "comb", "N", "f", "corner", "sf", "sn", "ok")}
    for k, comb in enumerate(s.combinations):
        if not s.t1[k] > s.t0[k]:
            continue  # a zero-length step holds no input
        ends = (starts[k], starts[k] + 1) if s.kind != "execution" else (starts[k],)
        for i in ends:
            sol, forces = corner_forces(p, z[i], u[k], comb, int(s.faces[k]))
            tang, normal = forces[:, 0], forces[:, 1]
            corner, sf, sn = "", math.nan, math.nan
            if not sol.singular:
                if comb == "FF":  # the grasp's cone is on the totals (planning.margins)
                    corner, (f, n) = "AB", sol.total_force
                    sf, sn = abs(float(f)), float(n)
                elif "F" in comb:
                    j = comb.index("F")
                    corner = "AB"[j]
                    sf, sn = abs(float(tang[j])), float(normal[j])
            rows["t"].append(float(s.t[i]))
            rows["step"].append(k)
            rows["seg"].append(int(s.segment[k]))
            rows["comb"].append(comb)
            rows["N"].append(normal)
            rows["f"].append(tang)
            rows["corner"].append(corner)
            rows["sf"].append(sf)
            rows["sn"].append(sn)
            rows["ok"].append(bool(sol.consistent))
    margins = s.margins
    return ForceSeries(
        t=np.array(rows["t"]), step=np.array(rows["step"]), segment=np.array(rows["seg"]),
        combinations=rows["comb"], normal=np.array(rows["N"]).reshape(-1, 2),
        tangential=np.array(rows["f"]).reshape(-1, 2), stick_corner=rows["corner"],
        stick_f=np.array(rows["sf"]), stick_n=np.array(rows["sn"]), consistent=np.array(rows["ok"], dtype=bool),
        mu=float(p.mu), mu_plan=None if margins is None else float(p.mu * margins.mu_fraction),
        floor_N=None if margins is None else margins.floor_newtons(p), weight_N=float(p.m * p.g),
        jumps=s.jumps, shading=_runs(s), title=s.title)


# ------------------------------------------------------------------------------ drawing
def _runs(s: TimeSeries) -> tuple[tuple[float, float, str], ...]:
    """Runs of one combination over consecutive steps: (t0, t1, combination)."""
    out: list[tuple[float, float, str]] = []
    for k, c in enumerate(s.combinations):
        if out and out[-1][2] == c and s.segment[k] == s.segment[k - 1]:
            out[-1] = (out[-1][0], float(s.t1[k]), c)
        else:
            out.append((float(s.t0[k]), float(s.t1[k]), c))
    return tuple(out)


def _drawable(s: TimeSeries) -> TimeSeries:
    if not s.combinations or not s.duration > 0:
        raise ValueError(f"source: the {s.kind} has no steps of positive length ({s.title}): nothing to draw "
                         "against time")
    return s


def _figure(rows: int, cols: int, height: float) -> tuple[Any, Any]:
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.0 * cols if cols > 1 else 9.0, height), layout="constrained")
    axes = fig.subplots(rows, cols, sharex=True, squeeze=False)
    return fig, axes


def _decorate(axes: Any, shading: tuple, jumps: tuple, t_end: float) -> list:
    """Shade the combination runs and mark the jumps on every axis; label the runs on the top
    row; return the legend handles for the modes and the jump kinds drawn."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    from nonprehensile.model.constants import MODE_OF
    from nonprehensile.viz.style import MODE_COLORS

    t_start = shading[0][0] if shading else 0.0
    width = max(t_end - t_start, 1e-12)
    flat = list(np.ravel(axes))
    for ax in flat:
        for t0, t1, c in shading:
            ax.axvspan(t0, t1, color=MODE_COLORS[MODE_OF[c]], alpha=0.10, lw=0, zorder=0)
        for j in jumps:
            ax.axvline(j.t, color="k", lw=0.9, ls="-" if j.impact else "--", zorder=1)
        ax.grid(alpha=0.3, lw=0.5)
        ax.set_xlim(t_start, t_end)
        fmt = ax.yaxis.get_major_formatter()
        if hasattr(fmt, "set_useOffset"):
            fmt.set_useOffset(False)  # an offset hides a flat line's value in "+1e-14"
    for ax in axes[0]:
        for t0, t1, c in shading:
            if (t1 - t0) / width > 0.04:  # name a run where there is room for its name
                ax.text(0.5 * (t0 + t1), 1.0, c, transform=ax.get_xaxis_transform(), ha="center", va="bottom",
                        fontsize=8, color=MODE_COLORS[MODE_OF[c]], fontweight="bold")
    handles = [Patch(color=MODE_COLORS[m], alpha=0.3, label=m)
               for m in dict.fromkeys(MODE_OF[c] for _, _, c in shading)]
    kinds = {j.impact for j in jumps}
    if True in kinds:
        handles.append(Line2D([], [], color="k", lw=0.9, ls="-", label="jump (impact)"))
    if kinds & {False, None}:
        handles.append(Line2D([], [], color="k", lw=0.9, ls="--", label="jump" if None not in kinds else "mode change"))
    return handles


def _min_span(ax: Any, values: Any, unit: str) -> None:
    """Keep the axis at least :data:`MIN_SPAN` [unit] tall about its data (constant series)."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return
    lo, hi = float(v.min()), float(v.max())
    span = MIN_SPAN[unit]
    if hi - lo < span:
        mid, half = 0.5 * (lo + hi), 0.5 * span * (1.0 + 1e-9)  # at least the span, after rounding
        ax.set_ylim(mid - half, mid + half)


def _finish(fig: Any, title: str, handles: list) -> Any:
    if handles:
        fig.legend(handles=handles, loc="outside lower center", ncol=min(len(handles), 4), fontsize=8, frameon=False)
    fig.suptitle(title, fontsize=10)
    return fig


def _object_pose(s: TimeSeries, frame: str) -> np.ndarray:
    if frame == "M":
        return np.asarray(s.z[:, [X_O, Y_O, TH_O]])
    from nonprehensile.model.geometry import object_pose_world

    return np.array([object_pose_world(z) for z in s.z]).reshape(-1, 3)


def _segments_of_nodes(s: TimeSeries) -> list[np.ndarray]:
    """Node indices of each segment (lines are drawn per segment: a jump is not a ramp)."""
    return np.split(np.arange(len(s.node_segment)), segment_starts(s.node_segment)[1:])


def plot_states(source: Any, *, frame: str | None = None, task: Any = None) -> Any:
    """The object's pose (left: x, y, θ in ``frame``) and the palm's pose (right: x_m, y_m, θ_m
    in W) against time; combinations shaded, jumps marked.  Returns the figure.

    Parameters
    ----------
    source : anything :func:`time_series` takes
    frame : {"W", "M"}, optional
        The object's frame: ``"W"`` the world, ``"M"`` relative to the palm; default the plan's
        planning frame (:attr:`TimeSeries.frame`).

    Examples
    --------
    >>> from nonprehensile.planning.registry import plan
    >>> fig = plot_states(plan("grasp-8.2", seed=0, keep_tree=False), frame="M")
    >>> theta = fig.axes[4]                        # θ_o on the palm: constant in a grasp
    >>> bool(theta.get_ylim()[1] - theta.get_ylim()[0] >= MIN_SPAN["rad"])
    True
    """
    s = _drawable(time_series(source, task=task))
    frame = s.frame if frame is None else frame
    if frame not in ("W", "M"):
        raise ValueError(f"frame: expected 'W' or 'M' (got {frame!r})")
    fig, axes = _figure(3, 2, 7.5)
    obj = _object_pose(s, frame)
    palm = np.asarray(s.z[:, Q_M])  # x_m, y_m, θ_m
    where = "in W" if frame == "W" else "relative to the palm (M)"
    # the model's names relative to the palm; in W the object's angle is φ = θ_m + θ_o
    obj_names = ("x_o", "y_o", "θ_o") if frame == "M" else ("x", "y", "φ = θ_m + θ_o")
    for r, unit in enumerate(("m", "m", "rad")):
        for col, data, name in ((0, obj, obj_names[r]), (1, palm, ("x_m", "y_m", "θ_m")[r])):
            ax = axes[r, col]
            for idx in _segments_of_nodes(s):
                ax.plot(s.t[idx], data[idx, r], color="tab:blue" if col == 0 else "0.25", lw=1.4)
            shown = data[:, r]
            if s.planned is not None:
                ref = _object_pose(s.planned, frame) if col == 0 else np.asarray(s.planned.z[:, Q_M])
                for idx in _segments_of_nodes(s.planned):
                    ax.plot(s.planned.t[idx], ref[idx, r], color="tab:orange", lw=1.3, ls="--", zorder=3)
                shown = np.concatenate([shown, ref[:, r]])
            ax.set_ylabel(f"{name} ({unit})")
            _min_span(ax, shown, unit)
    axes[0, 0].set_title(f"object pose {where}", fontsize=9, pad=14)
    axes[0, 1].set_title("palm pose in W", fontsize=9, pad=14)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    handles = _decorate(axes, _runs(s), s.jumps, float(s.t[-1]))
    if s.planned is not None:
        from matplotlib.lines import Line2D

        handles += [Line2D([], [], color="tab:blue", lw=1.4, label="executed (object)"),
                    Line2D([], [], color="0.25", lw=1.4, label="executed (palm)"),
                    Line2D([], [], color="tab:orange", lw=1.3, ls="--", label="planned")]
    return _finish(fig, f"states: {s.title}", handles)


def _limit_lines(ax: Any, value: float | None, label: str, both: bool) -> list:
    from matplotlib.lines import Line2D

    if value is None or not math.isfinite(value):
        return []
    for v in ((value, -value) if both else (value,)):
        ax.axhline(v, color="tab:red", lw=1.0, ls="--", zorder=2)
    return [Line2D([], [], color="tab:red", lw=1.0, ls="--", label=label)]


def plot_inputs(source: Any, *, task: Any = None) -> Any:
    """The palm's inputs and motion against the task's limits.  Left: the accelerations ẍ_m,
    ÿ_m, θ̈_m held over each step (steps), with the box the planner samples them from (grey,
    dotted).  Right: the palm's |acceleration|, speed and angular speed, with the task's palm
    limits (red, dashed; θ̈_m's limit on the left) where it has them.  Returns the figure.

    Examples
    --------
    >>> from nonprehensile.planning.hybrid.planner import plan_hybrid
    >>> fig = plot_inputs(plan_hybrid("grasp-roll-8.3", seed=0))
    >>> [ax.get_ylabel() for ax in fig.axes[0::2]]       # the left column
    ['ẍ_m (m/s²)', 'ÿ_m (m/s²)', 'θ̈_m (rad/s²)']
    """
    from matplotlib.lines import Line2D

    s = _drawable(time_series(source, task=task))
    fig, axes = _figure(3, 2, 7.5)
    lim = s.palm_limits
    handles: list = []
    for r, (slot, name, unit) in enumerate(((UX, "ẍ_m", "m/s²"), (UY, "ÿ_m", "m/s²"), (UTH, "θ̈_m", "rad/s²"))):
        ax = axes[r, 0]
        for i in np.unique(s.segment):
            sel = np.flatnonzero(s.segment == i)
            tt = np.append(s.t0[sel], s.t1[sel][-1])
            ax.step(tt, np.append(s.u[sel, slot], s.u[sel, slot][-1]), where="post", color="tab:blue", lw=1.2)
            for box in (s.input_lo, s.input_hi):
                ax.step(tt, np.append(box[sel, slot], box[sel, slot][-1]), where="post", color="0.45", lw=0.9, ls=":")
        ax.set_ylabel(f"{name} ({unit})")
        _min_span(ax, s.u[:, slot], unit)
    if np.isfinite(s.input_lo).any():
        handles.append(Line2D([], [], color="0.45", lw=0.9, ls=":", label="the planner's sampled input box"))
    drawn = _limit_lines(axes[2, 0], None if lim is None else lim.angular_accel, "palm limit", both=True)
    speed = np.hypot(s.z[:, XD_M], s.z[:, YD_M])
    accel = np.hypot(s.u[:, UX], s.u[:, UY])
    ax = axes[0, 1]
    for i in np.unique(s.segment):
        sel = np.flatnonzero(s.segment == i)
        ax.step(np.append(s.t0[sel], s.t1[sel][-1]), np.append(accel[sel], accel[sel][-1]), where="post",
                color="tab:blue", lw=1.2)
    ax.set_ylabel("|(ẍ_m, ÿ_m)| (m/s²)")
    drawn += _limit_lines(ax, None if lim is None else lim.accel, "palm limit", both=False)
    for r, (data, name, unit, value) in enumerate(((speed, "|(ẋ_m, ẏ_m)|", "m/s", None if lim is None else lim.speed),
                                                   (np.abs(s.z[:, THD_M]), "|θ̇_m|", "rad/s",
                                                    None if lim is None else lim.angular_speed)), start=1):
        ax = axes[r, 1]
        for idx in _segments_of_nodes(s):
            ax.plot(s.t[idx], data[idx], color="0.25", lw=1.4)
        ax.set_ylabel(f"{name} ({unit})")
        drawn += _limit_lines(ax, value, "palm limit", both=False)
        _min_span(ax, data, unit)
    for ax in axes[:, 1]:
        ax.set_ylim(bottom=0.0)
    if drawn:
        handles.append(drawn[0])
    who = "the controller's input" if s.kind == "execution" else "the plan's input"
    axes[0, 0].set_title(f"palm acceleration ({who}), W", fontsize=9, pad=14)
    axes[0, 1].set_title("palm motion against its limits", fontsize=9, pad=14)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    note = "" if lim is not None else " (task unknown: no limits drawn)"
    handles = _decorate(axes, _runs(s), s.jumps, float(s.t[-1])) + handles
    return _finish(fig, f"palm inputs: {s.title}{note}", handles)


def plot_forces(source: Any, *, params: Any = None, task: Any = None) -> Any:
    """The contact forces against their limits.  Top: the normal force of each corner in
    contact, with the planner's floor.  Bottom: ``|f|`` of the contact that must not slip (the
    grasp's totals, a roll's pivot) against the cone limit μ N and the planner's μ (1 − e) N, and
    (dotted) a sliding corner's |f|, which is μ N by the model.  Combinations shaded, jumps
    marked.  Returns the figure.

    Parameters
    ----------
    source : a ForceSeries, or anything :func:`contact_forces` takes
    """
    from matplotlib.lines import Line2D

    fs = source if isinstance(source, ForceSeries) else contact_forces(source, params=params, task=task)
    if fs.t.size == 0:
        raise ValueError("source: no step of positive length: no contact forces to draw")
    fig, axes = _figure(2, 1, 6.0)
    ax_n, ax_f = axes[0, 0], axes[1, 0]
    # lines per segment and per contact run: a gap where a corner is out of contact
    colours = {"A": "tab:blue", "B": "tab:orange"}
    for j, corner in enumerate("AB"):
        ax_n.plot(fs.t, fs.normal[:, j], color=colours[corner], lw=1.3, label=f"N_{corner}")
    handles = [Line2D([], [], color=colours[c], lw=1.3, label=f"N_{c}") for c in "AB"
               if np.isfinite(fs.normal[:, "AB".index(c)]).any()]
    ax_n.axhline(0.0, color="k", lw=0.6)
    if fs.floor_N is not None:
        ax_n.axhline(fs.floor_N, color="tab:red", lw=1.0, ls="--")
        handles.append(Line2D([], [], color="tab:red", lw=1.0, ls="--", label="normal floor (margins)"))
    ax_n.set_ylabel("normal force N (N)")
    _min_span(ax_n, np.concatenate([fs.normal.ravel(), [0.0]]), "N")
    if not (fs.normal < 0).any():  # compressive throughout: zero at the bottom, as for |f|
        top = max(ax_n.get_ylim()[1], MIN_SPAN["N"])
        ax_n.set_ylim(-0.04 * top, top)
    has_stick = bool(np.isfinite(fs.stick_f).any())
    if has_stick:
        ax_f.plot(fs.t, fs.stick_f, color="k", lw=1.3)
        ax_f.plot(fs.t, fs.mu * fs.stick_n, color="tab:red", lw=1.0, ls="-")
        handles += [Line2D([], [], color="k", lw=1.3, label="|f| of the sticking contact"),
                    Line2D([], [], color="tab:red", lw=1.0, ls="-", label=f"cone limit μN (μ = {fs.mu:.3g})")]
        if fs.mu_plan is not None:
            ax_f.plot(fs.t, fs.mu_plan * fs.stick_n, color="tab:red", lw=1.0, ls="--")
            handles.append(Line2D([], [], color="tab:red", lw=1.0, ls="--",
                                  label=f"planned limit μ(1−e)N (μ(1−e) = {fs.mu_plan:.3g})"))
    # a sliding corner's friction is its dynamics, |f| = μN (on the cone's edge by construction)
    for j, corner in enumerate("AB"):
        sliding = np.array([c[j] in "LR" for c in fs.combinations], dtype=bool)
        if sliding.any():
            ax_f.plot(fs.t, np.where(sliding, np.abs(fs.tangential[:, j]), np.nan), color=colours[corner], lw=1.0,
                      ls=":")
            handles.append(Line2D([], [], color=colours[corner], lw=1.0, ls=":", label=f"|f_{corner}| sliding (= μN)"))
    if not has_stick and not np.isfinite(fs.tangential).any():
        ax_f.text(0.5, 0.5, "no contact (in flight)", transform=ax_f.transAxes, ha="center",
                  va="center", color="0.4")
    ax_f.set_ylabel("friction |f| (N)")
    ax_f.set_ylim(bottom=0.0)
    _min_span(ax_f, np.concatenate([fs.stick_f, fs.mu * fs.stick_n, np.abs(fs.tangential.ravel()), [0.0]]), "N")
    ax_f.set_ylim(bottom=0.0)
    ax_f.set_xlabel("t (s)")
    corners = sorted({c for c in fs.stick_corner if c}, key=len, reverse=True)
    which = ", ".join("FF totals" if c == "AB" else f"pivot {c}" for c in corners)
    ax_n.set_title("normal force of each corner in contact", fontsize=9, pad=14)
    ax_f.set_title(f"friction of the contact that must not slip ({which})" if which else
                   "friction (no contact that must not slip: sliding or in flight)", fontsize=9)
    t_end = float(fs.shading[-1][1]) if fs.shading else float(fs.t[-1]) if fs.t.size else 1.0
    handles = _decorate(axes, fs.shading, fs.jumps, t_end) + handles
    bad = int((~fs.consistent).sum())
    note = f"; {bad} of {fs.consistent.size} points inconsistent" if bad else ""
    return _finish(fig, f"contact forces: {fs.title}{note}", handles)
