"""The sequence planner (planning/hybrid/sequences.py): order, the visit limit, completeness against
brute-force enumeration, failure feedback, immutable results, one-line errors."""

from __future__ import annotations

import dataclasses
import itertools
import json
import re
from collections import Counter
from fractions import Fraction
from pathlib import Path

import networkx as nx
import pytest

from nonprehensile.model import mode_graph
from nonprehensile.planning.hybrid.sequences import (
    DEFAULT_MODE_WEIGHTS,
    ModeSequence,
    SequenceConfig,
    SequencePlanner,
)

GRAPH = mode_graph()


def take(search, n):
    return list(itertools.islice(search, n))


def brute_force(graph, starts, goals, weights, max_visits):
    """Every walk start -> goal entering each mode at most max_visits times, by depth-first
    enumeration, sorted by (cost, jumps, names) with the cost written out independently."""
    found = []

    def cost(seq):
        total = sum(Fraction(weights[graph.nodes[c]["mode"]]) for c in seq)
        return total + sum(abs(graph.nodes[b]["dim"] - graph.nodes[a]["dim"]) for a, b in zip(seq, seq[1:]))

    def walk(seq):
        if seq[-1] in goals:
            found.append((cost(seq), len(seq) - 1, seq))
        for b in graph.successors(seq[-1]):
            mode = graph.nodes[b]["mode"]
            if sum(graph.nodes[c]["mode"] == mode for c in seq) < max_visits:
                walk(seq + (b,))

    for s in starts:
        walk((s,))
    return [seq for _, _, seq in sorted(found)]


# ---------------------------------------------------------------- order and the visit limit

def test_grasp_to_roll_comes_first_and_costs_never_decrease():
    got = take(SequencePlanner().sequences("FF", "FN"), 30)
    assert got[0].combinations == ("FF", "FN") and got[0].modes == ("grasp", "roll")
    assert got[0].cost == 2.0 and got[0].jumps == 1  # |Δdim| = 2: corner B's two constraints
    keys = [(s.cost, s.jumps, s.combinations) for s in got]
    assert keys == sorted(keys)
    for s in got:
        assert max(Counter(s.modes).values()) <= 2
        assert s.combinations[0] == "FF" and s.combinations[-1] == "FN"


def test_fifty_to_free_flight_in_cost_order_without_duplicates():
    got = take(SequencePlanner().sequences("FF", "NN"), 50)
    assert len(got) == 50
    assert len({s.combinations for s in got}) == 50
    assert [s.cost for s in got] == sorted(s.cost for s in got)
    assert all(max(Counter(s.modes).values()) <= 2 for s in got)
    assert all(GRAPH.has_edge(a, b) for s in got for a, b in s.edge_pairs)


def test_slide_is_penalised_but_reachable():
    seqs = take(SequencePlanner().sequences("FF", "NN"), 5)
    # FF -> LL -> NN switches 1 + 4 constraints, like FF -> NN, but pays the slide weight
    assert [str(s) for s in seqs] == ["FF -> NN", "FF -> FN -> NN", "FF -> NF -> NN", "FF -> LL -> NN",
                                      "FF -> RR -> NN"]
    plain = take(SequencePlanner(SequenceConfig(mode_weights={"slide": 0})).sequences("FF", "NN"), 3)
    assert str(plain[1]) == "FF -> FN -> NN" and plain[1].cost == plain[0].cost == 5.0
    assert any(str(s) == "FF -> LL -> NN" and s.cost == 5.0 for s in take(
        SequencePlanner(SequenceConfig(mode_weights={"slide": 0})).sequences("FF", "NN"), 6))


def test_start_and_goal_sets_and_mode_names():
    got = take(SequencePlanner().sequences("grasp", "roll"), 2)
    assert [s.combinations for s in got] == [("FF", "FN"), ("FF", "NF")]  # a tie, broken by name
    both = take(SequencePlanner().sequences(["FN", "NF"], "FF"), 2)
    assert {s.combinations for s in both} == {("FN", "FF"), ("NF", "FF")}
    assert next(SequencePlanner().sequences("FF", ["FF", "NN"])).combinations == ("FF",)  # no jump


def test_max_visits_is_respected():
    for limit in (1, 3):
        got = take(SequencePlanner(SequenceConfig(max_visits=limit)).sequences("FF", "FF"), 200)
        assert max(max(Counter(s.modes).values()) for s in got) <= limit
    assert [s.combinations for s in SequencePlanner(SequenceConfig(max_visits=1)).sequences("FF", "FF")] \
        == [("FF",)]


def test_the_order_is_deterministic():
    a = [s.to_json_dict() for s in take(SequencePlanner().sequences("NN", "grasp"), 40)]
    b = [s.to_json_dict() for s in take(SequencePlanner().sequences("NN", "grasp"), 40)]
    assert a == b


# ---------------------------------------------------------------- completeness

SMALL = GRAPH.subgraph(["FF", "LL", "FN", "LN", "NN"]).copy()


@pytest.mark.parametrize(("graph", "starts", "goals", "weights", "limit"), [
    (SMALL, ["FF"], ["NN", "FN"], DEFAULT_MODE_WEIGHTS, 1),
    (SMALL, ["FF"], ["NN", "FN"], DEFAULT_MODE_WEIGHTS, 2),
    (SMALL, ["FF", "LL"], ["FF"], {"slide": 0.1, "slide-roll": 0.2, "roll": 0.3}, 2),  # exact ties
    (GRAPH.subgraph(["FF", "FN", "NN"]).copy(), ["NN"], ["FF", "NN"], DEFAULT_MODE_WEIGHTS, 3),
    (GRAPH, ["FF"], ["NN"], DEFAULT_MODE_WEIGHTS, 1),
])
def test_complete_and_in_order_against_brute_force(graph, starts, goals, weights, limit):
    config = SequenceConfig(mode_weights=weights, max_visits=limit)
    full = {**DEFAULT_MODE_WEIGHTS, **weights}
    got = [s.combinations for s in SequencePlanner(config, graph=graph).sequences(starts, goals)]
    expected = brute_force(graph, starts, set(goals), full, limit)
    assert len(expected) > 10
    assert got == expected


def test_feedback_keeps_the_enumeration_complete_without_repeats():
    planner = SequencePlanner(graph=SMALL)
    search = planner.sequences("FF", ["NN", "FN"])
    got = []
    for i, s in enumerate(search):
        got.append(s.combinations)
        if i % 7 == 0:  # fail the segments of some sequences, credit others
            planner.report_failure(edge=s.edge_pairs[-1])
        elif i % 11 == 0:
            planner.report_success(edge=s.edge_pairs[0])
        if i % 13 == 0:
            planner.report_failure(node=s.combinations[-1])
    assert len(got) == len(set(got))
    assert set(got) == set(brute_force(SMALL, ["FF"], {"NN", "FN"}, DEFAULT_MODE_WEIGHTS, 2))


def test_an_unreachable_goal_ends_the_enumeration():
    g = nx.DiGraph()
    g.add_node("FF", mode="grasp", dim=10)
    g.add_node("FN", mode="roll", dim=12)
    g.add_node("NN", mode="free-flight", dim=15)
    g.add_edge("FF", "FN")
    g.add_edge("NN", "FF")
    assert list(SequencePlanner(graph=g).sequences("FF", "NN")) == []
    assert [s.combinations for s in SequencePlanner(graph=g).sequences("NN", "FN")] == [("NN", "FF", "FN")]


# ---------------------------------------------------------------- feedback

def test_a_failed_edge_is_avoided_by_the_next_sequences():
    planner = SequencePlanner()
    search = planner.sequences("FF", "FN")
    first = next(search)
    assert first.edge_pairs == (("FF", "FN"),)
    planner.report_failure(edge=("FF", "FN"))  # the grasp -> roll segment failed
    after = take(search, 4)
    assert all(("FF", "FN") not in s.edge_pairs for s in after)
    assert [str(s) for s in after] == ["FF -> NN -> FN", "FF -> LL -> LN -> FN", "FF -> NF -> NN -> FN",
                                       "FF -> RR -> RN -> FN"]
    assert planner.penalties() == {"nodes": {}, "edges": {("FF", "FN"): 4.0}}
    # still there, at a higher price: the enumeration stays complete
    later = next(s for s in search if ("FF", "FN") in s.edge_pairs)
    assert later.penalty == 4.0 and later.cost == planner.cost(later.combinations)


def test_feedback_shortens_the_search_for_a_working_sequence():
    """A stand-in for the lower level: the segment across FF -> FN never succeeds."""

    def tried_until_success(feedback):
        planner = SequencePlanner()
        for tried, seq in enumerate(planner.sequences("FF", "FN"), 1):
            bad = [e for e in seq.edge_pairs if e == ("FF", "FN")]
            if not bad:
                return tried, seq
            if feedback:
                planner.report_failure(edge=bad[0])

    without, _ = tried_until_success(False)
    with_fb, seq = tried_until_success(True)
    assert with_fb == 2 < without
    assert str(seq) == "FF -> NN -> FN"


def test_a_failed_mode_is_avoided_and_success_lowers_the_penalty():
    planner = SequencePlanner()
    planner.report_failure(node="roll")
    assert planner.penalties()["nodes"] == {"FN": 4.0, "NF": 4.0}
    got = take(planner.sequences("FF", "NN"), 3)
    assert str(got[0]) == "FF -> NN" and all("roll" not in s.modes for s in got[:3])
    planner.report_success(node="FN")
    assert planner.penalties()["nodes"] == {"NF": 4.0}
    planner.report_success(node="FN")  # never below zero
    assert planner.cost(["FF", "FN", "NN"]) == 5.0


def test_a_running_search_follows_a_success_too():
    planner = SequencePlanner()
    planner.report_failure(edge=("FF", "NN"))
    search = planner.sequences("FF", "NN")
    assert str(next(search)) == "FF -> FN -> NN"
    planner.report_success(edge=("FF", "NN"))
    assert str(next(search)) == "FF -> NN"


# ---------------------------------------------------------------- results

def test_results_are_immutable_and_serialisable():
    s = next(SequencePlanner().sequences("NN", "FF"))
    assert isinstance(s, ModeSequence)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.cost = 0.0  # type: ignore[misc]
    assert str(s) == "NN -> FF" and s.edges[0].impact and s.edges[0].guards == ("impact_AB",)
    d = json.loads(json.dumps(s.to_json_dict()))
    assert d["modes"] == ["NN", "FF"] and d["mode_names"] == ["free-flight", "grasp"]
    assert d["cost"] == 5.0 and d["jumps"] == 1 and d["penalty"] == 0.0
    assert d["edges"] == [{"source": "NN", "target": "FF", "guards": ["impact_AB"], "kinds": ["impact"],
                           "impact": True, "ddim": -5}]
    roll_back = SequencePlanner().sequences("FN", "FF")
    e = next(roll_back).edges[0]
    assert e.impact and "impact_B" in e.guards and e.ddim == -2
    with pytest.raises(dataclasses.FrozenInstanceError):
        SequenceConfig().max_visits = 3  # type: ignore[misc]
    with pytest.raises(TypeError):
        SequenceConfig().mode_weights["slide"] = 0  # type: ignore[index]


# ---------------------------------------------------------------- bad input

@pytest.mark.parametrize(("call", "message"), [
    (lambda p: p.sequences("XX", "FN"), "start: unknown mode or combination 'XX' (choose from grasp, slide"),
    (lambda p: p.sequences("FF", ["FN", "rolling"]), "goal: unknown mode or combination 'rolling'"),
    (lambda p: p.sequences("FF", []), "goal: names no combination"),
    (lambda p: p.sequences(["FF", 3], "FN"), "start: unknown mode or combination 3"),
    (lambda p: p.report_failure(edge=("FF", "NNN")), "edge: ('FF', 'NNN') is not an edge"),
    (lambda p: p.report_failure(edge=("FN", "NF")), "edge: ('FN', 'NF') is not an edge"),
    (lambda p: p.report_failure(edge="FF"), "edge: 'FF' is not an edge"),
    (lambda p: p.report_failure(), "report_failure: give exactly one of"),
    (lambda p: p.report_success(edge=("FF", "FN"), node="FF"), "report_success: give exactly one of"),
    (lambda p: p.report_failure(node="ZZ"), "node: unknown mode or combination 'ZZ'"),
    (lambda p: p.cost(["FF", "NF", "FN"]), "combinations: NF -> FN is not an edge"),
    (lambda p: p.cost([]), "combinations: must start with"),
])
def test_bad_input_is_one_line_naming_the_field(call, message):
    with pytest.raises(ValueError) as exc:
        call(SequencePlanner())
    assert str(exc.value).startswith(message) and "\n" not in str(exc.value)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"mode_weights": {"sliding": 1}}, "mode_weights: unknown mode 'sliding' (choose from grasp, slide, roll"),
    ({"mode_weights": {"slide": -1}}, "mode_weights['slide']: must be a finite number >= 0"),
    ({"mode_weights": {"slide": float("nan")}}, "mode_weights['slide']: must be a finite number"),
    ({"mode_weights": {"slide": "2"}}, "mode_weights['slide']: must be a finite number"),
    ({"mode_weights": [("slide", 1)]}, "mode_weights: must be a mapping"),
    ({"max_visits": 0}, "max_visits: must be an integer >= 1"),
    ({"max_visits": True}, "max_visits: must be an integer >= 1"),
    ({"max_visits": 2.0}, "max_visits: must be an integer >= 1"),
    ({"failure_penalty": 0}, "failure_penalty: must be a finite number > 0"),
    ({"success_credit": float("inf")}, "success_credit: must be a finite number >= 0"),
])
def test_bad_config_is_one_line_naming_the_field(kwargs, message):
    with pytest.raises(ValueError) as exc:
        SequenceConfig(**kwargs)
    assert str(exc.value).startswith(message)


def test_settings_as_keywords_and_a_sequence_reads_as_its_combinations():
    planner = SequencePlanner(mode_weights={"slide": 0}, max_visits=1)
    assert planner.config == SequenceConfig(mode_weights={"slide": 0}, max_visits=1)
    seq = next(planner.sequences("FF", "FN"))
    assert tuple(seq) == seq.combinations == ("FF", "FN") and seq[-1] == "FN" and len(seq) == 2
    with pytest.raises(ValueError, match=r"^config: give a SequenceConfig or its fields, not both"):
        SequencePlanner(SequenceConfig(), max_visits=1)
    with pytest.raises(ValueError, match=r"^weights: not a setting of the sequence planner \(choose from mode_weights"):
        SequencePlanner(weights={})


def test_a_graph_without_modes_is_refused():
    g = nx.DiGraph()
    g.add_node("FF", dim=10)
    with pytest.raises(ValueError, match=r"^graph: node 'FF' needs a known mode"):
        SequencePlanner(graph=g)


# ---------------------------------------------------------------- docs

def test_the_documented_example_runs():
    text = (Path(__file__).parents[2] / "docs" / "planning.md").read_text()
    section = text[text.index("## Sequences over the mode graph"):]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    ns: dict = {}
    exec(compile(code, "docs/planning.md (sequences)", "exec"), ns)  # noqa: S102 - our own docs
    assert ns["first"].combinations == ("FF", "FN")
