"""Issue 17's smaller points at the command line: each input either works honestly or is
refused with one line naming its field (exit 2), writing nothing."""

from __future__ import annotations

import os

import numpy as np
import pytest

from cli_runner import run_main


run = run_main


@pytest.fixture(scope="module")
def plan_file(tmp_path_factory):
    """A single-mode plan file (grasp-8.2, 1.32 s: played at 0.66 x real time by default)."""
    from nonprehensile.output import write_json
    from nonprehensile.planning.registry import plan

    d = tmp_path_factory.mktemp("plans")
    write_json(d / "grasp.json", plan("grasp-8.2", seed=0, keep_tree=False).to_json_dict())
    return d / "grasp.json"


def gif_delays(path):
    from PIL import Image

    with Image.open(path) as im:
        out = []
        for k in range(im.n_frames):
            im.seek(k)
            out.append(im.info["duration"])
    return out


def test_animate_fps_below_what_a_frame_can_last_is_refused_naming_fps(plan_file, tmp_path, capsys):
    code, out, err = run(["animate", plan_file, "--out", tmp_path / "a.gif", "--fps", "0.001"], capsys)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("nonprehensile: error: --fps: 0.001 frames a second")
    assert "655.35 s" in err
    assert os.listdir(tmp_path) == []
    code, _, err = run(["animate", plan_file, "--out", tmp_path / "a.mp4", "--fps", "0.001"], capsys)
    assert code == 2 and "--fps:" in err and os.listdir(tmp_path) == []


def test_animate_fps_just_above_the_bound_writes_its_frames(plan_file, tmp_path, capsys):
    code, out, err = run(["animate", plan_file, "--out", tmp_path / "a.gif", "--fps", "0.5", "--dpi", 30], capsys)
    assert code == 0, err
    assert gif_delays(tmp_path / "a.gif")[0] == 2000  # a frame every 2 s of the motion, real time


def test_animate_faster_than_a_gif_shows_drops_frames_and_says_the_real_speed(plan_file, tmp_path, capsys):
    gif = tmp_path / "a.gif"
    code, out, err = run(["animate", plan_file, "--out", gif, "--fps", "1000", "--speed", "100", "--dpi", 30],
                         capsys)
    assert code == 0, err
    delays = gif_delays(gif)
    assert min(delays) >= 20  # never a delay a browser would slow down to 100 ms
    assert "fewer than --fps 1000, as a GIF plays at most 50 frames a second" in out
    # the speed it says is the speed the file plays at: motion time over the delays' sum
    said = float(out.split("played at ")[1].split(" x real time")[0])
    from nonprehensile.viz.animation import load_motion

    motion, _ = load_motion(plan_file)
    assert said == pytest.approx(motion.duration / (sum(delays[:-1]) / 1000), rel=5e-3)


def test_animate_gif_delays_keep_the_speed_without_accumulating_round_off(plan_file, tmp_path, capsys):
    # 30 frames a second is 33.3 ms, not a whole number of centiseconds: 30, 40, 30, ... ms
    gif = tmp_path / "a.gif"
    code, out, err = run(["animate", plan_file, "--out", gif, "--fps", "30", "--speed", "1", "--dpi", 30], capsys)
    assert code == 0, err
    from nonprehensile.viz.animation import frame_times, load_motion

    motion, _ = load_motion(plan_file)
    times = frame_times(motion, 30.0)
    delays = np.array(gif_delays(gif)[:-1])
    starts = np.r_[0, np.cumsum(delays)] / 1000.0
    assert np.max(np.abs(starts - (times - times[0]))) <= 0.005 + 1e-9  # each frame within 5 ms of its time
    assert "played at 1 x real time" in out


def test_animate_speed_without_fps_plays_30_frames_a_second_as_help_says(plan_file, tmp_path, capsys):
    gif = tmp_path / "a.gif"
    code, out, err = run(["animate", plan_file, "--out", gif, "--speed", "0.5", "--dpi", 30], capsys)
    assert code == 0, err
    assert "(60 per second of the motion, played at 0.5 x real time)" in out


@pytest.mark.parametrize("argv", [["plot", "{f}", "--what", "forces", "--out", "{t}/x.png"], ["replay", "{f}"],
                                  ["animate", "{f}", "--out", "{t}/a.gif"], ["plan", "{f}"]])
def test_a_results_store_given_as_a_plan_says_what_reads_it(tmp_path, capsys, argv):
    import sqlite3

    store = tmp_path / "study.sqlite"
    with sqlite3.connect(store) as db:
        db.execute("create table runs (id integer)")
    db.close()
    code, out, err = run([a.format(f=store, t=tmp_path) for a in argv], capsys)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "not UTF-8" not in err
    assert f"{store}: an SQLite database (a study's results store?), not a text file" in err
    assert "report FILE.sqlite" in err and "experiment summary FILE.sqlite" in err
    assert sorted(os.listdir(tmp_path)) == ["study.sqlite"]

