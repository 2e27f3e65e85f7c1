"""An interrupted write (Ctrl-C, SIGTERM turned into an exception, SystemExit) leaves the
target as it was and no temporary file: the writer cleans up on any BaseException, not only
on an Exception."""

from __future__ import annotations

import pytest

from nonprehensile import output
from nonprehensile.output import open_output, save_figure, write_json, write_text


class _Stop(BaseException):
    """Neither an Exception nor a KeyboardInterrupt: what a signal handler may raise."""


@pytest.mark.parametrize("exc", [KeyboardInterrupt, SystemExit, _Stop])
def test_an_interrupt_inside_the_block_keeps_the_old_file(tmp_path, exc):
    target = tmp_path / "plan.json"
    target.write_text("old")
    with pytest.raises(exc):
        with open_output(target) as fh:
            fh.write("half a plan")
            raise exc()
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.json"]


@pytest.mark.parametrize("where", ["fsync", "replace"])
def test_an_interrupt_while_syncing_or_renaming_keeps_the_old_file(tmp_path, monkeypatch, where):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    target = tmp_path / "plan.json"
    target.write_text("old")
    monkeypatch.setattr(output.os, where, interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_json(target, {"x": 1})
    monkeypatch.undo()
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.json"]


def test_an_interrupt_leaves_no_new_file(tmp_path, monkeypatch):
    def interrupted(fd):
        raise KeyboardInterrupt

    monkeypatch.setattr(output.os, "fsync", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_text(tmp_path / "a.txt", "text")
    with pytest.raises(KeyboardInterrupt):
        import matplotlib.pyplot as plt

        fig = plt.figure()
        try:
            save_figure(fig, tmp_path / "a.png")
        finally:
            plt.close(fig)
    assert list(tmp_path.iterdir()) == []
