"""plan_margins(): a plan's smallest normal force, largest |f|/(mu N) and the mu it needs.

Checked against hand-derived statics (a block held on a tilted, accelerating palm; a block
balanced on a corner of a palm accelerating upward), against an independent Newton-Euler of
the rigid grasp along planned grasp paths, and for properties of the planners' plans.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from nonprehensile.model import Params
from nonprehensile.model.geometry import face_index
from nonprehensile.model.layout import OBJECT, PALM, TH_M, TH_O, THD_M, UTH, UX, UY, X_M, X_O, XD_M, Y_M, Y_O, YD_M
from nonprehensile.model.state import flat_rest_state, make_state
from nonprehensile.planning.hybrid.planner import plan_hybrid
from nonprehensile.planning.margins import PlanMargins, plan_margins
from nonprehensile.planning.palm.propagators import object_world_state
from nonprehensile.planning.palm.result import PlanPath, PlanResult
from nonprehensile.planning.registry import plan
from nonprehensile.planning.tasks.single_mode import load_task
from reference.contact import world_frame_contact_dynamics

DT = 0.01


def _plan_of(params, zs, us, combs, times=None, mode="grasp"):
    """A hand-built single-mode plan through the nodes ``zs`` under the inputs ``us``."""
    zs = np.asarray(zs, dtype=float)
    k = len(combs)
    times = np.arange(k + 1) * DT if times is None else np.asarray(times, dtype=float)
    path = PlanPath(times=times, object_world=object_world_state(zs), object_palm=zs[:, OBJECT],
                    palm=zs[:, PALM], palm_accel=np.asarray(us, dtype=float).reshape(k, 3),
                    contact_forces=np.zeros((k, 4)), combinations=tuple(combs))
    return PlanResult(status="solved", planner="rg-rrt", mode=mode, seed=0, samples=k + 1, iterations=k,
                      time_s=0.0, goal_distance=0.0, dt=DT, goal=zs[-1, OBJECT], tolerance=np.ones(6),
                      start_z=zs[0], path=path, params=params)


def _held_on_palm(p, alpha, ax):
    """One FF step of a flat block held on a palm tilted by alpha, at rest, then accelerating
    along W's x at ax: the palm translates, the block moves with it (no rotation)."""
    z0 = flat_rest_state(p, q_m=(0.0, 0.0, alpha))
    z1 = z0.copy()
    z1[X_M] += 0.5 * ax * DT ** 2
    z1[XD_M] += ax * DT
    return _plan_of(p, [z0, z1], [(ax, 0.0, 0.0)], ["FF"])


@pytest.mark.parametrize("alpha, ax", [(0.0, 0.0), (0.3, 0.0), (-0.4, 0.0), (0.0, 2.0), (0.2, -1.5)])
def test_a_held_block_has_its_static_forces(alpha, ax):
    p = Params()
    m = plan_margins(_held_on_palm(p, alpha, ax))
    # in palm axes the block's acceleration is R^T (ax, 0) and gravity R^T (0, -g):
    # the contacts supply m (a - g), the torque about the COM is zero (no rotation)
    c, s = math.cos(alpha), math.sin(alpha)
    f = p.m * (ax * c + p.g * s)
    n = p.m * (-ax * s + p.g * c)
    # torque balance about the COM with corners at (-l_o, -w_o), (l_o, -w_o):
    # l_o (N_B - N_A) + w_o f = 0
    n_a = 0.5 * (n + p.w_o * f / p.l_o)
    n_b = 0.5 * (n - p.w_o * f / p.l_o)
    assert m.n_points == 2 and m.n_inconsistent == 0
    assert m.min_normal_N == pytest.approx(min(n_a, n_b), rel=1e-12, abs=1e-15)
    assert m.min_normal_fraction == pytest.approx(min(n_a, n_b) / (p.m * p.g), rel=1e-12, abs=1e-15)
    assert m.weight_N == pytest.approx(p.m * p.g, rel=1e-15)
    assert m.mu_needed == pytest.approx(abs(f) / n, rel=1e-12, abs=1e-15)
    assert m.max_friction_ratio == pytest.approx(abs(f) / (p.mu * n), rel=1e-12, abs=1e-15)
    if ax == 0.0:  # at rest the grasp needs exactly the incline's tangent
        assert m.mu_needed == pytest.approx(abs(math.tan(alpha)), abs=1e-15)
    if f != 0.0:  # the lighter corner is the one the friction force turns away from
        assert m.min_normal_at.corner == ("B" if f > 0 else "A")
    at = m.max_friction_at
    assert (at.corner, at.combination, at.segment, at.step, at.end, at.node, at.t) == ("AB", "FF", 0, 0, "start", 0, 0.0)


def test_a_block_balanced_on_its_corner_presses_with_its_weight_and_needs_no_friction():
    # a block taller than long balances below theta = pi/4 (face 0): the COM right above
    # corner A; a palm accelerating upward at a only adds m a to the normal
    p = Params(l_o=0.02, w_o=0.03)
    theta = math.atan2(p.l_o, p.w_o)
    a = 2.0
    z0 = make_state(q_o=(-p.l_o, p.w_m + math.hypot(p.l_o, p.w_o), theta))
    z1 = z0.copy()
    z1[Y_M] += 0.5 * a * DT ** 2  # the palm rises; the block rides along (z is relative to M)
    z1[YD_M] += a * DT
    m = plan_margins(_plan_of(p, [z0, z1], [(0.0, a, 0.0)], ["FN"], mode="roll"))
    assert m.n_inconsistent == 0
    assert m.min_normal_N == pytest.approx(p.m * (p.g + a), rel=1e-12)
    assert m.min_normal_at.corner == "A"
    assert m.mu_needed == pytest.approx(0.0, abs=1e-12) and m.max_friction_at.corner == "A"


def test_zero_length_steps_are_skipped_and_flight_has_no_contact():
    p = Params()
    z = flat_rest_state(p)
    # a kick at a zero-length step would tip the block: it holds no input, so it is not measured
    m = plan_margins(_plan_of(p, [z, z, z], [(50.0, 0.0, 0.0), (0.0, 0.0, 0.0)], ["FF", "FF"], times=[0.0, 0.0, DT]))
    assert m.n_points == 2 and m.n_inconsistent == 0
    assert m.min_normal_N == pytest.approx(0.5 * p.m * p.g, rel=1e-12) and m.min_normal_at.step == 1
    up = z.copy()
    up[Y_O] += 0.01
    fl = _plan_of(p, [up, up], [(0.0, -p.g, 0.0)], ["NN"], mode="free-flight")
    f = plan_margins(fl)
    assert (f.min_normal_N, f.min_normal_fraction, f.min_normal_at) == (None, None, None)
    assert (f.max_friction_ratio, f.mu_needed, f.max_friction_at) == (None, None, None)
    d = f.to_json_dict()
    assert d["min_normal_N"] is None and d["mu_needed"] is None and d["segments"][0]["n_points"] == 2


def test_the_report_is_frozen_and_json():
    m = plan_margins(_held_on_palm(Params(), 0.3, 1.0))
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.mu_needed = 0.0
    d = json.loads(json.dumps(m.to_json_dict(), allow_nan=False))
    assert d["mu_needed"] == m.mu_needed and d["max_friction_at"]["corner"] == "AB"
    assert d["min_normal_at"]["node"] == m.min_normal_at.node and len(d["segments"]) == 1


def test_other_params_change_mu_not_the_sticking_forces():
    r = _held_on_palm(Params(), 0.3, 1.0)
    a, b = plan_margins(r), plan_margins(r, Params(mu=0.75))
    assert b.mu == 0.75 and b.mu_needed == pytest.approx(a.mu_needed, rel=1e-14)
    assert b.max_friction_ratio == pytest.approx(2.0 * a.max_friction_ratio, rel=1e-14)


@pytest.mark.parametrize("bad, params, msg", [
    ({"path": []}, None, "plan: expected a Plan (got dict); read plan files with planning.plan_file.load_plan"),
    (None, None, "plan: expected a Plan (got NoneType); read plan files with planning.plan_file.load_plan"),
    ("held", {"mu": 1.0}, "params: expected a nonprehensile.model.Params (got dict)"),
    ("held", 1.5, "params: expected a nonprehensile.model.Params (got float)"),
])
def test_bad_input_is_one_line_naming_it(bad, params, msg):
    if bad == "held":
        bad = _held_on_palm(Params(), 0.0, 0.0)
    with pytest.raises(ValueError) as exc:
        plan_margins(bad, params)
    assert str(exc.value) == msg


# ------------------------------------------------------------------ the planners' plans

def _grasp_reference(r):
    """Independent rigid-grasp Newton-Euler at both ends of every step: (min corner normal,
    max |f|/N of the totals).  The block is flat and fixed in M at c = (x_o, y_o): its
    acceleration in M is R^T a_m + thdd J c - thd^2 c; N_A, N_B by the torque about the COM."""
    p, path = r.params, r.path
    lo, hi = math.inf, 0.0
    for k in range(path.n_steps):
        u = path.palm_accel[k]
        for z in (path.z[k], path.z[k + 1]):
            c, s = math.cos(z[TH_M]), math.sin(z[TH_M])
            cx, cy = z[X_O], z[Y_O]
            om, al = z[THD_M], u[UTH]
            ax = c * u[UX] + s * u[UY] - al * cy - om * om * cx
            ay = -s * u[UX] + c * u[UY] + al * cx - om * om * cy
            f = p.m * (ax + p.g * s)
            n = p.m * (ay + p.g * c)
            tau = p.I_o * al
            n_a = (p.l_o * n + p.w_o * f - tau) / (2 * p.l_o)
            n_b = (p.l_o * n - p.w_o * f + tau) / (2 * p.l_o)
            lo, hi = min(lo, n_a, n_b), max(hi, abs(f) / n)
    return lo, hi


@pytest.fixture(scope="module")
def plans():
    out = {}
    for task in ("grasp-8.2", "roll-balance", "slide-5cm"):
        for seed in (0, 1, 2):
            out[task, seed] = plan(task, seed=seed, keep_tree=False)
    for seed in (0, 1):
        out["grasp-roll-8.3", seed] = plan_hybrid("grasp-roll-8.3", seed=seed)
    return out


def _solved(r):
    return bool(r.status)


def test_every_plan_stays_inside_its_cones_with_positive_normals(plans):
    for key, r in plans.items():
        assert _solved(r), key
        m = plan_margins(r)
        assert isinstance(m, PlanMargins)
        assert m.n_inconsistent == 0, key
        assert m.min_normal_N > 0.0 and m.min_normal_fraction == pytest.approx(m.min_normal_N / m.weight_N), key
        if key[0] == "slide-5cm":  # a pure slide has no fixed corner
            assert m.mu_needed is None and m.max_friction_ratio is None and m.max_friction_at is None, key
            continue
        # the planner keeps every sticking contact strictly in its cone
        assert 0.0 <= m.mu_needed <= m.mu * (1 + 1e-9), key
        assert m.mu_needed == pytest.approx(m.max_friction_ratio * m.mu, rel=1e-14), key
        segs = m.segments
        assert m.mu_needed == max(s.mu_needed for s in segs if s.mu_needed is not None), key
        assert m.min_normal_N == min(s.min_normal_N for s in segs), key
        assert m.n_points == sum(s.n_points for s in segs), key


def test_the_grasp_margins_equal_an_independent_newton_euler(plans):
    for seed in (0, 1, 2):
        r = plans["grasp-8.2", seed]
        lo, hi = _grasp_reference(r)
        m = plan_margins(r)
        assert m.min_normal_N == pytest.approx(lo, rel=1e-9, abs=1e-12)
        assert m.mu_needed == pytest.approx(hi, rel=1e-9)
        assert m.n_points == 2 * r.path.n_steps


def test_a_hybrid_plan_reports_each_segment(plans):
    h = plans["grasp-roll-8.3", 0]
    m = plan_margins(h)
    assert [s.combinations for s in m.segments] == [(s.combination,) for s in h.segments]
    assert m.max_friction_at.segment in range(len(h.segments))
    seg = h.segments[m.max_friction_at.segment]
    assert seg.path.times[m.max_friction_at.node] == m.max_friction_at.t
    # the roll's fixed corner is A (FN), the grasp's cone is the totals'
    assert m.max_friction_at.corner == ("AB" if seg.combination == "FF" else "A")


# Worked out from the thesis's numbers, not from the product: a 75 g block on a table tilted
# 23°, so the weight in the plane is m g sin(23°), and every task's floor is 5 % of it.
_THESIS_WEIGHT_N = 0.075 * 9.81 * math.sin(math.radians(23.0))


@pytest.mark.parametrize("task", ["grasp-8.2", "roll-balance", "slide-5cm"])
def test_every_plan_keeps_its_corners_above_the_normal_floor(plans, task):
    t = load_task(task)
    assert t.margins.normal_floor == 0.05  # the documented default every built-in task keeps
    floor = 0.05 * _THESIS_WEIGHT_N
    for seed in (0, 1, 2):
        r = plans[task, seed]
        p, path = r.params, r.path
        assert p.m * p.g == pytest.approx(_THESIS_WEIGHT_N, rel=1e-12)
        face = face_index(p, float(r.start_z[TH_O]))  # a single-mode plan keeps its start's face
        lowest = math.inf
        for k in range(path.n_steps):
            comb, u = path.combinations[k], path.palm_accel[k]
            for z in (path.z[k], path.z[k + 1]):
                sol = world_frame_contact_dynamics(p, z, u, comb, face)
                assert not sol.singular, (task, seed, k)
                for letter, corner in zip(comb, "AB"):
                    if letter != "N":
                        lowest = min(lowest, sol.forces[corner][1])
        # every corner in contact, at both ends of every step, keeps the floor (to round-off)
        assert lowest >= floor * (1 - 1e-6), (task, seed, lowest, floor)


def test_the_floor_in_newtons_is_the_fraction_of_the_weight_in_the_plane():
    from nonprehensile.planning.palm.limits import Margins

    assert Margins().floor_newtons(Params()) == pytest.approx(0.05 * _THESIS_WEIGHT_N, rel=1e-12)
    assert Margins(normal_floor=0.2).floor_newtons(Params(m=0.3)) == pytest.approx(
        0.2 * 0.3 * 9.81 * math.sin(math.radians(23.0)), rel=1e-12)
