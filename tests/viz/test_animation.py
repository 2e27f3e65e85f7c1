"""The animation of a plan or an execution (viz/animation.py): frames drawn from result data.

Each frame is read back from its artists and compared with the result's own numbers: the
block where the plan's object pose puts it (W, from ``object_world``, not through the model's
state maps), the palm where the plan's palm pose puts it, the forces of the planner's own
record, every force arrow inside the cone edges drawn beside it, the frame count of the
files written, and the files readable.
"""

from __future__ import annotations

import json
import math
import os

import numpy as np
import pytest

from nonprehensile.planning.hybrid.planner import plan_hybrid
from nonprehensile.planning.registry import plan
from nonprehensile.viz.animation import (
    Animator,
    Motion,
    frame_at,
    frame_times,
    load_motion,
    motion_from_execution_json,
    motion_of,
    save_animation,
)


@pytest.fixture(scope="module")
def grasp():
    return plan("grasp-8.2", seed=0, keep_tree=False)


@pytest.fixture(scope="module")
def roll():
    return plan_hybrid("grasp-roll-8.3", seed=0)


@pytest.fixture(scope="module")
def execution(roll):
    from nonprehensile.control.execute import execute

    return execute(roll, camera=None, hold_s=0.3, seed=0)


def _rect(x: float, y: float, phi: float, hl: float, hw: float) -> np.ndarray:
    # a second formulation of a rectangle's corners (complex numbers), counterclockwise from (-hl, -hw)
    c = [complex(-hl, -hw), complex(hl, -hw), complex(hl, hw), complex(-hl, hw)]
    turned = [complex(x, y) + v * complex(math.cos(phi), math.sin(phi)) for v in c]
    return np.array([[v.real, v.imag] for v in turned])


def _cross(a, b) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def test_the_block_and_the_palm_are_drawn_where_the_plan_puts_them(grasp):
    p, path = grasp.params, grasp.path
    anim = Animator(motion_of(grasp), dpi=40)
    for k in (0, 17, 60, path.n_steps):
        anim.draw(float(path.times[k]))
        x, y, phi = path.object_world[k, :3]
        assert np.allclose(anim.block.get_xy()[:4], _rect(x, y, phi, p.l_o, p.w_o), atol=1e-12)
        xm, ym, thm = path.palm[k, :3]
        assert np.allclose(anim.palm.get_xy()[:4], _rect(xm, ym, thm, p.l_m, p.w_m), atol=1e-12)
    # between two nodes: between the nodes' poses (the state is interpolated, not the pose: to 0.01 mm)
    t = 0.5 * (path.times[30] + path.times[31])
    anim.draw(float(t))
    mid = 0.5 * (path.object_world[30, :3] + path.object_world[31, :3])
    assert np.allclose(anim.block.get_xy()[:4], _rect(*mid, p.l_o, p.w_o), atol=1e-5)
    anim.close()


def test_a_frame_is_a_pure_function_of_the_result_and_the_time(grasp):
    anim = Animator(motion_of(grasp), dpi=40)
    first = anim.png(0.4)
    anim.png(1.1)
    assert anim.png(0.4) == first  # nothing of the frame drawn before is left
    assert Animator(motion_of(grasp), dpi=40).png(0.4) == first
    assert anim.png(1.1) != first


def test_a_fast_frame_has_the_pixels_of_a_full_draw(roll):
    import io

    from PIL import Image

    anim = Animator(motion_of(roll), dpi=50)
    for t in (0.2, 0.9):
        fast = anim.rgba(t)[..., :3].astype(int)
        anim.draw(t)
        buf = io.BytesIO()
        anim.fig.savefig(buf, format="png", dpi=50)
        full = np.asarray(Image.open(buf).convert("RGB")).astype(int)
        assert fast.shape == full.shape
        assert np.count_nonzero(np.abs(fast - full).max(axis=2) > 40) < 20  # anti-aliasing apart


@pytest.mark.parametrize("which", ["grasp", "execution"])
def test_no_text_overlaps_another_or_the_view(which, request, roll):
    result = request.getfixturevalue(which)
    anim = Animator(motion_of(result, plan=roll) if which == "execution" else motion_of(result), dpi=80)
    anim.draw(0.3)  # two contacts (grasp): the status's three lines
    anim.fig.canvas.draw()
    r = anim.fig.canvas.get_renderer()
    boxes = {"title": anim.title.get_window_extent(r), "status": anim.status.get_window_extent(r),
             "legend": anim.legend.get_window_extent(r), "note": anim.note.get_window_extent(r),
             "view": anim.ax.get_tightbbox(r), "timeline": anim.timeline.get_tightbbox(r)}
    fig_box = anim.fig.bbox
    names = sorted(boxes)
    for i, a in enumerate(names):
        assert fig_box.x0 - 1 <= boxes[a].x0 and boxes[a].x1 <= fig_box.x1 + 1, a  # nothing cut at the sides
        for b in names[i + 1:]:
            assert not boxes[a].overlaps(boxes[b]), (a, b)
    assert "deg" in anim.note.get_text() and "23" in anim.note.get_text()  # the table's tilt
    assert anim.ax.get_aspect() == 1.0  # equal axes: metres both ways
    anim.close()


def test_a_grasp_plan_shows_its_goal_box(grasp):
    anim = Animator(motion_of(grasp), dpi=40)
    g, tol = grasp.goal, grasp.tolerance
    assert anim.goal.get_xy() == pytest.approx((g[0] - tol[0], g[1] - tol[1]))
    assert (anim.goal.get_width(), anim.goal.get_height()) == pytest.approx((2 * tol[0], 2 * tol[1]))
    anim.close()


def test_the_forces_are_the_planners_own_record_at_the_nodes(grasp, roll):
    # path.contact_forces is the planner's record (its kernels); frames use the model's solve
    for result, paths in ((grasp, [grasp.path]), (roll, [s.path for s in roll.segments])):
        motion = motion_of(result)
        checked = 0
        for path in paths:
            for k in range(path.n_steps):
                if not path.times[k + 1] > path.times[k]:
                    continue
                fr = frame_at(motion, float(path.times[k]))
                f_a, n_a, f_b, n_b = path.contact_forces[k]
                got = {c.corner: c.force_palm for c in fr.contacts}
                assert set(got) == {c for c, letter in zip("AB", fr.combination) if letter != "N"}
                for corner, n in (("A", n_a), ("B", n_b)):
                    if corner in got:
                        assert got[corner][1] == pytest.approx(n, abs=1e-9)
                # FF splits f between the corners by convention: the total is determined
                assert sum(v[0] for v in got.values()) == pytest.approx(f_a + f_b, abs=1e-9)
                checked += 1
        assert checked > 50


@pytest.mark.parametrize("which", ["grasp", "roll"])
def test_every_force_arrow_lies_inside_the_cone_drawn_beside_it(which, request):
    result = request.getfixturevalue(which)
    motion = motion_of(result)
    anim = Animator(motion, dpi=40)
    drawn = 0
    for t in frame_times(motion, fps=60):
        fr = anim.draw(float(t))
        assert fr.consistent
        for c in fr.contacts:
            tail, tip = anim.arrow_ends[c.corner]
            force = tip - tail
            lines = anim.cones[c.corner]
            edges = [ln.get_xydata()[1] - ln.get_xydata()[0] for ln in lines]
            assert np.allclose(lines[0].get_xydata()[0], tail) and np.allclose(lines[1].get_xydata()[0], tail)
            left, right = edges  # friction_cone's rows: left edge, then right edge
            # inside the cone: right of its left edge and left of its right edge
            assert _cross(right, force) >= -1e-12 and _cross(force, left) >= -1e-12, (t, c.corner)
            # the arrow is the force, scaled, and points into the block (away from the palm)
            assert np.allclose(force, anim.metres_per_newton * c.force_world)
            assert np.linalg.norm(force) <= anim.cone_length * (1 + 1e-12)
            drawn += 1
        for corner in "AB":  # no arrow where the corner is not in contact
            assert anim.forces[corner].get_visible() == (corner in {c.corner for c in fr.contacts})
    assert drawn > 20
    anim.close()


def test_the_roll_shows_one_corner_and_the_jump_shows_the_next_segment(roll):
    motion = motion_of(roll)
    jump = roll.jumps[0]
    fr = frame_at(motion, jump.t)
    assert fr.segment == 1 and fr.combination == roll.segments[1].combination
    assert np.allclose(fr.z, roll.segments[1].path.z[0])
    just_before = frame_at(motion, jump.t - 1e-6)
    assert just_before.segment == 0 and just_before.combination == "FF"
    assert [c.corner for c in frame_at(motion, 0.9).contacts] == ["A"]
    assert motion.jumps == ((jump.t, jump.impact),)
    assert [r[2] for r in motion.runs()] == ["FF", "FN"]


def test_frame_times_every_step_of_fps_with_the_end_and_a_cap(grasp):
    motion = motion_of(grasp)
    times = frame_times(motion, fps=30)
    assert len(times) == 41 and times[0] == 0.0 and times[-1] == pytest.approx(1.32)
    assert np.allclose(np.diff(times[:-1]), 1 / 30)
    assert len(frame_times(motion, fps=1000, max_frames=25)) == 25
    with pytest.raises(ValueError, match="^fps: "):
        frame_times(motion, fps=0)
    with pytest.raises(ValueError, match="^max_frames: "):
        frame_times(motion, max_frames=1)


def test_gif_and_mp4_are_written_whole_with_the_expected_frames(grasp, tmp_path):
    from PIL import Image

    motion = motion_of(grasp)
    gif = tmp_path / "a.gif"
    n = save_animation(motion, gif, fps=5, dpi=30)
    assert n == len(frame_times(motion, fps=5)) == 8  # 0, 0.2, ..., 1.2 s and the end, 1.32 s
    times = frame_times(motion, fps=5)
    anim = Animator(motion, dpi=30)
    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames == n
        assert im.info["duration"] == pytest.approx(200, abs=10)  # 5 fps of plan time, real time
        for k in (0, 4, n - 1):  # each frame is the animator's frame at its time (a palette apart)
            im.seek(k)
            got = np.asarray(im.convert("RGB")).astype(int)
            want = anim.rgba(float(times[k]))[..., :3].astype(int)
            assert got.shape == want.shape and np.abs(got - want).mean() < 2.0
    mp4 = tmp_path / "a.mp4"
    assert save_animation(motion, mp4, fps=5, speed=0.5, dpi=30) == n
    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(mp4))
    meta = next(reader)
    assert sum(1 for _ in reader) == n and meta["fps"] == pytest.approx(2.5)
    assert sorted(os.listdir(tmp_path)) == ["a.gif", "a.mp4"]  # no temporary file left


def test_a_failed_write_leaves_the_old_file_and_no_temporary_file(grasp, tmp_path, monkeypatch):
    from matplotlib.animation import PillowWriter

    target = tmp_path / "a.gif"
    target.write_bytes(b"old")

    def fail(self):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(PillowWriter, "finish", fail)
    with pytest.raises(OSError, match="^--out: cannot write .*No space left"):
        save_animation(motion_of(grasp), target, fps=5, dpi=30)
    assert target.read_bytes() == b"old" and os.listdir(tmp_path) == ["a.gif"]
    with pytest.raises(ValueError, match=r"^--out: unsupported animation format '\.avi'"):
        save_animation(motion_of(grasp), tmp_path / "a.avi")


def test_an_execution_is_animated_from_its_samples(roll, execution, tmp_path):
    motion = motion_of(execution, plan=roll)
    assert motion.kind == "execution" and motion.params == execution.world
    assert len(motion.t) == len(execution.t) and motion.combinations == execution.combinations
    p = execution.world
    from nonprehensile.model.geometry import object_pose_world

    anim = Animator(motion, dpi=40)
    for k in (0, 400, len(execution.t) - 1):
        anim.draw(float(execution.t[k]))
        assert np.allclose(anim.block.get_xy()[:4], _rect(*object_pose_world(execution.z[k]), p.l_o, p.w_o))
    # the file `execute --out` writes gives the same motion
    f = tmp_path / "execution.json"
    f.write_text(json.dumps({"plan": "plan.json", "mode_sequence": list(execution.mode_sequence),
                             "mode_sequence_held": execution.mode_sequence_held, "feedback": True,
                             "world": {"mu": p.mu, "m": p.m, "mu_scale": 1.0, "m_scale": 1.0},
                             **{"trajectory": execution.to_json_dict()["trajectory"]}}))
    (tmp_path / "plan.json").write_text(json.dumps(roll.to_json_dict()))
    loaded, data = load_motion(f)
    assert np.array_equal(loaded.z, motion.z) and np.array_equal(loaded.faces, motion.faces)
    assert loaded.params.mu == p.mu and loaded.title.startswith("grasp-roll-8.3: execution (closed loop)")
    assert data["_plan"].task == "grasp-roll-8.3"


def test_execution_files_and_motions_refuse_bad_data_in_one_line(roll):
    good = {"world": {"mu": 1.5, "m": 0.075}, "trajectory": {"t": [0.0, 0.001], "z": [[0.0] * 12] * 2,
                                                             "u": [[0.0] * 3] * 2, "combinations": ["FF", "FF"]}}
    assert len(motion_from_execution_json(good, roll).t) == 2
    cases = [
        ({"world": good["world"]}, "^x: trajectory: missing"),
        ({**good, "trajectory": {**good["trajectory"], "z": [[0.0] * 11] * 2}}, "^x: trajectory.z: expected rows of 12"),
        ({**good, "trajectory": {**good["trajectory"], "combinations": ["FF", "XX"]}},
         "^x: trajectory.combinations.1: unknown combination 'XX'"),
        ({**good, "trajectory": {**good["trajectory"], "t": [0.0]}}, "^x: trajectory: t, z, u and combinations"),
        ({"trajectory": good["trajectory"]}, "^x: world: missing"),
    ]
    for data, match in cases:
        with pytest.raises(ValueError, match=match):
            motion_from_execution_json(data, roll, "x: ")
    # a simulation that stopped on a NaN state: shown up to its last finite sample
    nan = {**good, "trajectory": {**good["trajectory"], "z": [[0.0] * 12, [None] * 12]}}
    assert len(motion_from_execution_json(nan, roll).t) == 1
    with pytest.raises(ValueError, match="^motion: t, z, u, combinations, faces and segment"):
        Motion("plan", "", None, [0.0], np.zeros((2, 12)), np.zeros((1, 3)), ("FF",), [0], [0])
    with pytest.raises(ValueError, match="^motion: t and segment must be non-decreasing"):
        Motion("plan", "", None, [1.0, 0.0], np.zeros((2, 12)), np.zeros((2, 3)), ("FF", "FF"), [0, 0], [0, 0])
    with pytest.raises(ValueError, match="^result: expected a Plan "):
        motion_of({"t": []})


def test_frames_are_read_only(grasp):
    fr = frame_at(motion_of(grasp), 0.3)
    with pytest.raises(ValueError):
        fr.block[0, 0] = 1.0
    with pytest.raises(ValueError):
        motion_of(grasp).z[0, 0] = 1.0


def test_both_viewers_read_an_executions_recorded_faces_or_the_one_rule(roll, execution, tmp_path):
    from nonprehensile.control.execute import run_faces
    from nonprehensile.viz.time_plots import time_series

    (tmp_path / "plan.json").write_text(json.dumps(roll.to_json_dict()))
    p = execution.world
    base = {"plan": "plan.json", "world": {"mu": p.mu, "m": p.m}, "feedback": True}
    traj = execution.to_json_dict()["trajectory"]
    assert traj["faces"] == execution.faces.tolist()
    # recorded faces are taken as they are (here planted: 1 from sample 10 on) ...
    planted = [0] * 10 + [1] * (len(traj["faces"]) - 10)
    new, old = tmp_path / "new.json", tmp_path / "old.json"
    new.write_text(json.dumps({**base, "trajectory": {**traj, "faces": planted}}))
    assert load_motion(new)[0].faces.tolist() == planted
    assert time_series(new).faces.tolist() == planted[:-1]
    # ... and a file written before they were recorded gets the one rule, in both viewers
    old.write_text(json.dumps({**base, "trajectory": {k: v for k, v in traj.items() if k != "faces"}}))
    rule = run_faces(execution.world, execution.z, execution.combinations, roll.segments[0].face)
    assert load_motion(old)[0].faces.tolist() == rule.tolist() == execution.faces.tolist()
    assert time_series(old).faces.tolist() == rule.tolist()[:-1]
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({**base, "trajectory": {**traj, "faces": ["A"] * len(planted)}}))
    with pytest.raises(ValueError, match=r"bad.json: trajectory.faces: expected a list of whole numbers"):
        load_motion(bad)
