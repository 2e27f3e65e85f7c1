"""The planning tree and its solution path, like the thesis's figure 8.3, from result data only.

:func:`plot_tree` draws a single-mode :class:`~nonprehensile.planning.plan.Plan`'s
tree (``keep_tree``, or a plan file holding one) in the task's planning frame (W for a grasp,
relative to the palm M for every other mode), side by side: the configuration tree (x, y),
the velocity tree (ẋ, ẏ) and, where asked, the angle (θ, θ̇).  Each panel has the goal box
(the goal ± the task's tolerance), the state-space bounds of the task's workspace, the start,
the goal and the node the path ends at, and the solution path on top of the tree.  The tree's
edges are one :class:`~matplotlib.collections.LineCollection` per panel (thin, translucent and
rasterized), so tens of thousands of edges stay readable and a vector file stays small.

The workspace is not part of a plan file: it is taken from ``task`` when given, else from the
built-in task the plan names; a plan of a user's task file without ``task`` has none drawn
(the figure says so).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from nonprehensile.planning.search.layout import PS_TH, PS_THD, PS_X, PS_XD, PS_Y, PS_YD

__all__ = ["plot_tree", "TREE_PANELS"]

#: the panels :func:`plot_tree` can draw: name -> (the two planning-state slots, axis labels)
TREE_PANELS = {
    "configuration": ((PS_X, PS_Y), ("x", "m"), ("y", "m")),
    "velocity": ((PS_XD, PS_YD), ("ẋ", "m/s"), ("ẏ", "m/s")),
    "angle": ((PS_TH, PS_THD), ("θ", "rad"), ("θ̇", "rad/s")),
}

_TREE, _PATH, _GOAL, _BOUNDS = "0.55", "tab:red", "tab:green", "0.15"


def _workspace(plan: Any, task: Any) -> tuple[np.ndarray, np.ndarray] | None:
    """(lo, hi) of the planning state (6,), from ``task``, the plan's settings snapshot or the
    built-in task the plan names."""
    mode = plan.segments[0].mode
    box = plan.settings.box(mode) if task is None and plan.settings is not None else None
    if box is not None:
        lo, hi = box.workspace.bounds()
        return np.asarray(lo, float), np.asarray(hi, float)
    if task is None and plan.task:
        from nonprehensile.planning.tasks.single_mode import builtin_task_names, load_task

        if plan.task in builtin_task_names():
            task = load_task(plan.task)
    if task is None:
        return None
    ws = task.workspace if hasattr(task, "workspace") else task.settings(mode).workspace
    lo, hi = ws.bounds()
    return np.asarray(lo, float), np.asarray(hi, float)


def _box(ax: Any, lo: tuple[float, float], hi: tuple[float, float], gid: str, **style: Any) -> Any:
    from matplotlib.patches import Rectangle

    rect = Rectangle((lo[0], lo[1]), hi[0] - lo[0], hi[1] - lo[1], **style)
    rect.set_gid(gid)  # tests and readers find the boxes by name
    ax.add_patch(rect)
    return rect


def _panel(ax: Any, name: str, diagnostics: Any, states: np.ndarray | None, parent: np.ndarray | None,
           path: np.ndarray, bounds: tuple[np.ndarray, np.ndarray] | None, frame: str) -> None:
    from matplotlib.collections import LineCollection

    (i, j), (xn, xu), (yn, yu) = TREE_PANELS[name]
    if states is not None and states.shape[0] > 1:
        child = np.arange(1, states.shape[0])
        seg = np.stack([states[parent[child]][:, [i, j]], states[child][:, [i, j]]], axis=1)
        # thinner and lighter as the tree grows: 50k edges read as a density, not a blot
        alpha = float(np.clip(30.0 / np.sqrt(child.size), 0.06, 0.6))
        lc = LineCollection(seg, colors=_TREE, linewidths=0.35, alpha=alpha, rasterized=True, zorder=1)
        lc.set_gid("tree")
        ax.add_collection(lc)
    goal, tol = np.asarray(diagnostics.goal, float), np.asarray(diagnostics.tolerance, float)
    _box(ax, (goal[i] - tol[i], goal[j] - tol[j]), (goal[i] + tol[i], goal[j] + tol[j]), "goal-box",
         facecolor=_GOAL, alpha=0.25, edgecolor=_GOAL, lw=1.2, zorder=2)
    if bounds is not None:
        lo, hi = bounds
        _box(ax, (lo[i], lo[j]), (hi[i], hi[j]), "workspace", fill=False, edgecolor=_BOUNDS, lw=1.0, ls="-",
             zorder=2)
    ax.plot(path[:, i], path[:, j], "-", color=_PATH, lw=1.8, zorder=4, gid="path")
    ax.plot(path[0, i], path[0, j], "o", color="k", ms=6, zorder=5, gid="start")
    ax.plot(path[-1, i], path[-1, j], "X", color=_PATH, mec="k", mew=0.6, ms=7, zorder=5, gid="end")
    ax.plot(goal[i], goal[j], "*", color=_GOAL, mec="k", mew=0.6, ms=13, zorder=5, gid="goal")
    ax.set_xlabel(f"{xn} ({xu}), {frame}")
    ax.set_ylabel(f"{yn} ({yu}), {frame}")
    ax.grid(alpha=0.25, lw=0.5)
    _limits(ax, (i, j), states, path, goal, tol, bounds)
    if xu == yu:
        ax.set_aspect("equal", adjustable="box")


def _limits(ax: Any, slots: tuple[int, int], states: np.ndarray | None, path: np.ndarray, goal: np.ndarray,
            tol: np.ndarray, bounds: tuple[np.ndarray, np.ndarray] | None) -> None:
    """Everything drawn in view: the tree, the path, the goal box and the bounds (finite ones)."""
    pts = [path[:, slots], (goal - tol)[None, list(slots)], (goal + tol)[None, list(slots)]]
    if states is not None:
        pts.append(states[:, slots])
    if bounds is not None:
        for b in bounds:
            pts.append(b[None, list(slots)])
    allp = np.vstack(pts)
    allp = allp[np.all(np.isfinite(allp), axis=1)]
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = 0.04 * np.maximum(hi - lo, 1e-6)
    ax.set_xlim(lo[0] - pad[0], hi[0] + pad[0])
    ax.set_ylim(lo[1] - pad[1], hi[1] + pad[1])


def _edges_drawn(states: np.ndarray | None) -> int:
    """How many tree edges a panel draws for these states (0 without a tree)."""
    return 0 if states is None else max(states.shape[0] - 1, 0)


def plot_tree(result: Any, ax: Any = None, max_edges: int = 200_000, *, task: Any = None,
              panels: tuple[str, ...] = ("configuration", "velocity", "angle")) -> Any:
    """Draw a single-mode plan's tree and path (thesis figure 8.3); return the figure.

    Parameters
    ----------
    result : Plan, or a single-mode planner's result
        A single-mode plan with its ``tree`` (``plan(..., keep_tree=True)``, or a plan file holding one); without
        one, the path, the boxes and the marks are drawn and the title says so.
    ax : matplotlib Axes, optional
        Draw only the configuration panel into this axes (of the caller's figure).
    max_edges : int
        Draw at most this many edges (the first ones, the tree's oldest: the root's side); 0
        draws the path, the boxes and the marks alone.
    task : Task, optional
        The plan's task, for its workspace (default the built-in task the plan names).
    panels : tuple of str
        Which of :data:`TREE_PANELS` to draw, left to right.

    Examples
    --------
    >>> from nonprehensile.planning.registry import plan
    >>> result = plan("grasp-8.2", seed=0)
    >>> fig = plot_tree(result)
    >>> [ax.get_xlabel() for ax in fig.axes]
    ['x (m), W', 'ẋ (m/s), W', 'θ (rad), W']
    >>> box = [p for p in fig.axes[0].patches if p.get_gid() == "goal-box"][0]
    >>> bool(np.allclose(box.get_xy(), result.goal[:2] - result.tolerance[:2]))
    True
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    for name in panels:
        if name not in TREE_PANELS:
            raise ValueError(f"panels: unknown panel {name!r} (known: {', '.join(TREE_PANELS)})")
    if isinstance(max_edges, bool) or not isinstance(max_edges, int) or max_edges < 0:
        raise ValueError(f"max_edges: must be an integer >= 0 (got {max_edges!r})")
    from nonprehensile.planning.plan import as_plan

    plan = as_plan(result)
    if plan.multi_mode or len(plan.segments) != 1:
        raise ValueError("result: expected a single-mode plan (a multi-mode plan: viz.hybrid_plan.plot_hybrid_plan)")
    seg, diag = plan.segments[0], plan.diagnostics
    tree = seg.tree
    states = parent = None
    if tree is not None and max_edges > 0:
        n = min(tree.states.shape[0], max_edges + 1)
        states, parent = np.asarray(tree.states[:n], float), np.asarray(tree.parent[:n])
    grasp = seg.mode == "grasp"
    path = np.asarray(seg.path.object_world if grasp else seg.path.object_palm, float)
    frame = "W" if grasp else "M"
    bounds = _workspace(plan, task)
    if ax is not None:
        fig, axes = ax.figure, [ax]
        panels = ("configuration",)
    else:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(5.2 * len(panels), 5.4), layout="constrained")
        axes = list(np.ravel(fig.subplots(1, len(panels), squeeze=False)))
    for a, name in zip(axes, panels):
        _panel(a, name, diag, states, parent, path, bounds, frame)
        a.set_title(f"{name} tree" if _edges_drawn(states) else f"{name}", fontsize=10)
    edges = _edges_drawn(states)
    handles = [Line2D([], [], color=_TREE, lw=0.8, label=f"tree ({edges:,} edges)")] if edges else []
    handles += [Line2D([], [], color=_PATH, lw=1.8, label=f"solution path ({seg.path.n_steps} steps)"),
               Line2D([], [], ls="", marker="o", color="k", label="start"),
               Line2D([], [], ls="", marker="*", color=_GOAL, mec="k", ms=11, label="goal"),
               Line2D([], [], ls="", marker="X", color=_PATH, mec="k", label="path's end"),
               Patch(facecolor=_GOAL, alpha=0.25, edgecolor=_GOAL, label="goal ± tolerance")]
    if bounds is not None:
        handles.append(Patch(fill=False, edgecolor=_BOUNDS, label="workspace bounds"))
    where = "in W" if grasp else "relative to the palm (M)"
    notes = []
    if bounds is None:
        notes.append("workspace unknown (a user's task: give task=)")
    if max_edges == 0:
        pass  # the path alone was asked for
    elif tree is None:
        notes.append("no tree in the result")
    elif tree.states.shape[0] - 1 > edges:
        notes.append(f"first {edges:,} of {tree.states.shape[0] - 1:,} edges")
    title = (f"{plan.planner} {plan.task or ''} (seed {plan.seed}): {plan.status.value}, "
             f"{diag.samples:,} nodes, goal distance {diag.goal_distance:.3f}; object {where}")
    if ax is None:
        fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), fontsize=8, frameon=False)
        fig.suptitle(title + ("\n" + "; ".join(notes) if notes else ""), fontsize=10)
    else:
        ax.legend(handles=handles, fontsize=7, loc="best")
        ax.set_title(title, fontsize=8)
    return fig
