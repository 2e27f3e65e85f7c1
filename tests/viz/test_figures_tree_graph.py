"""viz.tree (thesis figure 8.3) and viz.mode_graph (figure 6.1): properties of what is drawn."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from matplotlib.collections import LineCollection
from matplotlib.patches import FancyArrowPatch

from nonprehensile.model import mode_graph
from nonprehensile.planning.search.layout import PS_TH, PS_THD, PS_X, PS_XD, PS_Y, PS_YD
from nonprehensile.planning.registry import plan
from nonprehensile.planning.tasks.single_mode import load_task
from nonprehensile.viz.mode_graph import MODE_GRAPH_LAYOUT, plot_mode_graph
from nonprehensile.viz.tree import plot_tree


@pytest.fixture(scope="module")
def grasp_plan():
    return plan("grasp-8.2", seed=0)


def _patch(ax, gid):
    found = [p for p in ax.patches if p.get_gid() == gid]
    assert len(found) == 1, gid
    return found[0]


def _corners(rect):
    x, y = rect.get_xy()
    return np.array([[x, y], [x + rect.get_width(), y + rect.get_height()]])


def test_goal_boxes_are_the_goal_plus_minus_the_tolerance_in_every_panel(grasp_plan):
    fig = plot_tree(grasp_plan)
    goal, tol = grasp_plan.goal, grasp_plan.tolerance
    for ax, (i, j) in zip(fig.axes, ((PS_X, PS_Y), (PS_XD, PS_YD), (PS_TH, PS_THD))):
        want = np.array([[goal[i] - tol[i], goal[j] - tol[j]], [goal[i] + tol[i], goal[j] + tol[j]]])
        np.testing.assert_allclose(_corners(_patch(ax, "goal-box")), want, rtol=0, atol=1e-15)
    # the grasp-8.2 goal (-0.3, 0.1) +- 0.05 m, at rest +- 0.1 m/s
    np.testing.assert_allclose(_corners(_patch(fig.axes[0], "goal-box")), [[-0.35, 0.05], [-0.25, 0.15]])
    np.testing.assert_allclose(_corners(_patch(fig.axes[1], "goal-box")), [[-0.1, -0.1], [0.1, 0.1]])


def test_workspace_rectangles_are_the_tasks_state_bounds_and_in_view(grasp_plan):
    fig = plot_tree(grasp_plan)
    lo, hi = load_task("grasp-8.2").workspace.bounds()
    for ax, (i, j) in zip(fig.axes, ((PS_X, PS_Y), (PS_XD, PS_YD), (PS_TH, PS_THD))):
        c = _corners(_patch(ax, "workspace"))
        np.testing.assert_allclose(c, [[lo[i], lo[j]], [hi[i], hi[j]]])
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        assert x0 < c[0, 0] and c[1, 0] < x1 and y0 < c[0, 1] and c[1, 1] < y1
    np.testing.assert_allclose(_corners(_patch(fig.axes[0], "workspace")), [[-0.35, -0.15], [0.15, 0.35]])


def test_tree_edges_path_start_and_goal_are_the_results(grasp_plan):
    fig = plot_tree(grasp_plan)
    ax = fig.axes[0]
    (tree,) = [c for c in ax.collections if isinstance(c, LineCollection) and c.get_gid() == "tree"]
    segs = tree.get_segments()
    states, parent = grasp_plan.tree.states, grasp_plan.tree.parent
    assert len(segs) == states.shape[0] - 1
    k = 17  # edge k is node k + 1 from its parent
    np.testing.assert_array_equal(segs[k], [states[parent[k + 1], :2], states[k + 1, :2]])
    (path,) = [line for line in ax.get_lines() if line.get_gid() == "path"]
    np.testing.assert_array_equal(path.get_xdata(), grasp_plan.path.object_world[:, PS_X])
    (start,) = [line for line in ax.get_lines() if line.get_gid() == "start"]
    (goal,) = [line for line in ax.get_lines() if line.get_gid() == "goal"]
    assert (start.get_xdata()[0], start.get_ydata()[0]) == (0.0, 0.0)
    assert (goal.get_xdata()[0], goal.get_ydata()[0]) == (-0.3, 0.1)
    assert [a.get_xlabel() for a in fig.axes] == ["x (m), W", "ẋ (m/s), W", "θ (rad), W"]
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "goal ± tolerance" in labels and "workspace bounds" in labels
    # a cap on the edges is honoured and said
    capped = plot_tree(grasp_plan, max_edges=100, panels=("configuration",))
    (tree,) = [c for c in capped.axes[0].collections if c.get_gid() == "tree"]
    assert len(tree.get_segments()) == 100 and "first 100 of" in capped.get_suptitle()


def test_tree_plot_keeps_the_old_calls_and_refuses_bad_arguments(grasp_plan):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    try:
        assert plot_tree(grasp_plan, ax=ax) is fig and len(fig.axes) == 1
    finally:
        plt.close(fig)
    with pytest.raises(ValueError, match="^panels: unknown panel 'phase'"):
        plot_tree(grasp_plan, panels=("phase",))
    with pytest.raises(ValueError, match="^max_edges: "):
        plot_tree(grasp_plan, max_edges=-1)


def test_user_task_without_a_name_we_know_draws_no_workspace_and_says_so(grasp_plan):
    import dataclasses

    # the plan's own settings snapshot draws its workspace whatever its task's name
    fig = plot_tree(dataclasses.replace(grasp_plan, task="my-own-task"))
    assert [p for p in fig.axes[0].patches if p.get_gid() == "workspace"]
    assert "workspace unknown" not in fig.get_suptitle()
    # without one (a version-1 plan file) the name must be a built-in task's, or task= given
    mine = dataclasses.replace(grasp_plan, task="my-own-task", settings=None)
    fig = plot_tree(mine)
    assert not [p for p in fig.axes[0].patches if p.get_gid() == "workspace"]
    assert "workspace unknown" in fig.get_suptitle()
    fig = plot_tree(mine, task=load_task("grasp-8.2"))
    assert [p for p in fig.axes[0].patches if p.get_gid() == "workspace"]


# ------------------------------------------------------------------------------ mode graph
def _tip(vertices, centre):
    """The arrowhead's tip: the arrow's vertex nearest the head's node."""
    return vertices[np.argmin(np.hypot(*(vertices - np.asarray(centre)).T))]


@pytest.fixture(scope="module")
def graph_figure():
    g = mode_graph()
    return g, plot_mode_graph(g)


def test_one_arrowhead_per_edge(graph_figure):
    g, fig = graph_figure
    ax = fig.axes[0]
    arrows = [p for p in ax.patches if isinstance(p, FancyArrowPatch)]
    assert len(arrows) == g.number_of_edges() == 54
    assert {p.get_gid() for p in arrows} == {f"edge:{s}->{t}" for s, t in g.edges}
    ax_to_px = ax.transData.transform
    for p in arrows:  # every arrow has a head: the style '-|>'
        assert type(p.get_arrowstyle()).__name__ == "CurveFilledB"
        _, gid = p.get_gid().split(":")
        s, t = gid.split("->")
        # from circle to circle: the ends on the two nodes' circles, and bowed (its middle control
        # point off the straight line), so that a pair's two arrows do not overlap
        v = p.get_path().vertices  # tail, control point, then the shaft's end and the head
        np.testing.assert_allclose(np.hypot(*(v[0] - MODE_GRAPH_LAYOUT[s])), 0.62, atol=0.01)
        tip = _tip(v, MODE_GRAPH_LAYOUT[t])
        # (the head's tip stands back from the path's end by a line width: matplotlib's -|>)
        np.testing.assert_allclose(np.hypot(*(tip - MODE_GRAPH_LAYOUT[t])), 0.62, atol=0.03)
        chord = tip - v[0]
        w = v[1] - v[0]
        off = abs(chord[0] * w[1] - chord[1] * w[0]) / np.hypot(*chord)
        assert off > 0.05 * np.hypot(*chord)
    # the two arrows of a pair bow to opposite sides: their middles are apart
    mid = {p.get_gid(): p.get_path().vertices[1] for p in arrows}
    assert np.hypot(*(ax_to_px(mid["edge:FF->NN"]) - ax_to_px(mid["edge:NN->FF"]))) > 20


def test_every_edge_label_is_that_edges_ddim(graph_figure):
    g, fig = graph_figure
    texts = {t.get_gid(): t.get_text() for t in fig.axes[0].texts if str(t.get_gid()).startswith("ddim:")}
    assert len(texts) == g.number_of_edges()
    for s, t, a in g.edges(data=True):
        assert texts[f"ddim:{s}->{t}"].replace("−", "-") == f"{a['ddim']:+d}"
    assert texts["ddim:NN->FF"] == "−5" and texts["ddim:FF->NN"] == "+5"


def test_node_labels_do_not_overlap_and_show_mode_and_dimension(graph_figure):
    g, fig = graph_figure
    renderer = fig.canvas.get_renderer()
    labels = {t.get_gid()[len("label:"):]: t for t in fig.axes[0].texts if str(t.get_gid()).startswith("label:")}
    assert set(labels) == set(g.nodes) == set(MODE_GRAPH_LAYOUT)
    for n, t in labels.items():
        assert t.get_text().split("\n") == [n, g.nodes[n]["mode"], str(g.nodes[n]["dim"])]
    boxes = {n: t.get_window_extent(renderer) for n, t in labels.items()}
    for a, b in itertools.combinations(boxes, 2):
        assert not boxes[a].overlaps(boxes[b]), (a, b)


@pytest.mark.parametrize("highlight", [None, ("NN", "FF", "LL", "LN")])
def test_no_two_labels_overlap_at_all(highlight):
    # node labels and Δdim labels together, as drawn (the label boxes with their padding)
    fig = plot_mode_graph(mode_graph(), highlight=highlight)
    fig.draw_without_rendering()
    renderer = fig.canvas.get_renderer()
    boxes = [t.get_window_extent(renderer) for t in fig.axes[0].texts
             if str(t.get_gid()).startswith(("ddim:", "label:"))]
    assert len(boxes) == 54 + 10
    overlapping = [(i, j) for i, j in itertools.combinations(range(len(boxes)), 2) if boxes[i].overlaps(boxes[j])]
    assert overlapping == []


def test_edge_labels_sit_on_their_edges_outside_the_nodes(graph_figure):
    g, fig = graph_figure
    ax = fig.axes[0]
    centres = {n: ax.transData.transform(MODE_GRAPH_LAYOUT[n]) for n in g.nodes}
    radius = abs(ax.transData.transform((0.62, 0))[0] - ax.transData.transform((0, 0))[0])
    for t in ax.texts:
        if not str(t.get_gid()).startswith("ddim:"):
            continue
        c = ax.transData.transform(t.get_position())
        assert min(np.hypot(*(c - p)) for p in centres.values()) > radius, t.get_gid()
        # on its own arrow: on the arrow's quadratic Bézier
        s, e = t.get_gid()[5:].split("->")
        arrow = [p for p in ax.patches if p.get_gid() == f"edge:{s}->{e}"][0]
        v = arrow.get_path().vertices
        p0, ctrl, p2 = v[0], v[1], _tip(v, MODE_GRAPH_LAYOUT[e])
        u = np.linspace(0, 1, 2001)[:, None]
        curve = (1 - u) ** 2 * p0 + 2 * (1 - u) * u * ctrl + u ** 2 * p2
        assert np.min(np.hypot(*(curve - np.array(t.get_position())).T)) < 2e-2, t.get_gid()


def test_highlighted_sequence_is_bold_and_unknown_edges_are_refused():
    g = mode_graph()
    fig = plot_mode_graph(g, highlight=("FF", "FN"))
    ax = fig.axes[0]
    widths = {p.get_gid(): p.get_linewidth() for p in ax.patches if str(p.get_gid()).startswith("edge:")}
    assert widths["edge:FF->FN"] > 2 * max(w for e, w in widths.items() if e != "edge:FF->FN")
    with pytest.raises(ValueError, match="^highlight: the graph has no edge FF -> LN"):
        plot_mode_graph(g, highlight=("FF", "LN"))
    with pytest.raises(ValueError, match="^highlight: unknown combination 'XY'"):
        plot_mode_graph(g, highlight=("FF", "XY"))


def test_modes_command_highlights_a_sequence_and_names_the_option(tmp_path, capsys):
    from nonprehensile.cli import main

    out = tmp_path / "modes.png"
    assert main(["modes", "--plot", str(out), "--highlight", "FF,FN,NN"]) == 0
    assert out.read_bytes().startswith(b"\x89PNG")
    capsys.readouterr()
    assert main(["modes", "--plot", str(tmp_path / "x.png"), "--highlight", "FF,LN"]) == 2
    assert capsys.readouterr().err.strip() == "nonprehensile: error: --highlight: the graph has no edge FF -> LN"
    assert main(["modes", "--highlight", "FF,FN"]) == 2
    assert "--highlight: applies to the picture" in capsys.readouterr().err
    assert not (tmp_path / "x.png").exists()


def test_a_tree_of_20k_edges_is_thin_translucent_and_rasterized(grasp_plan):
    import dataclasses
    import io

    from nonprehensile.planning.palm.result import PlanTree

    n = 20_001
    rng = np.random.default_rng(0)
    parent = np.concatenate([[-1], rng.integers(0, np.arange(1, n))])  # each node's parent is older
    states = np.zeros((n, 6))
    step = rng.normal(scale=[0.004, 0.004, 0.01, 0.01, 0.01, 0.05], size=(n, 6))
    for k in range(1, n):  # short edges, as a planner's are
        states[k] = states[parent[k]] + step[k]
    big = dataclasses.replace(grasp_plan, tree=PlanTree(states, parent), samples=n)
    fig = plot_tree(big)
    for ax in fig.axes:
        (tree,) = [c for c in ax.collections if c.get_gid() == "tree"]
        assert len(tree.get_segments()) == n - 1
        assert tree.get_rasterized() and tree.get_alpha() <= 0.25 and tree.get_linewidth()[0] <= 0.5
    buf = io.BytesIO()
    fig.savefig(buf, format="svg")
    assert buf.tell() < 3_000_000  # the edges are one embedded image, not 60k vector paths
