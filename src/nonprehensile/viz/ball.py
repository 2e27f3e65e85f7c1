"""The state-space picture of the bouncing ball (thesis figure 2.4), drawn from a solution."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from nonprehensile.hybrid import HybridSolution  # noqa: E402

__all__ = ["plot_ball_state_space"]


def plot_ball_state_space(solution: HybridSolution, title: str = "Bouncing ball: state space") -> Figure:
    """x against ẋ: flight arcs as solid lines, impact jumps as dashed segments.

    The grey region x < 0 is infeasible; the impact set is {x = 0, ẋ < 0}; dynamic grasp is
    the point x = ẋ = 0.
    """
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    x, v, j = solution.x[:, 0], solution.x[:, 1], solution.j
    for k in np.unique(j):
        sel = j == k
        ax.plot(x[sel], v[sel], color="tab:blue", lw=1.5, label="flight" if k == 0 else None)
    for n, jp in enumerate(solution.jumps):
        if jp.target is None:
            continue
        before = np.flatnonzero(j == jp.j)[-1]
        after = np.flatnonzero(j == jp.j + 1)[0]
        ax.plot([x[before], x[after]], [v[before], v[after]], ls="--", color="tab:red", lw=1,
                label="impact jump" if n == 0 else None)
    vmax = float(np.max(np.abs(v))) if v.size else 1.0
    ax.axvspan(-0.05 * max(float(x.max()), 1e-3), 0.0, color="0.85", label="infeasible (x < 0)")
    ax.plot([0, 0], [-1.1 * vmax, 0], color="k", lw=2.5, label="impact set (x = 0, ẋ < 0)")
    ax.plot([0], [0], "go", ms=7, label="dynamic grasp (x = ẋ = 0)")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("ẋ (m/s)")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig
