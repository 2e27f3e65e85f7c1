"""One Plan (issue 19 item 1): pickles, both version-1 plan files load, and the viewer's
limits come from the plan's own settings (a user's task file, not a built-in's by name)."""

import json
import pickle

import pytest

from nonprehensile.planning.plan import Plan, as_plan
from nonprehensile.planning.plan_file import load_plan, plan_to_json_dict, save_plan
from nonprehensile.planning.registry import plan
from nonprehensile.planning.tasks.single_mode import load_task


@pytest.fixture(scope="module")
def single():
    return plan("grasp-8.2", seed=0, keep_tree=False)


def test_a_plan_pickles_and_unpickles_equal(single):
    from nonprehensile.planning.replay import replay

    p = as_plan(single)
    replay(p)  # fills the Params' cache of compiled objects, which must stay out of the pickle
    q = pickle.loads(pickle.dumps(p))
    assert isinstance(q, Plan) and q == p
    assert q.params == p.params and q.settings == p.settings
    assert len(q.segments) == 1 and not q.jumps


def test_both_version_1_formats_and_version_2_load(tmp_path, single):
    from nonprehensile.planning.hybrid.result import HybridPlanResult, HybridStatus

    f1 = tmp_path / "single.json"
    f1.write_text(json.dumps(single.to_json_dict()))
    p1 = load_plan(f1)
    assert p1.level == "single-mode" and p1.settings is None
    assert plan_to_json_dict(p1)["segments"] == plan_to_json_dict(as_plan(single))["segments"]
    hybrid = HybridPlanResult(status=HybridStatus.NO_SEQUENCE, task="t", seed=0, planner="rg-rrt", sequence=None,
                              segments=(), jumps=(), start_z=single.start_z, params=single.params,
                              sequences_tried=(), attempts=(), time_s=0.0, time_sequence_s=0.0,
                              time_segments_s=0.0, message="no sequence")
    f2 = tmp_path / "multi.json"
    f2.write_text(json.dumps(hybrid.to_json_dict()))
    p2 = load_plan(f2)
    assert p2.level == "multi-mode" and p2.status.value == "no-sequence" and not p2.status
    assert p2.diagnostics.message == "no sequence"
    f3 = tmp_path / "v2.json"
    save_plan(as_plan(single), f3)
    assert load_plan(f3) == as_plan(single)
    assert plan_to_json_dict(load_plan(f3)) == plan_to_json_dict(as_plan(single))


def test_the_viewers_margins_come_from_a_users_own_task_file(tmp_path):
    from nonprehensile.viz.time_plots import time_series

    base = json.loads(load_task("grasp-8.2").model_dump_json())
    base.pop("palm_limits")  # its infinite tilt: the defaults
    # a user's own task: a name no built-in has, and margins no built-in uses
    base.update(name="my-own-grasp", margins={"friction": 0.37, "normal_floor": 0.11},
                accel_bounds=[7.0, 8.0, 90.0])
    f = tmp_path / "mine.json"
    f.write_text(json.dumps(base))
    task = load_task(f)
    out = tmp_path / "plan.json"
    save_plan(as_plan(plan(task, seed=0, keep_tree=False)), out)
    ts = time_series(out)
    assert ts.margins.friction == pytest.approx(0.37) and ts.margins.normal_floor == pytest.approx(0.11)
    assert list(ts.input_hi[0]) == [7.0, 8.0, 90.0]
