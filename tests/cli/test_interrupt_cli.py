"""Ctrl-C and SIGTERM stop a single-mode ``plan`` within a second, inside the compiled loop.

The planner's compiled loop runs in chunks of ~50 ms (``planning/search/interface.py``), so Python's
signal handler runs between two of them: SIGINT exits 130 with ``nonprehensile: interrupted``,
SIGTERM 143 with ``nonprehensile: terminated``, one line each, and no plan file (a partial
tree is not a plan) nor any temporary file is left.

The task is grasp-8.2 with a goal tolerance of 1e-6 (no tree reaches it: grasp-8.2 itself is
solved after 2129 samples, long before 3 s), planned with the largest sample cap.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from nonprehensile.cli.common import Terminated, sigterm_raises

#: Seconds between the signal and the process's end that the test accepts (the aim is 1 s;
#: the slack is for a loaded machine). The measured latency is printed.
MAX_LATENCY_S = 1.5
#: Seconds the plan runs before the signal (more when the machine takes longer to start).
RUN_BEFORE_SIGNAL_S = 3.0

_ROOT = Path(__file__).resolve().parents[2]


def _command(*args: str) -> list[str]:
    return [sys.executable, "-m", "nonprehensile.cli", *args]


@pytest.fixture(scope="module")
def hard_task(tmp_path_factory):
    """(a task file no plan solves, the seconds a tiny plan of it takes from the start of the
    process to its end: imports and the kernels' load or compilation included)."""
    folder = tmp_path_factory.mktemp("task")
    text = (_ROOT / "examples" / "tasks" / "grasp-8.2.yaml").read_text()
    head, tail = text.split("tolerance:\n", 1)
    rows = tail.split("\n")
    assert all(r.startswith("- ") for r in rows[:6])
    task = folder / "hard.yaml"
    task.write_text(head.replace("name: grasp-8.2", "name: grasp-8.2-unreachable")
                    + "tolerance:\n" + "- 1.0e-06\n" * 6 + "\n".join(rows[6:]))
    # The kernels compiled (or loaded from the cache) once: the timed runs start warm.
    proc = subprocess.run(_command("plan", str(task), "--max-samples", "50", "--json"), capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 1, proc.stderr
    t0 = time.perf_counter()
    proc = subprocess.run(_command("plan", str(task), "--max-samples", "50", "--json"), capture_output=True,
                          text=True, timeout=600)
    startup = time.perf_counter() - t0
    assert proc.returncode == 1 and json.loads(proc.stdout)["samples"] == 50, proc.stderr
    return task, startup


def _interrupt(task: Path, out: Path, signum: int, startup_s: float) -> tuple[int, str, float, float]:
    """Run the plan, send ``signum`` once it plans; (status, stderr, latency, seconds planned)."""
    proc = subprocess.Popen(_command("plan", str(task), "--max-samples", "5000000", "--out", str(out / "p.json")),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        wait = max(RUN_BEFORE_SIGNAL_S, startup_s + 1.0)  # well inside the compiled loop
        time.sleep(wait)
        assert proc.poll() is None, f"the plan ended before the signal: {proc.stderr.read()}"
        t0 = time.perf_counter()
        proc.send_signal(signum)
        status = proc.wait(timeout=60)
        latency = time.perf_counter() - t0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return status, proc.stderr.read(), latency, wait


@pytest.mark.slow
@pytest.mark.parametrize("signum, status, line", [
    (signal.SIGINT, 130, "nonprehensile: interrupted"),
    (signal.SIGTERM, 143, "nonprehensile: terminated"),
], ids=["SIGINT", "SIGTERM"])
def test_a_signal_stops_the_compiled_planner_within_a_second(hard_task, tmp_path, signum, status, line):
    task, startup = hard_task
    out = tmp_path / "out"
    out.mkdir()
    got, err, latency, planned = _interrupt(task, out, signum, startup)
    print(f"{signal.Signals(signum).name}: exit {got} {latency:.3f} s after the signal "
          f"(sent {planned:.1f} s into the plan; a tiny plan takes {startup:.1f} s)")
    assert got == status, err
    assert err.splitlines() == [line], err
    assert latency <= MAX_LATENCY_S, f"{latency:.2f} s from the signal to the exit"
    assert sorted(os.listdir(out)) == []  # no plan, no temporary file


def _main_thread_only() -> None:
    # signal handlers belong to the main thread: elsewhere a SIGTERM would end this process
    if threading.current_thread() is not threading.main_thread():
        pytest.skip("signal handlers are the main thread's")


def test_sigterm_raises_terminated_inside_and_is_restored_after():
    _main_thread_only()
    before = signal.getsignal(signal.SIGTERM)
    with pytest.raises(Terminated), sigterm_raises():
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(5)  # the handler runs at once (the main thread's next bytecode)
    assert signal.getsignal(signal.SIGTERM) is before
    assert issubclass(Terminated, KeyboardInterrupt)  # every Ctrl-C clean-up runs for it too


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")
def test_a_forked_child_keeps_sigterms_default():
    """A worker forked under the CLI's handler (robustness's pool) ends on SIGTERM as before."""
    _main_thread_only()
    with sigterm_raises():
        pid = os.fork()
        if pid == 0:  # the child: wait for the signal; SIGTERM's default ends it
            try:
                time.sleep(30)
            finally:
                os._exit(3)  # only reached if the handler raised instead
        time.sleep(0.2)
        os.kill(pid, signal.SIGTERM)
        _, code = os.waitpid(pid, 0)
    assert os.WIFSIGNALED(code) and os.WTERMSIG(code) == signal.SIGTERM


def test_the_study_runner_keeps_its_own_sigterm_handling(tmp_path):
    """Under the CLI's handler, SIGTERM during a study stops the study as before (its own
    handler: an interrupted run with the finished rows stored), not with Terminated."""
    _main_thread_only()
    from nonprehensile.studies import ResultsStore, runner
    from nonprehensile.studies.demo import demo_study

    _CALLS.clear()
    study = demo_study(5)
    study = type(study)(study.name, study.kind, study.definition, study.runs, _terminated_at_seed_2)
    store = ResultsStore(str(tmp_path / "s.sqlite"))
    with sigterm_raises():
        result = runner.run_study(study, store, workers=0, progress=False)
    assert result.interrupted and result.done == 2 and _CALLS == [0, 1, 2]


_CALLS: list[int] = []


def _terminated_at_seed_2(context, spec):
    """The demo study's run, which sends this process SIGTERM at seed 2."""
    _CALLS.append(spec.seed)
    if spec.seed == 2:
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(5)  # the handler raises at once
    return {"status": "ok", "metrics": {"square": spec.seed ** 2}}
