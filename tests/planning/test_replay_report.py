"""replay(): ok only when the plan is reproduced; otherwise the first divergence, on one line."""

import dataclasses

import numpy as np
import pytest

from nonprehensile.model import Params
from nonprehensile.planning.replay import ANGLE_TOL, POSITION_TOL, replay
from nonprehensile.planning.registry import plan


@pytest.fixture(scope="module")
def grasp_plan():
    r = plan("grasp-8.1", seed=0, keep_tree=False)
    assert r.path.n_steps > 20
    return r


def _with(r, **path_fields):
    return dataclasses.replace(r, path=dataclasses.replace(r.path, **path_fields))


def test_a_plan_replays_ok(grasp_plan):
    rep = replay(grasp_plan)
    assert rep.ok and rep.reason is None and rep.combinations_match
    d = rep.to_json_dict()
    assert d["ok"] is True and d["reason"] is None


@pytest.mark.parametrize("du", [(50.0, 0.0, 0.0), (0.0, -30.0, 0.0)])
def test_a_changed_input_is_named_at_its_step(grasp_plan, du):
    # a palm kick at step 5 breaks the grasp there; steps 0-4 are unchanged
    pa = grasp_plan.path.palm_accel.copy()
    pa[5] += du
    rep = replay(_with(grasp_plan, palm_accel=pa))
    assert not rep.ok and not rep.combinations_match
    assert rep.reason.startswith("the simulation jumped FF->") and "(step 5, " in rep.reason
    assert rep.reason.endswith("; the plan has no jump")
    assert "\n" not in rep.reason and rep.to_json_dict()["reason"] == rep.reason


def test_position_deviation_over_the_tolerance(grasp_plan):
    ow = grasp_plan.path.object_world.copy()
    ow[7, 0] += 2 * POSITION_TOL  # the plan claims a pose the simulation does not reach
    rep = replay(_with(grasp_plan, object_world=ow))
    assert rep.combinations_match and not rep.ok
    assert rep.reason == ("the object deviates from the plan at node 7 (t = 0.070 s): "
                          "position by 2 mm (tolerance 1 mm)")


def test_deviation_within_the_tolerance_is_ok(grasp_plan):
    ow = grasp_plan.path.object_world.copy()
    ow[7, 0] += 0.5 * POSITION_TOL
    ow[9, 2] += 0.5 * ANGLE_TOL
    rep = replay(_with(grasp_plan, object_world=ow))
    assert rep.ok and rep.max_object_deviation_m == pytest.approx(0.5 * POSITION_TOL, rel=1e-6)


def test_angle_deviation_over_the_tolerance(grasp_plan):
    ow = grasp_plan.path.object_world.copy()
    ow[9, 2] += 2 * ANGLE_TOL
    rep = replay(_with(grasp_plan, object_world=ow))
    assert not rep.ok and rep.reason.startswith("the object deviates from the plan at node 9 (t = 0.090 s): angle")


def test_the_earliest_divergence_is_reported(grasp_plan):
    ow = grasp_plan.path.object_world.copy()
    ow[3, 1] += 5 * POSITION_TOL  # node 3 (t = 0.03 s) comes before the kick at step 5
    pa = grasp_plan.path.palm_accel.copy()
    pa[5] += (50.0, 0.0, 0.0)
    rep = replay(_with(grasp_plan, object_world=ow, palm_accel=pa))
    assert rep.reason.startswith("the object deviates from the plan at node 3 ")


def test_a_simulation_that_stops_early(monkeypatch, grasp_plan):
    import nonprehensile.model.simulator as sim

    real = sim.simulate

    def short(params, z0, u, t_final, **kw):  # as if the simulator had stopped half way
        return real(params, z0, u, 0.5 * t_final, **kw)

    monkeypatch.setattr(sim, "simulate", short)
    rep = replay(grasp_plan)
    t_final = grasp_plan.path.times[-1]
    assert not rep.ok and not rep.combinations_match
    assert rep.reason.startswith(f"the simulation stopped at t = {0.5 * t_final:.3f} s of {t_final:.3f} s")


def test_replay_arguments():
    with pytest.raises(ValueError, match="^plan: expected a Plan "):
        replay({"path": {}})
    r = plan("grasp-8.1", seed=0, max_samples=50, keep_tree=False)
    with pytest.raises(ValueError, match="^params: expected a nonprehensile.model.Params"):
        replay(r, params={"m": 0.1})
    rep = replay(r, params=Params())
    # 50 samples leave grasp-8.1 unsolved with no step towards its goal: nothing to replay
    assert r.path.n_steps == 0 and not r.solved
    assert not rep.ok and rep.reason == "the plan is empty (status approximate): nothing to replay"
    assert replay(plan("grasp-8.1", seed=0, keep_tree=False), params=Params()).ok


def test_non_grasp_plan_replays_ok():
    r = plan("roll-balance", seed=0, keep_tree=False)
    assert r.solved
    rep = replay(r)
    assert rep.ok, rep.reason
    # the palm's motion is replayed, not just the object: a wrong start is caught
    bad = dataclasses.replace(r, start_z=r.start_z + np.r_[np.zeros(8), 0.05, np.zeros(3)])
    assert not replay(bad).ok


def test_termination_is_the_simulators_enum_and_json_keeps_its_value(grasp_plan):
    from nonprehensile.hybrid import Termination
    from nonprehensile.planning.replay import EMPTY_PLAN

    rep = replay(grasp_plan)
    assert rep.termination is Termination.END_TIME
    assert rep.to_json_dict()["termination"] == "end time reached"
    empty = _with(grasp_plan, times=grasp_plan.path.times[:1], object_world=grasp_plan.path.object_world[:1],
                  object_palm=grasp_plan.path.object_palm[:1], palm=grasp_plan.path.palm[:1],
                  palm_accel=grasp_plan.path.palm_accel[:0], contact_forces=grasp_plan.path.contact_forces[:0],
                  combinations=())
    status = type(empty.status)
    rep = replay(dataclasses.replace(empty, status=status("solved")))  # no step: a start in its goal
    assert rep.ok and rep.termination is None and rep.to_json_dict()["termination"] == EMPTY_PLAN == "empty plan"
    rep = replay(dataclasses.replace(empty, status=status("approximate")))
    assert not rep.ok and rep.reason == "the plan is empty (status approximate): nothing to replay"


def test_a_multi_mode_simulation_that_stops_after_its_last_jump(monkeypatch):
    # the jumps all match, yet the run ends short of the plan: the replay must say so
    import nonprehensile.model.simulator as sim
    from nonprehensile.planning.hybrid.planner import plan_hybrid
    from nonprehensile.planning.plan import as_plan

    p = as_plan(plan_hybrid("grasp-roll-8.3", seed=0))
    assert p.status and p.jumps and replay(p).ok
    t_final, t_cut = p.duration, p.jumps[-1].t + 0.5 * (p.duration - p.jumps[-1].t)
    real = sim.simulate

    def short(params, z0, u, t_end, **kw):
        return real(params, z0, u, min(t_end, t_cut), **kw)

    monkeypatch.setattr(sim, "simulate", short)
    rep = replay(p)
    assert rep.jumps_match and not rep.ok
    assert rep.reason.startswith(f"the simulation stopped at t = {t_cut:.3f} s of {t_final:.3f} s")
