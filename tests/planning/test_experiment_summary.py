"""rrt-vs-rgrrt summaries: paired runs only, distances in the task's planning frame."""

import numpy as np
import pytest

from nonprehensile.experiments.rrt_vs_rgrrt import ComparisonResult, RunRecord, run_comparison
from nonprehensile.planning.tasks.single_mode import load_task


def _rec(planner, seed, d, xy=(0.0, 0.0), solved=False):
    return RunRecord(planner, seed, solved, 100, 0.1, d, xy)


def test_only_paired_runs_are_summarised():
    runs = (_rec("rrt", 0, 0.2), _rec("rg-rrt", 0, 0.1), _rec("rrt", 1, 0.4), _rec("rg-rrt", 1, 0.3),
            _rec("rrt", 2, 100.0, solved=True))  # interrupted before seed 2's RG-RRT run
    s = ComparisonResult("grasp-8.1", 100, runs, interrupted=True).summary()
    assert s["paired_runs"] == 2 and s["unpaired_runs"] == 1
    assert s["planners"]["rrt"]["runs"] == s["planners"]["rg-rrt"]["runs"] == 2
    assert s["planners"]["rrt"]["mean_distance"] == pytest.approx(0.3)
    assert s["planners"]["rrt"]["solved"] == 0
    assert s["planners"]["rg-rrt"]["median_distance"] == pytest.approx(0.2)
    assert s["relative_improvement_mean"] == pytest.approx((0.3 - 0.2) / 0.3)


def test_no_pairs_no_statistics():
    s = ComparisonResult("grasp-8.1", 100, (_rec("rrt", 0, 0.2),)).summary()
    assert s["paired_runs"] == 0 and s["planners"]["rrt"]["runs"] == 0
    assert s["planners"]["rrt"]["mean_distance"] is None and s["relative_improvement_mean"] is None


@pytest.mark.parametrize("task", ["slide-5cm", "grasp-8.1"])
def test_distances_are_in_the_planning_frame(task):
    """The closest node's (x, y) and the goal's are in one frame: the metric distance bounds
    the weighted position error (the metric is a weighted L1 over all six components), and
    `solved` agrees with the goal box.  slide-5cm plans relative to the palm, whose world
    position is far from the palm-frame goal."""
    t = load_task(task)
    problem, _ = t.build()
    wn = problem.space.normalized_weights
    res = run_comparison(runs=2, max_samples=400, task=task)
    s = res.summary()
    assert s["paired_runs"] == 2
    gx, gy = res.goal_xy
    tol = np.asarray(t.tolerance)
    for r in res.runs:
        dx, dy = abs(r.final_xy[0] - gx), abs(r.final_xy[1] - gy)
        assert wn[0] * dx + wn[1] * dy <= r.goal_distance + 1e-12, (r, res.goal_xy)
        if r.solved:
            assert dx <= tol[0] and dy <= tol[1]
    e = max(np.hypot(r.final_xy[0] - gx, r.final_xy[1] - gy) for r in res.runs)
    assert s["planners"]["rrt"]["mean_position_error_m"] <= e + 1e-12


def test_bad_arguments():
    with pytest.raises(ValueError, match="^runs: must be between 1"):
        run_comparison(runs=0)
    with pytest.raises(ValueError, match="^max_samples: must be an integer"):
        run_comparison(runs=1, max_samples=1.5)
