"""The simulator's public API checks its arguments: one-line ValueErrors naming them, and
extreme inputs end the run cleanly (issue 7, item 1 for model.simulator)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nonprehensile.hybrid import PiecewiseConstantInput
from nonprehensile.model import Params
from nonprehensile.model.simulator import simulate
from nonprehensile.model.state import flat_rest_state

P = Params()
Z = flat_rest_state(P)
U = PiecewiseConstantInput([0.0], [[0.0, 0.0, 0.0]])


@pytest.mark.parametrize("args, kwargs, field", [
    (("params", Z, U, 1.0), {}, "params"),
    ((P, Z[:6], U, 1.0), {}, "z0"),
    ((P, np.where(np.arange(12) == 3, np.nan, Z), U, 1.0), {}, "z0"),
    ((P, "z", U, 1.0), {}, "z0"),
    ((P, Z, U, 0.0), {}, "t_final"),
    ((P, Z, U, math.inf), {}, "t_final"),
    ((P, Z, U, math.nan), {}, "t_final"),
    ((P, Z, U, 1e6), {}, "t_final"),
    ((P, Z, U, "1"), {}, "t_final"),
    ((P, Z, PiecewiseConstantInput([0.0], [[1.0, 0.0]]), 1.0), {}, "inputs"),
    ((P, Z, PiecewiseConstantInput([0.0], [[1.0, 0.0, 0.0, 0.0]]), 1.0), {}, "inputs"),
    ((P, Z, lambda t, z: (math.nan, 0.0, 0.0), 1.0), {}, "inputs"),
    ((P, Z, lambda t, z: (0.0, 0.0), 1.0), {}, "inputs"),
    ((P, Z, 5, 1.0), {}, "inputs"),
    ((P, Z, None, 1.0), {}, "inputs"),
    ((P, Z, U, 1.0), {"combination": "XX"}, "combination"),
    ((P, Z, U, 1.0), {"combination": ["FF"]}, "combination"),
    ((P, Z, U, 1.0), {"combination": "FN", "face": 2}, "face"),
    ((P, Z, U, 1.0), {"face": 1.5}, "face"),
    ((P, Z, U, 1.0), {"face": 99}, "face"),
    ((P, Z, U, 1.0), {"sample_dt": 0.0}, "sample_dt"),
    ((P, Z, U, 1.0), {"sample_dt": -1.0}, "sample_dt"),
    ((P, Z, U, 1e5), {"sample_dt": 1e-9}, "sample_dt"),
    ((P, Z, U, 1.0), {"max_jumps": -1}, "max_jumps"),
    ((P, Z, U, 1.0), {"max_jumps": 2.5}, "max_jumps"),
    ((P, Z, U, 1.0), {"rtol": 0.0}, "rtol"),
    ((P, Z, U, 1.0), {"atol": math.nan}, "atol"),
    ((P, Z, U, 1.0), {"max_step": 0.0}, "max_step"),
    ((P, Z, U, 1.0), {"fast": "yes"}, "fast"),
])
def test_bad_arguments_give_one_line_naming_the_argument(args, kwargs, field):
    with pytest.raises(ValueError, match=rf"^{field}: ") as exc:
        simulate(*args, **kwargs)
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize("comb", ["FF", "FN", "NF", "LL"])
def test_a_floating_block_is_not_labelled_in_contact(comb):
    z = Z.copy()
    z[1] += 1.0  # 1 m above the palm
    with pytest.raises(ValueError, match=rf"^combination: {comb} does not hold at z0"):
        simulate(P, z, U, 0.1, combination=comb)
    traj = simulate(P, z, U, 0.1)   # chosen by geometry: free flight
    assert traj.combinations[0] == "NN"


@pytest.mark.parametrize("x_o, corner", [(0.09, "B"), (-0.09, "A"), (1.0, "A")])
def test_a_block_past_the_palm_end_is_refused(x_o, corner):
    # Flat on the surface's line but overhanging (0.09 + l_o > l_m) or wholly beside the palm:
    # no corner there touches the palm, and the model has no palm-edge contact.
    z = flat_rest_state(P, x_o=x_o)
    for fast in (True, False):
        with pytest.raises(ValueError, match=rf"^z0: corner {corner} lies on the palm surface's line"):
            simulate(P, z, U, 0.1, fast=fast)
    assert simulate(P, flat_rest_state(P, x_o=0.07), U, 0.1).combinations[0] == "FF"  # still on it


def test_given_combination_that_holds_is_accepted_and_made_exact():
    z = Z.copy()
    z[4] = 5e-7          # separating below the contact tolerance: accepted as FF ...
    traj = simulate(P, z, U, 0.1, combination="FF")
    assert traj.combinations[0] == "FF"
    assert traj.z[0, 4] == 0.0          # ... and the start is projected onto it
    assert np.abs(traj.final_state[3:6]).max() <= 1e-12


@pytest.mark.parametrize("value", [1e308, 1e200, 1e150])
@pytest.mark.parametrize("fast", [True, False], ids=["compiled", "reference"])
def test_extreme_input_ends_the_run_cleanly(value, fast):
    # once a ZeroDivisionError in the compiled integrator's initial step
    u = PiecewiseConstantInput([0.0], [[value, 0.0, 0.0]])
    traj = simulate(P, Z, u, 1.0, fast=fast)
    assert traj.termination.name in ("NAN_STATE", "SOLVER_FAILURE", "TERMINAL_EVENT", "END_TIME")
    assert traj.t[-1] <= 1.0


def test_trajectory_is_immutable_and_its_termination_an_enum():
    from nonprehensile.hybrid import Termination

    traj = simulate(P, Z, U, 0.05)
    for name in ("t", "z", "u", "faces"):
        arr = getattr(traj, name)
        assert not arr.flags.writeable, name
        with pytest.raises(ValueError):
            arr[0] = 0
    with pytest.raises(ValueError):
        traj.final_state[0] = 1.0
    assert isinstance(traj.termination, Termination)
    assert traj.termination is Termination.END_TIME
    assert traj.to_json_dict()["termination"] == "end time reached"
