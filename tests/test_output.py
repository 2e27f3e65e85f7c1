"""The one output writer (nonprehensile.output): checks, atomicity, umask, '-', symlinks."""

from __future__ import annotations

import errno
import json
import os
import stat
import sys

import matplotlib.pyplot as plt
import pytest

from nonprehensile import output
from nonprehensile.output import (
    OutputError,
    OutputWriteError,
    check_output,
    open_output,
    save_figure,
    write_json,
    write_text,
)


@pytest.fixture
def umask():
    """Set the process umask for one test, restored afterwards."""
    old = os.umask(0o022)
    os.umask(old)

    def set_(mask: int) -> None:
        os.umask(mask)

    yield set_
    os.umask(old)


def mode_of(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


@pytest.mark.parametrize("mask, expected", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_new_file_follows_umask(tmp_path, umask, mask, expected):
    umask(mask)
    target = tmp_path / "a.json"
    write_json(target, {"a": 1})
    assert mode_of(target) == expected


def test_existing_file_keeps_its_mode(tmp_path, umask):
    umask(0o022)
    target = tmp_path / "a.txt"
    target.write_text("old")
    os.chmod(target, 0o640)
    write_text(target, "new")
    assert target.read_text() == "new" and mode_of(target) == 0o640


def test_symlink_is_followed_and_kept(tmp_path):
    real = tmp_path / "data" / "real.json"
    real.parent.mkdir()
    real.write_text("{}")
    link = tmp_path / "link.json"
    link.symlink_to(real)
    write_json(link, {"x": 2})
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert json.loads(real.read_text()) == {"x": 2}
    assert sorted(p.name for p in real.parent.iterdir()) == ["real.json"]  # no temp file
    # A dangling link: its target is created.
    gone = tmp_path / "data" / "new.json"
    link2 = tmp_path / "link2.json"
    link2.symlink_to(gone)
    write_text(link2, "hi")
    assert link2.is_symlink() and gone.read_text() == "hi"


def test_stdout(capsys):
    write_json("-", {"a": [1, 2]})
    assert json.loads(capsys.readouterr().out) == {"a": [1, 2]}


def test_figure_to_stdout_is_png_bytes(capsysbinary):
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    save_figure(fig, "-")
    plt.close(fig)
    assert capsysbinary.readouterr().out[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("suffix, magic", [(".png", b"\x89PNG"), (".pdf", b"%PDF"), (".svg", b"<?xml")])
def test_figure_formats_by_suffix(tmp_path, suffix, magic):
    fig, ax = plt.subplots()
    target = tmp_path / f"f{suffix}"
    save_figure(fig, target)
    plt.close(fig)
    assert target.read_bytes().startswith(magic)
    assert [p.name for p in tmp_path.iterdir()] == [target.name]


def test_bad_figure_format_refused_before_anything(tmp_path):
    with pytest.raises(OutputError, match=r"^--plot: unsupported picture format '\.xyz'"):
        check_output(tmp_path / "f.xyz", "--plot", figure=True)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("make, fragment", [
    (lambda d: str(d), "is a directory"),
    (lambda d: "", "empty path"),
    (lambda d: str(d / "a\0b"), "NUL"),
    (lambda d: str(d / "missing" / "x.json"), "does not exist"),
    (lambda d: (d / "FILE").write_text("x") and str(d / "FILE" / "x.json"), "FILE is not a directory"),
    (lambda d: "/dev/null", "character device"),
    (lambda d: "/sys/x.json", "cannot write /sys/x.json"),  # refused even for root
])
def test_refused_paths_name_the_option(tmp_path, make, fragment):
    path = make(tmp_path)
    before = sorted(p.name for p in tmp_path.iterdir())
    with pytest.raises(OutputError) as exc:
        check_output(path, "--out")
    assert str(exc.value).startswith("--out: ") and fragment in str(exc.value)
    assert "\n" not in str(exc.value)
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_fifo_refused_without_blocking(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with pytest.raises(OutputError, match="is a FIFO"):
        write_json(fifo, {})
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)  # left as it was


def test_symlink_to_directory_refused(tmp_path):
    (tmp_path / "d").mkdir()
    (tmp_path / "l").symlink_to(tmp_path / "d")
    with pytest.raises(OutputError, match="is a directory"):
        check_output(tmp_path / "l")


def test_symlink_loop_refused(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    a.symlink_to(b)
    b.symlink_to(a)
    with pytest.raises(OutputError, match="^--out: "):
        check_output(a)


def test_failure_while_writing_keeps_the_old_file_and_no_temp(tmp_path):
    target = tmp_path / "a.txt"
    target.write_text("old")
    with pytest.raises(RuntimeError):
        with open_output(target) as fh:
            fh.write("half")
            raise RuntimeError("boom")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]


def test_unserialisable_json_leaves_no_file(tmp_path):
    with pytest.raises(TypeError):
        write_json(tmp_path / "a.json", {"x": object()})
    assert list(tmp_path.iterdir()) == []


def test_disk_full_is_a_write_error_with_errno(tmp_path, monkeypatch):
    def full(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(output.os, "fsync", full)
    with pytest.raises(OutputWriteError) as exc:
        write_json(tmp_path / "a.json", {"x": 1}, "--out")
    assert exc.value.errno == errno.ENOSPC
    assert str(exc.value) == f"--out: cannot write {tmp_path / 'a.json'} (No space left on device)"
    assert list(tmp_path.iterdir()) == []


def test_nonfinite_numbers_become_null(tmp_path):
    write_json(tmp_path / "a.json", {"a": float("nan"), "b": [float("-inf"), 1.0]})
    assert json.loads((tmp_path / "a.json").read_text()) == {"a": None, "b": [None, 1.0]}


def test_no_suffix_figure_is_png(tmp_path):
    assert check_output(tmp_path / "picture", "--plot", figure=True).format == "png"


def test_stdout_can_be_refused():
    with pytest.raises(OutputError, match="standard output"):
        check_output("-", "--out-dir", allow_stdout=False)


def test_binary_stdout_is_not_closed(capsysbinary):
    with open_output("-", binary=True) as fh:
        fh.write(b"abc")
    assert not sys.stdout.closed
    assert capsysbinary.readouterr().out == b"abc"


# ------------------------------------------------------------------ output folders (issue 17 item 7)
def _full(*_a, **_k):
    raise OSError(errno.ENOSPC, "No space left on device")


def test_a_new_output_folder_appears_only_with_its_files(tmp_path, umask):
    umask(0o027)
    target = tmp_path / "run"
    with output.output_folder(target) as where:
        write_text(where / "a.txt", "a")
        assert not target.exists() and where.parent == tmp_path  # a hidden sibling until the end
        write_text(where / "b.txt", "b")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
    assert sorted(p.name for p in target.iterdir()) == ["a.txt", "b.txt"]
    assert mode_of(target) == 0o750  # 0o777 & ~umask, not mkdtemp's 0o700


@pytest.mark.parametrize("failure", [KeyboardInterrupt, RuntimeError])
def test_a_failed_output_folder_leaves_nothing(tmp_path, monkeypatch, failure):
    target = tmp_path / "run"
    with pytest.raises(failure):
        with output.output_folder(target) as where:
            write_text(where / "a.txt", "a")
            raise failure()
    assert list(tmp_path.iterdir()) == []
    # a full disk on the second file: no folder, and the message names the folder asked for
    monkeypatch.setattr(output.os, "fsync", _full)
    with pytest.raises(OutputWriteError) as exc:
        with output.output_folder(target, "--out") as where:
            write_text(where / "a.txt", "a", "--out")
    assert exc.value.errno == errno.ENOSPC and list(tmp_path.iterdir()) == []
    assert str(exc.value) == f"--out: cannot write {target / 'a.txt'} (No space left on device)"


def test_making_an_output_folder_on_a_full_disk_is_a_write_error(tmp_path, monkeypatch):
    monkeypatch.setattr(output.tempfile, "mkdtemp", _full)
    with pytest.raises(OutputWriteError) as exc:
        with output.output_folder(tmp_path / "run", "--out"):
            pass
    assert exc.value.errno == errno.ENOSPC and list(tmp_path.iterdir()) == []
    assert str(exc.value) == f"--out: cannot create {tmp_path / 'run'} (No space left on device)"


def test_an_existing_output_folder_is_written_into_and_kept(tmp_path):
    (tmp_path / "old.txt").write_text("kept")
    with pytest.raises(RuntimeError):
        with output.output_folder(tmp_path) as where:
            assert where == tmp_path
            write_text(where / "a.txt", "a")
            raise RuntimeError()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "old.txt"]


def test_an_output_folder_made_meanwhile_gets_the_files(tmp_path):
    target = tmp_path / "run"
    with output.output_folder(target) as where:
        write_text(where / "a.txt", "a")
        target.mkdir()
        (target / "theirs.txt").write_text("t")
    assert sorted(p.name for p in target.iterdir()) == ["a.txt", "theirs.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_an_unstaged_output_folder_is_removed_with_the_parents_it_made(tmp_path):
    target = tmp_path / "a" / "b" / "out"
    with pytest.raises(OutputWriteError):
        with output.output_folder(target, staged=False) as where:
            assert where == target and target.is_dir()  # there at once: written as the work goes
            write_text(where / "x.txt", "x")
            raise OutputWriteError(errno.ENOSPC, "--out: disk full")
    assert list(tmp_path.iterdir()) == []
    with output.output_folder(target, staged=False) as where:
        write_text(where / "x.txt", "x")
    assert (target / "x.txt").read_text() == "x"


def test_an_interrupted_write_keeps_the_old_file_and_no_temporary_file(tmp_path, monkeypatch):
    target = tmp_path / "a.json"
    target.write_text("old")

    def interrupted(fd):
        raise KeyboardInterrupt

    monkeypatch.setattr(output.os, "fsync", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_json(target, {"x": 1})
    assert target.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["a.json"]
