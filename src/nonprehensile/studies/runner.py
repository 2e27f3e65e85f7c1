"""Run a study on ``dask.distributed``, writing each finished run to the results store.

By default the runs go to a :class:`distributed.LocalCluster` of this machine's cores (one
process per core, one thread each); ``scheduler="tcp://HOST:PORT"`` sends them to a running
cluster instead (an HPC job's, ``docs/studies.md``).  Runs already in the store are skipped,
so a study that was killed resumes where it stopped.  Runs travel in chunks (several runs a
task) so that thousands of short runs do not drown in the scheduler's per-task overhead;
the rows of a chunk are written, each in its own transaction, the moment the chunk returns.
Only the client process writes the store.

Ctrl-C or SIGTERM stops the study: the unfinished tasks are cancelled, the cluster closed,
and what finished stays stored (:attr:`StudyRun.interrupted`).
"""

from __future__ import annotations

import math
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from nonprehensile.studies.study import RunSpec, Study

__all__ = ["StudyRun", "run_study", "run_chunk", "default_chunk", "MAX_WORKERS", "MAX_CHUNK"]

#: cap on the local cluster's worker processes
MAX_WORKERS = 256
#: cap on the runs of one task
MAX_CHUNK = 1000
#: chunks per worker aimed at by :func:`default_chunk` (load balance vs per-task overhead)
_CHUNKS_PER_WORKER = 16
#: largest chunk :func:`default_chunk` chooses (a killed study recomputes at most this many
#: runs per worker)
_AUTO_CHUNK_MAX = 10


@dataclass(frozen=True)
class StudyRun:
    """What one :func:`run_study` call did (immutable).

    Attributes
    ----------
    study : str
    requested : int
        Runs in the study.
    skipped : int
        Runs already in the store (not run again).
    done : int
        Runs finished and stored by this call.
    interrupted : bool
        Stopped by Ctrl-C / SIGTERM before every run was stored.
    workers : int
        Worker processes (threads) of the cluster used (0 when nothing was left to run).
    chunk : int
        Runs per task.
    wall_s : float
        Seconds this call took, cluster start-up included.
    startup_s : float
        Of which: starting the local cluster (or connecting to the scheduler).
    """

    study: str
    requested: int
    skipped: int
    done: int
    interrupted: bool
    workers: int
    chunk: int
    wall_s: float
    startup_s: float = 0.0

    @property
    def complete(self) -> bool:
        return self.skipped + self.done == self.requested


def default_chunk(pending: int, workers: int) -> int:
    """Runs per task: about :data:`_CHUNKS_PER_WORKER` tasks a worker, at most
    :data:`_AUTO_CHUNK_MAX` runs a task.

    Examples
    --------
    >>> default_chunk(2000, 2), default_chunk(20, 2), default_chunk(0, 2)
    (10, 1, 1)
    """
    if pending <= 0 or workers <= 0:
        return 1
    return max(1, min(_AUTO_CHUNK_MAX, math.ceil(pending / (workers * _CHUNKS_PER_WORKER))))


def run_chunk(run: Callable[[Any, RunSpec], dict[str, Any]], context: Any, specs: Sequence[RunSpec],
              version: str) -> list[dict[str, Any]]:
    """Run ``specs`` one after the other (on a worker) and return their rows, ready for
    :meth:`.store.ResultsStore.put`.

    Examples
    --------
    >>> from nonprehensile.studies.demo import demo_run
    >>> row, = run_chunk(demo_run, None, [RunSpec("demo", "t", None, 4)], "0.1.0")
    >>> row["key"], row["status"], row["metrics"], row["version"]
    ('demo:t:-:4', 'ok', {'square': 16}, '0.1.0')
    """
    import socket

    worker = f"{socket.gethostname()}:{os.getpid()}"
    rows = []
    for spec in specs:
        t0, c0 = time.perf_counter(), time.process_time()
        out = run(context, spec)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0  # cpu: what a busy machine does not inflate
        rows.append({"key": spec.key, "study": spec.study, "planner": spec.planner, "seed": spec.seed,
                     "params": dict(spec.params), "status": str(out["status"]), "metrics": out["metrics"],
                     "time_s": out.get("time_s"), "compile_s": out.get("compile_s"), "wall_s": wall, "cpu_s": cpu,
                     "worker": worker, "version": version})
    return rows


class _Stop(Exception):
    """SIGTERM, turned into an exception in the main thread."""


def _progress_bar(progress: bool | Callable[[int, int], None], name: str, total: int,
                  skipped: int) -> tuple[Any, Callable[[int], None]]:
    """(context manager, update(done)) for ``progress``: a rich bar on stderr (counts and
    ETA; none when stderr is not a terminal), a caller's callable(done, total), or nothing."""
    import contextlib

    if callable(progress):
        return contextlib.nullcontext(), lambda done: progress(skipped + done, total)
    if not progress:
        return contextlib.nullcontext(), lambda done: None
    from rich.console import Console
    from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn,
                               TimeRemainingColumn)

    console = Console(file=sys.stderr)
    bar = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                   TextColumn("ETA"), TimeRemainingColumn(), console=console, transient=True,
                   disable=not console.is_terminal)
    tid = bar.add_task(name, total=total, completed=skipped)
    return bar, lambda done: bar.update(tid, completed=skipped + done)


def run_study(study: Study, store: Any, *, scheduler: str | None = None, workers: int | None = None,
              chunk: int | None = None, progress: bool | Callable[[int, int], None] = True) -> StudyRun:
    """Run the study's runs that ``store`` does not hold yet, storing each as it finishes.

    Parameters
    ----------
    study : Study
    store : ResultsStore
        Checked first: a study of the same name with another definition is refused
        (one-line ``ValueError``).
    scheduler : str, optional
        A running scheduler's address (``tcp://HOST:PORT``); default: a local cluster.
    workers : int, optional
        Worker processes of the local cluster (default: this machine's cores); not used
        with ``scheduler``.
    chunk : int, optional
        Runs per task (default :func:`default_chunk`).
    progress : bool or callable(done, total)
        A progress bar on stderr (True), a callback, or nothing (False).

    Returns
    -------
    StudyRun

    Examples
    --------
    >>> import os, tempfile
    >>> from nonprehensile.studies import ResultsStore
    >>> from nonprehensile.studies.demo import demo_study
    >>> store = ResultsStore(os.path.join(tempfile.mkdtemp(), "demo.sqlite"))
    >>> run_study(demo_study(3), store, workers=0, progress=False).done   # workers=0: in this process
    3
    >>> run_study(demo_study(5), store, workers=0, progress=False).skipped   # resumes: 3 stored
    3
    >>> [r["metrics"]["square"] for r in store.rows("demo")]
    [0, 1, 4, 9, 16]
    """
    import nonprehensile

    t0 = time.perf_counter()
    if not isinstance(study, Study):
        raise ValueError(f"study: expected a Study (got {type(study).__name__})")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or not 0 <= workers <= MAX_WORKERS):
        raise ValueError(f"workers: an integer in [0, {MAX_WORKERS}] (got {workers!r})")
    if chunk is not None and (isinstance(chunk, bool) or not isinstance(chunk, int) or not 1 <= chunk <= MAX_CHUNK):
        raise ValueError(f"chunk: an integer in [1, {MAX_CHUNK}] (got {chunk!r})")
    version = nonprehensile.__version__
    store.open_study(study.name, study.kind, study.definition, version)
    stored = store.keys(study.name)
    pending = [s for s in study.runs if s.key not in stored]
    skipped = len(study.runs) - len(pending)
    done = 0
    if not pending:
        return StudyRun(study.name, len(study.runs), skipped, 0, False, 0, 0, time.perf_counter() - t0)

    bar, update = _progress_bar(progress, study.name, len(study.runs), skipped)
    previous = None
    if threading.current_thread() is threading.main_thread():
        def _on_term(signum: int, frame: Any) -> None:
            raise _Stop()

        previous = signal.signal(signal.SIGTERM, _on_term)
    interrupted = False
    n_workers, size, startup = 1, chunk or 1, [0.0]
    try:
        with bar:
            if workers == 0 and scheduler is None:  # in this process: tests, doctests, debugging
                size = chunk or 1
                for i in range(0, len(pending), size):
                    done += store.put_many(run_chunk(study.run, study.context, pending[i:i + size], version))
                    update(done)
            else:
                n_workers, size, done = _run_distributed(study, store, pending, version, scheduler, workers,
                                                         chunk, update, startup)
    except (KeyboardInterrupt, _Stop):
        interrupted = True
        # what the file holds now (a stop between two rows of a chunk leaves the count behind)
        done = len(store.keys(study.name) & {s.key for s in pending})
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
    return StudyRun(study.name, len(study.runs), skipped, done, interrupted, n_workers, size,
                    time.perf_counter() - t0, startup[0])


def _cluster(scheduler: str | None, workers: int | None) -> tuple[Any, Any]:
    """(client, cluster or None)."""
    import logging

    from distributed import Client, LocalCluster

    if scheduler is not None:
        _probe(scheduler)
        try:
            return Client(scheduler, timeout="20s"), None
        except (OSError, TimeoutError, ValueError) as exc:
            raise ValueError(f"scheduler: cannot reach {scheduler} ({str(exc).splitlines()[0]})") from None
    import dask

    n = workers or os.cpu_count() or 1
    # No statistical profiler in our workers: its thread samples the running task's stack every
    # 10 ms, which costs CPU the runs are timed on, and with OMPL's Python bindings (nanobind
    # callbacks inside OMPL's solve) it made workers segfault now and then (seen here in about
    # half of 3-run grasp-8.2 studies; none in 8 with it off).  Workers get this config as they start.
    # Ctrl-C reaches the whole process group; the client alone handles it (it closes the
    # cluster), so the workers start with SIGINT ignored (an ignored signal stays ignored
    # through fork and exec, and Python keeps it so): otherwise a Ctrl-C prints every worker's
    # traceback.  The client's main thread blocks it meanwhile, so a Ctrl-C while the cluster
    # starts (a second or two) stays pending and is raised after; one that another thread of
    # the client takes then is lost (press again).
    previous = _hold_sigint()
    try:
        with dask.config.set({"distributed.worker.profile.enabled": False}):
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                                   silence_logs=logging.CRITICAL)  # a failed run reaches the client as its error
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
            signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    return Client(cluster), cluster


def _hold_sigint() -> Any:
    """Ignore and block SIGINT (POSIX, main thread); the handler it replaced, or None where it
    cannot."""
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "pthread_sigmask"):
        return None
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    return previous


def _probe(address: str) -> None:
    """A refused or unresolvable ``tcp://`` address fails at once (the client would retry
    until its timeout)."""
    import socket
    from urllib.parse import urlsplit

    if not isinstance(address, str) or "://" not in address:
        raise ValueError(f"scheduler: expected an address like tcp://HOST:PORT (got {address!r})")
    parts = urlsplit(address)
    if parts.scheme != "tcp":
        return  # tls://, ucx://, ...: left to the client
    try:
        port = parts.port
    except ValueError:
        port = None
    if not parts.hostname or port is None:
        raise ValueError(f"scheduler: expected an address like tcp://HOST:PORT (got {address!r})")
    try:
        socket.create_connection((parts.hostname, port), timeout=10).close()
    except OSError as exc:
        raise ValueError(f"scheduler: cannot reach {address} ({exc.strerror or exc})") from None


def _run_distributed(study: Study, store: Any, pending: list[RunSpec], version: str, scheduler: str | None,
                     workers: int | None, chunk: int | None,
                     update: Callable[[int], None], startup: list[float]) -> tuple[int, int, int]:
    from distributed import as_completed

    t0 = time.perf_counter()
    client, cluster = _cluster(scheduler, workers)
    startup[0] = time.perf_counter() - t0
    done = 0
    try:
        n_workers = max(1, sum(w.get("nthreads", 1) for w in client.scheduler_info()["workers"].values()))
        size = chunk or default_chunk(len(pending), n_workers)
        # the context goes to every worker once, not with every task
        context = client.scatter(study.context, broadcast=True) if study.context is not None else None
        chunks = [pending[i:i + size] for i in range(0, len(pending), size)]
        futures = [client.submit(run_chunk, study.run, context, part, version, pure=False) for part in chunks]
        try:
            for future in as_completed(futures):
                rows = future.result()  # a run's error is raised here and stops the study
                done += store.put_many(rows)
                update(done)
                future.release()
        except BaseException as exc:
            if isinstance(exc, (KeyboardInterrupt, _Stop)):
                # stopping on purpose: the workers' and the client's complaints about tasks
                # cut short are noise (a run's own error still comes through future.result())
                import logging

                logging.getLogger("distributed").setLevel(logging.CRITICAL)
            client.cancel(futures)
            raise
        return n_workers, size, done
    finally:
        _close(client, cluster)


def _close(client: Any, cluster: Any) -> None:
    # closing may itself be interrupted by a second Ctrl-C: the study's rows are already stored
    try:
        client.close(timeout=10)
        if cluster is not None:
            cluster.close(timeout=10)
    except (Exception, KeyboardInterrupt):  # noqa: BLE001 - nothing left to save
        pass
