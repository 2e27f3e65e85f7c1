"""Drawing of the mode graph (like the thesis's figure 6.1), from graph data only."""

from __future__ import annotations

import math

__all__ = ["plot_mode_graph"]

# one grey per mode, darkest for the most constrained, in the model's order (its names)
_GREYS = ("#4d4d4d", "#7f7f7f", "#a6a6a6", "#cccccc", "#f2f2f2")


def plot_mode_graph(graph, path=None, ax=None):
    """Draw ``graph`` (from :func:`nonprehensile.model.graph.mode_graph`).

    Nodes show combination, mode and dimension; impact edges end in a black dot; the
    edge labels are the dimension changes.  Saves to ``path`` when given; returns the
    matplotlib figure.
    """
    import matplotlib

    from nonprehensile.model.constants import MODES

    shades = dict(zip(MODES, _GREYS))
    if ax is None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig = ax.figure if ax is not None else plt.figure(figsize=(9, 9))
    ax = ax or fig.add_subplot(111)
    # Layered like the thesis's figure 6.1: one row per control-state dimension, the most
    # constrained mode (grasp, 10) on top and free flight (15) at the bottom.
    levels: dict[int, list] = {}
    for n, a in graph.nodes(data=True):
        levels.setdefault(a["dim"], []).append(n)
    dims = sorted(levels)
    pos = {}
    for row, d in enumerate(dims):
        members = levels[d]
        for k, n in enumerate(members):
            x = 0.0 if len(members) == 1 else -1.0 + 2.0 * k / (len(members) - 1)
            pos[n] = (x, 1.0 - 2.0 * row / max(len(dims) - 1, 1))
    for s, t, a in graph.edges(data=True):
        (x0, y0), (x1, y1) = pos[s], pos[t]
        ax.annotate("", xy=(x1, y1), xytext=(x0, y0),
                    arrowprops=dict(arrowstyle="-|>", color="tab:red" if a.get("impact") else "0.45",
                                    lw=0.8, shrinkA=18, shrinkB=18,
                                    connectionstyle="arc3,rad=0.12"))
        fx, fy = x0 + 0.8 * (x1 - x0), y0 + 0.8 * (y1 - y0)
        if a.get("impact"):
            ax.plot([fx], [fy], "ko", ms=4)
        ax.text(fx, fy + 0.03, f"{a['ddim']:+d}", fontsize=7, ha="center")
    for n, a in graph.nodes(data=True):
        x, y = pos[n]
        ax.add_patch(plt.Circle((x, y), 0.13, color=shades.get(a["mode"], "white"), ec="k", zorder=3))
        col = "white" if a["mode"] in ("grasp", "slide") else "black"
        ax.text(x, y, f"{n}\n{a['mode']}\n{a['dim']}", ha="center", va="center", fontsize=7,
                zorder=4, color=col)
    ax.set_aspect("equal")
    ax.set_xlim(-1.3, 1.3)
    ax.set_ylim(-1.3, 1.3)
    ax.axis("off")
    ax.set_title("Mode graph: rows by control-state dimension; red = impact edges, labels = Δdim",
                 fontsize=9)
    if path is not None:
        fig.savefig(path, bbox_inches="tight")
    return fig
