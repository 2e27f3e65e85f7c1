"""Output options on the command line: checked before work, one-line refusals, no leftovers."""

from __future__ import annotations

import json
import os
import stat

import pytest

from nonprehensile.cli import main


def listing(d) -> list[str]:
    return sorted(p.name for p in d.iterdir())


@pytest.mark.parametrize("out", ["/sys/x.json", "FILE/x.json", "", "DIR", "/dev/null", "FIFO",
                                 "missing/x.json"])
def test_simulate_bad_out_is_one_line_exit_2(cli, one_line, tmp_path, out):
    (tmp_path / "FILE").write_text("x")
    (tmp_path / "DIR").mkdir()
    os.mkfifo(tmp_path / "FIFO")
    before = listing(tmp_path)
    r = cli("simulate", "tip-over", "--out", out, cwd=tmp_path)
    assert r.code == 2
    one_line(r.err, "--out")
    assert r.out == ""
    assert listing(tmp_path) == before
    assert listing(tmp_path / "DIR") == []


def test_rejected_plot_means_no_out_file(cli, one_line, tmp_path):
    r = cli("simulate", "tip-over", "--out", "traj.json", "--plot", "traj.xyz", cwd=tmp_path)
    assert r.code == 2
    one_line(r.err, "--plot")
    assert listing(tmp_path) == []


@pytest.mark.parametrize("argv", [
    ["plan", "grasp-8.2", "--max-samples", "5", "--out", "plan.json", "--plot", "tree.nope"],
    ["plan", "grasp-8.2", "--max-samples", "5", "--out", "plan.json", "--plot", "nodir/tree.png"],
    ["bouncing-ball", "--plot", "ball.bmp-not-a-format"],
    ["modes", "--plot", "modes.xyz"],
    ["experiment", "rrt-vs-rgrrt", "--runs", "1", "--samples", "5", "--out", "runs.json", "--plot", "h.xyz"],
])
def test_every_command_checks_plot_before_writing(argv, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--plot" in err[0]
    assert listing(tmp_path) == []


def test_out_dash_streams_json_to_stdout(cli, tmp_path):
    r = cli("simulate", "tip-over", "--out", "-", cwd=tmp_path)
    assert r.code == 0
    data = json.loads(r.out)  # stdout holds only the file
    assert data["scenario"] == "tip-over" and len(data["trajectory"]["t"]) > 100
    assert "tip-over:" in r.err  # the summary moved to stderr
    assert listing(tmp_path) == []


def test_plot_dash_streams_png(cli, tmp_path):
    r = cli("bouncing-ball", "--bounces", "3", "--plot", "-", cwd=tmp_path, text=False)
    assert r.code == 0
    assert r.out[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"3 impacts" in r.err
    assert listing(tmp_path) == []


@pytest.mark.parametrize("argv, option", [
    (["simulate", "tip-over", "--json", "--out", "-"], "--out"),
    (["simulate", "tip-over", "--out", "-", "--plot", "-"], "--plot"),
    (["modes", "--dot", "--plot", "-"], "--plot"),
])
def test_stdout_taken_once(argv, option, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"nonprehensile: error: {option}:") and "standard output" in err[0]


def test_out_file_follows_umask(cli, tmp_path):
    r = cli("simulate", "tip-over", "--out", "t.json", "--plot", "t.png", cwd=tmp_path, umask=0o022)
    assert r.code == 0, r.err
    assert stat.S_IMODE(os.stat(tmp_path / "t.json").st_mode) == 0o644
    assert stat.S_IMODE(os.stat(tmp_path / "t.png").st_mode) == 0o644
    assert listing(tmp_path) == ["t.json", "t.png"]


def test_out_symlink_is_written_through(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "results").mkdir()
    (tmp_path / "latest.json").symlink_to(tmp_path / "results" / "run1.json")
    assert main(["simulate", "tip-over", "--out", "latest.json"]) == 0
    assert (tmp_path / "latest.json").is_symlink()
    assert json.loads((tmp_path / "results" / "run1.json").read_text())["scenario"] == "tip-over"
    assert listing(tmp_path / "results") == ["run1.json"]


def test_disk_full_exit_1_one_line_no_leftover(tmp_path, monkeypatch, capsys):
    import errno

    from nonprehensile import output

    def full(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(output.os, "fsync", full)
    assert main(["simulate", "tip-over", "--out", "t.json"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["nonprehensile: error: --out: cannot write t.json (No space left on device)"]
    assert listing(tmp_path) == []


@pytest.mark.parametrize("code, status", [("EACCES", 2), ("EROFS", 2), ("EIO", 1)])
def test_oserror_at_rename_is_one_line(tmp_path, monkeypatch, capsys, code, status):
    import errno

    from nonprehensile import output

    def fail(src, dst):
        raise OSError(getattr(errno, code), os.strerror(getattr(errno, code)))

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(output.os, "replace", fail)
    assert main(["modes", "--plot", "m.png"]) == status
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("nonprehensile: error: --plot: cannot write m.png (")
    assert listing(tmp_path) == []
