"""The slide's model-based estimator (control.estimators.SlideEKF) against the simulated truth.

Worlds are drawn from the filter's own prior (start place and speed, μ), the slide is held by
its TVLQR on the true state (so every run stays in LL), and the filter sees the camera's
frames (1 mm, 250 Hz, one frame late) and the inputs the controller applied.  A consistent
filter's normalised estimation error squared (NEES, 3 dof) averages to 3 over runs.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.stats

from nonprehensile.control.controllers import plan_controller
from nonprehensile.control.estimators import DEFAULT_MU_SIGMA_REL, SlideEKF
from nonprehensile.control.execute import closed_loop
from nonprehensile.control.sensors import Camera
from nonprehensile.model import Params
from nonprehensile.model.geometry import object_pose_world, world_to_palm
from nonprehensile.model.layout import PALM, STATE_DIM, X_O, XD_O

RUNS = 12
SIGMA_X0, SIGMA_V0 = 5e-4, 5e-3


@pytest.fixture(scope="module")
def slide():
    from nonprehensile.planning.registry import plan as rrt_plan

    return rrt_plan("slide-5cm", seed=0)


def _filter_run(plan, r: int, *, replay_filter: str = "ekf"):
    """One world from the prior, the filter over it: (times, errors (K, 3), covariances (K, 3, 3)),
    at every frame time after the first; ``replay_filter='steady'`` runs the old steady-state
    slide filter instead (errors only)."""
    from nonprehensile.control.sensors import ContactEstimator

    p = plan.params
    rng = np.random.default_rng([11, r])
    mu = p.mu * (1.0 + DEFAULT_MU_SIGMA_REL * rng.standard_normal())
    world = Params(**{**p.model_dump(), "mu": mu})
    z0 = np.array(plan.path.z[0], dtype=float)
    prior_mean = z0.copy()
    z0[X_O] += SIGMA_X0 * rng.standard_normal()
    z0[XD_O] += SIGMA_V0 * rng.standard_normal()
    run = closed_loop(world, z0, plan_controller(plan), float(plan.path.times[-1]), combination="LL")
    cam = Camera()
    if replay_filter == "ekf":
        f = SlideEKF(p, "LL", 0, prior_mean, sigma_position_m=cam.sigma_position_m, sigma_x0=SIGMA_X0,
                     sigma_v0=SIGMA_V0)
    else:
        f = ContactEstimator(p, prior_mean, cam, slide_ekf=False)
        f.switch("LL", 0)
    every = 4
    pending, ts, errs, covs = [], [], [], []
    for k in range(run.t.size - 1):
        z = run.z[k]
        assert run.combinations[k] == "LL"
        if k % every == 0:
            pending.append((k + every, run.t[k], cam.measure(z, rng), z[PALM].copy()))
        while pending and pending[0][0] <= k:
            _, tk, frame, palm = pending.pop(0)
            zc = np.zeros(STATE_DIM)
            zc[PALM] = palm
            x_seen = float(world_to_palm(zc, [frame[:2]])[0][0])
            if replay_filter == "ekf":
                f.correct(tk, x_seen)
            else:
                f.set_palm(z[PALM])
                f.correct(tk, frame, palm)
        if k % every == 0 and k > 0:
            if replay_filter == "ekf":
                errs.append(f.state - np.array([z[X_O], z[XD_O], mu]))
                covs.append(f.covariance)
            else:
                est = f.estimate
                errs.append(np.array([est[X_O] - z[X_O], est[XD_O] - z[XD_O], 0.0]))
            ts.append(run.t[k])
        dt = run.t[k + 1] - run.t[k]
        if replay_filter == "ekf":
            f.predict(run.t[k], z, run.u[k], dt)
        else:
            f.set_palm(z[PALM])
            f.predict(run.t[k], run.u[k], dt)
    return np.array(ts), np.array(errs), np.array(covs) if covs else None, world


@pytest.fixture(scope="module")
def runs(slide):
    return [_filter_run(slide, r) for r in range(RUNS)]


def test_nees_is_consistent_with_the_covariance(runs):
    n = min(len(r[0]) for r in runs)
    nees = np.array([[e @ np.linalg.solve(P, e) for e, P in zip(r[1][:n], r[2][:n])] for r in runs])
    mean_t = nees.mean(axis=0)
    lo, hi = scipy.stats.chi2.ppf([0.005, 0.995], 3 * RUNS) / RUNS
    inside = np.mean((mean_t > lo) & (mean_t < hi))
    assert inside >= 0.85, (inside, np.round(mean_t, 2))
    assert 2.0 < nees.mean() < 4.0


def test_friction_is_learned_and_the_speed_error_stays_within_its_sigma(runs):
    for ts, errs, covs, world in runs:
        sig_mu = np.sqrt(covs[:, 2, 2])
        assert sig_mu[-1] < 0.6 * sig_mu[0]                       # the frames tell μ
        assert abs(errs[-1, 2]) < 3.5 * sig_mu[-1], (world.mu, errs[-1, 2], sig_mu[-1])
        sig_v = np.sqrt(covs[:, 1, 1])
        assert np.mean(np.abs(errs[:, 1]) < 3.0 * sig_v) > 0.97


def test_model_based_speed_beats_the_steady_state_filter(slide, runs):
    # the same worlds and frames: the old filter (2 m/s² of process noise, no model of μ)
    # differentiates camera noise.  The model's prediction does better, though not by much on
    # this plan: the palm's spin (to 13 rad/s) makes the sliding speed an unstable mode (the
    # normal force's Coriolis part changes the friction, 2 μ θ̇_m ≈ 39 /s at the end), so even
    # the model-based speed is known to only ~20 mm/s late in the slide (measured: 17 mm/s RMS
    # against 20 mm/s)
    ekf = np.sqrt(np.mean(np.concatenate([r[1][:, 1] for r in runs[:4]]) ** 2))
    old = np.sqrt(np.mean(np.concatenate([_filter_run(slide, r, replay_filter="steady")[1][:, 1]
                                          for r in range(4)]) ** 2))
    assert ekf < 0.95 * old, (ekf, old)


def test_the_filter_is_deterministic(slide):
    a, b = _filter_run(slide, 3), _filter_run(slide, 3)
    assert np.array_equal(a[1], b[1]) and np.array_equal(a[2], b[2])


@pytest.mark.parametrize("kwargs, name", [
    ({"combination": "FF"}, "combination"), ({"face": 5}, "face"), ({"sigma_mu_rel": 0.0}, "sigma_mu_rel"),
    ({"sigma_position_m": -1.0}, "sigma_position_m"), ({"history": 0}, "history"), ({"z0": [0.0] * 3}, "z0"),
])
def test_bad_arguments_name_the_field(slide, kwargs, name):
    args = {"params": slide.params, "combination": "LL", "face": 0, "z0": slide.path.z[0], "sigma_position_m": 1e-3}
    args.update(kwargs)
    p, c, f, z0 = args.pop("params"), args.pop("combination"), args.pop("face"), args.pop("z0")
    with pytest.raises(ValueError, match=f"^{name}:"):
        SlideEKF(p, c, f, z0, **args)
