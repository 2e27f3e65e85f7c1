import json
import re

import networkx as nx

from nonprehensile.model import COMBINATIONS, control_state_dimension, mode_graph, to_dot, to_json_dict


def test_dimensions():
    G = mode_graph()
    by_mode = {}
    for n, a in G.nodes(data=True):
        by_mode.setdefault(a["mode"], set()).add(a["dim"])
    assert by_mode == {"grasp": {10}, "slide": {11}, "roll": {12}, "slide-roll": {13}, "free-flight": {15}}
    assert control_state_dimension(__import__("nonprehensile.model", fromlist=["Params"]).Params(), "FF") == 10


def test_every_contact_mode_reaches_flight_and_flight_reaches_contacts():
    G = mode_graph()
    assert set(G.nodes) == set(COMBINATIONS)
    for c in COMBINATIONS:
        if c != "NN":
            assert G.has_edge(c, "NN"), c
    assert {"FN", "NF", "LN", "NL", "RN", "NR", "FF"} <= set(G.successors("NN"))
    assert nx.is_strongly_connected(G)


def test_edges_are_labelled():
    G = mode_graph()
    for s, t, a in G.edges(data=True):
        assert a["ddim"] == G.nodes[t]["dim"] - G.nodes[s]["dim"]
        assert a["impact"] == any(k in ("impact", "flip") for k in a["kinds"])
    assert all(a["impact"] for _, _, a in G.out_edges("NN", data=True))
    assert not G.edges["FF", "NN"]["impact"] and G.edges["FF", "NN"]["ddim"] == 5
    assert G.edges["FN", "FF"]["impact"]
    assert G.edges["FF", "LL"]["kinds"] == ["slip"] and G.edges["LL", "FF"]["kinds"] == ["stick"]
    assert not G.has_edge("LL", "RR")  # slip direction does not reverse without passing stick


def test_exports(tmp_path):
    G = mode_graph()
    d = to_json_dict(G)
    assert len(d["nodes"]) == 10 and len(d["edges"]) == G.number_of_edges()
    json.loads(json.dumps(d))
    dot = to_dot(G)
    assert dot.startswith("digraph") and dot.rstrip().endswith("}")
    assert dot.count("{") == dot.count("}")
    edges = re.findall(r'^\s*"(\w\w)" -> "(\w\w)"', dot, flags=re.M)
    assert set(edges) == set(G.edges)
    assert "arrowhead=dot" in dot
    from nonprehensile.viz.mode_graph import plot_mode_graph
    out = tmp_path / "g.png"
    plot_mode_graph(G, out)
    assert out.stat().st_size > 1000


def test_importing_the_model_loads_the_graph_and_heavy_libraries_only_on_use():
    # the mode graph's networkx (and the plotting / integration / MuJoCo libraries) are
    # not paid for by `import nonprehensile.model`; the graph's names load on first use
    import subprocess
    import sys

    heavy = ("networkx", "matplotlib", "scipy.integrate", "mujoco", "nonprehensile.model.graph")
    probe = ("import sys, json\nimport nonprehensile.model as m\n"
             f"before = [x for x in {heavy!r} if x in sys.modules]\n"
             "from nonprehensile.model import mode_graph\n"
             "print(json.dumps([before, 'networkx' in sys.modules, "
             "m.mode_graph is mode_graph, set(m.__all__) <= set(dir(m))]))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert json.loads(out.stdout.strip().splitlines()[-1]) == [[], True, True, True]
