"""The runner on dask.distributed: a local cluster (the default) and a running scheduler's
address give the same rows as the serial loop, and the store's summary is the serial
comparison's."""

from __future__ import annotations

import logging

import pytest

from nonprehensile.experiments.rrt_vs_rgrrt import comparison_study, run_comparison, summary_from_rows
from nonprehensile.studies import ResultsStore, run_study

RUNS, SAMPLES = 6, 400


def _metrics(store):
    return {r["key"]: (r["status"], r["metrics"], r["time_s"] is not None) for r in store.rows("rrt-vs-rgrrt")}


@pytest.fixture(scope="module")
def local_rows(tmp_path_factory):
    """The default: a local cluster of worker processes (two here)."""
    with ResultsStore(tmp_path_factory.mktemp("local") / "s.sqlite") as store:
        run = run_study(comparison_study(RUNS, SAMPLES), store, workers=2, chunk=2, progress=False)
        assert (run.done, run.workers, run.chunk, run.interrupted) == (2 * RUNS, 2, 2, False)
        return _metrics(store), store.summary(), {r["worker"] for r in store.rows()}


def test_the_local_cluster_matches_the_serial_loop(local_rows):
    metrics, summary, workers = local_rows
    serial = run_comparison(RUNS, SAMPLES)
    assert len(metrics) == 2 * RUNS and len(workers) == 2  # both worker processes ran runs
    for rec in serial.runs:
        status, m, timed = metrics[f"rrt-vs-rgrrt:grasp-8.1:{rec.planner}:{rec.seed}"]
        assert timed and (m["solved"], m["samples"], m["goal_distance"], tuple(m["final_xy"])) == (
            rec.solved, rec.samples, rec.goal_distance, rec.final_xy)
    ref = serial.summary()
    assert summary["planners"] == ref["planners"] and summary["paired_runs"] == RUNS
    assert summary["relative_improvement_mean"] == ref["relative_improvement_mean"]


def test_a_scheduler_address_gives_the_same_rows(local_rows, tmp_path):
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None,
                      silence_logs=logging.ERROR) as cluster:
        with ResultsStore(tmp_path / "s.sqlite") as store:
            progress = []
            run = run_study(comparison_study(RUNS, SAMPLES), store, scheduler=cluster.scheduler_address,
                            progress=lambda done, total: progress.append((done, total)))
            assert (run.done, run.workers, run.interrupted) == (2 * RUNS, 1, False)
            assert _metrics(store) == local_rows[0]
            assert progress[-1] == (2 * RUNS, 2 * RUNS) and [d for d, _ in progress] == sorted(d for d, _ in progress)


def test_an_unreachable_scheduler_is_one_line(tmp_path):
    with ResultsStore(tmp_path / "s.sqlite") as store:
        with pytest.raises(ValueError, match=r"^scheduler: cannot reach tcp://127\.0\.0\.1:9"):
            run_study(comparison_study(1, 10), store, scheduler="tcp://127.0.0.1:9")


def test_summary_from_rows_is_the_paired_comparison(local_rows):
    # an interrupted study: one seed's RG-RRT run missing -> that seed is left out
    _, summary, _ = local_rows
    entry = {"name": "rrt-vs-rgrrt", "kind": "rrt-vs-rgrrt",
             "definition": comparison_study(RUNS, SAMPLES).definition}
    rows = [{"planner": "rrt", "seed": 0, "time_s": 0.1, "compile_s": 0.0, "wall_s": 0.1, "worker": "w", "version": "v",
             "metrics": {"solved": False, "samples": 5, "goal_distance": 0.3, "final_xy": [0.0, 0.0]}}]
    s = summary_from_rows(entry, rows)
    assert s["paired_runs"] == 0 and s["unpaired_runs"] == 1 and s["planners"]["rrt"]["mean_distance"] is None


def _profiling() -> bool:
    import dask

    return bool(dask.config.get("distributed.worker.profile.enabled"))


def test_the_local_workers_run_without_the_statistical_profiler():
    # the profiler's thread made workers running OMPL's planners segfault now and then
    import dask

    from nonprehensile.studies.runner import _close, _cluster

    client, cluster = _cluster(None, 1)
    try:
        assert set(client.run(_profiling).values()) == {False}
    finally:
        _close(client, cluster)
    assert dask.config.get("distributed.worker.profile.enabled") is True  # only the workers' config changed
