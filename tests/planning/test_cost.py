"""A plan's cost (planning/cost.py): each term against a hand-computed value on paths built here,
the objective from the task file, the plan file and the command line."""

import dataclasses
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from pydantic import ValidationError

from nonprehensile.planning.cost import OBJECTIVES, CostSpec, plan_cost
from nonprehensile.planning.palm.result import PlanPath
from nonprehensile.planning.plan import PlanSettings, as_plan
from nonprehensile.planning.plan_file import plan_from_json_dict, plan_to_json_dict
from nonprehensile.planning.registry import plan
from nonprehensile.planning.tasks.single_mode import builtin_task_data, load_task, task_from_mapping


@pytest.fixture(scope="module")
def grasp():
    t = load_task("grasp-8.2")
    p = as_plan(plan(t, seed=0, keep_tree=False), PlanSettings.from_task(t))
    assert p.step_times.size  # solved in 2129 samples
    return p


def _path(times, accel, forces, combs):
    n = len(times)
    z = np.zeros((n, 6))
    return PlanPath(np.asarray(times, float), z, z, z, np.asarray(accel, float), np.asarray(forces, float),
                    tuple(combs))


def _with_paths(p, *paths):
    seg = p.segments[0]
    return dataclasses.replace(p, segments=tuple(dataclasses.replace(seg, path=q) for q in paths))


def test_each_term_on_a_path_built_here(grasp):
    prm = grasp.params
    mg, mu = prm.m * prm.g, prm.mu
    a, b = np.array([1.0, -2.0, 3.0]), np.array([0.5, 0.0, -10.0])
    # FF: each corner carries the weight (normal term capped at 1), friction at half the cone on
    # the totals: s = 0.5 in steps 0-1; in step 2 the totals' ratio is 0.9, s = 0.1
    f_half = [0.5 * mu * mg, mg, 0.5 * mu * mg, mg]
    f_edge = [0.9 * mu * mg, mg, 0.9 * mu * mg, mg]
    p = _with_paths(grasp, _path([0.0, 0.1, 0.2, 0.3], [a, a, b], [f_half, f_half, f_edge], ["FF"] * 3))
    w = np.array([1.0, 1.0, prm.l_m ** 2])
    c = plan_cost(p, CostSpec(objective="jerk"))
    assert c.duration_s == pytest.approx(0.3)
    assert c.effort == pytest.approx(0.1 * (2 * a @ (w * a) + b @ (w * b)), rel=1e-12)
    assert c.jerk == pytest.approx((b - a) @ (w * (b - a)) / 0.1, rel=1e-12)  # a -> a adds nothing
    assert c.jerk_rms == pytest.approx(math.sqrt(c.jerk / 0.3), rel=1e-12)
    assert c.robustness == pytest.approx(0.1 * (0.5 ** 2 + 0.5 ** 2 + 0.9 ** 2), rel=1e-12)  # (1 - s)^2
    assert c.value == c.jerk and c.objective == "jerk"


def test_rolls_slides_flight_and_a_jump_at_a_step_boundary(grasp):
    prm = grasp.params
    mg, mu = prm.m * prm.g, prm.mu
    u = np.array([0.0, 1.0, 0.0])
    # FN: corner A fixed with N = mg/4 and |f| = 0.6 mu N: s = min(0.25, 0.4) = 0.25;
    # LN: A sliding, N = mg/2: s = 0.5; NN: no contact, s = 1
    roll = _path([0.0, 0.05, 0.1], [u, u], [[0.6 * mu * mg / 4, mg / 4, 0, 0]] * 2, ["FN"] * 2)
    # the next segment starts with a zero-length step (a jump at the step boundary): no input
    slide = _path([0.1, 0.1, 0.2], [[9.0, 9.0, 9.0], 2 * u], [[0, 0, 0, 0], [0.3, mg / 2, 0, 0]], ["LN"] * 2)
    flight = _path([0.2, 0.3], [u], [[0, 0, 0, 0]], ["NN"])
    c = plan_cost(_with_paths(grasp, roll, slide, flight))
    assert c.duration_s == pytest.approx(0.3) and c.objective == "duration" and c.value == c.duration_s
    assert c.robustness == pytest.approx(2 * 0.05 * 0.75 ** 2 + 0.1 * 0.5 ** 2, rel=1e-12)
    assert c.effort == pytest.approx(0.1 * 1 + 0.1 * 4 + 0.1 * 1, rel=1e-12)
    # across the segments: u -> 2u (tau = 0.075 s, the zero-length step skipped), 2u -> u (tau = 0.1 s)
    assert c.jerk == pytest.approx(1 / 0.075 + 1 / 0.1, rel=1e-12)


def test_weights_and_their_validation(grasp):
    c1 = plan_cost(grasp, CostSpec(objective="effort", input_weights=(1.0, 0.0, 0.0)))
    u = np.vstack([s.path.palm_accel for s in grasp.segments])
    dt = np.concatenate([np.diff(s.path.times) for s in grasp.segments])
    assert c1.value == pytest.approx(float(np.sum(dt * u[:, 0] ** 2)), rel=1e-12)
    with pytest.raises(ValidationError, match="input_weights"):
        CostSpec(input_weights=(0.0, 0.0, 0.0))
    with pytest.raises(ValidationError, match="input_weights"):
        CostSpec(input_weights=(1.0, -1.0, 0.0))
    with pytest.raises(ValidationError, match="objective"):
        CostSpec(objective="time")


@pytest.mark.parametrize("objective", OBJECTIVES)
def test_every_term_is_non_negative_and_robustness_is_at_most_the_duration(grasp, objective):
    c = plan_cost(grasp, CostSpec(objective=objective))
    assert min(c.duration_s, c.effort, c.jerk, c.robustness) >= 0.0
    assert c.robustness <= c.duration_s + 1e-12 and c.value == c.to_json_dict()["value"]


def test_the_task_file_names_the_objective_and_the_plan_file_keeps_it(grasp):
    d = builtin_task_data("grasp-8.2")
    t = task_from_mapping({**d, "cost": {"objective": "robustness", "input_weights": [1, 1, 0]}}, "test")
    assert t.cost.objective == "robustness"
    with pytest.raises(ValueError, match=r"^cost\.objective"):
        task_from_mapping({**d, "cost": {"objective": "speed"}}, "test")
    p = dataclasses.replace(grasp, settings=PlanSettings.from_task(t))
    data = json.loads(json.dumps(plan_to_json_dict(p)))
    assert data["cost"]["objective"] == "robustness" and data["cost"]["value"] == plan_cost(p).robustness
    back = plan_from_json_dict(data)
    assert back.settings.cost == t.cost
    del data["settings"]["cost"], data["cost"]  # a file written before costs: the default objective
    assert plan_from_json_dict(data).settings.cost == CostSpec()


def test_plan_cost_on_the_command_line():
    out = subprocess.run([sys.executable, "-m", "nonprehensile", "plan", "grasp-8.2", "--cost", "effort",
                          "--json"], capture_output=True, text=True, check=False)
    assert out.returncode == 0, out.stderr
    cost = json.loads(out.stdout)["cost"]
    assert cost["objective"] == "effort" and cost["value"] == cost["effort"] > 0.0
    bad = subprocess.run([sys.executable, "-m", "nonprehensile", "plan", "grasp-8.2", "--cost", "speed"],
                         capture_output=True, text=True, check=False)
    assert bad.returncode == 2 and "--cost" in bad.stderr
