"""Controllers and closed-loop execution: balance recovery, consistent grasp corrections,
grasp-roll-8.3 balanced closed loop, seeded runs, one-line errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nonprehensile.control.controllers import BalanceLQR, GraspTracking, keep_consistent, plan_controller
from nonprehensile.control.execute import ExecutionResult, closed_loop, draw_world, execute, run_faces
from nonprehensile.control.linearize import R_TH, balance_angle, embed
from nonprehensile.control.sensors import Camera
from nonprehensile.model import Params, contact_dynamics
from nonprehensile.model.layout import TH_O, X_O, XD_O
from nonprehensile.planning.hybrid.planner import plan_hybrid

P = Params()


@pytest.fixture(scope="module")
def plan():
    return plan_hybrid("grasp-roll-8.3", seed=0)


@pytest.fixture(scope="module")
def noisy_run(plan):
    return execute(plan, camera=Camera(), seed=3)


def test_balance_recovers_from_a_small_tilt():
    ctrl = BalanceLQR.design(P)
    x0 = np.array(ctrl.x_eq)
    x0[R_TH] += 0.05  # 2.9 degrees off the balance, everything else at rest
    run = closed_loop(P, embed(P, x0, -P.l_o), ctrl, 1.5, combination="FN")
    tilt = np.abs(run.z[:, 2] + run.z[:, 8] - balance_angle(P))  # world tilt φ - φ*
    assert set(run.combinations) == {"FN"}
    assert tilt[run.t > 1.0].max() < 0.1 * tilt[0]          # the error decays ...
    assert np.all(np.abs(run.z[-1, 9:]) < 0.05)              # ... and the palm comes to rest
    for z, u in zip(run.z[::50], run.u[::50]):               # its input never leaves FN
        assert contact_dynamics(P, z, u, "FN", 0).consistent


def test_grasp_corrections_pass_the_model_ff_test(plan, noisy_run):
    ctrl = plan_controller(plan, P)
    grasp = ctrl.controllers[0]
    assert isinstance(grasp, GraspTracking)
    check = Params(**{**P.model_dump(), "mu": P.mu * (1 - grasp.mu_margin)})
    t_jump = plan.jumps[0].t
    n = 0
    for t, zhat, u in zip(noisy_run.t, noisy_run.estimates, noisy_run.u):
        if t >= t_jump - 0.01:
            break
        if contact_dynamics(check, zhat, plan.segments[0].path.palm_accel[min(int(t / 0.01), 83)], "FF", 0).consistent:
            assert contact_dynamics(check, zhat, u, "FF", 0).consistent, t
            n += 1
    assert n > 500


def test_keep_consistent_cuts_a_tipping_push():
    from nonprehensile.model.state import flat_rest_state

    z = flat_rest_state(P)
    u = keep_consistent(P, z, (0, 0, 0), (9.0, 0, 0), "FF", 0)
    assert contact_dynamics(P, z, u, "FF", 0).consistent
    assert P.g * P.l_o / P.w_o * 0.99 < u[0] <= P.g * P.l_o / P.w_o


@pytest.fixture(scope="module")
def nominal_run(plan):
    return execute(plan, camera=None)


def test_grasp_roll_tracks_to_the_transition_closed_loop(plan, nominal_run):
    e = nominal_run
    assert e.mode_sequence[:2] == ("FF", "FN")
    assert abs(e.transition_time_s - plan.jumps[0].t) < 0.01
    # the grasp tracks to a millimetre; in the roll the TVLQR keeps the pivot inside the friction
    # cone of μ reduced by the margin, which the plan's own inputs may leave, so it departs from
    # the plan there by millimetres
    from nonprehensile.model.geometry import object_pose_world

    seg = plan.segments[0].path
    grasp = e.t <= seg.times[-1]
    ref = np.column_stack([np.interp(e.t[grasp], seg.times, seg.object_world[:, j]) for j in range(2)])
    pos = np.array([object_pose_world(z)[:2] for z in e.z[grasp]])
    assert np.max(np.linalg.norm(pos - ref, axis=1)) < 1e-3
    assert e.max_tracking_error_m < 1e-2


# the plans leave the palm at -1.1 to -1.6 rad turning at -3.5 to -5.4 rad/s: the tail levels it
# within the planners' palm acceleration limits (within (10, 10, 50) it lost the block)
def test_grasp_roll_balances_closed_loop(nominal_run):
    e = nominal_run
    assert e.mode_sequence_held and e.mode_sequence == ("FF", "FN")
    assert e.balance_time_s >= 2.0 and not e.fell


def test_an_execution_records_the_faces_it_ran_with(plan, nominal_run):
    e = nominal_run
    assert e.faces.shape == e.t.shape and not e.faces.flags.writeable
    # the roll passes 45 degrees (the balance angle is 0.85 rad) and keeps its pivot's face
    roll = np.array([c == "FN" for c in e.combinations])
    assert e.z[roll, TH_O].max() > math.pi / 4 + 0.05
    assert set(e.faces[roll].tolist()) == {plan.segments[1].face}
    assert set(e.faces[~roll].tolist()) == {plan.segments[0].face}
    assert e.to_json_dict()["trajectory"]["faces"] == e.faces.tolist()


def test_faces_left_out_are_inferred_by_the_one_rule(nominal_run):
    e = nominal_run
    kept = {k: getattr(e, k) for k in ExecutionResult.__dataclass_fields__ if k != "faces"}
    assert np.array_equal(ExecutionResult(**kept).faces, run_faces(e.world, e.z, e.combinations))
    # a run keeps its face past 45 degrees; a new run takes the face nearest the palm
    z = np.zeros((4, 12))
    z[1:, TH_O] = [0.5, 0.9, 0.9]
    assert run_faces(Params(), z, ["FN", "FN", "FN", "NN"]).tolist() == [0, 0, 0, 1]
    assert run_faces(Params(), z, ["FN", "FN", "NN", "NN"], face0=-1).tolist() == [-1, -1, 1, 1]
    with pytest.raises(ValueError, match="^faces: expected one face per sample"):
        ExecutionResult(**{**kept, "faces": [0]})


@pytest.fixture(scope="module")
def slide():
    from nonprehensile.planning.registry import plan as rrt_plan

    return rrt_plan("slide-5cm", seed=0)


def test_slide_estimator_replays_a_late_frame(slide):
    # a precise camera one frame late: the slide's filter corrects the estimate at the frame's
    # time and replays the inputs since, so the estimate stays on the truth and the TVLQR holds
    # the slide in a world with the wrong friction (correcting the present with the past's
    # innovation made the filter's high gain ring and lost the contact)
    cam = Camera(sigma_position_m=0.0, sigma_angle_rad=0.0, latency_frames=1)
    world = draw_world(slide.params, np.random.default_rng(0), mu_error=0.05, m_error=0.0)
    e = execute(slide, world=world, camera=cam, seed=0, hold_s=0.0)
    assert e.mode_sequence_held and e.final_error_m < 5e-3
    assert np.max(np.abs(e.estimates[:-1, XD_O] - e.z[:-1, XD_O])) < 5e-3
    assert np.max(np.abs(e.estimates[:-1, X_O] - e.z[:-1, X_O])) < 5e-4


def test_single_mode_slide_plan_executes_as_one_segment(slide):
    from nonprehensile.control.controllers import SlideTracking, plan_segments
    from nonprehensile.control.tvlqr import TVLQR

    segs = plan_segments(slide)
    assert len(segs) == 1 and segs[0].combination == slide.path.combinations[0]
    assert isinstance(plan_controller(slide).controllers[0], SlideTracking)
    assert isinstance(plan_controller(slide, slide_control="tvlqr").controllers[0], TVLQR)
    for kind in ("forces", "tvlqr"):
        e = execute(slide, camera=None, hold_s=0.0, controller=plan_controller(slide, slide_control=kind))
        assert e.mode_sequence == (segs[0].combination,) and e.mode_sequence_held
        assert e.final_error_m < 5e-3


def test_slide_tracking_sets_its_normal_forces(slide):
    # at the estimate the slide's outputs are what it asked for: the unloaded corner at its
    # floor, the other with its room, the acceleration along the palm the plan's plus the PD's
    from nonprehensile.control.controllers import SlideTracking

    c = SlideTracking.design(slide.path, slide.params)
    z = np.array(slide.path.z[3], dtype=float)
    z[XD_O] += 0.01
    u = c(float(slide.path.times[3]) + 1e-3, z)
    sol = contact_dynamics(slide.params, z, u, "LL", 0)
    w = slide.params.m * slide.params.g
    hi = "A" if c.low_corner == "B" else "B"
    assert sol.consistent
    assert sol.margins[f"N_{c.low_corner}"] == pytest.approx(c.forces[0] * w, rel=1e-6)
    assert sol.margins[f"N_{hi}"] == pytest.approx(c.forces[1] * w, rel=1e-6)
    with pytest.raises(ValueError, match="^forces:"):
        SlideTracking.design(slide.path, slide.params, forces=(0.05, 1.5))
    with pytest.raises(ValueError, match="^slide_control:"):
        plan_controller(slide, slide_control="pid")


@pytest.mark.slow
def test_slide_held_within_5mm_under_the_camera(slide):
    # issue 10: a slide held by its controller under the camera (1 mm / 1 deg, 250 Hz, one frame
    # late) ends within 5 mm of its planned end: mu +-20 %, m +-10 %, >= 9 of 10 seeded draws;
    # mu +-5 % keeps its combination in all of 5 (the 100-run figures: benchmarks/bench_closed_loop.py)
    ctrl = plan_controller(slide)
    for mu_error, m_error, runs, need in ((0.2, 0.1, 10, 9), (0.05, 0.0, 5, 5)):
        ok = 0
        for r in range(runs):
            world = draw_world(slide.params, np.random.default_rng([0, r]), mu_error=mu_error, m_error=m_error)
            e = execute(slide, world=world, seed=r, controller=ctrl, hold_s=0.0)
            ok += e.mode_sequence_held and e.final_error_m < 5e-3
        assert ok >= need, (mu_error, ok)


def test_execution_is_seeded(plan, noisy_run):
    again = execute(plan, camera=Camera(), seed=3)
    assert np.array_equal(again.z, noisy_run.z) and np.array_equal(again.estimates, noisy_run.estimates)
    other = execute(plan, camera=Camera(), seed=4, hold_s=0.0)
    assert not np.array_equal(other.estimates[:200], noisy_run.estimates[:200])
    w1, w2 = (draw_world(P, np.random.default_rng(7)) for _ in range(2))
    assert w1 == w2 and w1 != P


def test_result_is_immutable(noisy_run):
    with pytest.raises(ValueError):
        noisy_run.z[0, 0] = 1.0
    with pytest.raises(AttributeError):
        noisy_run.balance_time_s = 5.0
    assert set(noisy_run.summary()) >= {"mode_sequence_held", "max_tracking_error_m", "final_error", "balance_time_s"}


@pytest.mark.parametrize("kw, match", [
    (dict(hold_s=-1.0), "^hold_s:"), (dict(control_rate_hz=0), "^control_rate_hz:"),
    (dict(seed=-2), "^seed:"), (dict(world="mu"), "^world:"), (dict(camera=3), "^camera:"),
    (dict(controller=lambda t, z: z), "^controller:"),
])
def test_execute_bad_input_one_line(plan, kw, match):
    with pytest.raises(ValueError, match=match) as e:
        execute(plan, **kw)
    assert "\n" not in str(e.value)


def test_other_bad_input_one_line():
    cases = [(lambda: execute(object()), "^plan:"), (lambda: Camera(rate_hz=0), "^rate_hz:"),
             (lambda: Camera(latency_frames=-1), "^latency_frames:"),
             (lambda: draw_world(P, np.random.default_rng(0), mu_error=1.5), "^mu_error:"),
             (lambda: BalanceLQR.design(P, mu_margin=1.0), "^mu_margin:"),
             (lambda: closed_loop(P, np.zeros(12), None, math.inf, combination="FF"), "^t_final:")]
    for f, match in cases:
        with pytest.raises(ValueError, match=match) as e:
            f()
        assert "\n" not in str(e.value)


@pytest.mark.parametrize("seed", range(5))
def test_open_loop_execution_reproduces_the_planned_palm_path(seed):
    """The feed-forward input held at each 1 ms tick is the plan's at that time: node times
    that fall a few ulps off the tick (23 of seed 0's 114, 15 of seed 2's) no longer hold the
    previous input one tick longer (0.5 mm / 0.025 rad off at the plan's end before)."""
    from nonprehensile.model.layout import PALM

    r = plan_hybrid("grasp-roll-8.3", seed=seed)
    run = execute(r, feedback=False, camera=None, hold_s=0.0)
    t = np.concatenate([s.path.times for s in r.segments])
    palm = np.vstack([s.path.palm for s in r.segments])
    k = np.rint(t / 1e-3).astype(int)
    assert np.all(np.abs(k * 1e-3 - t) < 1e-9)  # every node on a tick (the jump is taken by the input)
    np.testing.assert_allclose(run.z[k][:, PALM][:, :3], palm[:, :3], rtol=0, atol=1e-9)
    np.testing.assert_allclose(run.z[k][:, PALM][:, 3:], palm[:, 3:], rtol=0, atol=1e-9)
