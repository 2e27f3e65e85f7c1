"""Event names say what happened (issue 7, item 5): a separation leaves its corner off the
palm, a slip onset or a stick keeps it on, over every built-in scenario."""

from __future__ import annotations

import numpy as np
import pytest

from nonprehensile.model import GAP_TOL, guards
from nonprehensile.model.geometry import corner_gaps
from nonprehensile.model.scenarios import builtin_scenarios, load_scenario
from nonprehensile.model.simulator import simulate, transition_name

NAMES = sorted(builtin_scenarios())


def _corners(suffix: str) -> list[int]:
    return [0] if suffix == "A" else [1] if suffix == "B" else [0, 1]


def _segments(name):
    sc = load_scenario(name)
    p = sc.model_params
    traj = simulate(p, sc.initial_state(), sc.palm_input, sc.duration, sample_dt=sc.duration / 400)
    t_ends = [e.t for e in traj.events[1:]] + [float(traj.t[-1])]
    for e, t_end in zip(traj.events, t_ends):
        sel = (traj.t > e.t) & (traj.t < t_end)
        gaps = np.array([corner_gaps(p, z, int(f)) for z, f in zip(traj.z[sel], traj.faces[sel])]).reshape(-1, 2)
        yield p, traj, e, gaps


@pytest.mark.parametrize("name", NAMES)
def test_names_match_what_the_corners_do(name):
    for p, traj, e, gaps in _segments(name):
        for part in e.guard.split("+"):
            kind, corner = part.rsplit("_", 1) if not part.endswith(("_left", "_right")) else \
                (part.rsplit("_", 2)[0], part.rsplit("_", 2)[1])
            for i in _corners(corner):
                if kind == "separation":
                    assert e.target[i] == "N", e
                    if gaps.size:   # off the palm over the flight that follows
                        assert gaps[-1, i] > GAP_TOL, (e, gaps[-1])
                elif kind in ("slip_onset", "stick", "slip_reversal"):
                    assert e.source[i] != "N" and e.target[i] != "N", e
                    assert np.all(np.abs(gaps[:, i]) <= GAP_TOL), (e, np.abs(gaps[:, i]).max())
                    want = {"slip_onset": "LR", "stick": "F", "slip_reversal": "LR"}[kind]
                    assert e.target[i] in want, e
                    if kind == "slip_onset":
                        assert e.source[i] == "F" and e.target[i] == ("L" if part.endswith("_left") else "R"), e
                elif kind == "impact":
                    assert e.impact and e.source[i] == "N", e


@pytest.mark.parametrize("name", NAMES)
def test_event_names_are_guards_of_their_source(name):
    # Each name is a guard of the mode it leaves, or a combination of corner changes.
    for p, traj, e, _ in _segments(name):
        k = int(np.flatnonzero(traj.t == e.t)[0])
        names = {g.name for g in guards(p, e.source, face=int(traj.faces[k]))}
        assert e.guard in names or "+" in e.guard, e


def test_slide_roll_pivot_slips_it_does_not_separate():
    sc = load_scenario("slide-roll")
    traj = simulate(sc.model_params, sc.initial_state(), sc.palm_input, sc.duration)
    first = traj.events[0]
    assert (first.source, first.target, first.guard, first.kind) == ("FN", "RN", "slip_onset_A_right", "slip")


def test_toss_leaves_both_corners_and_lands_flat():
    sc = load_scenario("toss-and-land")
    traj = simulate(sc.model_params, sc.initial_state(), sc.palm_input, sc.duration)
    assert [(e.source, e.target, e.guard) for e in traj.events] == [
        ("FF", "NN", "separation_AB"), ("NN", "FF", "impact_AB")]


@pytest.mark.parametrize("source, target, name", [
    ("FF", "NF", "separation_A"), ("FF", "LL", "slip_onset_AB_left"), ("RR", "FF", "stick_AB"),
    ("FN", "LN", "slip_onset_A_left"), ("NL", "NF", "stick_B"), ("LN", "RN", "slip_reversal_A"),
    ("FF", "NL", "separation_A+slip_onset_B_left"),
])
def test_transition_names(source, target, name):
    assert transition_name(source, target)[0] == name
