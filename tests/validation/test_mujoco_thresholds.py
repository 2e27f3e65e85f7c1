"""Independent MuJoCo check of the onset thresholds (tip-over, tilted-palm slide, toss/land).

Each threshold is measured in MuJoCo by bisection and compared (3 %) with the closed-form value
and with the bisection on our model's ``active_combinations``; the combinations on either side
(and after landing) must agree.  The module is skipped only when MuJoCo itself is not
installed; any other error (in our model, in the MuJoCo model built from it) fails the tests.
"""

from __future__ import annotations

import numpy as np
import pytest

try:
    import mujoco  # noqa: F401
except ModuleNotFoundError as exc:  # only a missing MuJoCo skips; a broken install fails
    if exc.name != "mujoco":
        raise
    pytest.skip("mujoco is not installed", allow_module_level=True)

from nonprehensile.validation import mujoco_model as mm  # noqa: E402
from nonprehensile.validation import thresholds as th  # noqa: E402

REL_TOL = 0.03


@pytest.fixture(scope="module")
def params():
    return mm.SystemParams()


@pytest.fixture(scope="module")
def tip(params):
    return th.mujoco_tip_threshold(params)


@pytest.fixture(scope="module")
def slide(params):
    return th.mujoco_tilted_slide_threshold(params)


@pytest.fixture(scope="module")
def toss(params):
    return th.mujoco_toss_threshold(params)


@pytest.fixture(scope="module")
def landing(params):
    return th.mujoco_toss_and_land(params)


# ----------------------------------------------------------------------------- model basics
def test_rest_forces_and_penetration(params):
    r = mm.simulate_mujoco(params, mm.flat_rest_z(params), [0.0, 0.0, 0.0], 0.02)
    total = r.corners["A"].normal_force[-1] + r.corners["B"].normal_force[-1]
    assert total == pytest.approx(params.m * params.g, rel=1e-3)
    assert r.corners["A"].normal_force[-1] == pytest.approx(r.corners["B"].normal_force[-1], rel=1e-3)
    assert abs(r.corners["A"].gap[-1]) < 1e-7  # stiff contact: nm penetration
    assert set(r.combination) == {"FF"}


def test_world_frame_palm_tracks_profile(params):
    """The joint-driven palm (frame='world') follows u(t); same tip-over physics as the
    palm-frame formulation."""
    settings = mm.MujocoSettings(frame="world")
    r = mm.simulate_mujoco(params, mm.flat_rest_z(params), [4.6, 0.0, 0.0], 0.03, settings=settings)
    assert r.tracking_error["max_position"] < 1e-9
    assert r.tracking_error["max_velocity"] < 1e-6
    r2 = mm.simulate_mujoco(params, mm.flat_rest_z(params), [4.6, 0.0, 0.0], 0.03)
    assert np.allclose(r.q_o, r2.q_o, atol=1e-6)
    assert r.final_combination == r2.final_combination == "FN"
    # palm pose follows x = a t²/2 (semi-implicit Euler discretisation: error a·h·t/2)
    assert r.palm[-1, 0] == pytest.approx(0.5 * 4.6 * 0.03**2, abs=4.6 * 1e-4 * 0.03)


# ----------------------------------------------------------------------------- tip-over
def test_tip_over_threshold_matches_analytic(tip, params):
    assert tip.analytic == pytest.approx(params.g * params.l_o / params.w_o)
    assert tip.rel_diff < REL_TOL
    assert tip.combination_below == "FF"
    assert tip.combination_above == "FN"  # corner B lifts: counterclockwise about A
    assert tip.details["lifted_corner"] == "B"
    assert tip.details["theta_o_sign_above"] > 0


def test_tip_over_threshold_matches_model(tip, params):
    ours = th.model_tip_threshold(params)
    assert abs(tip.mujoco - ours["threshold"]) / ours["threshold"] < REL_TOL
    assert ours["below"] == ["FF"]
    assert tip.combination_above in ours["above"]


def test_tipping_combination_along_mujoco_run(params):
    r = mm.simulate_mujoco(params, mm.flat_rest_z(params), [4.6, 0.0, 0.0], 0.04, sample_dt=5e-3)
    for i in range(1, len(r.t)):
        assert r.combination[i] == "FN"
        assert r.combination[i] in th.model_combination_at(r, i, params)


# ----------------------------------------------------------------------------- tilted slide
def test_tilted_slide_threshold_matches_analytic(slide):
    ana = slide.details["analytic"]
    assert ana["valid"] and ana["N_A"] > 0 and ana["N_B"] > 0
    assert slide.rel_diff < REL_TOL
    assert slide.combination_below == "FF"
    assert slide.combination_above == "LL"


def test_no_flat_slide_without_rotation(params):
    """On a palm that does not rotate the block tips before it can slide flat."""
    ana = th.analytic_tilted_slide(params, theta_m=-0.3, alpha=0.0)
    assert not ana["valid"] and ana["N_B"] < 0


def test_tilted_slide_threshold_matches_model(slide, params):
    ours = th.model_tilted_slide_threshold(params)
    assert abs(slide.mujoco - ours["threshold"]) / ours["threshold"] < REL_TOL
    assert ours["below"] == ["FF"]
    assert slide.combination_above in ours["above"]


def test_sliding_combination_along_mujoco_run(params):
    r = mm.simulate_mujoco(params, mm.flat_rest_z(params, theta_m=-0.3),
                           mm.along_palm_profile(-0.3, 12.0, 150.0), 0.01, sample_dt=2e-3)
    agree = [r.combination[i] in th.model_combination_at(r, i, params) for i in range(1, len(r.t))]
    assert r.dominant_combination(0.0)[0] == "LL"
    assert np.mean(agree) >= 0.8


# ----------------------------------------------------------------------------- toss and land
def test_toss_threshold_matches_analytic(toss, params):
    assert toss.analytic == pytest.approx(-params.g)
    assert toss.rel_diff < REL_TOL
    assert toss.combination_below == "FF"
    assert toss.combination_above == "NN"


def test_toss_threshold_matches_model(toss, params):
    ours = th.model_toss_threshold(params)
    assert abs(toss.mujoco - ours["threshold"]) / abs(ours["threshold"]) < REL_TOL
    assert ours["below"] == ["FF"]
    assert ours["above"] == ["NN"]


def test_toss_and_land_ends_in_grasp(landing, params):
    s = th.landing_summary(landing)
    assert s["combinations"] == ["FF", "NN"]
    assert s["t_separation"] <= 1e-3
    # landing time from the relative ballistic motion (see docs/validation.md)
    g = params.g
    gap1, v1 = 0.25 * g * 0.04**2, 0.5 * g * 0.04
    tau = (v1 + np.sqrt(v1**2 + 4 * 1.25 * g * gap1)) / (2.5 * g)
    assert s["t_landing"] == pytest.approx(0.04 + tau, abs=1e-3)
    assert s["final_combination"] == "FF"
    assert s["final_relative_speed"] < 1e-6


def test_toss_and_land_combinations_match_model(landing, params):
    idx = np.linspace(1, len(landing.t) - 1, 12).astype(int)
    for i in idx:
        t = landing.t[i]
        if abs(t - 0.0680) < 2e-3:  # impact instant
            continue
        assert landing.combination[i] in th.model_combination_at(landing, i, params), t
    assert th.model_combination_at(landing, len(landing.t) - 1, params) == ["FF"]
