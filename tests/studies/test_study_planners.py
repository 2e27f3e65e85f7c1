"""The planner comparison (experiments/planners.py): ours and OMPL's planners on one task under
one goal region, sample cap and time limit; complete rows, resumed with nothing duplicated, the
same rows for the same seeds (in this process and on a local cluster), the summary per planner."""

from __future__ import annotations

import math

import pytest

from nonprehensile.experiments.planners import ALL_PLANNERS, planners_study, summary_from_rows
from nonprehensile.planning.palm.ompl_planners import OMPLUnavailable, import_ompl
from nonprehensile.planning.registry import plan
from nonprehensile.studies import ResultsStore, run_study

try:
    import_ompl()
    HAVE_OMPL = True
except OMPLUnavailable:
    HAVE_OMPL = False
needs_ompl = pytest.mark.skipif(not HAVE_OMPL, reason="OMPL's Python bindings cannot be imported "
                                                      "(pip install 'nonprehensile[compare]')")

# small caps; a time limit far above what these runs take, so that it never binds (rows repeat)
SMALL = {"max_samples": 400, "time_limit_s": 120.0}
METRICS = {"solved", "samples", "propagations", "invalid_propagations", "goal_distance", "iterations", "steps",
           "stopped_by_time"}
# what a run's row holds apart from its timings and where it ran
SAME = ("key", "study", "planner", "seed", "params", "status", "metrics")


def _same(rows):
    return [{k: r[k] for k in SAME} for r in rows]


@needs_ompl
@pytest.mark.slow
def test_a_tiny_comparison_is_complete_resumes_and_repeats(tmp_path):
    study = planners_study("roll-balance", ("rg-rrt", "ompl-rrt"), 2, **SMALL)
    assert [r.key for r in study.runs] == ["planners:roll-balance:rg-rrt:0", "planners:roll-balance:rg-rrt:1",
                                           "planners:roll-balance:ompl-rrt:0", "planners:roll-balance:ompl-rrt:1"]
    with ResultsStore(tmp_path / "a.sqlite") as store:
        first = run_study(study, store, workers=0, progress=False)
        assert (first.done, first.skipped) == (4, 0)
        rows = store.rows("planners")
        again = run_study(study, store, workers=0, progress=False)  # nothing left: nothing run, nothing added
        assert (again.done, again.skipped) == (0, 4) and store.rows("planners") == rows
        more = run_study(planners_study("roll-balance", ("rg-rrt", "ompl-rrt", "rrt"), 3, **SMALL), store,
                         workers=0, progress=False)  # a planner and a seed more: only the new runs
        assert (more.done, more.skipped) == (5, 4)
        grown = store.rows("planners")
        assert len(grown) == 9 and len({r["key"] for r in grown}) == 9
        assert [r for r in grown if r["key"] in {s.key for s in study.runs}] == rows
        s = store.summary("planners")
    for r in rows:
        assert set(r["metrics"]) == METRICS and r["status"] in ("solved", "approximate", "failed")
        assert r["metrics"]["solved"] == (r["status"] == "solved")
        assert 1 <= r["metrics"]["samples"] <= SMALL["max_samples"] and r["metrics"]["propagations"] >= 1
        assert r["time_s"] >= 0 and r["cpu_s"] >= 0 and r["compile_s"] is not None and not r["metrics"]["stopped_by_time"]
    for r in rows:  # ours is the plan `plan` gives for that seed and cap
        if r["planner"] == "rg-rrt":
            ref = plan("roll-balance", planner="rg-rrt", seed=r["seed"], max_samples=400, keep_tree=False)
            assert (r["metrics"]["samples"], r["metrics"]["goal_distance"]) == (ref.samples, ref.goal_distance)
    assert list(s["planners"]) == ["rg-rrt", "rrt", "ompl-rrt"]  # ours first
    assert all(v["runs"] == 3 for v in s["planners"].values())
    assert set(s["fair_by_samples"]) == {"ompl-rrt"} and set(s["ratios"]) == {"rg-rrt", "rrt", "ompl-rrt"}
    # the same seeds give the same rows: a fresh store, on a local cluster of one worker process
    with ResultsStore(tmp_path / "b.sqlite") as store:
        run = run_study(study, store, workers=1, progress=False)
        assert run.workers == 1 and run.done == 4
        assert _same(store.rows("planners")) == _same(rows)


def test_ours_alone_need_no_ompl_and_the_store_checks_the_budget(tmp_path, monkeypatch):
    import sys

    for name in ("ompl", "ompl.base", "ompl.control", "ompl.util"):
        monkeypatch.setitem(sys.modules, name, None)
    with pytest.raises(OMPLUnavailable, match=r"pip install 'nonprehensile\[compare\]'"):
        planners_study("roll-balance", ("rg-rrt", "ompl-est"), 1, **SMALL)
    study = planners_study("roll-balance", ("rrt",), 2, **SMALL)
    with ResultsStore(tmp_path / "s.sqlite") as store:
        assert run_study(study, store, workers=0, progress=False).done == 2
        with pytest.raises(ValueError, match=r"another definition \(time_limit_s: stored 120.0, asked 60.0\)"):
            run_study(planners_study("roll-balance", ("rrt",), 2, max_samples=400, time_limit_s=60), store,
                      workers=0, progress=False)
        with pytest.raises(ValueError, match=r"another definition \(max_samples: stored 400, asked 500\)"):
            run_study(planners_study("roll-balance", ("rrt",), 2, max_samples=500, time_limit_s=120), store,
                      workers=0, progress=False)


@pytest.mark.parametrize("kwargs, fragment", [
    ({"planners": ("rrt", "ompl-sst")}, "planners: distinct names of rg-rrt, rrt, sst, ompl-rrt, ompl-kpiece1, "
                                        "ompl-est (unknown 'ompl-sst')"),
    ({"planners": ("rrt", "rrt")}, "a planner named twice"),
    ({"planners": ()}, "none given"),
    ({"time_limit_s": 0}, "time_limit_s: seconds per run"),
    ({"time_limit_s": math.inf}, "time_limit_s: seconds per run"),
    ({"seeds": 0}, "seeds:"),
])
def test_bad_arguments_are_one_line(kwargs, fragment):
    args = {"planners": ("rrt",), "seeds": 1, "time_limit_s": 1.0} | kwargs
    with pytest.raises(ValueError) as exc:
        planners_study("roll-balance", args.pop("planners"), args.pop("seeds"), **args)
    assert fragment in str(exc.value) and "\n" not in str(exc.value)


def test_the_summary_per_planner_with_wilson_intervals():
    def row(p, k, ok, t, samples, props=100):
        return {"planner": p, "seed": k, "time_s": t, "cpu_s": t, "compile_s": 0.0, "version": "x",
                "metrics": {"solved": ok, "samples": samples, "propagations": props, "invalid_propagations": 10,
                            "goal_distance": 0.0 if ok else 0.5, "stopped_by_time": not ok and t >= 0.98}}

    rows = [row("ompl-est", 0, False, 1.0, 50), row("ompl-est", 1, True, 0.4, 30),
            row("rrt", 0, True, 0.1, 20), row("rrt", 1, True, 0.3, 40), row("rg-rrt", 0, True, 0.2, 10, 20),
            row("rg-rrt", 1, False, 1.0, 60)]
    s = summary_from_rows({"definition": {"task": "t", "max_samples": 60, "time_limit_s": 1.0}}, rows)
    assert list(s["planners"]) == ["rg-rrt", "rrt", "ompl-est"]
    est = s["planners"]["ompl-est"]
    assert (est["runs"], est["solved"], est["success_rate"], est["stopped_by_time"]) == (2, 1, 0.5, 1)
    assert (est["median_time_s"], est["max_time_s"], est["median_time_solved_s"]) == (0.7, 1.0, 0.4)
    assert est["valid_fraction"] == 0.9 and est["median_samples"] == 40
    z = 1.959963984540054  # Wilson's interval for 1 of 2, written out
    centre = (0.5 + z * z / 4) / (1 + z * z / 2)
    half = z / (1 + z * z / 2) * math.sqrt(0.25 / 2 + z * z / 16)
    assert est["ci95"] == pytest.approx([centre - half, centre + half])
    assert s["ratios"]["ompl-est"]["median_time_vs_rg_rrt"] == pytest.approx(0.7 / 0.6)
    # fair by samples: within EST's median tree (40 nodes) rrt solves seeds 0 and 1, rg-rrt seed 0
    f = s["fair_by_samples"]["ompl-est"]
    assert (f["tree_nodes"], f["rrt"], f["rg-rrt"], f["ompl-est"]) == (40, 1.0, 0.5, 0.5)
    assert (f["propagations"], f["rg-rrt_within_propagations"], f["rrt_within_propagations"]) == (100, 0.5, 1.0)
    assert ALL_PLANNERS[:2] == ("rg-rrt", "rrt")
