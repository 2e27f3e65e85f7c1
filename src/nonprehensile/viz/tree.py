"""Plot of a planning tree and its path in the (x, y) plane (thesis fig. 8.3)."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["plot_tree"]


def plot_tree(result: Any, ax: Any = None, max_edges: int = 200_000) -> Any:
    """Draw ``result.tree`` (edges, grey) and ``result.path`` (red); return the figure."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    if ax is None:
        fig, ax = plt.subplots(figsize=(6, 5))
    else:
        fig = ax.figure
    tree = result.tree
    if tree is not None and tree.states.shape[0] > 1:
        child = np.arange(1, min(tree.states.shape[0], max_edges + 1))
        seg = np.stack([tree.states[tree.parent[child], :2], tree.states[child, :2]], axis=1)
        ax.add_collection(LineCollection(seg, colors="0.6", linewidths=0.4))
    p = result.path.object_world if result.mode == "grasp" else result.path.object_palm
    ax.plot(p[:, 0], p[:, 1], "r-", lw=1.5, label="path")
    ax.plot(p[0, 0], p[0, 1], "ko", label="start")
    ax.plot(result.goal[0], result.goal[1], "g*", ms=12, label="goal")
    frame = "W" if result.mode == "grasp" else "M"
    ax.set_xlabel(f"x [m] ({frame})")
    ax.set_ylabel(f"y [m] ({frame})")
    ax.set_title(f"{result.planner} {result.task or ''}: {result.samples} nodes, {result.status.value}")
    ax.autoscale()
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="best", fontsize=8)
    return fig
