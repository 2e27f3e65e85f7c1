"""Budgets in counts (issue 18, item 3): the same seed gives the same plan whatever a wall-time
limit that does not bind; a limit that binds says so; a segment whose start no step leaves
ends at once; draws are capped per attempt and per task."""

from __future__ import annotations

import json
import time

import pytest

from nonprehensile.planning.hybrid.planner import STALL_DRAWS, HybridPlanner, HybridStatus
from nonprehensile.planning.tasks.multi_mode import ITERATIONS_PER_SAMPLE, hybrid_task_from_mapping, load_hybrid_task

TIMINGS = ("time_s", "time_sequence_s", "time_segments_s", "compile_time_s")


def _strip(d):
    d = {k: v for k, v in d.items() if k not in TIMINGS}
    d["attempts"] = [{k: v for k, v in a.items() if k != "time_s"} for a in d["attempts"]]
    return json.dumps(d, sort_keys=True)


def _with_budget(name, **budget):
    d = load_hybrid_task(name).to_yaml_dict()
    d["budget"].update(budget)
    return hybrid_task_from_mapping(d)


@pytest.mark.parametrize("name, seed", [("roll-back", 0), ("grasp-roll-8.3", 4)])
def test_a_wall_time_limit_that_does_not_bind_leaves_the_plan_as_it_is(name, seed):
    plain = HybridPlanner(load_hybrid_task(name), seed=seed).solve()
    limited = HybridPlanner(_with_budget(name, time_s=3600.0), seed=seed).solve()
    assert plain.status is HybridStatus.SOLVED and not plain.time_limited and not limited.time_limited
    assert _strip(plain.to_json_dict()) == _strip(limited.to_json_dict())
    assert plain.iterations == sum(a.iterations for a in plain.attempts) > 0


def test_a_wall_time_limit_that_binds_says_so():
    # toss-catch seed 4 grows 107,300 nodes before its plan (seconds on any machine)
    t0 = time.perf_counter()
    r = HybridPlanner(_with_budget("toss-catch", time_s=0.5), seed=4).solve()
    assert time.perf_counter() - t0 < 10.0
    assert r.status is HybridStatus.BUDGET and r.time_limited
    assert "wall-time stop" in r.message and "depends on the machine" in r.message
    assert r.to_json_dict()["time_limited"] is True and r.iterations < 2_000_000


def test_a_start_that_no_step_leaves_ends_the_attempt_at_once():
    # roll-back seed 2 through slide-roll: every input from the start leaves LN (the search
    # used to draw 50 x 20,000 samples from a tree of one node: 13-17 s an attempt)
    task = load_hybrid_task("roll-back")
    t0 = time.perf_counter()
    r = HybridPlanner(task, seed=2, sequences=[("FN", "LN", "FF")]).solve()
    elapsed = time.perf_counter() - t0
    stalled = [a for a in r.attempts if a.reason.startswith("no step from the segment's start stays in LN: 2,000 draws")]
    assert len(stalled) >= 4 and all(not a.solved and a.samples == 1 and a.iterations == STALL_DRAWS for a in stalled)
    assert all(a.iterations <= STALL_DRAWS for a in r.attempts if a.combination == "LN")
    assert elapsed < 20.0  # attempts of 2,000 draws, not of 1,000,000


def test_draws_are_capped_per_attempt_and_per_task():
    d = load_hybrid_task("toss-catch").to_yaml_dict()
    d["modes"]["free-flight"]["max_iterations"] = 300
    d["budget"].update(max_iterations=20_000)
    r = HybridPlanner(hybrid_task_from_mapping(d), seed=0).solve()
    assert r.iterations <= 20_000
    flight = [a for a in r.attempts if a.combination == "NN" and a.candidate >= 0 and a.samples]
    assert flight and all(a.iterations <= 300 for a in flight)
    assert any(a.reason.endswith("draws (the attempt's cap)") for a in flight if not a.solved)
    if not r.status:
        assert r.message.startswith("budget: ") or "sequence" in r.message
    # a mode without its own cap draws ITERATIONS_PER_SAMPLE per node of its cap
    grasp = [a for a in r.attempts if a.combination == "FF" and a.candidate >= 0]
    assert all(a.iterations <= ITERATIONS_PER_SAMPLE * 50_000 for a in grasp)


def test_the_task_draw_budget_ends_the_search_and_says_so():
    r = HybridPlanner(_with_budget("toss-catch", max_iterations=500), seed=0).solve()
    assert r.status is HybridStatus.BUDGET and not r.time_limited
    assert r.message == f"budget: {r.iterations:,} draws (budget.max_iterations = 500)"
    assert r.iterations == 500


def test_budget_fields_are_checked_and_round_trip():
    with pytest.raises(ValueError, match="budget.max_iterations"):
        _with_budget("roll-back", max_iterations=0)
    with pytest.raises(ValueError, match="budget.time_s"):
        _with_budget("roll-back", time_s=-1.0)
    task = load_hybrid_task("roll-back")
    assert task.budget.time_s is None and task.budget.max_iterations == 2_000_000
    assert "time_s" not in task.to_yaml_dict()["budget"]  # unset: left out, as in the file
    assert hybrid_task_from_mapping(task.to_yaml_dict()) == task
