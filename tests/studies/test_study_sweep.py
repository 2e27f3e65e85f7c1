"""The sweep: each parameter lands where it belongs in the task, a value the task refuses stops
the study before it starts (one line), the runs are the planner's own, the summary per value."""

from __future__ import annotations

import math

import pytest

from nonprehensile.planning.registry import plan
from nonprehensile.planning.tasks.single_mode import load_task
from nonprehensile.studies import ResultsStore, run_study
from nonprehensile.experiments.sweep import summary_from_rows, sweep_study, swept_task

BASE = load_task("grasp-8.2")


@pytest.mark.parametrize("param, value, check", [
    ("mu", 1.3, lambda t: t.physical_params.mu == 1.3),
    ("mass", 0.1, lambda t: t.physical_params.m == 0.1 and math.isclose(
        t.physical_params.I_o, 0.1 * ((2 * 0.0255) ** 2 + (2 * 0.0225) ** 2) / 12)),  # the inertia follows
    ("size", 0.8, lambda t: math.isclose(t.physical_params.l_o, 0.8 * 0.0255)
     and math.isclose(t.physical_params.w_o, 0.8 * 0.0225)),
    ("samples", 1234, lambda t: t.max_samples == 1234),
    ("goal_bias", 0.1, lambda t: t.goal_bias == 0.1),
    ("num_inputs", 5, lambda t: t.num_inputs == 5),
])
def test_each_parameter_lands_in_the_task(param, value, check):
    t = swept_task(BASE.to_yaml_dict(), param, value)
    assert check(t)
    assert t.start == BASE.start and t.goal == BASE.goal  # nothing else moves


def test_a_refused_value_is_one_line_before_any_run():
    with pytest.raises(ValueError) as exc:
        sweep_study("grasp-8.2", "mu", [1.0, -1.0], 2)
    assert str(exc.value).startswith("values: mu = -1: params.mu") and "\n" not in str(exc.value)
    with pytest.raises(ValueError, match="^param: one of"):
        sweep_study("grasp-8.2", "gravity", [1.0], 2)
    with pytest.raises(ValueError, match="takes integers"):
        sweep_study("grasp-8.2", "samples", [10.5], 2)


def test_the_runs_are_the_planners_own_and_the_summary_per_value(tmp_path):
    study = sweep_study("grasp-8.2", "samples", [30, 60], 2, planner="rrt")
    with ResultsStore(tmp_path / "s.sqlite") as store:
        run_study(study, store, workers=0, progress=False)
        rows = store.rows("sweep-samples")
        s = store.summary()
    assert len(rows) == 4
    for r in rows:  # the same plan as `plan` with that cap and seed
        ref = plan("grasp-8.2", planner="rrt", seed=r["seed"], max_samples=r["params"]["samples"], keep_tree=False)
        assert (r["metrics"]["samples"], r["metrics"]["goal_distance"], r["status"]) == (
            ref.samples, ref.goal_distance, ref.status.value)
    assert [v["value"] for v in s["values"]] == [30, 60] and all(v["runs"] == 2 for v in s["values"])


def test_summary_rates_and_intervals():
    entry = {"name": "sweep-mu", "kind": "sweep",
             "definition": {"task": "t", "param": "mu", "planner": "rg-rrt", "max_samples": 10}}

    def row(v, ok, t):
        return {"params": {"mu": v}, "time_s": t, "version": "x", "metrics": {"solved": ok, "samples": 10}}

    s = summary_from_rows(entry, [row(1.0, True, 1.0), row(1.0, False, 3.0), row(2.0, True, 2.0)])
    a, b = s["values"]
    assert (a["value"], a["runs"], a["solved"], a["success_rate"]) == (1.0, 2, 1, 0.5)
    assert a["median_time_s"] == 2.0 and a["median_time_solved_s"] == 1.0
    # Wilson's interval for 1 of 2, written out
    z = 1.959963984540054
    centre = (0.5 + z * z / 4) / (1 + z * z / 2)
    half = z / (1 + z * z / 2) * math.sqrt(0.25 / 2 + z * z / 16)
    assert a["ci95"] == pytest.approx([centre - half, centre + half])
    assert (b["success_rate"], b["ci95"][1]) == (1.0, pytest.approx(1.0))


def test_a_sweep_of_an_ompl_planner_runs_its_plans(tmp_path):
    pytest.importorskip("ompl", reason="OMPL's Python bindings (pip install 'nonprehensile[compare]')")
    from nonprehensile.planning.palm.ompl_planners import plan_ompl

    study = sweep_study("roll-balance", "samples", [200, 400], 1, planner="ompl-rrt")
    with ResultsStore(tmp_path / "s.sqlite") as store:
        run_study(study, store, workers=0, progress=False)
        rows = store.rows("sweep-samples")
    assert [r["planner"] for r in rows] == ["ompl-rrt"] * 2
    for r in rows:  # the same plan as `plan --planner ompl-rrt` with that cap and seed
        ref = plan_ompl("roll-balance", planner="ompl-rrt", seed=r["seed"], max_samples=r["params"]["samples"],
                        keep_tree=False)
        assert (r["metrics"]["samples"], r["metrics"]["goal_distance"], r["status"]) == (
            ref.samples, ref.goal_distance, ref.status.value)
    with pytest.raises(ValueError, match="^planner: one of rg-rrt, rrt, sst, ompl-rrt"):
        sweep_study("roll-balance", "mu", [1.0], 1, planner="ompl-sst")
