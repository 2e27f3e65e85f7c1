"""`nonprehensile animate` and `nonprehensile report`: files written whole, one-line errors
(exit 2) that write nothing, and an execution file found with its plan."""

from __future__ import annotations

import os

import pytest

from cli_runner import run_main


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    from nonprehensile.control.execute import execute
    from nonprehensile.output import write_json
    from nonprehensile.planning.hybrid.planner import plan_hybrid
    from nonprehensile.planning.registry import plan

    d = tmp_path_factory.mktemp("plans")
    write_json(d / "grasp.json", plan("grasp-8.2", seed=0, keep_tree=False).to_json_dict())
    write_json(d / "empty.json", plan("grasp-8.2", seed=0, max_samples=5, keep_tree=False).to_json_dict())
    hybrid = plan_hybrid("grasp-roll-8.3", seed=0)
    write_json(d / "hybrid.json", hybrid.to_json_dict())
    run = execute(hybrid, camera=None, hold_s=0.2, seed=0)
    (d / "run").mkdir()
    # as `execute hybrid.json --out run` writes it from the plans' folder: the plan named as given
    write_json(d / "run" / "execution.json",
               {"plan": "hybrid.json", **run.summary(), "world": {"mu": run.world.mu, "m": run.world.m,
                                                                  "mu_scale": 1.0, "m_scale": 1.0},
                "trajectory": run.to_json_dict()["trajectory"]})
    return d


run = run_main


def test_animate_writes_a_gif_and_an_mp4(files, tmp_path, capsys):
    from PIL import Image

    code, out, err = run(["animate", files / "grasp.json", "--out", tmp_path / "a.gif", "--fps", 5, "--dpi", 40],
                         capsys)
    assert code == 0 and err == ""
    assert out.strip().endswith(f"wrote 8 frames (5 per second of the motion, played at 0.66 x real time) to "
                                f"{tmp_path / 'a.gif'}")
    with Image.open(tmp_path / "a.gif") as im:
        assert im.n_frames == 8
    code, out, err = run(["animate", files / "run" / "execution.json", "--out", tmp_path / "b.MP4",
                          "--max-frames", 6, "--dpi", 40], capsys)
    assert code == 0, err
    assert "execution" in out and (tmp_path / "b.MP4").stat().st_size > 0
    assert sorted(os.listdir(tmp_path)) == ["a.gif", "b.MP4"]


@pytest.mark.parametrize("args, message", [
    (["animate", "{d}/grasp.json", "--out", "{t}/a.avi"], "--out: unsupported animation format '.avi'"),
    (["animate", "{d}/grasp.json", "--out", "-"], "--out: '-' (standard output) is not accepted here"),
    (["animate", "{d}/nope.json", "--out", "{t}/a.gif"], "nope.json: no such file"),
    (["animate", "{d}/grasp.json", "--out", "{t}/missing/a.gif"], "does not exist"),
    (["animate", "{d}/grasp.json", "--out", "{t}/a.gif", "--fps", "0"], "argument --fps: must be in (0, 1000]"),
    (["animate", "{d}/grasp.json", "--out", "{t}/a.gif", "--plan", "{d}/hybrid.json"],
     "--plan is only for an execution file"),
    (["animate", "{t}/bad.json", "--out", "{t}/a.gif"], "bad.json: schema_version: Field required"),
    (["animate", "{t}/orphan.json", "--out", "{t}/a.gif"], "its plan file 'gone.json' was not found"),
    (["animate", "{d}/empty.json", "--out", "{t}/a.gif"], "empty.json: path: the plan has no steps"),
    (["report", "{d}/grasp.json", "--out", "{t}/r.txt"], "--out: expected an .html file"),
    (["report", "{d}/nope.json", "--out", "{t}/r.html"], "nope.json: no such file"),
    (["report", "{t}/bad.json", "--out", "{t}/r.html"], "bad.json: schema_version: Field required"),
])
def test_bad_input_is_one_line_exit_2_and_writes_nothing(files, tmp_path, capsys, args, message):
    (tmp_path / "bad.json").write_text('{"a": 1}')
    (tmp_path / "orphan.json").write_text('{"plan": "gone.json", "trajectory": {}}')
    before = sorted(os.listdir(tmp_path))
    code, out, err = run([a.format(d=files, t=tmp_path) for a in args], capsys)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("nonprehensile") and ": error: " in lines[0], err
    assert message in lines[0], err
    assert sorted(os.listdir(tmp_path)) == before


def test_report_writes_one_page(files, tmp_path, capsys):
    code, out, err = run(["report", files / "hybrid.json", "--out", tmp_path / "r.html", "--max-frames", 4,
                          "--dpi", 40], capsys)
    assert code == 0, err
    assert "hybrid plan report, 4 frames" in out
    page = (tmp_path / "r.html").read_text()
    assert page.startswith("<!DOCTYPE html>") and 'type="range"' in page
    code, out, err = run(["report", files / "run" / "execution.json", "--out", "-", "--max-frames", 3,
                          "--dpi", 40], capsys)
    assert code == 0 and out.startswith("<!DOCTYPE html>") and "execution report, 3 frames" in err


def test_report_of_a_results_store(files, tmp_path, capsys):
    from nonprehensile.experiments.rrt_vs_rgrrt import comparison_study
    from nonprehensile.studies import ResultsStore, run_study

    with ResultsStore(tmp_path / "study.sqlite") as store:
        run_study(comparison_study(2, 100), store, workers=0, progress=False)
    code, out, err = run(["report", tmp_path / "study.sqlite", "--out", tmp_path / "s.html"], capsys)
    assert code == 0 and "study report" in out, err
    assert "Study rrt-vs-rgrrt" in (tmp_path / "s.html").read_text()
    code, out, err = run(["report", tmp_path / "study.sqlite", "--out", tmp_path / "t.html", "--plan",
                          files / "hybrid.json"], capsys)
    assert code == 2 and "--plan is only for an execution file" in err and not (tmp_path / "t.html").exists()


def test_the_commands_restate_the_librarys_defaults():
    # the parser imports no library, so the defaults it shows are restated: held equal here
    from nonprehensile.cli import animate, report
    from nonprehensile.viz import animation
    from nonprehensile.viz import report as viz_report

    assert animate.MAX_FRAMES == animation.MAX_FRAMES
    assert animate.ANIMATION_SUFFIXES == tuple(f".{f}" for f in animation.ANIMATION_FORMATS)
    assert report.REPORT_MAX_FRAMES == viz_report.REPORT_MAX_FRAMES and report.REPORT_DPI == viz_report.REPORT_DPI
