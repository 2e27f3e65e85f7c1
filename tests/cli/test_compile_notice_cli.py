"""The first-run notice: one line on stderr while Numba compiles a kernel for the first time
(what, and roughly how long), nothing when the kernels load from the cache."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest
from numba import njit

from nonprehensile.cli import common
from nonprehensile.cli.common import compile_notice, watching_compilation


def _fresh_kernel(module: str):
    def kernel(x):
        total = 0.0
        for i in range(x.shape[0]):
            total += x[i] * (i + 1)
        return total

    kernel.__module__ = module
    return njit(kernel)


@pytest.fixture
def at_once(monkeypatch):
    monkeypatch.setattr(common, "COMPILE_NOTICE_AFTER_S", (0.0, 0.0))
    monkeypatch.delenv(common.COMPILE_NOTICE_ENV, raising=False)


def _wait_for_notice(capsys, kernel, arg):
    kernel(arg)
    time.sleep(0.2)  # the timer thread writes it
    return capsys.readouterr().err


def test_a_compilation_is_announced_once(at_once, capsys):
    import numpy as np

    with watching_compilation(always=True):
        err = _wait_for_notice(capsys, _fresh_kernel("nonprehensile.fake"), np.ones(3))
        again = _wait_for_notice(capsys, _fresh_kernel("nonprehensile.fake"), np.ones(3))
    assert err.splitlines() == [compile_notice("numerical kernels", None)]
    assert again == ""  # the same part is announced once a process


def test_a_loaded_or_compiled_kernel_is_not_announced_outside(at_once, capsys):
    import numpy as np

    kernel = _fresh_kernel("nonprehensile.fake")
    with watching_compilation(always=True):
        kernel(np.ones(3))
    time.sleep(0.2)
    capsys.readouterr()
    with watching_compilation(always=True):
        kernel(np.ones(3))  # compiled already: no compilation, no notice
        kernel(np.ones(4))
    assert _wait_for_notice(capsys, _fresh_kernel("nonprehensile.fake"), np.ones(3)) == ""  # outside: nothing


def test_no_notice_for_other_code_or_when_switched_off(at_once, capsys, monkeypatch):
    import numpy as np

    with watching_compilation(always=True):
        assert _wait_for_notice(capsys, _fresh_kernel("someone_else"), np.ones(3)) == ""
    monkeypatch.setenv(common.COMPILE_NOTICE_ENV, "0")
    with watching_compilation(always=True):
        assert _wait_for_notice(capsys, _fresh_kernel("nonprehensile.fake"), np.ones(3)) == ""


def test_the_notice_waits_for_a_second(monkeypatch, capsys):
    """A compilation shorter than COMPILE_NOTICE_AFTER_S says nothing."""
    import numpy as np

    monkeypatch.setattr(common, "COMPILE_NOTICE_AFTER_S", (30.0, 30.0))
    with watching_compilation(always=True):
        assert _wait_for_notice(capsys, _fresh_kernel("nonprehensile.fake"), np.ones(3)) == ""


def test_the_parts_are_named():
    from nonprehensile.planning.search import _loop

    assert common._part(_fresh_kernel("nonprehensile.model.simulator")) == ("numerical kernels", None)
    fake = _fresh_kernel("nonprehensile.planning.search._loop")
    fake.py_func.__qualname__ = "grow_0123456789abcdef"
    assert common._part(fake)[0].startswith("the contact-mode planner")
    assert _loop.__name__ == "nonprehensile.planning.search._loop"


def test_numba_is_not_imported_for_the_notice():
    code = ("import argparse, sys\nfrom nonprehensile.cli.common import run_command\n"
            "assert run_command(lambda args: 0, argparse.Namespace(compile_notice=True)) == 0\n"
            "assert 'numba' not in sys.modules, 'numba imported'")
    env = {**os.environ, common.COMPILE_NOTICE_ENV: "1"}
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, env=env, timeout=120)


@pytest.mark.slow
def test_a_cold_cache_prints_the_notice_and_a_warm_one_does_not(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"), common.COMPILE_NOTICE_ENV: "1"}
    cmd = [sys.executable, "-m", "nonprehensile.cli", "plan", "grasp-8.2", "--max-samples", "5", "--json"]
    cold = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=900)
    warm = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=900)
    notice = compile_notice("the grasp planner (RG-RRT in grasp)", 30)
    assert notice in cold.stderr.splitlines(), cold.stderr
    assert "compiling" not in warm.stderr, warm.stderr
