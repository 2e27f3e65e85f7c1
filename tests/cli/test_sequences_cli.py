"""``nonprehensile sequences``: the sequence planner from the command line (issue 9, item 1)."""

from __future__ import annotations

import json
from collections import Counter

import pytest

from nonprehensile.cli import main


def sequences_json(capsys, *args: str) -> list[dict]:
    assert main(["sequences", *args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)["sequences"]


def test_grasp_to_roll_lists_ff_fn_first(cli):
    r = cli("sequences", "--start", "FF", "--goal", "FN", "--json")
    assert r.code == 0, r.err
    data = json.loads(r.out)
    seqs = data["sequences"]
    assert data["start"] == ["FF"] and data["goal"] == ["FN"]
    assert len(seqs) == 10  # the default count
    assert seqs[0]["modes"] == ["FF", "FN"] and seqs[0]["mode_names"] == ["grasp", "roll"]
    assert seqs[0]["cost"] == 2 and seqs[0]["jumps"] == 1
    costs = [s["cost"] for s in seqs]
    assert costs == sorted(costs)
    for s in seqs:
        assert max(Counter(s["modes"]).values()) <= 2
        assert s["jumps"] == len(s["modes"]) - 1 == len(s["edges"])


def test_fifty_sequences_to_free_flight(capsys):
    seqs = sequences_json(capsys, "--start", "FF", "--goal", "NN", "--count", "50")
    assert len(seqs) == 50
    assert len({tuple(s["modes"]) for s in seqs}) == 50
    keys = [(s["cost"], s["jumps"], s["modes"]) for s in seqs]
    assert keys == sorted(keys)
    assert all(s["modes"][0] == "FF" and s["modes"][-1] == "NN" for s in seqs)
    assert all(max(Counter(s["modes"]).values()) <= 2 for s in seqs)


def test_mode_names_sets_weights_and_visits(capsys):
    seqs = sequences_json(capsys, "--start", "grasp", "--goal", "FN,NF", "--count", "2")
    assert [s["modes"] for s in seqs] == [["FF", "FN"], ["FF", "NF"]]
    seqs = sequences_json(capsys, "--start", "FF", "--goal", "NN", "--count", "6", "--weight", "slide=0")
    assert ["FF", "LL", "NN"] in [s["modes"] for s in seqs[:5]]
    seqs = sequences_json(capsys, "--start", "FF", "--goal", "FF", "--count", "30", "--max-visits", "3")
    assert max(max(Counter(s["modes"]).values()) for s in seqs) == 3
    assert seqs[0]["modes"] == ["FF"] and seqs[0]["jumps"] == 0


def test_text_output_is_a_table(capsys):
    assert main(["sequences", "--start", "FF", "--goal", "FN", "--count", "3"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("mode sequences FF -> FN (cost = sum |Δdim| + mode weights: slide 2, slide-roll 2")
    assert lines[1].split() == ["#", "cost", "jumps", "combinations", "modes"]
    assert lines[2].split() == ["1", "2", "1", "FF", "->", "FN", "grasp", "->", "roll"]
    assert len(lines) == 5


def test_no_sequence_is_exit_1(monkeypatch, capsys):
    # The palm's mode graph is strongly connected: every goal is reachable. A planner over a
    # graph where the goal cannot be reached shows the command's answer.
    import networkx as nx

    from nonprehensile.planning.hybrid import sequences as module

    g = nx.DiGraph()
    for c, mode, dim in (("FF", "grasp", 10), ("FN", "roll", 12), ("NN", "free-flight", 15)):
        g.add_node(c, mode=mode, dim=dim)
    g.add_edge("FF", "FN")
    real = module.SequencePlanner
    monkeypatch.setattr(module, "SequencePlanner", lambda config: real(config, graph=g))
    assert main(["sequences", "--start", "FF", "--goal", "NN"]) == 1
    got = capsys.readouterr()
    assert got.out == ""
    assert got.err == "nonprehensile: no mode sequence from FF to NN (each mode at most 2 times)\n"
    assert main(["sequences", "--start", "FF", "--goal", "NN", "--json"]) == 1
    assert json.loads(capsys.readouterr().out)["sequences"] == []


@pytest.mark.parametrize(("args", "name"), [
    (["--start", "XX", "--goal", "FN"], "--start: unknown mode or combination 'XX' (choose from grasp"),
    (["--start", "FF", "--goal", "roll,flight"], "--goal: unknown mode or combination 'flight'"),
    (["--start", "FF", "--goal", ""], "--goal: unknown mode or combination ''"),
    (["--start", "FF"], "--goal"),
    (["--start", "FF", "--goal", "FN", "--count", "0"], "--count"),
    (["--start", "FF", "--goal", "FN", "--count", "10001"], "--count"),
    (["--start", "FF", "--goal", "FN", "--max-visits", "5"], "--max-visits"),
    (["--start", "FF", "--goal", "FN", "--weight", "slide"], "--weight"),
    (["--start", "FF", "--goal", "FN", "--weight", "slid=1"], "--weight: unknown mode 'slid'"),
    (["--start", "FF", "--goal", "FN", "--weight", "slide=-1"], "--weight slide: must be a finite number >= 0"),
    (["--start", "FF", "--goal", "FN", "--weight", "roll=nan"], "--weight roll: must be a finite number"),
])
def test_bad_input_is_exit_2_with_one_line(cli, one_line, args, name):
    r = cli("sequences", *args)
    assert r.code == 2
    one_line(r.err, name)
    assert r.out == ""


def test_help_says_what_modes_holds(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["sequences", "--help"])
    assert exc.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert '"modes" lists the combinations of each sequence and "mode_names" their modes' in text
    assert "caps: --count <= 10,000" in text and "exit status:" in text
