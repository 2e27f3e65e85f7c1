"""What a multi-mode plan records is what happened (issue 18, item 2): each jump's kind is its
guard's, and the simulator's, jump for jump; bridge steps carry their own contact forces;
replay reports per segment the jump that ends it and compares velocities on the same side of
a jump; an unsolved plan does not replay "ok"."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from nonprehensile.hybrid import PiecewiseConstantInput
from nonprehensile.model import face_index
from nonprehensile.model.guards import guard_table
from nonprehensile.model.shape import Rectangle
from nonprehensile.model.layout import TH_O
from nonprehensile.model.simulator import simulate
from nonprehensile.planning.hybrid.planner import HybridStatus, plan_hybrid
from nonprehensile.planning.tasks.multi_mode import builtin_hybrid_task_names
from nonprehensile.planning.replay import JUMP_TIME_TOL, replay
from nonprehensile.planning.hybrid.transitions import INPUT_KINDS, EdgeKind, JumpKind
from reference.contact import world_frame_contact_dynamics

#: one solved seed of every built-in multi-mode task (each with a flow edge but the grasp-rolls);
#: the other shapes' seeds are quick ones of benchmarks/results/shapes.json
SEEDS = {"grasp-roll-8.3": 0, "roll-back": 0, "toss-catch": 3, "slide-grasp-roll": 1,
         "grasp-roll-hexagon": 1, "roll-back-hexagon": 1, "roll-back-triangle": 3, "roll-back-bar": 2}
#: the tasks whose only jump is the input's separation (no flow edge, no bridge)
INPUT_ONLY = {"grasp-roll-8.3", "grasp-roll-hexagon"}


@pytest.fixture(scope="module")
def plans():
    assert set(SEEDS) == set(builtin_hybrid_task_names())
    out = {name: plan_hybrid(name, seed=seed) for name, seed in SEEDS.items()}
    for name, r in out.items():
        assert r.status is HybridStatus.SOLVED, (name, r.message)
    return out


def _simulated(r):
    """The plan's input profile in the forward simulator, as replay runs it."""
    times, accel = np.asarray(r.step_times), np.asarray(r.palm_accel)
    keep = np.append(np.diff(times) > 0, True)
    first = r.segments[0]
    return simulate(r.params, r.start_z, PiecewiseConstantInput(times[keep], accel[keep]), r.duration,
                    combination=first.combination, face=first.face, max_jumps=1000)


@pytest.mark.parametrize("name", sorted(SEEDS))
def test_every_jump_is_its_guards_kind_and_the_simulators(plans, name):
    r = plans[name]
    traj = _simulated(r)
    assert [(e.source, e.target, e.guard) for e in traj.events] == [(j.source, j.target, j.guard) for j in r.jumps]
    for j, e in zip(r.jumps, traj.events):
        assert abs(e.t - j.t) <= JUMP_TIME_TOL
        row = next(g for g in guard_table(j.source) if g.name == j.guard)
        assert isinstance(j.kind, JumpKind) and j.kind.value == row.kind == e.kind, (name, j)
        assert j.impact == row.impact
        assert j.taken_by is (EdgeKind.INPUT if row.kind in INPUT_KINDS else EdgeKind.FLOW)
        assert j.to_json_dict()["kind"] == row.kind
    if name not in INPUT_ONLY:  # a bridged flow edge: its jumps are the flow's (impact, stick)
        assert any(j.kind in (JumpKind.IMPACT, JumpKind.STICK) for j in r.jumps)
    # a combination outside the planned sequence appears only inside a landing's impact chain:
    # impacts after an impact, from the segment's combination on to the next's
    planned = set(r.sequence)
    for n, j in enumerate(r.jumps):
        if j.target not in planned:
            chain_from = max(k for k in range(n + 1) if r.jumps[k].source in planned)
            assert all(c.impact for c in r.jumps[chain_from:n + 1]), (name, j)
            after = next(c for c in r.jumps[n:] if c.target in planned)
            assert after.impact, (name, after)


@pytest.mark.parametrize("name", sorted(SEEDS))
def test_bridge_steps_carry_their_own_contact_forces(plans, name):
    """A bridged segment's coasting step, and the dwell step that starts the segment after it,
    record the contact forces of an independent world-frame contact solve at the step's start
    state and input (the palm coasting), in the step's combination."""
    r = plans[name]
    p = r.params
    if not isinstance(p.shape, Rectangle):
        pytest.skip("the reference contact solve (tests/reference/contact.py) has a rectangle's corners only")
    checked = 0
    for n, seg in enumerate(r.segments):
        path = seg.path
        z, u, f = np.asarray(path.z), np.asarray(path.palm_accel), np.asarray(path.contact_forces)
        steps = []
        if seg.bridged:
            steps.append(len(u) - 1)
        if n > 0 and r.segments[n - 1].bridged:
            steps.append(0)
        for k in steps:
            # the dwell coasts; the bridge's step has the bridge's input (a stick's: the last held)
            if k == 0:
                assert np.all(u[k] == 0.0)
            elif seg.combination in ("LL", "RR"):
                assert np.array_equal(u[k], u[k - 1])
            else:
                assert np.all(u[k] == 0.0)
            face = seg.face if k else face_index(p, float(z[k][TH_O]))
            ref = world_frame_contact_dynamics(p, z[k], u[k], seg.combination, face)
            expected = [ref.forces["A"][0], ref.forces["A"][1], ref.forces["B"][0], ref.forces["B"][1]]
            np.testing.assert_allclose(f[k], expected, rtol=1e-7, atol=1e-9, err_msg=f"{name} segment {n} step {k}")
            assert np.all(np.isfinite(f[k]))
            checked += 1
    assert checked >= (0 if name in INPUT_ONLY else 2)


@pytest.mark.parametrize("name", ["roll-back", "toss-catch", "slide-grasp-roll", "roll-back-triangle",
                                  "roll-back-hexagon", "roll-back-bar"])
def test_replay_reports_the_jump_that_ends_each_segment(plans, name):
    r = plans[name]
    rep = r.replay
    traj = _simulated(r)
    for n, seg in enumerate(rep.segments[:-1]):
        end = float(r.segments[n].path.times[-1])
        k = max(i for i, j in enumerate(r.jumps) if j.t <= end + 1e-9)  # the last of a bridge's chain
        assert r.jumps[k].target == r.segments[n + 1].combination
        assert seg.jump_time_error_s == pytest.approx(abs(traj.events[k].t - r.jumps[k].t), abs=1e-15)
    assert rep.segments[-1].jump_time_error_s is None
    # a landing's chain of several jumps ends some segment: jump n is not the one that ends segment n
    # (the block's landings; slide-grasp-roll's stick is one jump, and the triangle, the hexagon
    # and the bar land from their roll-backs' tilts in one impact, FN -> FF)
    if name in ("roll-back", "toss-catch"):
        assert len(r.jumps) > len(r.segments)


@pytest.mark.parametrize("name", sorted(SEEDS))
def test_velocities_are_compared_on_the_same_side_of_a_jump(plans, name):
    # a pre-jump node against the pre-jump state: the velocities agree to the simulator's
    # accuracy (a pre-jump node against the post-jump state was off by ~1e-4 after an impact)
    assert plans[name].replay.max_velocity_deviation < 1e-6


def test_an_unsolved_plan_does_not_replay_ok(plans):
    r = plans["roll-back"]
    unsolved = dataclasses.replace(r, status=HybridStatus.BUDGET, sequence=None, segments=(), jumps=(),
                                   message="budget: 10 samples (budget.max_samples = 10)", replay=None)
    rep = replay(unsolved)
    assert not rep.ok and not rep.combinations_match
    assert rep.reason == ("the plan is empty (status budget: budget: 10 samples (budget.max_samples = 10)): "
                          "nothing to replay")
    assert rep.to_json_dict()["ok"] is False and "\n" not in rep.reason
    rep = replay(dataclasses.replace(r, status=HybridStatus.FAILED))  # segments, but not a solved plan
    assert not rep.ok and rep.reason.startswith("the plan is not solved (status failed")


def test_replay_of_an_unsolved_plan_file_exits_1(tmp_path, capsys):
    from nonprehensile.cli import main
    from nonprehensile.output import write_json
    from nonprehensile.planning.hybrid.planner import HybridPlanner
    from nonprehensile.planning.tasks.multi_mode import load_hybrid_task

    task = load_hybrid_task("roll-back")
    tiny = task.model_copy(update={"budget": task.budget.model_copy(update={"max_samples": 5})})
    r = HybridPlanner(tiny, seed=0).solve()
    assert r.status is HybridStatus.BUDGET and not r.segments
    f = tmp_path / "unsolved.json"
    write_json(f, r.to_json_dict())
    capsys.readouterr()
    assert main(["replay", str(f)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "the plan is empty (status budget" in err[0] and "nothing to replay" in err[0]
    assert main(["replay", str(f), "--json"]) == 1
