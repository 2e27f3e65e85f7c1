"""A block pushed past its balance angle rolls onto its next face: a new pair of corners
takes the A/B roles.  The compiled fast path against the Python reference path, and the
invariants at each event (issue 7, item 7)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nonprehensile.model import corner_positions_palm, guards, relative_kinetic_energy
from nonprehensile.model.modes import constraint_residuals
from nonprehensile.model.scenarios import Scenario
from nonprehensile.model.simulator import simulate

# Above g l_o / w_o = 4.34 m/s^2 the block tips about A; 6 m/s^2 for 0.15 s carries it past
# the balance angle atan(l_o / w_o) = 0.848 rad, and it falls onto its left face.
SCENARIO = Scenario.model_validate({
    "name": "roll-onto-next-face",
    "initial": {"object": {"rest_on": "flat", "x": 0.0}},
    "inputs": {"times": [0.0, 0.15], "values": [[6.0, 0.0, 0.0], [0.0, 0.0, 0.0]]},
    "duration": 0.5,
})


def _runs(traj):
    """(combination, face) runs of the samples, in order."""
    out = []
    for c, f in zip(traj.combinations, traj.faces.tolist()):
        if not out or out[-1] != (c, f):
            out.append((c, f))
    return out


@pytest.fixture(scope="module")
def runs():
    p, z0, u = SCENARIO.model_params, SCENARIO.initial_state(), SCENARIO.palm_input
    return p, simulate(p, z0, u, SCENARIO.duration, fast=True), simulate(p, z0, u, SCENARIO.duration, fast=False)


def test_the_block_rolls_onto_its_next_face(runs):
    p, fast, _ = runs
    roll = [e for e in fast.events if e.guard == "roll_over_A"]
    assert len(roll) == 1 and fast.faces[0] == 0 and fast.faces[-1] == 1
    k = np.flatnonzero(fast.t == roll[0].t)
    before, after = k[0], k[-1]
    assert fast.faces[before] == 0 and fast.faces[after] == 1
    # theta_o is a quarter turn at the landing, past the balance angle well before
    assert fast.z[before, 2] == pytest.approx(math.pi / 2, abs=1e-9)
    assert np.max(fast.z[:before, 2]) < math.pi / 2 and math.atan(p.l_o / p.w_o) < math.pi / 2
    # the roles move on: the old pivot A is the new right corner B, a new corner is A
    old = corner_positions_palm(p, fast.z[before], 0)
    new = corner_positions_palm(p, fast.z[after], 1)
    np.testing.assert_allclose(new[1], old[0], atol=1e-9)
    assert np.linalg.norm(new[0] - old[0]) == pytest.approx(2 * p.w_o, abs=1e-9)
    assert abs(new[0][1] - p.w_m) <= 1e-9   # the new A has landed


def test_compiled_path_matches_the_reference(runs):
    _, fast, ref = runs
    assert fast.termination == ref.termination and fast.termination.name == "END_TIME"
    assert [(e.source, e.target, e.guard, e.kind, e.impact) for e in fast.events] == \
        [(e.source, e.target, e.guard, e.kind, e.impact) for e in ref.events]
    assert len(fast.events) >= 2
    for a, b in zip(fast.events, ref.events):
        assert abs(a.t - b.t) <= 1e-9
        za = fast.z[np.flatnonzero(fast.t == a.t)]
        zb = ref.z[np.flatnonzero(ref.t == b.t)]
        np.testing.assert_allclose(za[[0, -1]], zb[[0, -1]], atol=1e-9, rtol=0)
    assert [c for c, _ in _runs(fast)] == [c for c, _ in _runs(ref)]
    np.testing.assert_allclose(fast.final_state, ref.final_state, atol=1e-9, rtol=0)
    np.testing.assert_array_equal(fast.faces[[0, -1]], ref.faces[[0, -1]])


@pytest.mark.parametrize("path", [1, 2], ids=["compiled", "reference"])
def test_invariants_at_each_event(runs, path):
    p, traj = runs[0], runs[path]
    breakpoints = set(np.round(SCENARIO.inputs.times, 12))
    for e in traj.events:
        ks = np.flatnonzero(traj.t == e.t)
        pre, post = ks[0], ks[-1]
        face = int(traj.faces[pre])
        if round(e.t, 12) not in breakpoints:
            g = {gg.name: gg for gg in guards(p, e.source, face=face)}[e.guard]
            assert abs(g.function(traj.z[pre], traj.u[pre])) <= 1e-9, e      # on the guard
        if e.impact:
            assert relative_kinetic_energy(p, traj.z[post]) <= relative_kinetic_energy(p, traj.z[pre]) + 1e-15
        # the state after the jump lies exactly in the combination it is labelled with
        res = constraint_residuals(p, traj.z[post], traj.combinations[post], int(traj.faces[post]))
        assert max([abs(v) for v in res.values()] or [0.0]) <= 1e-12, (e, res)
