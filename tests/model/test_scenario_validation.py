"""Scenario files: bad values and physically contradictory initial states are one-line errors
naming the field; every built-in and example scenario still validates."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from nonprehensile.model import Params
from nonprehensile.model.scenarios import (MAX_DURATION, MAX_INPUT_ROWS, MAX_PALM_ACCEL, builtin_scenarios,
                                           load_scenario)
from nonprehensile.model.simulator import simulate

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "scenarios"
P = Params()
BASE = "name: x\ninputs: {times: [0.0], values: [[0.0, 0.0, 0.0]]}\nduration: 0.1\n"


def error_of(tmp_path, text: str) -> str:
    f = tmp_path / "scenario.yaml"
    f.write_text(text)
    with pytest.raises(ValueError) as exc:
        load_scenario(f)
    msg = str(exc.value)
    assert "\n" not in msg, msg
    return msg


def load_text(tmp_path, text: str):
    f = tmp_path / "scenario.yaml"
    f.write_text(text)
    return load_scenario(f)


@pytest.mark.parametrize("name", sorted(builtin_scenarios()))
def test_builtins_and_examples_validate(name):
    assert load_scenario(name) == load_scenario(EXAMPLES / f"{name}.yaml")


# --------------------------------------------------------------- physical consistency
def test_block_beyond_the_palm_end_is_refused(tmp_path):
    # Issue 7: a flat block 1 m along a 0.2 m palm "floats 1 m off the palm" and was labelled FF.
    msg = error_of(tmp_path, BASE + "initial: {object: {rest_on: flat, x: 1.0}}\n")
    x_a = 1.0 - P.l_o  # corner A of the flat block
    assert msg == (f"initial.object.x: corner A is at x = {x_a:.4g} m, beyond the palm's end (|x| <= 0.1 m), "
                   "but rest_on flat has it on the palm")


def test_flat_block_limit_is_the_palm_end(tmp_path):
    edge = P.l_m - P.l_o  # corner B exactly at the palm's end
    assert load_text(tmp_path, BASE + f"initial: {{object: {{rest_on: flat, x: {edge!r}}}}}\n")
    msg = error_of(tmp_path, BASE + f"initial: {{object: {{rest_on: flat, x: {edge + 1e-4!r}}}}}\n")
    assert msg.startswith("initial.object.x: corner B is at x = 0.1001 m, beyond the palm's end")
    assert error_of(tmp_path, BASE + f"initial: {{object: {{rest_on: flat, x: {-edge - 1e-4!r}}}}}\n") \
        .startswith("initial.object.x: corner A is at x = -0.1001 m")


def test_pivot_beyond_the_palm_end(tmp_path):
    msg = error_of(tmp_path, BASE + "initial: {object: {rest_on: A, x: 0.2, theta: 0.3}}\n")
    assert msg.startswith("initial.object.x: corner A is at x = 0.2 m, beyond the palm's end")


@pytest.mark.parametrize("rest_on, theta", [("A", -0.2), ("B", 0.2), ("B", 1.0)])
def test_tilt_the_wrong_way_penetrates(tmp_path, rest_on, theta):
    # Tilting about one bottom corner by theta puts the other one 2 l_o sin(theta) above the
    # pivot: the wrong sign puts it below the palm surface.
    msg = error_of(tmp_path, BASE + f"initial: {{object: {{rest_on: {rest_on}, theta: {theta}}}}}\n")
    assert msg.startswith("initial.object.theta: corner ")
    depth = msg.split(" is ")[1].split(" m below")[0]
    if abs(theta) < math.pi / 4:
        assert depth == f"{2 * P.l_o * math.sin(abs(theta)):.3g}"
    assert "below the palm surface" in msg


@pytest.mark.parametrize("rest_on, theta", [("A", 0.2), ("A", 1.0), ("B", -0.2), ("B", -1.0)])
def test_tilts_the_right_way_are_accepted(tmp_path, rest_on, theta):
    sc = load_text(tmp_path, BASE + f"initial: {{object: {{rest_on: {rest_on}, theta: {theta}}}}}\n")
    z = sc.initial_state()
    # the pivot on the surface: COM height w_m + l_o sin|θ| + w_o cos θ
    assert math.isclose(z[1], P.w_m + P.l_o * math.sin(abs(theta)) + P.w_o * math.cos(theta), rel_tol=1e-12)


def test_free_block_below_the_surface(tmp_path):
    msg = error_of(tmp_path, BASE + "initial: {object: {rest_on: free, y: 0.02}}\n")
    gap = 0.02 - P.w_o - P.w_m
    assert msg == f"initial.object.y: corner A is {-gap:.3g} m below the palm surface, but rest_on free has it off the palm"


def test_free_block_touching_beyond_the_end_or_moving_into_the_palm(tmp_path):
    flat_y = P.w_m + P.w_o
    assert error_of(tmp_path, BASE + f"initial: {{object: {{rest_on: free, x: 0.5, y: {flat_y}}}}}\n") \
        .startswith("initial.object.x: corner A is at x = 0.4745 m on the palm surface's line")
    assert error_of(tmp_path, BASE + f"initial: {{object: {{rest_on: free, y: {flat_y}, vy: -1.0}}}}\n") \
        .startswith("initial.object.vy: corner A touches the palm moving into it at 1 m/s")
    # floating 1 m above the palm is a legitimate free flight
    assert load_text(tmp_path, BASE + "initial: {object: {rest_on: free, y: 1.0}}\n")


@pytest.mark.parametrize("obj, field, text", [
    ("{rest_on: flat, vy: 0.1}", "vy", "corner A moves at 0.1 m/s normal to the palm"),
    ("{rest_on: flat, omega: 0.1}", "omega", f"corner A moves at {-0.1 * P.l_o:.3g} m/s normal to the palm"),
    ("{rest_on: A, theta: 0.3, vy: 0.1}", "vy", "corner A moves at 0.1 m/s normal to the palm"),
    ("{rest_on: flat, theta: 0.1}", "theta", "a flat block has theta = 0"),
    ("{rest_on: flat, y: 0.1}", "y", "only for rest_on 'free'"),
    ("{rest_on: free}", "y", "required when rest_on is 'free'"),
    ("{rest_on: A, theta: 2.0}", "theta", "a tilt on a corner must be in (0, pi/2)"),
    ("{rest_on: side}", "rest_on", "Input should be"),
])
def test_contradictory_object_fields(tmp_path, obj, field, text):
    msg = error_of(tmp_path, BASE + f"initial: {{object: {obj}}}\n")
    assert msg.startswith(f"initial.object.{field}: ") and text in msg


def test_sliding_flat_is_fine(tmp_path):
    assert load_text(tmp_path, BASE + "initial: {object: {rest_on: flat, vx: 0.1}}\n")


def test_params_must_fit_the_palm(tmp_path):
    assert error_of(tmp_path, BASE + "params: {l_o: 5}\n") == \
        "params.l_o: the block (2 l_o = 10 m) must be shorter than the palm (2 l_m = 0.2 m)"


# ----------------------------------------------------------------------- values and caps
def test_huge_input_refused_at_validation(tmp_path):
    # 1e308 used to reach the integrator and end in ZeroDivisionError (its initial step
    # estimate overflowed); YAML 1.1 reads 1e308 as text, which still means the number.
    msg = error_of(tmp_path, "name: x\ninputs: {times: [0], values: [[1e308, 0, 0]]}\nduration: 1\n")
    assert msg == f"inputs.values.0.0: must be <= {MAX_PALM_ACCEL:g} (got 1e+308)"


def test_inputs_at_the_cap_simulate(tmp_path):
    # The cap is far below what breaks the simulator: a short run at it ends normally.
    sc = load_text(tmp_path, f"name: x\ninputs: {{times: [0.0], values: [[0.0, {MAX_PALM_ACCEL!r}, 0.0]]}}\n"
                             "duration: 0.01\n")
    traj = simulate(sc.model_params, sc.initial_state(), sc.palm_input, sc.duration)
    assert traj.termination.name == "END_TIME"
    assert set(traj.combinations) == {"FF"}  # pressed onto the palm: held


@pytest.mark.parametrize("text, message", [
    ("name: x\ninputs: {times: [0], values: [[.nan, 0, 0]]}\nduration: 1\n", "inputs.values.0.0: must be finite (got nan)"),
    ("name: x\ninputs: {times: [0], values: [[0, -.inf, 0]]}\nduration: 1\n", "inputs.values.0.1: must be finite (got -inf)"),
    ("name: x\ninputs: {times: [0], values: [[0, 0, true]]}\nduration: 1\n", "inputs.values.0.2: must be a number (got True)"),
    ("name: x\ninputs: {times: [-1], values: [[0, 0, 0]]}\nduration: 1\n", "inputs.times.0: must be >= 0 (got -1)"),
    ("name: x\ninputs: {times: [0, 0.5, 0.2], values: [[0,0,0],[0,0,0],[0,0,0]]}\nduration: 1\n",
     "inputs.times: must be strictly increasing (times[2] = 0.2 <= 0.5)"),
    ("name: x\ninputs: {times: [0], values: [[0, 0]]}\nduration: 1\n", "inputs.values.0.2: Field required"),
    ("name: x\ninputs: {times: [0], values: [[0, 0, 0]]}\nduration: 1e9\n", f"duration: must be <= {MAX_DURATION:g} (got 1e+09)"),
    ("name: x\ninputs: {times: [0], values: [[0, 0, 0]]}\nduration: 0\n", "duration: must be > 0 (got 0)"),
    ("name: x\ninputs: {times: [0], values: [[0, 0, 0]]}\nduration: .nan\n", "duration: must be finite (got nan)"),
    ("name: x\ninputs: {times: [0], values: [[0, 0, 0]]}\nduration: 1\ninitial: {palm: {vx: 1e300}}\n",
     "initial.palm.vx: must be <= 1000 (got 1e+300)"),
    ("name: x\ninputs: {times: [0], values: [[0, 0, 0]]}\nduration: 1\ninitial: {palm: {theta: abc}}\n",
     "initial.palm.theta: must be a number (got 'abc')"),
    ("name: \"a\\nb\"\ninputs: {times: [0], values: [[0, 0, 0]]}\nduration: 1\n", "name: must be one line of printable text"),
    ("name: x\ninputs: {times: [0], values: [[0, 0, 0]]}\nduration: 1\nexpect: {visits: [QQ]}\n",
     "expect.visits: unknown combination 'QQ'"),
    ("name: x\ninputs: {times: [0], values: [[0, 0, 0]]}\nduration: 1\nexpect: {first_event: [FF, XX]}\n",
     "expect.first_event: unknown combination 'XX'"),
    ("name: x\ninputs: {times: [0], values: [[0, 0, 0]]}\nduration: 1\nparams: {mu: .inf}\n", "params.mu: must be finite"),
])
def test_bad_values_name_the_field(tmp_path, text, message):
    assert error_of(tmp_path, text).startswith(message)


@pytest.mark.slow
def test_too_many_input_rows(tmp_path):
    n = MAX_INPUT_ROWS + 1
    times = ", ".join(str(k) for k in range(n))
    values = ", ".join(["[0, 0, 0]"] * n)
    msg = error_of(tmp_path, f"name: x\ninputs: {{times: [{times}], values: [{values}]}}\nduration: 1\n")
    assert msg.startswith("inputs.times: List should have at most 100000 items")


# --------------------------------------------------------------- files cut off mid-line
@pytest.mark.parametrize("tail, field", [
    ("duration:", "duration"), ("expect:\n  final_combination:", "expect.final_combination"),
    ("initial:\n  object:", "initial.object"), ("params:\n  mu:", "params.mu"), ("expect:", "expect"),
    ("initial:\n  object: {rest_on: free, x: 0.0, y:", None),
])
def test_file_cut_off_after_a_key_is_an_error(tmp_path, tail, field):
    text = "name: x\ninputs: {times: [0], values: [[0, 0, 0]]}\n" + ("" if tail == "duration:" else "duration: 1\n") + tail
    msg = error_of(tmp_path, text)
    if field is None:
        assert "malformed YAML" in msg
    else:
        assert msg.startswith(f"{field}: empty value (null)") or msg.startswith(f"{field}: must be a number (got None)")


def test_unknown_name_and_bad_argument():
    with pytest.raises(ValueError, match=r"^scenario: unknown scenario 'nope'"):
        load_scenario("nope")
    with pytest.raises(ValueError, match=r"^scenario: expected a built-in name or a YAML path \(got int\)$"):
        load_scenario(3)


def test_directory_is_named(tmp_path):
    with pytest.raises(ValueError, match="not a regular file"):
        load_scenario(tmp_path)


def test_initial_state_matches_the_claim_for_builtins():
    # Every built-in starts with its claimed corners on the surface and at rest on it.
    from nonprehensile.model import corner_state, face_index

    for name in builtin_scenarios():
        sc = load_scenario(name)
        z = sc.initial_state()
        cs = corner_state(sc.model_params, z, face_index(sc.model_params, z[2]))
        gaps = np.array([cs["gap_A"], cs["gap_B"]])
        assert gaps.min() >= -1e-12 and np.isclose(gaps, 0.0, atol=1e-12).any(), name
