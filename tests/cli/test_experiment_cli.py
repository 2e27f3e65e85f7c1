"""`nonprehensile experiment rrt-vs-rgrrt | sweep | summary` and `robustness --results`: the
store written, read back by `summary` alone, and one-line errors (exit 2) for a store that
cannot be written, a malformed one, a mismatched study."""

from __future__ import annotations

import json
import sqlite3

import pytest

from nonprehensile.cli import main
from cli_runner import run_main

SMALL = ["--runs", "3", "--samples", "300", "--workers", "0"]


run = run_main


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    """A store with a small comparison and a small sweep (in process: --workers 0)."""
    path = tmp_path_factory.mktemp("store") / "study.sqlite"
    assert main(["experiment", "rrt-vs-rgrrt", *SMALL, "--results", str(path)]) == 0
    assert main(["experiment", "sweep", "--param", "mu", "--values", "1.0,1.5", "--task", "grasp-8.2", "--seeds",
                 "2", "--samples", "400", "--workers", "0", "--results", str(path)]) == 0
    return path


def test_comparison_keeps_its_options_and_reads_the_store(store, tmp_path, capsys):
    code, out, err = run(["experiment", "rrt-vs-rgrrt", *SMALL, "--results", store, "--json",
                          "--out", tmp_path / "runs.json", "--plot", tmp_path / "h.png"], capsys)
    assert code == 0, err
    s = json.loads(out)
    assert s["paired_runs"] == 3 and s["run"]["skipped"] == 6 and s["run"]["done"] == 0
    assert s["planners"]["rrt"]["runs"] == 3 and s["versions"]
    runs = json.loads((tmp_path / "runs.json").read_text())["runs"]
    assert [(r["planner"], r["seed"]) for r in runs] == [(p, k) for k in range(3) for p in ("rrt", "rg-rrt")]
    assert (tmp_path / "h.png").read_bytes()[:4] == b"\x89PNG"


def test_without_results_a_temporary_store(capsys):
    code, out, err = run(["experiment", "rrt-vs-rgrrt", "--runs", "1", "--samples", "50", "--workers", "0"], capsys)
    assert code == 0, err
    assert "1 paired runs" in out and "2 runs: 2 ran now, 0 already stored, in " in out


def test_summary_from_the_store_alone(store, tmp_path, capsys):
    code, out, err = run(["experiment", "summary", store], capsys)
    assert code == 0, err
    assert "study rrt-vs-rgrrt (rrt-vs-rgrrt, 6 runs stored" in out and "study sweep-mu (sweep, 4 runs stored" in out
    assert "relative improvement (mean)" in out and "success (95 % CI)" in out
    code, out, _ = run(["experiment", "summary", store, "--study", "sweep-mu", "--json", "--plot",
                        tmp_path / "sweep.png", "--out", tmp_path / "rows.json"], capsys)
    assert code == 0
    s = json.loads(out)
    assert s["kind"] == "sweep" and s["param"] == "mu" and [v["value"] for v in s["values"]] == [1.0, 1.5]
    assert all(v["runs"] == 2 and 0 <= v["success_rate"] <= 1 for v in s["values"])
    assert (tmp_path / "sweep.png").stat().st_size > 0
    rows = json.loads((tmp_path / "rows.json").read_text())["rows"]
    assert len(rows) == 4 and {r["params"]["mu"] for r in rows} == {1.0, 1.5}
    code, _, err = run(["experiment", "summary", store, "--plot", tmp_path / "x.png"], capsys)
    assert code == 2 and "holds 2 studies" in err and not (tmp_path / "x.png").exists()


def test_a_mismatched_study_is_refused(store, capsys):
    before = sqlite3.connect(store).execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    code, _, err = run(["experiment", "rrt-vs-rgrrt", "--runs", "3", "--samples", "301", "--workers", "0",
                        "--results", store], capsys)
    assert code == 2 and err.count("\n") == 1
    assert "another definition (max_samples: stored 300, asked 301)" in err
    code, _, err = run(["experiment", "rrt-vs-rgrrt", *SMALL, "--task", "grasp-8.2", "--results", store], capsys)
    assert code == 2 and "another definition (goal_xy:" in err
    assert sqlite3.connect(store).execute("SELECT COUNT(*) FROM runs").fetchone()[0] == before


@pytest.mark.parametrize("make, expected", [
    (lambda d: d / "no" / "s.sqlite", "does not exist"),
    (lambda d: d, "not a file"),
    (lambda d: "/proc/nonprehensile-test.sqlite", "cannot be created"),  # made whole beside it, or not at all
])
def test_a_results_path_that_cannot_be_written(tmp_path, capsys, make, expected):
    code, out, err = run(["experiment", "rrt-vs-rgrrt", *SMALL, "--results", make(tmp_path)], capsys)
    assert code == 2 and out == "" and err.count("\n") == 1 and expected in err


def test_a_malformed_store(tmp_path, capsys):
    bad = tmp_path / "bad.sqlite"
    bad.write_bytes(b"garbage" * 100)
    for argv in (["experiment", "rrt-vs-rgrrt", *SMALL, "--results", bad], ["experiment", "summary", bad]):
        code, _, err = run(argv, capsys)
        assert code == 2 and err.count("\n") == 1 and "not a results store" in err
    assert bad.read_bytes() == b"garbage" * 100
    code, _, err = run(["experiment", "summary", tmp_path / "missing.sqlite"], capsys)
    assert code == 2 and "no such file" in err


@pytest.mark.parametrize("argv, option", [
    (["experiment", "sweep", "--param", "mu", "--values", "1,x"], "--values"),
    (["experiment", "sweep", "--param", "nosuch", "--values", "1"], "--param"),
    (["experiment", "sweep", "--param", "mu", "--values", "1,1", "--workers", "0"], "--values"),
    (["experiment", "sweep", "--param", "mu", "--values", "-1", "--workers", "0", "--seeds", "1"], "--values"),
    (["experiment", "rrt-vs-rgrrt", "--workers", "-1"], "--workers"),
    (["experiment", "rrt-vs-rgrrt", "--study", "a:b"], "--study"),
    (["experiment", "summary", "x.sqlite", "--study", ""], "--study"),
    (["experiment", "rrt-vs-rgrrt", "--runs", "1", "--scheduler", "nowhere"], "--scheduler"),
])
def test_bad_options_are_one_line(argv, option, capsys):
    code, _, err = run(argv, capsys)
    assert code == 2 and err.count("\n") == 1 and option in err, err


def test_the_parser_restates_the_library_caps():
    from nonprehensile.cli import experiment as cli_experiment
    from nonprehensile.experiments import sweep
    from nonprehensile.studies import runner

    assert cli_experiment.MAX_WORKERS == runner.MAX_WORKERS
    assert set(cli_experiment.SWEEP_PARAMS) == set(sweep.SWEEP_PARAMS) | {"mass"}


@pytest.mark.slow
def test_robustness_on_the_study_runner(tmp_path, capsys):
    from nonprehensile.output import write_json
    from nonprehensile.planning.hybrid.planner import plan_hybrid

    plan_file = tmp_path / "hybrid.json"
    write_json(plan_file, plan_hybrid("grasp-roll-8.3", seed=0).to_json_dict())
    store = tmp_path / "r.sqlite"
    argv = ["robustness", plan_file, "--runs", 2, "--seed", 11, "--no-camera", "--hold", 0.5, "--min-balance", 0.1,
            "--json", "--results", store]
    code, out, err = run([*argv, "--workers", 1], capsys)  # a local cluster of one worker process
    assert code == 0, err
    first = json.loads(out)
    assert first["runs"] == 2 and first["workers"] == 1
    code, out, err = run([*argv, "--runs", 3, "--workers", 1], capsys)  # one run more: the two are kept
    assert code == 0 and "2 of 3 runs were already in" in err
    more = json.loads(out)
    assert more["runs"] == 3 and [w["run"] for w in more["worst"]["largest_final_error"]] != []
    # the same runs as the plain command (run k from (seed, k) alone)
    code, out, _ = run([a for a in argv if a not in ("--results", store)] + ["--runs", 3], capsys)
    plain = json.loads(out)
    for k in ("successes", "failures", "worst", "balanced", "ci95"):
        assert more[k] == plain[k], k
    code, out, _ = run(["experiment", "summary", store, "--json"], capsys)
    (s,) = json.loads(out)
    assert s["kind"] == "robustness" and s["successes"] == plain["successes"] and s["runs"] == 3


PLANNERS_SMALL = ["--task", "roll-balance", "--seeds", "2", "--max-samples", "400", "--time-limit", "120",
                  "--workers", "0"]


def test_planners_study_runs_resumes_and_summarises_from_the_store(tmp_path, capsys):
    pytest.importorskip("ompl", reason="OMPL's Python bindings (pip install 'nonprehensile[compare]')")
    path = tmp_path / "p.sqlite"
    argv = ["experiment", "planners", *PLANNERS_SMALL, "--planners", "rg-rrt,ompl-rrt", "--results", path]
    code, out, err = run([*argv, "--plot", tmp_path / "p.png"], capsys)
    assert code == 0, err
    assert "roll-balance: 2 planners, the task's goal region, cap 400 samples and 120 s a run: 4 runs" in out
    assert "4 runs: 4 ran now, 0 already stored, in " in out and "fair by samples: within" in out
    assert (tmp_path / "p.png").read_bytes()[:4] == b"\x89PNG"
    table = [line for line in out.splitlines() if line.startswith(("rg-rrt ", "ompl-rrt "))]
    assert len(table) == 2
    code, out, err = run([*argv, "--json"], capsys)  # resumed: nothing left to run
    assert code == 0, err
    s = json.loads(out)
    assert (s["run"]["done"], s["run"]["skipped"]) == (0, 4) and list(s["planners"]) == ["rg-rrt", "ompl-rrt"]
    assert all(p["runs"] == 2 and len(p["ci95"]) == 2 for p in s["planners"].values())
    code, out, err = run(["experiment", "summary", path], capsys)
    assert code == 0, err
    assert "study planners (planners, 4 runs stored" in out
    assert [line for line in out.splitlines() if line.startswith(("rg-rrt ", "ompl-rrt "))] == table


@pytest.mark.parametrize("argv, fragment", [
    (["--planners", "rrt,nosuch"], "--planners: distinct names of rg-rrt, rrt, sst, ompl-rrt, ompl-kpiece1, ompl-est"),
    (["--planners", "rrt,rrt"], "a planner named twice"),
    (["--time-limit", "0"], "--time-limit"),
    (["--max-samples", "1"], "--max-samples"),
    (["--task", "grasp-roll-8.3"], "multi-mode task"),
])
def test_planners_bad_options_are_one_line(argv, fragment, capsys):
    code, _, err = run(["experiment", "planners", "--planners", "rrt", "--seeds", "1", "--workers", "0", *argv],
                       capsys)
    assert code == 2 and err.count("\n") == 1 and fragment in err, err


@pytest.mark.parametrize("argv", [
    ["experiment", "planners", *PLANNERS_SMALL, "--planners", "rrt,ompl-kpiece1"],
    ["experiment", "sweep", "--param", "mu", "--values", "1.5", "--task", "roll-balance", "--planner", "ompl-est",
     "--seeds", "1", "--workers", "0"],
])
def test_ompl_missing_is_one_line_naming_the_extra(argv, capsys, monkeypatch):
    import sys

    for name in ("ompl", "ompl.base", "ompl.control", "ompl.util"):
        monkeypatch.setitem(sys.modules, name, None)  # import then raises ImportError
    code, out, err = run(argv, capsys)
    assert code == 2 and out == "" and err.count("\n") == 1 and "pip install 'nonprehensile[compare]'" in err


def test_sweep_takes_an_ompl_planner(tmp_path, capsys):
    pytest.importorskip("ompl", reason="OMPL's Python bindings (pip install 'nonprehensile[compare]')")
    code, out, err = run(["experiment", "sweep", "--param", "samples", "--values", "200,400", "--task", "roll-balance",
                          "--planner", "ompl-rrt", "--seeds", "1", "--workers", "0", "--json"], capsys)
    assert code == 0, err
    s = json.loads(out)
    assert s["planner"] == "ompl-rrt" and [v["value"] for v in s["values"]] == [200, 400]


def test_the_closing_line_reads_as_a_sentence():
    from argparse import Namespace

    from nonprehensile.cli.experiment import _run_line
    from nonprehensile.studies import StudyRun

    args = Namespace(results="s.sqlite")
    assert _run_line(StudyRun("s", 2000, 0, 2000, False, 2, 10, 120.64), args) == (
        "2000 runs: 2000 ran now, 0 already stored, in 120.6 s on 2 worker(s), 10 run(s) a task (s.sqlite)")
    assert _run_line(StudyRun("s", 30, 6, 0, False, 0, 0, 0.01), Namespace(results=None)) == (
        "30 runs: 0 ran now, 6 already stored, in 0.0 s")
    assert _run_line(StudyRun("s", 30, 0, 6, True, 1, 1, 12.5), args) == (
        "30 runs: 6 ran now, 0 already stored, 24 not run (interrupted), in 12.5 s on 1 worker(s), 1 run(s) a task "
        "(s.sqlite)")
