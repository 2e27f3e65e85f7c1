"""The shared argument checks (nonprehensile.checks) and the two error types: every bad value
is one InputError naming the argument; a planning failure maps to exit 1, bad input to 2."""

from __future__ import annotations

import argparse
import math

import numpy as np
import pytest

from nonprehensile import checks
from nonprehensile.cli.common import EXIT_BAD_INPUT, EXIT_NOT_SOLVED, run_command
from nonprehensile.errors import InputError, PlanningFailure


@pytest.mark.parametrize("v", [True, np.bool_(False), "1", None, [1.0], complex(1, 0)])
def test_number_refuses_what_is_not_a_real_number(v):
    with pytest.raises(InputError, match=r"^dt: expected a number"):
        checks.number("dt", v)


@pytest.mark.parametrize("v", [math.nan, math.inf, -math.inf, np.float64("nan")])
def test_number_refuses_non_finite(v):
    with pytest.raises(InputError, match=r"^dt: must be finite"):
        checks.number("dt", v)


def test_number_bounds_strict_and_not():
    assert checks.number("x", np.float32(0.5), low=0.0) == 0.5
    assert type(checks.number("x", np.int64(2))) is float
    with pytest.raises(InputError, match=r"x: must be > 0 \(got 0\)"):
        checks.number("x", 0, low=0.0)
    assert checks.number("x", 0, low=0.0, strict=False) == 0.0
    with pytest.raises(InputError, match=r"x: must be >= 0"):
        checks.number("x", -1e-300, low=0.0, strict=False)
    with pytest.raises(InputError, match=r"x: must be < 1"):
        checks.number("x", 1, high=1.0)
    assert checks.number("x", 1, high=1.0, strict=False) == 1.0


@pytest.mark.parametrize("v", [True, 1.0, "3", np.float64(3.0), 0, 11])
def test_integer_refuses_bools_floats_and_out_of_range(v):
    with pytest.raises(InputError, match=r"^n: expected an integer in \[1, 10\]"):
        checks.integer("n", v, 1, 10)


def test_integer_takes_numpy_integers():
    out = checks.integer("n", np.int32(7), 1, 10)
    assert out == 7 and type(out) is int


def test_flag_choice_fraction_face_vector():
    assert checks.flag("f", np.bool_(True)) is True
    with pytest.raises(InputError, match=r"^f: must be True or False \(got 1\)"):
        checks.flag("f", 1)
    assert checks.choice("planner", "rrt", ("rrt", "rg-rrt")) == "rrt"
    with pytest.raises(InputError, match=r"^planner: expected one of rrt, rg-rrt, got 'RRT'"):
        checks.choice("planner", "RRT", ("rrt", "rg-rrt"))
    assert checks.fraction("m", 0) == 0.0 and checks.fraction("m", 0.999) == 0.999
    for bad in (1, 1.5, -0.1):
        with pytest.raises(InputError, match=r"^m: must be"):
            checks.fraction("m", bad)
    assert checks.face("face", -3) == -3 and checks.face("face", None, allow_none=True) is None
    with pytest.raises(InputError, match=r"^face: expected an integer face index, got None"):
        checks.face("face", None)
    with pytest.raises(InputError, match=r"^face: expected an integer face index, got True"):
        checks.face("face", True)
    a = checks.vector("u", (1, 2, 3), 3, positive=True)
    assert a.dtype == float and a.tolist() == [1.0, 2.0, 3.0]
    for bad in ("abc", (1, 2), (1, 2, math.nan), [[1, 2, 3]], ("a", 1, 2)):
        with pytest.raises(InputError, match=r"^u: expected 3"):
            checks.vector("u", bad, 3)
    with pytest.raises(InputError, match=r"^u: every component must be > 0"):
        checks.vector("u", (1, 0, 3), 3, positive=True)


def test_the_library_raises_input_errors_that_callers_catching_valueerror_still_catch():
    from nonprehensile.model import Params
    from nonprehensile.planning.palm.propagators import GraspPropagator

    with pytest.raises(InputError, match=r"^n_inputs: expected an integer"):
        GraspPropagator(Params(), n_inputs=True)
    with pytest.raises(ValueError, match=r"^dt: must be > 0"):
        GraspPropagator(Params(), dt=0.0)


def _command_raising(exc):
    def run(args):
        raise exc
    return run


@pytest.mark.parametrize(("exc", "code"), [
    (PlanningFailure("grasp on face 1: the grasp planner holds the block on face 0"), EXIT_NOT_SOLVED),
    (InputError("mass: must be > 0 (got -1)"), EXIT_BAD_INPUT),
    (ValueError("a plain ValueError is bad input as before"), EXIT_BAD_INPUT),
])
def test_the_command_line_tells_a_planning_failure_from_bad_input(exc, code, capsys, monkeypatch):
    monkeypatch.delenv("NONPREHENSILE_DEBUG", raising=False)
    assert run_command(_command_raising(exc), argparse.Namespace()) == code
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(exc) in err and "Traceback" not in err
