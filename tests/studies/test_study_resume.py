"""A study killed part-way (SIGKILL, SIGTERM) resumes with nothing lost and nothing
duplicated: the CLI in a subprocess, killed once rows are in the store, run again."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time

import pytest

from nonprehensile.experiments.rrt_vs_rgrrt import comparison_study
from nonprehensile.studies import ResultsStore, run_study

RUNS, SAMPLES = 15, 1500
ARGS = ["experiment", "rrt-vs-rgrrt", "--runs", str(RUNS), "--samples", str(SAMPLES), "--chunk", "1"]
# killed on a local cluster of two worker processes; resumed in process (quicker to start)
KILLED, RESUMED = ["--workers", "2"], ["--workers", "0"]


def _cli(*args):
    return [sys.executable, "-m", "nonprehensile", *args]


def _count(path) -> int:
    try:
        con = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=5)
        try:
            return con.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
        finally:
            con.close()
    except sqlite3.Error:  # not created yet
        return 0


def _kill_part_way(path, sig) -> subprocess.Popen:
    proc = subprocess.Popen(_cli(*ARGS, *KILLED, "--results", str(path)), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    deadline = time.monotonic() + 120
    while _count(path) < 4 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert proc.poll() is None, "the study ended before it could be killed"
    os.kill(proc.pid, sig)
    return proc


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    with ResultsStore(tmp_path_factory.mktemp("whole") / "s.sqlite") as store:
        run_study(comparison_study(RUNS, SAMPLES), store, workers=0, progress=False)
        return {r["key"]: r["metrics"] for r in store.rows()}, store.summary()


def _check_complete(path, uninterrupted):
    con = sqlite3.connect(path)
    keys = [k for (k,) in con.execute("SELECT key FROM runs")]
    con.close()
    assert len(keys) == len(set(keys)) == 2 * RUNS  # none lost, none twice
    with ResultsStore(path) as store:
        rows = store.rows()
        assert {r["key"]: r["metrics"] for r in rows} == uninterrupted[0]
        assert all(r["status"] in ("solved", "approximate") and r["time_s"] > 0 and r["version"] for r in rows)
        s = store.summary()
    for k in ("planners", "paired_runs", "unpaired_runs", "relative_improvement_mean", "relative_improvement_median"):
        assert s[k] == uninterrupted[1][k], k


@pytest.mark.slow
def test_sigkill_part_way_then_resume(tmp_path, uninterrupted):
    path = tmp_path / "study.sqlite"
    proc = _kill_part_way(path, signal.SIGKILL)
    proc.communicate(timeout=60)
    assert proc.returncode == -signal.SIGKILL
    left = _count(path)
    assert 4 <= left < 2 * RUNS
    done = subprocess.run(_cli(*ARGS, *RESUMED, "--results", str(path), "--json"), capture_output=True, text=True, timeout=180)
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    assert out["run"]["skipped"] == left and out["run"]["done"] == 2 * RUNS - left
    _check_complete(path, uninterrupted)
    for k in ("planners", "paired_runs"):
        assert out[k] == uninterrupted[1][k]


@pytest.mark.slow
def test_sigterm_stops_cleanly_keeping_what_finished(tmp_path, uninterrupted):
    path = tmp_path / "study.sqlite"
    proc = _kill_part_way(path, signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted; keeping" in err and "Traceback" not in err, err
    kept = _count(path)
    assert 4 <= kept <= 2 * RUNS
    done = subprocess.run(_cli(*ARGS, *RESUMED, "--results", str(path)), capture_output=True, text=True, timeout=180)
    assert done.returncode == 0, done.stderr
    assert f"{kept} already stored" in done.stdout
    _check_complete(path, uninterrupted)
