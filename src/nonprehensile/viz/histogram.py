"""Histogram of final positions of RRT vs RG-RRT (thesis fig. 8.2)."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["plot_comparison"]


def plot_comparison(comparison: Any) -> Any:
    """Histograms of the closest node's x and y for both planners; goal as dashed green."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for k, (ax, label) in enumerate(zip(axes, ("x [m]", "y [m]"))):
        for planner, colour in (("rrt", "tab:blue"), ("rg-rrt", "tab:orange")):
            v = np.array([r.final_xy[k] for r in comparison.of(planner)])
            if v.size:
                ax.hist(v, bins=30, alpha=0.6, color=colour, label=planner)
        ax.axvline(comparison.goal_xy[k], color="g", ls="--", label="goal")
        ax.set_xlabel(label)
        ax.set_ylabel("runs")
        ax.legend(fontsize=8)
    fig.suptitle(f"{comparison.task}: RRT vs RG-RRT after {comparison.max_samples} samples")
    return fig
