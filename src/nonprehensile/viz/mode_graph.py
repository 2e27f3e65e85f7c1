"""Drawing of the mode graph (like the thesis's figure 6.1), from graph data only.

The ten combinations are nodes at fixed, hand-chosen places: one row per mode, from the most
constrained (grasp, dimension 10) at the top to free flight (15) at the bottom, the combinations
with corner A in contact on the left and those with corner B on the right.  Each node shows
its combination, its mode and the dimension of its control-state set; each edge is an arrow
(a :class:`~matplotlib.patches.FancyArrowPatch` along a bowed quadratic Bézier from circle to
circle, matplotlib's ``arc3`` curve, so that the two directions of a pair do not overlap) labelled near its head with the edge's own ``ddim``
(the change of dimension); impact edges are red.  A plan's mode sequence can be highlighted.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["plot_mode_graph", "MODE_GRAPH_LAYOUT"]

#: Node places (data units): rows by mode, corner A's combinations left, corner B's right.
MODE_GRAPH_LAYOUT = {
    "FF": (0.0, 4.4),
    "LL": (-2.9, 3.0), "RR": (2.9, 3.0),
    "FN": (-5.4, 1.4), "NF": (5.4, 1.4),
    "LN": (-6.0, -0.9), "RN": (-2.3, -0.9), "NL": (2.3, -0.9), "NR": (6.0, -0.9),
    "NN": (0.0, -3.0),
}

_RADIUS = 0.62
_RAD = 0.14  # the bow of every edge: a pair's two arrows bow to opposite sides


def _bezier(p0: np.ndarray, p2: np.ndarray, rad: float, t: np.ndarray) -> np.ndarray:
    """Points at ``t`` of matplotlib's ``arc3`` curve from p0 to p2 (with an equal aspect its
    control point in data units is the one it computes on the screen)."""
    mid = 0.5 * (p0 + p2)
    d = p2 - p0
    c = mid + rad * np.array([d[1], -d[0]])
    t = np.asarray(t, float)[:, None]
    return (1 - t) ** 2 * p0 + 2 * (1 - t) * t * c + t ** 2 * p2


def _sub_curve(p0: np.ndarray, p2: np.ndarray, ta: float, tb: float) -> np.ndarray:
    """The three control points of the arc3 curve's piece between ``ta`` and ``tb`` (blossoming)."""
    mid = 0.5 * (p0 + p2)
    d = p2 - p0
    c = mid + _RAD * np.array([d[1], -d[0]])

    def blossom(a: float, b: float) -> np.ndarray:
        return (1 - a) * (1 - b) * p0 + ((1 - a) * b + a * (1 - b)) * c + a * b * p2

    return np.array([blossom(ta, ta), blossom(ta, tb), blossom(tb, tb)])


def _visible(p0: np.ndarray, p2: np.ndarray) -> tuple[float, float]:
    """The curve's parameters where it leaves the tail's circle and enters the head's (bisection:
    the distance from an end grows along the curve near that end)."""

    def crossing(centre: np.ndarray, inside: float, outside: float) -> float:
        for _ in range(50):
            mid = 0.5 * (inside + outside)
            if np.hypot(*(_bezier(p0, p2, _RAD, [mid])[0] - centre)) < _RADIUS:
                inside = mid
            else:
                outside = mid
        return 0.5 * (inside + outside)

    return crossing(p0, 0.0, 0.5), crossing(p2, 1.0, 0.5)


def _place_labels(fig: Any, ax: Any, labels: list, pos: dict) -> None:
    """Slide each Δdim label along its own edge (near the head first) to the first place where
    it overlaps no label placed before it and no node; the least-overlapping place otherwise."""
    if not hasattr(fig.canvas, "get_renderer"):
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        FigureCanvasAgg(fig)
    fig.draw_without_rendering()  # the layout, so that display sizes are final
    renderer = fig.canvas.get_renderer()
    to_disp = ax.transData.transform
    r_disp = abs(to_disp((_RADIUS, 0.0))[0] - to_disp((0.0, 0.0))[0])
    centres = np.array([to_disp(p) for p in pos.values()])
    placed: list[Any] = []

    def overlap(bb: Any) -> float:
        cost = 0.0
        for other in placed:
            w = min(bb.x1, other.x1) - max(bb.x0, other.x0)
            h = min(bb.y1, other.y1) - max(bb.y0, other.y0)
            if w > 0 and h > 0:
                cost += w * h
        # a node: the distance from its centre to the box, inside the circle
        dx = np.maximum(np.maximum(bb.x0 - centres[:, 0], 0.0), centres[:, 0] - bb.x1)
        dy = np.maximum(np.maximum(bb.y0 - centres[:, 1], 0.0), centres[:, 1] - bb.y1)
        inside = np.maximum(r_disp + 2.0 - np.hypot(dx, dy), 0.0)
        return cost + float(np.sum(inside * bb.height * 4.0))

    for text, p0, p2 in labels:
        ta, tb = _visible(p0, p2)
        best = None
        for f in (0.75, 0.65, 0.85, 0.55, 0.45, 0.92, 0.35, 0.25):
            xy = _bezier(p0, p2, _RAD, [ta + f * (tb - ta)])[0]
            text.set_position((float(xy[0]), float(xy[1])))
            bb = text.get_window_extent(renderer).expanded(1.08, 1.15)
            cost = overlap(bb)
            if best is None or cost < best[0]:
                best = (cost, (float(xy[0]), float(xy[1])), bb)
            if cost == 0.0:
                break
        text.set_position(best[1])
        placed.append(best[2])


def _pairs(sequence: Any, graph: Any) -> set[tuple[str, str]]:
    if sequence is None:
        return set()
    seq = [str(c) for c in sequence]
    for c in seq:
        if c not in graph.nodes:
            raise ValueError(f"highlight: unknown combination {c!r} (known: {', '.join(graph.nodes)})")
    pairs = set(zip(seq[:-1], seq[1:]))
    for s, t in pairs:
        if not graph.has_edge(s, t):
            raise ValueError(f"highlight: the graph has no edge {s} -> {t}")
    return pairs


def plot_mode_graph(graph: Any, path: Any = None, ax: Any = None, *, highlight: Any = None,
                    title: str | None = None) -> Any:
    """Draw ``graph`` (from :func:`nonprehensile.model.graph.mode_graph`); return the figure.

    Parameters
    ----------
    graph : networkx.DiGraph
        Nodes with ``mode`` and ``dim``, edges with ``ddim`` and ``impact``.
    path : str or Path, optional
        Save the figure there too.
    ax : matplotlib Axes, optional
        Draw into this axes (of the caller's figure).
    highlight : sequence of str, optional
        A mode sequence (e.g. a plan's ``("FF", "FN")``): its nodes and edges are drawn bold.

    Examples
    --------
    >>> from nonprehensile.model import mode_graph
    >>> g = mode_graph()
    >>> fig = plot_mode_graph(g, highlight=("FF", "FN"))
    >>> ax = fig.axes[0]
    >>> arrows = [p for p in ax.patches if str(p.get_gid()).startswith("edge:")]
    >>> len(arrows) == g.number_of_edges()
    True
    >>> [t.get_text() for t in ax.texts if t.get_gid() == "ddim:NN->FF"]
    ['−5']
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle, FancyArrowPatch, Patch
    from matplotlib.path import Path

    from nonprehensile.viz.hybrid_plan import MODE_COLORS

    missing = [n for n in graph.nodes if n not in MODE_GRAPH_LAYOUT]
    if missing:
        raise ValueError(f"graph: no place for node {missing[0]!r} (nodes: {', '.join(MODE_GRAPH_LAYOUT)})")
    bold = _pairs(highlight, graph)
    on_path = {c for pair in bold for c in pair} | (set(highlight or ()) if highlight is not None else set())
    if ax is None:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(12.5, 8.6), layout="constrained")
        ax = fig.add_subplot(111)
    else:
        fig = ax.figure
    pos = {n: np.array(MODE_GRAPH_LAYOUT[n], float) for n in graph.nodes}
    for n, a in graph.nodes(data=True):
        c = Circle(tuple(pos[n]), _RADIUS, facecolor=MODE_COLORS.get(a["mode"], "white"), alpha=None,
                   edgecolor="k", lw=2.6 if n in on_path else 1.0, zorder=3)
        c.set_facecolor(matplotlib.colors.to_rgba(MODE_COLORS.get(a["mode"], "white"), 0.28))
        c.set_gid(f"node:{n}")
        ax.add_patch(c)
    labels: list = []
    for s, t, a in graph.edges(data=True):
        on = (s, t) in bold
        colour = "tab:blue" if on else ("tab:red" if a.get("impact") else "0.35")
        # the visible part of the bowed curve, from circle to circle, as its own quadratic Bézier
        # (clipped here once rather than by matplotlib at every draw)
        ta, tb = _visible(pos[s], pos[t])
        arrow = FancyArrowPatch(path=Path(_sub_curve(pos[s], pos[t], ta, tb), [Path.MOVETO, Path.CURVE3, Path.CURVE3]),
                                arrowstyle="-|>", mutation_scale=11, color=colour, lw=2.4 if on else 0.8,
                                alpha=1.0 if on or not bold else 0.75, zorder=4 if on else 2, shrinkA=0, shrinkB=0)
        arrow.set_gid(f"edge:{s}->{t}")
        ax.add_patch(arrow)
        ddim = int(a["ddim"])
        label = f"{ddim:+d}".replace("-", "−")  # a true minus sign
        text = ax.text(0.0, 0.0, label, ha="center", va="center", fontsize=7.5, color=colour, zorder=5,
                       fontweight="bold" if on else "normal", gid=f"ddim:{s}->{t}",
                       bbox=dict(boxstyle="round,pad=0.12", fc="white", ec="none", alpha=0.85))
        labels.append((on, text, pos[s], pos[t]))
    for n, a in graph.nodes(data=True):
        x, y = pos[n]
        ax.text(x, y, f"{n}\n{a['mode']}\n{a['dim']}", ha="center", va="center", fontsize=9, zorder=6,
                linespacing=1.15, fontweight="bold" if n in on_path else "normal", gid=f"label:{n}")
    xs = np.array([p[0] for p in pos.values()])
    ys = np.array([p[1] for p in pos.values()])
    ax.set_xlim(xs.min() - 1.1, xs.max() + 1.1)
    ax.set_ylim(ys.min() - 1.0, ys.max() + 0.9)
    ax.set_aspect("equal")
    ax.axis("off")
    # the highlighted sequence's labels get the first choice of place
    _place_labels(fig, ax, [(tx, p0, p2) for on, tx, p0, p2 in sorted(labels, key=lambda r: not r[0])], pos)
    modes = list(dict.fromkeys(a["mode"] for _, a in graph.nodes(data=True)))
    handles = [Patch(facecolor=matplotlib.colors.to_rgba(MODE_COLORS.get(m, "white"), 0.28), edgecolor="k",
                     label=m) for m in modes]
    handles += [Line2D([], [], color="0.35", lw=0.9, marker=">", ms=5, label="jump (flow continues)"),
                Line2D([], [], color="tab:red", lw=0.9, marker=">", ms=5, label="jump with an impact")]
    if bold:
        handles.append(Line2D([], [], color="tab:blue", lw=2.4, marker=">", label="highlighted sequence"))
    ax.legend(handles=handles, loc="lower left", fontsize=8, frameon=False, ncol=1)
    sub = "" if highlight is None else f"; highlighted: {' → '.join(highlight)}"
    ax.set_title(title if title is not None else
                 "Mode graph: nodes show combination, mode and control-state dimension; "
                 f"edge labels are Δdim (target − source){sub}", fontsize=10)
    if path is not None:
        fig.savefig(path, bbox_inches="tight")
    return fig
