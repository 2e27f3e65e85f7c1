"""Helpers for the command-line tests.

``NONPREHENSILE_DEBUG=1`` is set for every CLI test: an unexpected exception (a bug) then
shows its traceback instead of the one-line "internal error" that users get, so a test can
never pass over a crash. User errors stay one line either way.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest


@pytest.fixture(autouse=True)
def _debug_tracebacks(monkeypatch):
    monkeypatch.setenv("NONPREHENSILE_DEBUG", "1")


class Result:
    def __init__(self, proc: subprocess.CompletedProcess):
        self.code = proc.returncode
        self.out = proc.stdout
        self.err = proc.stderr

    @property
    def err_lines(self) -> list[str]:
        return self.err.strip().splitlines()


@pytest.fixture
def cli():
    """Run ``nonprehensile ARGS...`` as a real process: ``cli(*args, cwd=..., umask=...)``."""

    def run(*args: str, cwd: str | Path | None = None, umask: int | None = None,
            env: dict[str, str] | None = None, text: bool = True) -> Result:
        full_env = {**os.environ, **(env or {})}
        pre = (lambda: os.umask(umask)) if umask is not None else None
        proc = subprocess.run([sys.executable, "-m", "nonprehensile.cli", *args], capture_output=True,
                              text=text, cwd=cwd, env=full_env, preexec_fn=pre, timeout=300)
        return Result(proc)

    return run


@pytest.fixture
def shell():
    """Run a shell pipeline where ``NP`` is the command; returns (status of NP, stderr)."""

    def run(pipeline: str, cwd: str | Path | None = None) -> tuple[int, str]:
        np_cmd = f"{sys.executable} -m nonprehensile.cli"
        script = pipeline.replace("NP", np_cmd) + '\necho "STATUS=${PIPESTATUS[0]}" >&2'
        proc = subprocess.run(["bash", "-c", script], capture_output=True, text=True, cwd=cwd, timeout=300)
        lines = proc.stderr.strip().splitlines()
        status = int(lines[-1].split("=", 1)[1])
        return status, "\n".join(lines[:-1])

    return run


def _one_line_naming(err: str, name: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    assert name in lines[0], lines[0]
    return lines[0]


@pytest.fixture
def one_line():
    """``one_line(stderr, name)``: stderr is exactly one line, no traceback, naming ``name``."""
    return _one_line_naming
