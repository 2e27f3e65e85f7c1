"""Built-in scenarios through the forward hybrid simulator: expected mode sequences and
physics invariants at the events (guards ≈ 0, impacts never add relative energy)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from nonprehensile.model import guards, relative_kinetic_energy
from nonprehensile.model.scenarios import builtin_scenarios, load_scenario
from nonprehensile.model.simulator import simulate

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "scenarios"
NAMES = sorted(builtin_scenarios())


def run(name):
    sc = load_scenario(name)
    return sc, simulate(sc.model_params, sc.initial_state(), sc.palm_input, sc.duration)


def test_required_scenarios_exist():
    assert {"tip-over", "tilted-slide", "toss-and-land", "roll-back", "slide-roll"} <= set(NAMES)


@pytest.mark.parametrize("name", NAMES)
def test_examples_folder_matches_builtins(name):
    assert (EXAMPLES / f"{name}.yaml").read_text() == builtin_scenarios()[name].read_text()


@pytest.mark.parametrize("name", NAMES)
def test_scenario_expectations(name):
    sc, traj = run(name)
    assert traj.termination.name == "END_TIME", traj.message
    if sc.expect.first_event:
        first = traj.events[0]
        assert (first.source, first.target) == tuple(sc.expect.first_event)
    if sc.expect.final_combination:
        assert traj.final_combination == sc.expect.final_combination
    for comb in sc.expect.visits:
        assert comb in traj.combinations


@pytest.mark.parametrize("name", NAMES)
def test_guard_is_zero_at_each_located_event(name):
    sc, traj = run(name)
    p = sc.model_params
    breakpoints = set(np.round(sc.inputs.times, 12))
    for e in traj.events:
        if round(e.t, 12) in breakpoints:
            continue  # fired by a jump of the input, not a located crossing
        k = int(np.flatnonzero(traj.t == e.t)[0])  # the pre-jump sample
        face = int(traj.faces[k])
        g = {gg.name: gg for gg in guards(p, e.source, face=face)}[e.guard]
        assert abs(g.function(traj.z[k], traj.u[k])) <= 1e-9, (e, g.function(traj.z[k], traj.u[k]))


@pytest.mark.parametrize("name", ["tip-over", "toss-and-land", "roll-back"])
def test_impacts_never_add_relative_energy(name):
    sc, traj = run(name)
    p = sc.model_params
    impacts = [e for e in traj.events if e.impact]
    assert impacts
    for e in impacts:
        ks = np.flatnonzero(traj.t == e.t)
        before, after = traj.z[ks[0]], traj.z[ks[-1]]
        assert relative_kinetic_energy(p, after) <= relative_kinetic_energy(p, before) + 1e-15


def test_tip_over_threshold_in_the_simulator():
    # Below g l_o / w_o the block is held for the whole run; above it, it tips at once.
    sc = load_scenario("tip-over")
    p, z = sc.model_params, sc.initial_state()
    from nonprehensile.hybrid import PiecewiseConstantInput

    held = simulate(p, z, PiecewiseConstantInput([0.0], [[4.30, 0, 0]]), 0.2)
    tips = simulate(p, z, PiecewiseConstantInput([0.0], [[4.40, 0, 0]]), 0.2)
    assert set(held.combinations) == {"FF"}
    assert tips.combinations[0] == "FN"


@pytest.mark.parametrize(
    "text, field",
    [("name: x\nduration: 1\n", "inputs"),
     ("name: x\ninputs: {times: [0], values: [[0,0,0]]}\nduration: -1\n", "duration"),
     ("name: x\ninputs: {times: [0, 0], values: [[0,0,0],[0,0,0]]}\nduration: 1\n", "times"),
     ("name: x\ninputs: {times: [0], values: [[0,0,0]]}\nduration: 1\nparams: {mu: -1}\n", "params.mu"),
     ("name: x\ninputs: {times: [0], values: [[0,0,0]]}\nduration: 1\nbogus: 3\n", "bogus"),
     ("name: x\ninputs: {times: [0], values: [[.nan,0,0]]}\nduration: 1\n", "values"),
     ("name: [unclosed\n", "YAML")],
)
def test_malformed_scenarios_name_the_field(tmp_path, text, field):
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    with pytest.raises(ValueError) as exc:
        load_scenario(f)
    msg = str(exc.value)
    assert field in msg and "\n" not in msg


def test_a_scenario_keeps_one_params_and_one_input():
    from nonprehensile.model.scenarios import load_scenario

    s = load_scenario("tip-over")
    assert s.model_params is s.model_params and s.palm_input is s.palm_input
    assert not s.palm_input.values.flags.writeable
