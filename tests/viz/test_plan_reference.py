"""Files name files relative to themselves (issue 17 item 4): an execution file's ``plan`` is
resolved against the execution file's own folder, never the current one, and checked against
the task, seed and SHA-256 it records, wherever it is read (plot, animate, report, joints)."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from pathlib import Path

import pytest

from nonprehensile.cli import main
from nonprehensile.viz.animation import load_motion
from nonprehensile.viz.data import execution_plan, relative_path
from nonprehensile.viz.time_plots import time_series
from cli_runner import run_main


run = run_main


@pytest.fixture(scope="module")
def hybrid_json():
    from nonprehensile.planning.hybrid.planner import plan_hybrid

    return json.dumps(plan_hybrid("grasp-roll-8.3", seed=0).to_json_dict())


@pytest.fixture(scope="module")
def layout(tmp_path_factory, hybrid_json):
    """The issue's reproduction: ``exp/plan.json`` (grasp-roll-8.3) executed into ``exp/run``
    from inside ``exp/``; the parent folder and an unrelated one each hold another plan.json."""
    root = tmp_path_factory.mktemp("layout")
    exp = root / "exp"
    exp.mkdir()
    (exp / "plan.json").write_text(hybrid_json)
    other = json.loads(hybrid_json)
    other["task"] = "grasp-8.2"  # another plan (another task, another digest)
    (root / "plan.json").write_text(json.dumps(other))
    (root / "elsewhere").mkdir()
    (root / "elsewhere" / "plan.json").write_text(json.dumps(other))
    old = os.getcwd()
    os.chdir(exp)
    try:
        code = main(["execute", "plan.json", "--out", "run", "--hold", "0.3", "--no-camera"])
    finally:
        os.chdir(old)
    assert code in (0, 1)
    return root


def _copy(layout, tmp_path) -> Path:
    dest = tmp_path / "copy"
    shutil.copytree(layout, dest)
    return dest


def test_an_execution_records_its_plan_relative_to_itself_with_task_seed_and_digest(layout):
    d = json.loads((layout / "exp" / "run" / "execution.json").read_text())
    assert d["plan"] == os.path.join("..", "plan.json")
    assert (d["plan_task"], d["plan_seed"]) == ("grasp-roll-8.3", 0)
    assert d["plan_sha256"] == hashlib.sha256((layout / "exp" / "plan.json").read_bytes()).hexdigest()


@pytest.mark.parametrize("where", ["", "elsewhere", "exp/run"])
def test_the_plan_an_execution_ran_is_found_from_any_working_directory(layout, monkeypatch, where):
    monkeypatch.chdir(layout / where)  # the parent and "elsewhere" hold another plan.json
    f = os.path.relpath(layout / "exp" / "run" / "execution.json")
    motion, data = load_motion(f)
    assert motion.title.startswith("grasp-roll-8.3: execution") and data["_plan"].task == "grasp-roll-8.3"
    assert Path(data["_plan_path"]).resolve() == (layout / "exp" / "plan.json").resolve()
    s = time_series(f)
    assert s.planned is not None and s.planned.kind == "multi-mode plan"


def test_report_of_the_reproduction_titles_the_plan_it_ran(layout, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(layout)  # beside another plan.json, as in the issue
    code, _, err = run(["report", "exp/run/execution.json", "--out", tmp_path / "r.html", "--max-frames", 2,
                        "--dpi", 30], capsys)
    assert code == 0, err
    html = (tmp_path / "r.html").read_text()
    assert "<title>grasp-roll-8.3: execution" in html and "grasp-8.2" not in html


def _one_line_error(code, err, *fragments):
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("nonprehensile: error: "), err
    for f in fragments:
        assert f in lines[0], err


@pytest.mark.parametrize("command", [["plot", "--out", "{t}/s.png"], ["animate", "--out", "{t}/a.gif"],
                                     ["report", "--out", "{t}/r.html"]])
def test_a_tampered_plan_path_is_refused_in_one_line(layout, tmp_path, monkeypatch, capsys, command):
    root = _copy(layout, tmp_path)
    f = root / "exp" / "run" / "execution.json"
    d = json.loads(f.read_text())
    d["plan"] = os.path.join("..", "..", "plan.json")  # the parent's plan: another task
    f.write_text(json.dumps(d))
    monkeypatch.chdir(root)
    argv = [command[0], f] + [a.format(t=tmp_path) for a in command[1:]]
    code, _, err = run(argv, capsys)
    _one_line_error(code, err, f"{f}: plan: ", "task grasp-8.2", "task grasp-roll-8.3")
    assert not any(p.suffix in (".png", ".gif", ".html") for p in tmp_path.iterdir())


def test_an_edited_or_missing_plan_is_refused_in_one_line(layout, tmp_path, capsys):
    root = _copy(layout, tmp_path)
    f = root / "exp" / "run" / "execution.json"
    plan = root / "exp" / "plan.json"
    plan.write_text(plan.read_text() + "\n")  # the same plan, re-written: another digest
    code, _, err = run(["plot", f, "--out", tmp_path / "s.png"], capsys)
    _one_line_error(code, err, f"{f}: plan: ", "SHA-256 differs from plan_sha256")
    plan.unlink()
    code, _, err = run(["plot", f, "--out", tmp_path / "s.png"], capsys)
    _one_line_error(code, err, f"{f}: plan: ", "'../plan.json' was not found")
    d = json.loads(f.read_text())
    d["plan_sha256"] = "xyz"
    f.write_text(json.dumps(d))
    code, _, err = run(["plot", f, "--out", tmp_path / "s.png"], capsys)
    _one_line_error(code, err, f"{f}: plan_sha256: ")
    assert not (tmp_path / "s.png").exists()


def test_plan_given_with_the_option_must_be_the_recorded_task_and_seed(layout, capsys, tmp_path):
    f = layout / "exp" / "run" / "execution.json"
    code, _, err = run(["plot", f, "--out", tmp_path / "s.png", "--plan", layout / "plan.json"], capsys)
    _one_line_error(code, err, "--plan: ", "task grasp-8.2")
    code, _, err = run(["plot", f, "--out", tmp_path / "s.png", "--plan", layout / "exp" / "plan.json"], capsys)
    assert code == 0, err
    code, _, err = run(["plot", layout / "exp" / "plan.json", "--out", tmp_path / "t.png", "--plan",
                        layout / "plan.json"], capsys)
    _one_line_error(code, err, "--plan is only for an execution file")


def test_a_moved_folder_still_finds_its_plan(layout, tmp_path, monkeypatch):
    dest = tmp_path / "somewhere" / "else"
    dest.mkdir(parents=True)
    shutil.copytree(layout / "exp", dest / "exp2")  # the folder with its plan, elsewhere
    (tmp_path / "plan.json").write_text((layout / "plan.json").read_text())
    monkeypatch.chdir(tmp_path)
    motion, data = load_motion(dest / "exp2" / "run" / "execution.json")
    assert data["_plan"].task == "grasp-roll-8.3" and motion.title.startswith("grasp-roll-8.3")


def test_an_older_execution_file_is_read_beside_itself_never_the_current_folder(layout, tmp_path, monkeypatch):
    root = _copy(layout, tmp_path)
    f = root / "exp" / "run" / "execution.json"
    d = json.loads(f.read_text())
    for key in ("plan_task", "plan_seed", "plan_sha256"):
        del d[key]
    d["plan"] = "plan.json"  # as typed in exp/, as older versions wrote it
    f.write_text(json.dumps(d))
    monkeypatch.chdir(root)  # holds another plan.json: not taken
    plan, found = execution_plan(d, f)
    assert plan.task == "grasp-roll-8.3" and found.resolve() == (root / "exp" / "plan.json").resolve()
    (root / "exp" / "plan.json").unlink()
    with pytest.raises(ValueError, match=r": plan: its plan file 'plan.json' was not found beside the execution"):
        execution_plan(d, f)
    assert execution_plan(d, f, required=False) == (None, None)


def test_joints_records_its_plan_or_execution_relative_to_its_file(layout, tmp_path, monkeypatch, capsys):
    # an execution file is followed (its executed palm path) and recorded relative to the output
    (tmp_path / "ex").mkdir()
    code, _, err = run(["joints", layout / "exp" / "run" / "execution.json", "--out", tmp_path / "ex" / "j.json"],
                       capsys)
    assert code in (0, 1), err
    d = json.loads((tmp_path / "ex" / "j.json").read_text())
    assert (tmp_path / "ex" / d["execution"]).resolve() == (layout / "exp" / "run" / "execution.json").resolve()
    monkeypatch.chdir(layout / "exp")
    (tmp_path / "out").mkdir()
    code, _, err = run(["joints", "plan.json", "--out", tmp_path / "out" / "j.json"], capsys)
    assert code in (0, 1), err
    d = json.loads((tmp_path / "out" / "j.json").read_text())
    assert (tmp_path / "out" / d["plan"]).resolve() == (layout / "exp" / "plan.json").resolve()
    assert d["plan_task"] == "grasp-roll-8.3" and len(d["plan_sha256"]) == 64


def test_relative_paths_follow_symbolic_links_of_folders(tmp_path):
    (tmp_path / "real" / "run").mkdir(parents=True)
    (tmp_path / "link").symlink_to(tmp_path / "real")
    (tmp_path / "plan.json").write_text("{}")
    rel = relative_path(tmp_path / "plan.json", tmp_path / "link" / "run")
    assert (tmp_path / "link" / "run" / rel).resolve() == (tmp_path / "plan.json").resolve()
