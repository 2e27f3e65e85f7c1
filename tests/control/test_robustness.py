"""The robustness study: seeded runs (the same seed, the same study; workers do not change
it), the success rule, the Wilson interval (against its closed form), worst cases, Ctrl-C,
one-line errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nonprehensile.control.execute import draw_world, execute
from nonprehensile.control.robustness import RobustnessResult, robustness, run_seeds
from nonprehensile.control.sensors import Camera
from nonprehensile.planning.hybrid.planner import plan_hybrid

RUNS = 3


@pytest.fixture(scope="module")
def plan():
    return plan_hybrid("grasp-roll-8.3", seed=0)


@pytest.fixture(scope="module")
def study(plan):
    return robustness(plan, runs=RUNS, seed=7)


def wilson(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    # the score interval written out (Wilson 1927), independent of scipy's
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return centre - half, centre + half


def test_study_fields_and_rule(plan, study):
    assert isinstance(study, RobustnessResult)
    assert study.runs_done == study.runs_requested == RUNS and not study.interrupted
    assert [o.run for o in study.outcomes] == list(range(RUNS))
    assert study.planned_sequence == ("FF", "FN") and study.ends_balanced
    for o in study.outcomes:
        assert 0.8 <= o.mu_scale <= 1.2 and 0.9 <= o.m_scale <= 1.1
        assert o.mu == pytest.approx(plan.params.mu * o.mu_scale) and o.m == pytest.approx(plan.params.m * o.m_scale)
        assert o.success == (o.mode_sequence_held and o.balance_time_s >= 2.0 and o.within_limits and o.at_rest)
    assert study.successes == sum(o.success for o in study.outcomes)
    assert study.successes <= study.balanced == sum(o.balance_time_s >= 2.0 and not o.fell for o in study.outcomes)
    assert study.success_rate == study.successes / RUNS
    lo, hi = study.ci95
    assert (lo, hi) == pytest.approx(wilson(study.successes, RUNS), abs=1e-12)
    assert 0.0 <= lo <= study.success_rate <= hi <= 1.0
    d = study.to_json_dict()
    assert d["runs"] == RUNS and d["success_rate"] == study.success_rate and d["ci95"] == [lo, hi]
    assert len(d["outcomes"]) == RUNS and "balance_time_s" in d["outcomes"][0]


def test_wilson_interval_at_the_edges():
    # all runs successful: the interval keeps a width (a Wald interval would be [1, 1])
    from nonprehensile.control.robustness import RunOutcome

    runs = tuple(RunOutcome(k, 1.5, 0.075, 1.0, 1.0, k, ("FF", "FN"), True, 0.8, 2.3, 1e-4, 1e-3, 0.01, False, True)
                 for k in range(20))
    full = RobustnessResult(runs, 20, False, ("FF", "FN"), True, 0, 0.2, 0.1, 0.0, True, None, 2.0, 2.0, None)
    assert full.success_rate == 1.0 and full.ci95 == pytest.approx(wilson(20, 20), abs=1e-12)
    assert full.ci95[0] < 0.85 and full.ci95[1] == pytest.approx(1.0)
    empty = RobustnessResult((), 20, True, (), False, 0, 0.2, 0.1, 0.0, True, None, 2.0, 2.0, None)
    assert empty.ci95 is None and math.isnan(empty.success_rate) and empty.to_json_dict()["success_rate"] is None


def test_a_run_is_its_seeds_alone(plan, study):
    o = study.outcomes[1]
    world_ss, camera_seed = run_seeds(7, 1)
    assert camera_seed == o.camera_seed
    world = draw_world(plan.params, np.random.default_rng(world_ss), mu_error=0.2, m_error=0.1)
    r = execute(plan, world=world, camera=Camera(), seed=camera_seed)  # the study's default hold (3 s)
    assert (world.mu, world.m) == (o.mu, o.m)
    assert (r.balance_time_s, r.max_tracking_error_m, r.final_error_m) == (o.balance_time_s, o.max_tracking_error_m,
                                                                           o.final_error)


@pytest.mark.slow
def test_workers_give_the_same_study(plan, study):
    seen = []
    # one run more than the workers keep in flight (workers + 1): the queue refills
    par = robustness(plan, runs=RUNS + 1, seed=7, workers=2, progress=lambda d, n: seen.append((d, n)))
    assert par.runs_done == RUNS + 1 and [o.run for o in par.outcomes] == list(range(RUNS + 1))
    assert par.outcomes[:RUNS] == study.outcomes  # every run, bit for bit
    assert [o.to_json_dict() for o in par.outcomes[:RUNS]] == study.to_json_dict()["outcomes"]
    assert seen == [(k, RUNS + 1) for k in range(1, RUNS + 2)]


@pytest.mark.slow
def test_ctrl_c_keeps_the_finished_runs(plan, study):
    def stop(done, total):
        if done == 2:
            raise KeyboardInterrupt

    r = robustness(plan, runs=RUNS, seed=7, progress=stop)
    assert r.interrupted and r.runs_done == 2 < r.runs_requested == RUNS
    assert r.outcomes == study.outcomes[:2]
    assert r.to_json_dict()["runs"] == 2


def test_worst_cases_are_ordered(study):
    w = study.worst()
    assert set(w) == {"lowest_balance", "largest_tracking_error", "largest_final_error"}
    assert min(o.balance_time_s for o in study.outcomes) == w["lowest_balance"][0].balance_time_s
    errs = [o.max_tracking_error_m for o in w["largest_tracking_error"]]
    assert errs == sorted(errs, reverse=True) and errs[0] == max(o.max_tracking_error_m for o in study.outcomes)
    entry = study.summary()["worst"]["lowest_balance"][0]
    assert {"run", "draw", "balance_time_s", "success"} <= set(entry) and "mu" in entry["draw"]


@pytest.mark.parametrize("kwargs, field", [
    ({"runs": 0}, "runs"), ({"runs": -3}, "runs"), ({"runs": 2.5}, "runs"),
    ({"runs": 2, "mu_error": float("nan")}, "mu_error"), ({"runs": 2, "mass_error": 1.0}, "mass_error"),
    ({"runs": 2, "size_error": 0.05}, "size_error"), ({"runs": 2, "workers": 0}, "workers"),
    ({"runs": 2, "seed": -1}, "seed"), ({"runs": 2, "camera": "yes"}, "camera"),
    ({"runs": 2, "hold_s": -1.0}, "hold_s"), ({"runs": 2, "min_balance_s": math.inf}, "min_balance_s"),
    ({"runs": 2, "max_final_error_m": 0.0}, "max_final_error_m"),
])
def test_bad_arguments_are_one_line(plan, kwargs, field):
    with pytest.raises(ValueError) as exc:
        robustness(plan, **kwargs)
    msg = str(exc.value)
    assert msg.startswith(field + ":") and "\n" not in msg


@pytest.mark.slow
def test_a_spawned_worker_gets_the_same_plan(plan, study):
    # without fork the plan travels as its JSON dict: the rebuilt plan runs the same run
    from nonprehensile.control.robustness import _one_run, _portable, _restore

    rebuilt = _restore(_portable(plan, "spawn"))
    assert rebuilt is not plan
    # the study's own set-up (its hold is the default, DEFAULT_HOLD_S)
    cfg = {"seed": 7, "mu_error": 0.2, "mass_error": 0.1, "camera": Camera(), "feedback": True,
           "hold_s": study.hold_s, "min_balance_s": study.min_balance_s, "max_final_error_m": None}
    assert _one_run(rebuilt, 2, cfg) == study.outcomes[2]


@pytest.mark.slow
def test_the_study_runner_gives_the_same_study(plan, study, tmp_path):
    # issue 11: the same runs on the study runner, stored one by one, read back from the store
    from nonprehensile.control.robustness import robustness_from_rows, robustness_study
    from nonprehensile.studies import ResultsStore, run_study

    s = robustness_study(plan, runs=RUNS, seed=7)
    assert [r.seed for r in s.runs] == list(range(RUNS)) and s.definition["planned_sequence"] == ["FF", "FN"]
    with ResultsStore(tmp_path / "r.sqlite") as store:
        # two runs first (a study stopped part-way), then the rest: the stored ones are skipped
        first = run_study(robustness_study(plan, runs=2, seed=7), store, workers=0, progress=False)
        rest = run_study(s, store, workers=0, progress=False)
        assert (first.done, rest.skipped, rest.done) == (2, 2, RUNS - 2)
        back = robustness_from_rows(store.study("robustness"), store.rows("robustness"), runs_requested=RUNS)
        assert store.summary()["successes"] == study.successes
        with pytest.raises(ValueError, match=r"another definition \(seed: stored 7, asked 8\)"):
            run_study(robustness_study(plan, runs=RUNS, seed=8), store, workers=0)
    assert back == study  # every outcome and the set-up, bit for bit (NaNs compare as stored: none here)
    assert back.to_json_dict()["outcomes"] == study.to_json_dict()["outcomes"]
