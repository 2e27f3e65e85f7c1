"""Smoothing (issue 21 item 3) checked against the model, not against smoothing's own output:
the smoothed plan simulated open loop by the forward simulator, and at ≥ 8 of its samples inside every
step the model's contact solve (``contact_dynamics``) of the claimed combination consistent,
with the task's normal-force floor and friction reserve; the palm limits on the simulated
palm; the jerk and effort by :func:`~nonprehensile.planning.cost.plan_cost`; the replay's jumps."""

from __future__ import annotations

import numpy as np
import pytest

from nonprehensile.planning.cost import plan_cost
from nonprehensile.planning.plan import as_plan
from nonprehensile.planning.replay import JUMP_TIME_TOL, POSITION_TOL, replay

N_CHECK = 8


def _raw(task: str, seed: int = 0):
    from nonprehensile.planning.hybrid.planner import plan_hybrid
    from nonprehensile.planning.registry import plan
    from nonprehensile.planning.tasks.multi_mode import builtin_hybrid_task_names

    if task in builtin_hybrid_task_names():
        return as_plan(plan_hybrid(task, seed=seed))
    return as_plan(plan(task, seed=seed, keep_tree=False))


def _model_check(plan) -> None:
    """Simulate ``plan`` open loop, sampled 2 N_CHECK times a step (the simulator's own samples,
    not interpolated: a pivot's corner moves on a circle); at every sample strictly inside a step
    (at least N_CHECK), the claimed combination consistent in the model with the margins, and
    the palm within its limits."""
    from nonprehensile.hybrid import PiecewiseConstantInput
    from nonprehensile.model.dynamics import contact_dynamics
    from nonprehensile.model.simulator import simulate

    p, s = plan.params, plan.settings
    times, accel = np.asarray(plan.step_times), np.asarray(plan.palm_accel)
    keep = np.append(np.diff(times) > 0, True)
    first = plan.segments[0]
    h = min(float(np.min(np.diff(np.asarray(seg.path.times)))) for seg in plan.segments)
    traj = simulate(p, plan.start_z, PiecewiseConstantInput(times[keep], accel[keep]), plan.duration,
                    combination=first.combination, face=first.face, sample_dt=h / (2 * N_CHECK))
    ts, zs = np.asarray(traj.t), np.asarray(traj.z)
    floor = s.margins.floor_newtons(p) * (1 - 1e-9)
    mu_fixed = p.mu * s.margins.mu_fraction
    lim = s.palm_limits
    for seg in plan.segments:
        t = np.asarray(seg.path.times)
        for k in range(seg.path.n_steps):
            u = np.asarray(seg.path.palm_accel[k])
            assert np.hypot(u[0], u[1]) <= lim.accel and abs(u[2]) <= lim.angular_accel
            inside = np.flatnonzero((ts > t[k] + 1e-12) & (ts < t[k + 1] - 1e-12))
            assert inside.size >= N_CHECK
            for i in inside:
                z = zs[i]
                sol = contact_dynamics(p, z, u, seg.combination, seg.face)
                where = f"{seg.combination} at t = {ts[i]:.5f} s"
                assert sol.consistent, where
                contacts = [c for c, letter in zip("AB", seg.combination, strict=True) if letter != "N"]
                for c in contacts:
                    assert sol.forces[c][1] >= floor, where
                if seg.combination == "FF":
                    f = sol.forces["A"][0] + sol.forces["B"][0]
                    assert mu_fixed * (sol.forces["A"][1] + sol.forces["B"][1]) >= abs(f), where
                elif "F" in seg.combination:
                    c = "AB"[seg.combination.index("F")]
                    assert mu_fixed * sol.forces[c][1] >= abs(sol.forces[c][0]), where
                assert np.hypot(z[9], z[10]) <= lim.speed and abs(z[11]) <= lim.angular_speed, where


def _check_smoothed(raw, new) -> None:
    before, after = plan_cost(raw), plan_cost(new)
    assert before.jerk_rms >= 10.0 * after.jerk_rms
    assert after.effort < before.effort
    _model_check(new)
    rep = replay(new)
    assert rep.ok, rep.reason
    assert rep.jumps_match and rep.max_object_deviation_m <= POSITION_TOL
    assert [(j.source, j.target) for j in new.jumps] == [(j.source, j.target) for j in raw.jumps]
    assert all(abs(a.t - b.t) <= JUMP_TIME_TOL for a, b in zip(new.jumps, raw.jumps, strict=True))
    assert [s.combination for s in new.segments] == [s.combination for s in raw.segments]


@pytest.mark.parametrize("task", ["grasp-8.2", "slide-roll"])
def test_single_mode_smoothed_plan_holds_in_the_model(task):
    from nonprehensile.planning.smoothing import check_plan_steps, smooth

    raw = _raw(task)
    new = smooth(raw)
    _check_smoothed(raw, new)
    assert check_plan_steps(new, N_CHECK) == (True, None)


@pytest.mark.slow
def test_multi_mode_smoothed_plan_keeps_its_jump():
    from nonprehensile.planning.smoothing import check_plan_steps, smooth

    raw = _raw("grasp-roll-8.3")
    new = smooth(raw)
    _check_smoothed(raw, new)
    assert check_plan_steps(new, N_CHECK) == (True, None)
    assert len(new.jumps) == 1 and new.jumps[0].guard == raw.jumps[0].guard


def test_same_seed_same_smoothed_plan_bit_for_bit():
    from nonprehensile.planning.smoothing import smooth

    a, b = smooth(_raw("grasp-8.2")), smooth(_raw("grasp-8.2"))
    # every step, node, force and jump the same (the diagnostics' wall times differ)
    assert a.segments == b.segments and a.jumps == b.jumps and a.start_z.tobytes() == b.start_z.tobytes()
    assert np.asarray(a.palm_accel).tobytes() == np.asarray(b.palm_accel).tobytes()
    assert a.diagnostics.message == b.diagnostics.message


def test_the_raw_plan_fails_the_smoothness_bar():
    """The properties above can fail: the raw plan's jerk is not 10x below itself."""
    raw = _raw("grasp-8.2")
    with pytest.raises(AssertionError):
        _check_smoothed(raw, raw)


def test_a_plan_through_a_flow_jump_is_not_smoothed():
    from nonprehensile.planning.smoothing import SmoothingFailure, smooth

    with pytest.raises(SmoothingFailure, match="segment 0 \\(FN\\) ends in the simulator's bridge"):
        smooth(_raw("roll-back"))


def test_check_plan_steps_finds_a_broken_step():
    import dataclasses

    from nonprehensile.planning.smoothing import check_plan_steps, smooth

    new = smooth(_raw("grasp-8.2"))
    seg = new.segments[0]
    u = np.array(seg.path.palm_accel)
    u[5] += (30.0, 0.0, 0.0)  # beyond the grasp's friction cone
    path = dataclasses.replace(seg.path, palm_accel=u)
    bad = dataclasses.replace(new, segments=(dataclasses.replace(seg, path=path),))
    ok, why = check_plan_steps(bad, N_CHECK)
    assert not ok and "step 5" in why


@pytest.mark.parametrize("options, field", [({"substeps": 0}, "substeps"), ({"jerk_weight": -1.0}, "jerk_weight"),
                                            ({"shortcut": 1.5}, "shortcut")])
def test_bad_options_name_their_field(options, field):
    from nonprehensile.errors import InputError
    from nonprehensile.planning.smoothing import smooth

    with pytest.raises(InputError, match=f"^{field}"):
        smooth(_raw("grasp-8.2"), **options)
