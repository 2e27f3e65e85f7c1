"""The palm's actuator (issue 22 item 3): a first-order lag exact against the analytic step
response 1 - exp(-t/τ), a latency that shifts the step, the two together, one-line errors
naming the field, off bit for bit the plant without one, and both plants' palms following the
lagged acceleration (MuJoCo's skipped without it)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nonprehensile.control.actuator import Actuator, actuator_or_none, substeps
from nonprehensile.control.plant import SimulatedPlant
from nonprehensile.control.plants import make_plant, plant_actuator
from nonprehensile.errors import InputError
from nonprehensile.model.params import Params
from nonprehensile.model.state import flat_rest_state

DT = 1e-3
TAU = 0.01
DELAY = 0.005


def _step_response(t, tau=TAU, delay=0.0):
    """The lagged, delayed unit step: acceleration, velocity and position at ``t`` (analytic)."""
    s = np.maximum(np.asarray(t, dtype=float) - delay, 0.0)
    if tau == 0.0:
        return (s > 0).astype(float), s, s**2 / 2
    e = np.exp(-s / tau)
    return 1 - e, s - tau * (1 - e), s**2 / 2 - tau * s + tau**2 * (1 - e)


@pytest.mark.parametrize("n", [1, 10])
def test_the_lag_is_exact_for_a_step(n):
    f = Actuator(lag_s=TAU).filter()
    h = DT / n
    for k in range(60):
        means = f.step([1.0, 0.0, -2.0], DT, n)
        t0 = k * DT
        edges = t0 + h * np.arange(n + 1)
        # the mean over each substep: the step response's integral over it, divided by h
        _, v, _ = _step_response(edges)
        np.testing.assert_allclose(means[:, 0], np.diff(v) / h, rtol=0, atol=1e-12)
        np.testing.assert_allclose(means[:, 2], -2 * np.diff(v) / h, rtol=0, atol=1e-12)
        assert means[:, 1].tolist() == [0.0] * n
        a, _, _ = _step_response(t0 + DT)
        assert abs(f.acceleration[0] - a) < 1e-12 and abs(f.acceleration[2] + 2 * a) < 1e-12
    assert f.t == pytest.approx(60 * DT)


def test_the_lag_of_piecewise_commands_is_the_sum_of_shifted_steps():
    # 1 for 7 ms, then -2: a(t) = r(t) - 3 r(t - 7 ms), r the lag's step response
    f = Actuator(lag_s=TAU).filter()
    for k in range(30):
        f.step([1.0 if k < 7 else -2.0, 0.0, 0.0], DT, 4)
        t = (k + 1) * DT
        expected = _step_response(t)[0] - 3 * _step_response(t, delay=7 * DT)[0]
        assert abs(f.acceleration[0] - expected) < 1e-12


def test_the_latency_shifts_the_step():
    f = Actuator(latency_s=DELAY).filter()
    out = np.array([f.step([1.0, 0.5, 0.0], DT, 1)[0] for _ in range(10)])
    assert out[:5].tolist() == [[0.0, 0.0, 0.0]] * 5  # issued at 0, acting from 5 ms on
    np.testing.assert_allclose(out[5:], [[1.0, 0.5, 0.0]] * 5, rtol=0, atol=1e-15)
    # a latency that is not a multiple of the period: the switch falls inside one
    f = Actuator(latency_s=0.0023).filter()
    rows = [f.step([1.0, 0.0, 0.0], DT, 10)[:, 0] for _ in range(4)]
    assert rows[0].tolist() == rows[1].tolist() == [0.0] * 10
    np.testing.assert_allclose(rows[2], [0.0] * 3 + [1.0] * 7, rtol=0, atol=1e-9)
    np.testing.assert_allclose(rows[3], [1.0] * 10, rtol=0, atol=1e-12)
    # with n = 1 the period's mean
    f = Actuator(latency_s=0.0023).filter()
    assert [round(float(f.step([1.0, 0.0, 0.0], DT, 1)[0, 0]), 12) for _ in range(4)] == [0.0, 0.0, 0.7, 1.0]


def test_lag_and_latency_together_are_the_shifted_step_response():
    f = Actuator(lag_s=TAU, latency_s=DELAY).filter()
    for k in range(40):
        means = f.step([2.0, 0.0, 0.0], DT, 5)
        edges = k * DT + DT / 5 * np.arange(6)
        _, v, _ = _step_response(edges, delay=DELAY)
        np.testing.assert_allclose(means[:, 0], 2 * np.diff(v) / (DT / 5), rtol=0, atol=1e-12)
        assert abs(f.acceleration[0] - 2 * _step_response((k + 1) * DT, delay=DELAY)[0]) < 1e-12


def test_reset_starts_again_at_rest():
    f = Actuator(lag_s=TAU, latency_s=DELAY).filter()
    first = [f.step([1.0, 0.0, 0.0], DT, 2).copy() for _ in range(20)]
    f.reset()
    again = [f.step([1.0, 0.0, 0.0], DT, 2).copy() for _ in range(20)]
    assert all(np.array_equal(a, b) for a, b in zip(first, again, strict=True))


@pytest.mark.parametrize("kwargs, field", [({"lag_s": -0.01}, "lag_s"), ({"latency_s": float("nan")}, "latency_s"),
                                          ({"lag_s": float("inf")}, "lag_s"), ({"latency_s": 2.0}, "latency_s"),
                                          ({"lag_s": True}, "lag_s"), ({"latency_s": "5ms"}, "latency_s")])
def test_bad_settings_are_one_line_naming_the_field(kwargs, field):
    with pytest.raises(InputError) as exc:
        Actuator(**kwargs)
    msg = str(exc.value)
    assert msg.startswith(f"{field}:") and "\n" not in msg


def test_the_setting_is_frozen_and_off_by_default():
    a = Actuator(0.01, 0.005)
    with pytest.raises(AttributeError):
        a.lag_s = 0.0  # type: ignore[misc]
    assert a.to_json_dict() == {"lag_s": 0.01, "latency_s": 0.005} and not a.off
    assert Actuator().off and actuator_or_none(Actuator()) is None and actuator_or_none(None) is None
    assert actuator_or_none(a) is a
    with pytest.raises(InputError, match="^actuator:"):
        actuator_or_none({"lag_s": 0.01})
    assert substeps(1e-3) == 10 and substeps(1e-5) == 1


def test_off_is_the_plant_without_one_bit_for_bit():
    p = Params()
    z0 = flat_rest_state(p)
    plants = [SimulatedPlant(p), SimulatedPlant(p, actuator=Actuator()),
              make_plant("simulator", p, actuator=Actuator())]
    for plant in plants:
        plant.reset(z0, combination="FF")
    assert [plant_actuator(plant) for plant in plants] == [None, None, None]
    rng = np.random.default_rng(0)
    for _ in range(20):
        u = rng.uniform(-0.5, 0.5, 3)
        for plant in plants:
            plant.step(u, DT)
        zs = [plant.state().z for plant in plants]
        assert all(np.array_equal(zs[0], z) for z in zs[1:])


def _palm_run(plant, accel=0.3, periods=30):
    p = plant.world
    plant.reset(flat_rest_state(p), combination="FF")
    palms, combos = [], []
    for _ in range(periods):
        assert not plant.step([accel, 0.0, 0.0], DT).stopped
        palms.append(plant.palm())
        combos.append(plant.state().combination)
    return np.array(palms), combos


def test_the_simulated_palm_follows_the_lagged_delayed_acceleration():
    p = Params()
    plant = SimulatedPlant(p, actuator=Actuator(lag_s=TAU, latency_s=DELAY))
    assert plant_actuator(plant) == Actuator(TAU, DELAY)
    palms, combos = _palm_run(plant)
    t = DT * np.arange(1, 31)
    _, v, x = _step_response(t, delay=DELAY)
    # the velocity is exact (the substeps' means are the acceleration's integrals); the
    # position to the substeps' hold: ~h³ |da/dt| / 12 a substep (h = 0.1 ms, 300 substeps)
    np.testing.assert_allclose(palms[:, 3], 0.3 * v, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(palms[:, 0], 0.3 * x, rtol=0, atol=1e-9)
    assert set(combos) == {"FF"} and np.abs(palms[:, [1, 2, 4, 5]]).max() < 1e-12
    # without the actuator, the command itself: v = a t
    bare, _ = _palm_run(SimulatedPlant(p))
    np.testing.assert_allclose(bare[:, 3], 0.3 * t, rtol=1e-12)


def test_the_mujoco_palm_follows_the_same_acceleration():
    pytest.importorskip("mujoco")
    p = Params()
    plant = make_plant("mujoco", p, actuator=Actuator(lag_s=TAU, latency_s=DELAY))
    assert plant_actuator(plant) == Actuator(TAU, DELAY)
    palms, _ = _palm_run(plant)
    t = DT * np.arange(1, 31)
    _, v, x = _step_response(t, delay=DELAY)
    np.testing.assert_allclose(palms[:, 3], 0.3 * v, rtol=1e-9, atol=1e-12)
    # MuJoCo's semi-implicit Euler on the position: within h * v
    np.testing.assert_allclose(palms[:, 0], 0.3 * x, rtol=0, atol=1e-4 * 0.3 * v.max() + 1e-12)
    # the same command through the simulator's plant: the same palm velocity
    sim, _ = _palm_run(SimulatedPlant(p, actuator=Actuator(lag_s=TAU, latency_s=DELAY)))
    np.testing.assert_allclose(palms[:, 3], sim[:, 3], rtol=1e-9, atol=1e-12)


def test_execute_records_the_actuator_and_refuses_one_beside_a_plant_object():
    from nonprehensile.control.execute import execute
    from nonprehensile.planning.registry import plan

    pl = plan("grasp-8.2", seed=0)
    on = execute(pl, camera=None, hold_s=0.0, actuator=Actuator(lag_s=TAU, latency_s=DELAY))
    off = execute(pl, camera=None, hold_s=0.0, actuator=Actuator())
    bare = execute(pl, camera=None, hold_s=0.0)
    assert on.actuator == Actuator(TAU, DELAY) and on.summary()["actuator"] == {"lag_s": TAU, "latency_s": DELAY}
    assert off.actuator is None and off.summary()["actuator"] is None
    for name in ("t", "z", "u", "estimates", "faces"):
        assert np.array_equal(getattr(off, name), getattr(bare, name)), name
    assert not np.array_equal(on.z, bare.z)
    # the commanded input is what the run records; the palm (z) followed the lagged one
    assert math.isfinite(on.max_tracking_error_m)
    with pytest.raises(ValueError, match="^actuator:"):
        execute(pl, plant=SimulatedPlant(pl.params), actuator=Actuator(lag_s=TAU))


def test_a_study_records_the_actuator_only_when_on():
    from nonprehensile.control.robustness import robustness_from_rows, robustness_study
    from nonprehensile.planning.registry import plan

    pl = plan("grasp-8.2", seed=0)
    off = robustness_study(pl, runs=2, actuator=Actuator())
    on = robustness_study(pl, runs=2, actuator=Actuator(lag_s=TAU, latency_s=DELAY))
    assert "actuator" not in off.definition  # a store written before the actuator still matches
    assert on.definition["actuator"] == {"lag_s": TAU, "latency_s": DELAY}
    assert {k: v for k, v in on.definition.items() if k != "actuator"} == off.definition
    entry = {"definition": on.definition}
    assert robustness_from_rows(entry, []).actuator == Actuator(TAU, DELAY)
    assert robustness_from_rows({"definition": off.definition}, []).actuator is None
