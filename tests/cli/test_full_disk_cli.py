"""Full disks (issue 17 item 7): every output's exit status is 1 with one line ("output not
written"), an output folder appears only with its files, and a results store is made whole or
not at all. A mocked ENOSPC everywhere; a real 64 KB tmpfs where mounting one is permitted."""

from __future__ import annotations

import errno
import json
import os
import subprocess
import uuid

import pytest

from nonprehensile import output
from cli_runner import run_main


run = run_main


def assert_disk_full(code, err):
    lines = err.strip().splitlines()
    assert code == 1 and len(lines) == 1, err
    assert lines[0].startswith("nonprehensile: error: ") and ("No space left" in lines[0] or "disk full" in lines[0])


@pytest.fixture(scope="module")
def plan_files(tmp_path_factory):
    from nonprehensile.output import write_json
    from nonprehensile.planning.hybrid.planner import plan_hybrid

    d = tmp_path_factory.mktemp("plans")
    write_json(d / "hybrid.json", plan_hybrid("grasp-roll-8.3", seed=0).to_json_dict())
    return d


def _full(*_a, **_k):
    raise OSError(errno.ENOSPC, "No space left on device")


@pytest.fixture
def full_disk(monkeypatch):
    """Every atomic write (output.open_output's fsync) and every folder made finds the disk full."""
    monkeypatch.setattr(output.os, "fsync", _full)
    monkeypatch.setattr(output.tempfile, "mkdtemp", _full)


@pytest.mark.parametrize("argv", [
    ["execute", "{p}/hybrid.json", "--out", "{t}/run", "--hold", "0.2", "--no-camera"],
    ["robustness", "{p}/hybrid.json", "--runs", "1", "--out", "{t}/run", "--hold", "0.2", "--no-camera"],
    ["joints", "{p}/hybrid.json", "--out", "{t}/j.json"],
    ["joints", "{p}/hybrid.json", "--csv", "{t}/j.csv"],
    ["plot", "{p}/hybrid.json", "--out", "{t}/s.png"],
    ["report", "{p}/hybrid.json", "--out", "{t}/r.html", "--max-frames", "2", "--dpi", "30"],
    ["simulate", "tip-over", "--out", "{t}/traj.json"],
    ["modes", "--plot", "{t}/modes.png"],
])
def test_a_full_disk_is_status_1_in_one_line_and_leaves_nothing(plan_files, tmp_path, capsys, full_disk, argv):
    out = tmp_path / "out"
    out.mkdir()
    code, _, err = run([a.format(p=plan_files, t=out) for a in argv], capsys)
    assert_disk_full(code, err)
    assert list(out.iterdir()) == []  # no empty folder, no temporary file


def test_the_demo_removes_the_folder_it_made_when_a_write_fails(tmp_path, capsys, monkeypatch):
    from nonprehensile.cli import demo

    def steps(args, out):  # the demo's first file written, the second finds the disk full
        output.write_text(out / "tip-over.png", "x", "--out")
        raise output.OutputWriteError(errno.ENOSPC, f"--out: cannot write {out / 'b'} (No space left on device)")

    monkeypatch.setattr(demo, "_steps", steps)
    code, _, err = run(["demo", "--out", tmp_path / "a" / "demo-output"], capsys)
    assert_disk_full(code, err)
    assert list(tmp_path.iterdir()) == []
    (tmp_path / "kept").mkdir()  # a folder that was there is kept, with what the demo wrote
    code, _, err = run(["demo", "--out", tmp_path / "kept"], capsys)
    assert code == 1 and [p.name for p in (tmp_path / "kept").iterdir()] == ["tip-over.png"]


def test_a_results_store_on_a_full_disk_is_status_1_and_not_half_made(tmp_path, capsys, monkeypatch):
    import sqlite3

    from nonprehensile.studies import store as store_module

    def full(con):
        con.execute("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)")
        exc = sqlite3.OperationalError("database or disk is full")
        exc.sqlite_errorcode = 13
        raise exc

    real = store_module._make_schema
    monkeypatch.setattr(store_module, "_make_schema", full)
    argv = ["experiment", "rrt-vs-rgrrt", "--runs", "1", "--samples", "10", "--results", tmp_path / "s.sqlite",
            "--workers", "1"]
    code, _, err = run(argv, capsys)
    assert_disk_full(code, err)
    assert list(tmp_path.iterdir()) == []
    monkeypatch.setattr(store_module, "_make_schema", real)
    code, _, err = run(argv, capsys)  # the next run makes it and runs
    assert code in (0, 1) and "not a nonprehensile results store" not in err, err
    assert (tmp_path / "s.sqlite").is_file()


# ------------------------------------------------------------------------------- a real tmpfs
@pytest.fixture
def tmpfs(tmp_path):
    """A 64 KB tmpfs at tmp_path/fs (skipped where mounting is not permitted)."""
    where = tmp_path / f"fs-{uuid.uuid4().hex[:8]}"
    where.mkdir()
    try:
        r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(where)], capture_output=True,
                           timeout=30)
    except (OSError, subprocess.SubprocessError):
        pytest.skip("mount is not available")
    if r.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here ({r.stderr.decode(errors='replace').strip()})")
    try:
        yield where
    finally:
        subprocess.run(["umount", str(where)], capture_output=True, timeout=30)


def test_on_a_real_full_disk_execute_leaves_no_folder(plan_files, tmpfs, capsys):
    code, _, err = run(["execute", plan_files / "hybrid.json", "--out", tmpfs / "run", "--hold", "0.2",
                        "--no-camera"], capsys)
    assert_disk_full(code, err)
    assert f"--out: cannot write {tmpfs / 'run' / 'execution.json'}" in err  # the folder asked for, not a temporary one
    assert os.listdir(tmpfs) == []


def test_on_a_real_full_disk_a_results_store_is_status_1_and_usable_next_time(tmpfs, capsys):
    path = tmpfs / "s.sqlite"
    argv = ["experiment", "rrt-vs-rgrrt", "--runs", "1", "--samples", "10", "--results", path, "--workers", "1"]
    code, _, err = run(argv, capsys)
    assert_disk_full(code, err)
    assert [p for p in os.listdir(tmpfs) if p.startswith(".")] == []  # no temporary file left
    subprocess.run(["mount", "-o", "remount,size=4m", str(tmpfs)], check=True, capture_output=True, timeout=30)
    code, out, err = run(argv, capsys)  # room again: the store is read as a store, and the study runs
    assert code in (0, 1) and "results store" not in err, err
    code, out, err = run(["experiment", "summary", path, "--json"], capsys)
    assert code == 0 and json.loads(out), err
