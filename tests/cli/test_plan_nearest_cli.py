"""``plan --nearest`` on every single-mode task: honoured (the search runs the method asked
for), reported by ``--json``, and refused with one line where it cannot apply."""

from __future__ import annotations

import json

import pytest

from nonprehensile.cli import main
from nonprehensile.planning.search import interface


@pytest.fixture
def nearest_used(monkeypatch):
    """The nearest-neighbour method of every search run meanwhile."""
    used: list[str] = []
    solve = interface.TreeSearch.solve

    def spy(self, termination=None):
        used.append(self.nearest)
        return solve(self, termination)

    monkeypatch.setattr(interface.TreeSearch, "solve", spy)
    return used


@pytest.mark.parametrize("nearest", ["grid", "brute", "kdtree"])
def test_nearest_is_honoured_on_a_slide_task(nearest, nearest_used, capsys):
    assert main(["plan", "slide-5cm", "--max-samples", "300", "--nearest", nearest, "--json"]) in (0, 1)
    s = json.loads(capsys.readouterr().out)
    assert nearest_used == [nearest] and s["nearest"] == nearest and s["mode"] == "slide"


def test_every_method_gives_the_same_slide_plan(tmp_path, capsys):
    plans = []
    for nearest in ("grid", "kdtree"):
        out = tmp_path / f"{nearest}.json"
        assert main(["plan", "slide-5cm", "--max-samples", "300", "--nearest", nearest, "--out", str(out)]) in (0, 1)
        d = json.loads(out.read_text())
        plans.append((d["diagnostics"]["samples"], d["diagnostics"]["iterations"], d["segments"]))
    assert plans[0] == plans[1]


def test_the_default_is_reported(nearest_used, capsys):
    assert main(["plan", "slide-5cm", "--max-samples", "50", "--json"]) in (0, 1)
    assert json.loads(capsys.readouterr().out)["nearest"] == "grid" and nearest_used == ["grid"]


def test_nearest_is_refused_where_it_cannot_apply(capsys):
    # OMPL's planners keep their own structure; a multi-mode task its planner's method
    for argv in (["plan", "slide-5cm", "--planner", "ompl-rrt", "--nearest", "kdtree"],
                 ["plan", "grasp-roll-8.3", "--nearest", "kdtree"]):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "--nearest" in err[0]
