"""Picture of a multi-mode plan, drawn from its :class:`~nonprehensile.planning.plan.Plan` data only."""

from __future__ import annotations

from typing import Any

import numpy as np

from nonprehensile.model.layout import TH_M, TH_O, X_M, Y_M
from nonprehensile.planning.search.layout import PS_TH, PS_X, PS_Y
from nonprehensile.viz.style import MODE_COLORS
from nonprehensile.viz.time_plots import _decorate, _min_span, _runs, time_series

__all__ = ["plot_hybrid_plan", "MODE_COLORS"]


def _outline(params: Any, z: Any) -> np.ndarray:
    # the object's shape in W, closed (its corners counterclockwise, the first again)
    from nonprehensile.model.geometry import corner_positions_world

    pts = corner_positions_world(params, z)
    return np.vstack([pts, pts[:1]])


def _rect(cx: float, cy: float, phi: float, hl: float, hw: float) -> np.ndarray:
    from nonprehensile.model.geometry import rotation

    pts = np.array([[-hl, -hw], [hl, -hw], [hl, hw], [-hl, hw], [-hl, -hw]])
    return pts @ rotation(phi).T + np.array([cx, cy])


def plot_hybrid_plan(result: Any, title: str | None = None) -> Any:
    """Left: the object's path (solid) and the palm's (dashed) in W, each segment coloured by
    its mode, the block and palm drawn where each segment starts and where the plan ends, the
    jumps marked (× an impact, ○ a jump without one). Right: the object's angle in W against
    time (solid) and its angle on the palm θ_o (dashed), coloured the same way, the combinations
    shaded and each jump a vertical line (solid an impact, dashed otherwise), as in
    :mod:`nonprehensile.viz.time_plots`. ``result``: a :class:`~nonprehensile.planning.plan.Plan`
    (or the hybrid planner's result). Returns the matplotlib figure.

    Examples
    --------
    >>> from nonprehensile.planning.hybrid.planner import plan_hybrid
    >>> fig = plot_hybrid_plan(plan_hybrid("grasp-roll-8.3", seed=0))
    >>> [ax.get_xlabel() for ax in fig.axes]
    ['x (m), W', 't (s)']
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    from nonprehensile.model.geometry import object_pose_world
    from nonprehensile.planning.plan import as_plan

    result = as_plan(result)
    p = result.params
    fig = Figure(figsize=(11, 4.8), layout="constrained")  # not pyplot's: nothing to close
    ax0, ax1 = fig.subplots(1, 2)
    seen: set[str] = set()
    for seg in result.segments:
        path, color = seg.path, MODE_COLORS[seg.mode]
        ow, z = np.asarray(path.object_world), np.asarray(path.z)
        label = None if seg.mode in seen else seg.mode
        seen.add(seg.mode)
        ax0.plot(ow[:, PS_X], ow[:, PS_Y], "-", color=color, lw=1.5, label=label)
        ax0.plot(z[:, X_M], z[:, Y_M], "--", color=color, lw=0.8)
        ax1.plot(path.times, ow[:, PS_TH], "-", color=color, lw=1.5)
        ax1.plot(path.times, z[:, TH_O], "--", color=color, lw=1.0)
    # the block and palm where each segment starts and where the plan ends (light = early)
    shots = [(seg.path.z[0], seg.mode) for seg in result.segments]
    if result.segments:
        shots.append((result.segments[-1].path.z[-1], result.segments[-1].mode))
    for n, (z, mode) in enumerate(shots):
        shade = str(0.25 + 0.6 * (1 - n / max(len(shots) - 1, 1)))
        palm = _rect(z[X_M], z[Y_M], z[TH_M], p.l_m, p.w_m)
        ax0.plot(palm[:, 0], palm[:, 1], color=shade, lw=1)
        block = _outline(p, z)
        ax0.fill(block[:, 0], block[:, 1], color=MODE_COLORS[mode], alpha=0.25)
    for j in result.jumps:
        x, y, _ = object_pose_world(np.asarray(j.z_before))
        ax0.plot(x, y, "kx" if j.impact else "ko", ms=6, mfc="none")
    ax0.set_aspect("equal", adjustable="datalim")
    ax0.set_xlabel("x (m), W")
    ax0.set_ylabel("y (m), W (up the incline)")
    ax0.set_title("object (solid) and palm (dashed); jumps: × impact, ○ other", fontsize=10)
    ax1.set_xlabel("t (s)")
    ax1.set_ylabel("object angle (rad)")
    ax1.set_title("object angle: in W (solid), on the palm θ_o (dashed)", fontsize=10, pad=14)
    if result.segments:
        # the time plots' conventions: combinations shaded and named, jumps as vertical lines
        series = time_series(result)
        handles = _decorate(np.array([[ax1]]), _runs(series), series.jumps, float(series.t[-1]))
        angles = np.concatenate([np.concatenate([np.asarray(seg.path.object_world)[:, PS_TH],
                                                 np.asarray(seg.path.z)[:, TH_O]]) for seg in result.segments])
        _min_span(ax1, angles, "rad")
        ax1.legend(handles=handles, fontsize=8, loc="best")
    if seen:
        ax0.legend(fontsize=8, loc="best", title="mode")
    seq = " → ".join(result.sequence) if result.sequence else "no plan"
    fig.suptitle(title if title is not None else
                 f"{result.planner} {result.task} (seed {result.seed}): {result.status.value}, {seq}")
    return fig
