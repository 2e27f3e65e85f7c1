"""Planning with margins and palm limits: no plan exceeds them, and they do what they are for.

The palm's motion is read off the plans' own model states and inputs (``z`` palm slots and
``palm_accel``), independently of the kernels' test; the contact margins are measured with
:func:`nonprehensile.planning.margins.plan_margins` (the model's contact solve), and what
they buy is checked by replaying plans open loop in a world with less friction.
"""

import math

import numpy as np
import pytest

from nonprehensile.model.layout import TH_M, THD_M, XD_M, YD_M, X_M, Y_M
from nonprehensile.planning.hybrid.planner import plan_hybrid
from nonprehensile.planning.tasks.multi_mode import load_hybrid_task
from nonprehensile.planning.palm.limits import DEFAULT_MARGINS, DEFAULT_PALM_LIMITS, Margins, PalmLimits, Reach
from nonprehensile.planning.margins import plan_margins
from nonprehensile.planning.replay import replay
from nonprehensile.planning.registry import plan
from nonprehensile.planning.tasks.single_mode import builtin_task_names, load_task, task_from_mapping, builtin_task_data

TOL = 1e-9


def _paths(result):
    if hasattr(result, "segments"):
        return [s.path for s in result.segments]
    return [result.path]


def _peaks(result):
    v = w = a = al = 0.0
    for p in _paths(result):
        z = np.asarray(p.z)
        u = np.asarray(p.palm_accel).reshape(-1, 3)
        v = max(v, float(np.max(np.hypot(z[:, XD_M], z[:, YD_M]))))
        w = max(w, float(np.max(np.abs(z[:, THD_M]))))
        if u.size:
            a = max(a, float(np.max(np.hypot(u[:, 0], u[:, 1]))))
            al = max(al, float(np.max(np.abs(u[:, 2]))))
    return v, w, a, al


def _within(result, lim):
    v, w, a, al = _peaks(result)
    return (v <= lim.speed + TOL and w <= lim.angular_speed + TOL and a <= lim.accel + TOL
            and al <= lim.angular_accel + TOL), (v, w, a, al)


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n == "slide-roll" else n
                                  for n in builtin_task_names()])
def test_no_single_mode_plan_exceeds_the_default_palm_limits(name):
    lim = load_task(name).palm_limits
    if name == "grasp-8.1":  # the thesis's planner: no limits (its task file)
        assert lim == PalmLimits.none()
        return
    assert lim == DEFAULT_PALM_LIMITS
    solved = 0
    for seed in range(3):
        r = plan(name, seed=seed, keep_tree=False)
        if r.path is None or not r.status:
            continue
        solved += 1
        ok, peaks = _within(r, lim)
        assert ok, f"{name} seed {seed}: palm peaks {peaks} exceed {lim}"
    assert solved >= 1


@pytest.mark.parametrize("name", ["grasp-roll-8.3", "roll-back", "slide-grasp-roll"])
def test_no_hybrid_plan_exceeds_the_default_palm_limits(name):
    lim = load_hybrid_task(name).palm_limits
    for seed in range(2):
        r = plan_hybrid(name, seed=seed)
        if not r.status:
            continue
        ok, peaks = _within(r, lim)
        assert ok, f"{name} seed {seed}: palm peaks {peaks} exceed {lim}"
        # the bridges (the palm coasting into a jump) are in the segments' paths too
        assert all(_within(r, lim)[0] for _ in r.segments)


def test_the_limits_bind_a_plan_that_would_exceed_them():
    # without limits, grasp-8.2's plans spin the palm up faster than 100 rad/s²; with
    # that limit they do not (the test above could fail)
    free = load_task("grasp-8.2").model_copy(update={"palm_limits": PalmLimits.none()})
    tight = load_task("grasp-8.2").model_copy(update={"palm_limits": PalmLimits(angular_accel=100.0, accel=10.0)})
    peaks_free = [_peaks(plan(free, seed=s, keep_tree=False)) for s in range(2)]
    assert max(p[3] for p in peaks_free) > 100.0
    for s in range(2):
        r = plan(tight, seed=s, keep_tree=False)
        if r.status:
            assert _within(r, tight.palm_limits)[0]


def test_a_tilt_limit_keeps_the_palm_near_level():
    lim = PalmLimits(tilt=0.15)
    t = load_task("grasp-8.2").model_copy(update={"palm_limits": lim})
    free = plan(load_task("grasp-8.2").model_copy(update={"palm_limits": PalmLimits.none()}), seed=0, keep_tree=False)
    assert np.max(np.abs(np.asarray(free.path.z)[:, TH_M])) > 0.15  # θ_m: the limit binds
    r = plan(t, seed=0, keep_tree=False)
    assert r.path is not None and np.max(np.abs(np.asarray(r.path.z)[:, TH_M])) <= 0.15 + TOL


def test_a_reach_disc_keeps_the_palm_inside():
    lim = PalmLimits(reach=Reach(center=(0.0, -0.3), radius=0.45))
    t = load_task("grasp-8.2").model_copy(update={"palm_limits": lim})
    r = plan(t, seed=0, keep_tree=False)
    assert r.status
    z = np.asarray(r.path.z)
    assert np.max(np.hypot(z[:, X_M] - 0.0, z[:, Y_M] + 0.3)) <= 0.45 + TOL


@pytest.mark.parametrize("name", ["grasp-8.2", "roll-balance"])
def test_plans_keep_their_default_contact_margins(name):
    m = load_task(name).margins
    assert m == DEFAULT_MARGINS
    for seed in range(3):
        r = plan(name, seed=seed, keep_tree=False)
        assert r.status
        rep = plan_margins(r)
        mu = r.params.mu
        # a fixed contact uses at most μ (1 − friction margin), less the cone floor
        assert rep.mu_needed <= mu * m.mu_fraction + 1e-9, (seed, rep.mu_needed)
        assert rep.min_normal_fraction >= m.normal_floor - 1e-6, (seed, rep.min_normal_fraction)


@pytest.mark.parametrize("name", ["grasp-8.2", "roll-balance"])
def test_with_the_default_margins_open_loop_plans_hold_under_mu_less_10_percent(name):
    held = 0
    for seed in range(5):
        r = plan(name, seed=seed, keep_tree=False)
        world = r.params.from_mapping({**r.params.to_dict(), "mu": 0.9 * r.params.mu})
        held += replay(r, params=world).combinations_match
    assert held >= 4  # 20 seeds: benchmarks/bench_margins.py


def test_without_margins_some_plan_breaks_under_mu_less_10_percent():
    # the comparison that makes the test above mean something
    t = load_task("roll-balance").model_copy(update={"margins": Margins.none()})
    broke = 0
    for seed in range(5):
        r = plan(t, seed=seed, keep_tree=False)
        broke += not replay(r, params=r.params.from_mapping({**r.params.to_dict(), "mu": 0.9 * r.params.mu})).combinations_match
    assert broke >= 1


@pytest.mark.parametrize("field, value, message", [
    ("margins", {"friction": 1.0}, "margins.friction"),
    ("margins", {"normal_floor": True}, "margins.normal_floor"),
    ("palm_limits", {"tilt": 0.0}, "palm_limits.tilt"),
    ("margins", {"normal_floor": -0.1}, "margins.normal_floor"),
    ("margins", {"frction": 0.1}, "margins.frction"),
    ("palm_limits", {"speed": -1.0}, "palm_limits.speed"),
    ("palm_limits", {"angular_accel": float("nan")}, "palm_limits.angular_accel"),
    ("palm_limits", {"reach": {"radius": 0.0}}, "palm_limits.reach.radius"),
])
def test_bad_margins_and_limits_are_one_line_naming_the_field(field, value, message):
    data = builtin_task_data("grasp-8.2")
    data[field] = value
    with pytest.raises(ValueError) as exc:
        task_from_mapping(data)
    text = str(exc.value)
    assert message in text and "\n" not in text


def test_limits_round_trip_through_a_task_file():
    data = builtin_task_data("grasp-8.2")
    data["palm_limits"] = {"speed": 1.0, "angular_speed": math.inf, "reach": {"center": [0.0, -0.3], "radius": 0.5}}
    t = task_from_mapping(data)
    again = task_from_mapping(t.to_yaml_dict())
    assert again.palm_limits == t.palm_limits
    none = task_from_mapping({**builtin_task_data("grasp-8.2"), "palm_limits": PalmLimits().model_dump(mode="json")})
    assert task_from_mapping(none.to_yaml_dict()).palm_limits.reach is None


def test_replay_refuses_a_first_input_that_the_world_cannot_hold():
    # the simulator starts in the plan's first combination as given: replay checks that the
    # first input is consistent with it in the world's parameters, for both kinds of plan
    for r in (plan("roll-balance", seed=0, keep_tree=False), plan_hybrid("grasp-roll-8.3", seed=0)):
        slippery = r.params.from_mapping({**r.params.to_dict(), "mu": 0.05})
        rep = replay(r, params=slippery)
        assert not rep.ok and "first input is not consistent" in rep.reason
        assert replay(r).ok
