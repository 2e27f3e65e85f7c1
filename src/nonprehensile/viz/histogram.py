"""Histogram of final positions of RRT vs RG-RRT (thesis fig. 8.2)."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["plot_comparison"]

#: colours of the planners, in the order their runs first appear (RRT, then RG-RRT in §8.1)
_COLOURS = ("tab:blue", "tab:orange", "tab:purple", "tab:brown", "tab:pink", "tab:olive")


def plot_comparison(comparison: Any, bins: int = 30) -> Any:
    """Histograms of the closest node's x and y (the task's planning frame: W for a grasp) for
    both planners over the same bins, each planner's median as a thin line of its colour, the
    goal as a dashed green line.

    Parameters
    ----------
    comparison : ComparisonResult
        From :mod:`nonprehensile.experiments.rrt_vs_rgrrt` (``runs``, ``goal_xy``, ``task``).
    bins : int
        Bins over the range both planners' values span.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from nonprehensile.experiments.rrt_vs_rgrrt import ComparisonResult, RunRecord
    >>> runs = tuple(RunRecord(p, s, False, 100, 0.1, 0.2, (-0.2 + 0.01 * s, 0.05 * s))
    ...              for p in ("rrt", "rg-rrt") for s in range(4))
    >>> fig = plot_comparison(ComparisonResult("grasp-8.1", 100, runs, goal_xy=(-0.2, 0.1)))
    >>> [ax.get_xlabel() for ax in fig.axes]
    ['x of the closest node (m)', 'y of the closest node (m)']
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator

    if isinstance(bins, bool) or not isinstance(bins, int) or bins < 1:
        raise ValueError(f"bins: must be an integer >= 1 (got {bins!r})")
    fig = Figure(figsize=(10, 4.2), layout="constrained")
    axes = fig.subplots(1, 2)
    planners = list(dict.fromkeys(r.planner for r in comparison.runs))  # the study's, in its order
    colours = {p: _COLOURS[i % len(_COLOURS)] for i, p in enumerate(planners)}
    for k, (ax, name) in enumerate(zip(axes, ("x", "y"))):
        values = {p: np.array([r.final_xy[k] for r in comparison.of(p)], float) for p in planners}
        every = np.concatenate([v for v in values.values()] + [np.array([comparison.goal_xy[k]])])
        lo, hi = float(every.min()), float(every.max())
        edges = np.linspace(lo, hi if hi > lo else lo + 1e-3, bins + 1)  # the same bins for both
        for planner, colour in colours.items():
            v = values[planner]
            if v.size:
                ax.hist(v, bins=edges, alpha=0.55, color=colour, label=f"{planner} ({v.size} runs)")
                ax.axvline(float(np.median(v)), color=colour, lw=1.2)
        ax.axvline(comparison.goal_xy[k], color="g", ls="--", lw=1.5, label="goal")
        ax.set_xlabel(f"{name} of the closest node (m)")
        ax.set_ylabel("runs")
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))  # counts
        ax.grid(alpha=0.25, lw=0.5)
        ax.legend(fontsize=8)
    fig.suptitle(f"{comparison.task}: RRT vs RG-RRT after {comparison.max_samples:,} samples "
                 "(the closest node in the planning frame; thin lines: medians)", fontsize=10)
    return fig
