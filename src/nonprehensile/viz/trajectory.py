"""Pictures of a palm–object trajectory, drawn from :class:`ModelTrajectory` data only."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from nonprehensile.model.dynamics import COMBINATIONS  # noqa: E402
from nonprehensile.model.geometry import corner_positions_world, object_pose_world, rotation  # noqa: E402
from nonprehensile.model.layout import TH_M, TH_O, X_M, Y_M, Y_O  # noqa: E402
from nonprehensile.viz.time_plots import _min_span  # noqa: E402

__all__ = ["plot_trajectory"]

_COLORS = dict(zip(COMBINATIONS, matplotlib.colormaps["tab10"].colors))


def _rect(cx: float, cy: float, phi: float, hl: float, hw: float) -> np.ndarray:
    pts = np.array([[-hl, -hw], [hl, -hw], [hl, hw], [-hl, hw], [-hl, -hw]])
    return pts @ rotation(phi).T + np.array([cx, cy])


def _outline(params, z) -> np.ndarray:
    # the object's shape in W, closed (its corners counterclockwise, the first again)
    pts = corner_positions_world(params, z)
    return np.vstack([pts, pts[:1]])


def plot_trajectory(traj, params, title: str = "", snapshots: int = 8) -> Figure:
    """Top: snapshots of palm and block in W (to scale, as wide as the figure). Bottom: θ_o and
    the object's height in M against time, coloured by contact combination, with the events
    marked."""
    # the snapshots' panel takes the height its scene needs at the figure's width (equal axes)
    x_all, y_all = [], []
    for z in traj.z:
        x_all += [z[X_M] - params.l_m, z[X_M] + params.l_m]
        y_all += [z[Y_M] - params.l_m, z[Y_M] + params.l_m]
        px, py, _ = object_pose_world(z)
        x_all.append(px)
        y_all.append(py)
    span_x = max(np.ptp(x_all), 1e-3)
    span_y = max(np.ptp(y_all), 1e-3)
    top = float(np.clip(10.0 * span_y / span_x, 1.4, 5.0))
    fig = Figure(figsize=(11, top + 3.8), layout="constrained")
    ax0, ax1 = fig.subplots(2, 1, height_ratios=[top, 3.8])
    idx = np.unique(np.linspace(0, len(traj.t) - 1, snapshots).astype(int))
    for n, k in enumerate(idx):
        z = traj.z[k]
        shade = 0.25 + 0.65 * (1 - n / max(len(idx) - 1, 1))
        palm = _rect(z[X_M], z[Y_M], z[TH_M], params.l_m, params.w_m)
        ax0.plot(palm[:, 0], palm[:, 1], color=str(shade), lw=1)
        obj = _outline(params, z)
        ax0.fill(obj[:, 0], obj[:, 1], color=_COLORS[traj.combinations[k]], alpha=0.35)
        ax0.plot(obj[:, 0], obj[:, 1], color=_COLORS[traj.combinations[k]], lw=1)
    ax0.set_aspect("equal", adjustable="datalim")
    ax0.set_xlabel("x (m), W")
    ax0.set_ylabel("y (m), W (up the incline)")
    ax0.set_title("snapshots (light = early)")
    t = traj.t
    for c in dict.fromkeys(traj.combinations):
        sel = np.array([cc == c for cc in traj.combinations])
        ax1.plot(t[sel], traj.z[sel, TH_O], ".", ms=3, color=_COLORS[c], label=f"{c}")
    ax1.set_xlabel("t (s)")
    ax1.set_ylabel("θ_o (rad)")
    ax2 = ax1.twinx()
    ax2.plot(t, traj.z[:, Y_O] - params.w_m, color="0.5", lw=0.8)
    ax2.set_ylabel("COM height above the palm (m)", color="0.5")
    # a constant series (a block at rest: θ_o at 1e-14) gets a fixed span, not autoscaled noise
    _min_span(ax1, traj.z[:, TH_O], "rad")
    _min_span(ax2, traj.z[:, Y_O] - params.w_m, "m")
    for ax in (ax1, ax2):
        ax.yaxis.get_major_formatter().set_useOffset(False)
    for e in traj.events:
        ax1.axvline(e.t, color="k", lw=0.5, ls=":" if not e.impact else "-")
    ax1.legend(fontsize=8, loc="best", title="combination")
    ax1.set_title("events: dotted = mode change, solid = impact")
    if title:
        fig.suptitle(title)
    return fig
