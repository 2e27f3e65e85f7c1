"""The mode graph (thesis chapter 6, figure 6.1), derived rather than typed in.

* Nodes: the ten combinations, with their mode and the dimension of their control-state
  set ``|C_i| = 15 - rank`` of the combination's equality constraints (gap and normal
  velocity of every contact corner, and the slip velocity of every fixed one), the rank
  computed from the constraints' Jacobian at a representative point of the stratum.
* Edges: from every guard of the source combination (:mod:`~nonprehensile.model.guards`)
  to each of its targets other than itself (a face change in flight, ``turn_over_X``, keeps
  NN), labelled with the guard names and kinds, whether the jump is an impact (jump map
  :func:`~nonprehensile.model.impacts.impact`), and the change of dimension
  ``Δdim = dim(target) - dim(source)``.
"""

from __future__ import annotations

import json
import math

import networkx as nx
import numpy as np

from .dynamics import COMBINATIONS, MODE_OF, _common
from .layout import CM_GAP_A, CM_VAX, CM_VAY
from .guards import guards
from .params import Params
from .state import CONTROL_STATE_DIM, STATE_DIM

__all__ = ["constraint_rows", "control_state_dimension", "mode_graph", "to_json_dict", "to_dot"]


def _representative_w(params, combination) -> np.ndarray:
    """A generic point of the combination's stratum (15-vector w = (z, u))."""
    p = params
    rng = np.random.default_rng(12345)
    zm = rng.uniform(-0.3, 0.3, 6)  # generic palm pose and velocity
    u = rng.uniform(-1.0, 1.0, 3)
    n = sum(c != "N" for c in combination)
    if n == 2:
        th = p.shape.rest_angle(0)
        y = p.w_m + p.shape.rest_height(0)
        xd = 0.0 if combination == "FF" else 0.2
        qd = (xd, 0.0, 0.0)
    elif n == 1:
        th = 0.3 if combination[0] != "N" else -0.3
        c = p.shape.face_corners(0)[0 if combination[0] != "N" else 1]
        rho = (math.cos(th) * c[0] - math.sin(th) * c[1], math.sin(th) * c[0] + math.cos(th) * c[1])
        y = p.w_m - rho[1]
        thd = 0.7
        vx_corner = 0.0 if "F" in combination else 0.2
        # corner velocity q̇ + θ̇ J ρ: zero normal, given slip
        qd = (vx_corner + thd * rho[1], -thd * rho[0], thd)
    else:
        th, y, qd = 0.2, p.w_m + 0.1, (0.1, 0.2, 0.3)
    z = np.concatenate([[0.01, y, th], qd, zm])
    return np.concatenate([z, u])


def constraint_rows(params, combination: str):
    """The equality constraints ``h(w) = 0`` of a combination, as a function of w (15,).

    Rows: for each contact corner its gap and normal relative velocity; for each fixed
    corner also its slip velocity.
    """

    def h(w):
        cm = _common(params, w[:STATE_DIM], w[STATE_DIM:], None)
        rows = []
        for i, letter in enumerate(combination):
            if letter == "N":
                continue
            rows += [cm[CM_GAP_A + i], cm[CM_VAY + 2 * i]]
            if letter == "F":
                rows.append(cm[CM_VAX + 2 * i])
        return np.array(rows)

    return h


def control_state_dimension(params, combination: str) -> int:
    """``15 - rank(∂h/∂w)`` at a representative point (central differences).

    Examples
    --------
    >>> from nonprehensile.model.params import Params
    >>> [control_state_dimension(Params(), c) for c in ("FF", "LL", "FN", "LN", "NN")]
    [10, 11, 12, 13, 15]
    """
    h = constraint_rows(params, combination)
    w0 = _representative_w(params, combination)
    base = h(w0)
    if base.size == 0:
        return CONTROL_STATE_DIM
    eps = 1e-6
    Jac = np.empty((base.size, CONTROL_STATE_DIM))
    for k in range(CONTROL_STATE_DIM):
        dw = np.zeros(CONTROL_STATE_DIM)
        dw[k] = eps
        Jac[:, k] = (h(w0 + dw) - h(w0 - dw)) / (2 * eps)
    sv = np.linalg.svd(Jac, compute_uv=False)
    rank = int(np.sum(sv > 1e-6 * max(1.0, sv[0])))
    return CONTROL_STATE_DIM - rank


def mode_graph(params: Params | None = None) -> nx.DiGraph:
    """Build the mode graph.

    Node attributes: ``mode``, ``dim``.  Edge attributes: ``guards`` (names), ``kinds``,
    ``impact`` (bool), ``ddim``.

    Examples
    --------
    >>> G = mode_graph()
    >>> G.nodes["FF"]["dim"], G.has_edge("FF", "FN"), G.edges["NN", "FN"]["impact"]
    (10, True, True)
    """
    params = params or Params()
    G = nx.DiGraph()
    for c in COMBINATIONS:
        G.add_node(c, mode=MODE_OF[c], dim=control_state_dimension(params, c))
    for c in COMBINATIONS:
        for g in guards(params, c):
            for t in g.targets:
                if t == c:  # a face change in flight (turn_over_X, NN -> NN) changes no combination
                    continue
                if G.has_edge(c, t):
                    e = G.edges[c, t]
                    e["guards"].append(g.name)
                    if g.kind not in e["kinds"]:
                        e["kinds"].append(g.kind)
                    e["impact"] = e["impact"] or g.impact
                else:
                    G.add_edge(c, t, guards=[g.name], kinds=[g.kind], impact=g.impact,
                               ddim=G.nodes[t]["dim"] - G.nodes[c]["dim"])
    return G


def to_json_dict(graph: nx.DiGraph) -> dict:
    """A JSON-serialisable description ``{"nodes": [...], "edges": [...]}``."""
    d = {
        "nodes": [{"id": n, **{k: v for k, v in a.items()}} for n, a in graph.nodes(data=True)],
        "edges": [{"source": s, "target": t, "guards": list(a["guards"]), "kinds": list(a["kinds"]),
                   "impact": bool(a["impact"]), "ddim": int(a["ddim"])}
                  for s, t, a in graph.edges(data=True)],
    }
    json.dumps(d)  # fail here, not in the caller, if something is not serialisable
    return d


def to_dot(graph: nx.DiGraph) -> str:
    """Graphviz DOT text (no graphviz dependency).  Impact edges end in a filled dot."""
    lines = ["digraph mode_graph {", "  rankdir=LR;", "  node [shape=circle];"]
    for n, a in graph.nodes(data=True):
        lines.append(f'  "{n}" [label="{n}\\n{a["mode"]}\\n{a["dim"]}"];')
    for s, t, a in graph.edges(data=True):
        head = "dot" if a["impact"] else "normal"
        lines.append(f'  "{s}" -> "{t}" [label="{a["ddim"]:+d}", arrowhead={head}, '
                     f'tooltip="{",".join(a["kinds"])}"];')
    lines.append("}")
    return "\n".join(lines) + "\n"
