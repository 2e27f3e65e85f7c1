"""viz.time_plots: the data behind the state, input and force plots, and what the figures draw.

The forces are checked independently of the plotting code: against hand statics (a block held
at rest on a tilted palm; a block balanced on corner A), and against the planner's own
margins report (``planning.margins``) on a planned grasp.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from nonprehensile.model import Params
from nonprehensile.model.layout import OBJECT, PALM, TH_O, UX, UY
from nonprehensile.model.state import flat_rest_state, make_state
from nonprehensile.planning.margins import plan_margins
from nonprehensile.planning.palm.propagators import object_world_state
from nonprehensile.planning.palm.result import PlanPath, PlanResult
from nonprehensile.planning.registry import plan
from nonprehensile.viz.time_plots import (MIN_SPAN, contact_forces, plot_forces, plot_inputs, plot_states,
                                          time_series)

DT = 0.01


def _still_plan(params, z, combination, steps=4, mode="grasp", task=None):
    """A hand-built plan that holds ``z`` (a state at rest) with the palm still."""
    zs = np.tile(np.asarray(z, float), (steps + 1, 1))
    path = PlanPath(times=np.arange(steps + 1) * DT, object_world=object_world_state(zs), object_palm=zs[:, OBJECT],
                    palm=zs[:, PALM], palm_accel=np.zeros((steps, 3)), contact_forces=np.zeros((steps, 4)),
                    combinations=(combination,) * steps)
    return PlanResult(status="solved", planner="rg-rrt", mode=mode, seed=0, samples=steps + 1, iterations=steps,
                      time_s=0.0, goal_distance=0.0, dt=DT, goal=zs[-1, OBJECT], tolerance=np.ones(6),
                      start_z=zs[0], path=path, task=task, params=params)


@pytest.fixture(scope="module")
def grasp_plan():
    return plan("grasp-8.2", seed=0, keep_tree=False)


def test_grasp_at_rest_on_a_tilted_palm_matches_hand_statics():
    # At rest on a palm tilted by a: in M, the contact holds m g (sin a, cos a) and the
    # moment about the COM splits N:  N_A = (N + w_o f / l_o) / 2,  N_B = (N - w_o f / l_o) / 2.
    p, a = Params(), 0.3
    fs = contact_forces(_still_plan(p, flat_rest_state(p, q_m=(0.0, 0.0, a)), "FF"))
    w = p.m * p.g
    f, n = w * math.sin(a), w * math.cos(a)
    assert fs.t.size == 8 and set(fs.stick_corner) == {"AB"}
    np.testing.assert_allclose(fs.stick_f, f, rtol=1e-9)
    np.testing.assert_allclose(fs.stick_n, n, rtol=1e-9)
    np.testing.assert_allclose(fs.normal[:, 0], 0.5 * (n + p.w_o * f / p.l_o), rtol=1e-9)
    np.testing.assert_allclose(fs.normal[:, 1], 0.5 * (n - p.w_o * f / p.l_o), rtol=1e-9)
    assert fs.consistent.all() and fs.weight_N == pytest.approx(w)
    assert fs.mu_plan is None and fs.floor_N is None  # a hand-built plan names no task: no margins


def test_block_balanced_on_corner_a_carries_its_weight_at_the_pivot():
    # COM straight above corner A (world angle atan(l_o / w_o)), palm still and tilted by a:
    # the pivot holds the weight, (f, N) = m g (sin a, cos a) in M; corner B carries nothing.
    p, a = Params(), 0.3
    th = math.atan2(p.l_o, p.w_o) - a
    y = p.w_m + p.l_o * math.sin(th) + p.w_o * math.cos(th)
    z = make_state(q_o=(0.0, y, th), q_m=(0.0, 0.0, a))
    fs = contact_forces(_still_plan(p, z, "FN", mode="roll"))
    w = p.m * p.g
    assert set(fs.stick_corner) == {"A"} and fs.consistent.all()
    np.testing.assert_allclose(fs.stick_n, w * math.cos(a), rtol=1e-7)
    np.testing.assert_allclose(fs.stick_f, w * math.sin(a), rtol=1e-7)
    assert np.isnan(fs.normal[:, 1]).all() and np.isnan(fs.tangential[:, 1]).all()


def test_planned_grasp_forces_stay_inside_the_planned_cone_and_above_the_floor(grasp_plan):
    fs = contact_forces(grasp_plan)
    m = plan_margins(grasp_plan)
    assert fs.mu == 1.5 and fs.mu_plan == pytest.approx(1.5 * 0.8) and fs.floor_N == pytest.approx(0.05 * fs.weight_N)
    assert fs.t.size == m.n_points and fs.consistent.all()
    assert np.all(fs.stick_f <= fs.mu_plan * fs.stick_n * (1 + 1e-9))
    assert np.nanmin(fs.normal) >= fs.floor_N * (1 - 1e-9)
    # the same points as the margins report: the same extremes
    assert np.nanmin(fs.normal) == pytest.approx(m.min_normal_N, rel=1e-12)
    assert np.max(fs.stick_f / fs.stick_n) == pytest.approx(m.mu_needed, rel=1e-12)


def test_force_figure_draws_the_force_data_and_its_limits(grasp_plan):
    fs = contact_forces(grasp_plan)
    fig = plot_forces(fs)
    ax_n, ax_f = fig.axes
    ys = [line.get_ydata() for line in ax_f.get_lines()]
    assert any(np.array_equal(y, fs.stick_f, equal_nan=True) for y in ys)
    assert any(np.allclose(y, fs.mu * fs.stick_n) for y in ys if len(y) == fs.t.size)
    assert any(np.allclose(y, fs.mu_plan * fs.stick_n) for y in ys if len(y) == fs.t.size)
    floors = [line for line in ax_n.get_lines() if np.allclose(line.get_ydata(), fs.floor_N)]
    assert floors and ax_f.get_ylim()[0] == 0.0
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "normal floor (margins)" in labels and any(s.startswith("cone limit μN") for s in labels)


def test_constant_theta_panel_gets_the_minimum_span_not_autoscaled_noise(grasp_plan):
    # relative to the palm a grasp's θ_o is constant (rounding at most): a fixed span about it
    fig = plot_states(grasp_plan, frame="M")
    ax = fig.axes[4]  # rows x, y, θ; columns object, palm
    assert ax.get_ylabel() == "θ_o (rad)"
    lo, hi = ax.get_ylim()
    assert hi - lo >= MIN_SPAN["rad"] * (1 - 1e-12)
    theta = np.asarray(grasp_plan.path.object_palm[:, TH_O])
    assert lo < theta.min() and theta.max() < hi
    assert ax.yaxis.get_major_formatter().get_offset() == ""
    # a panel with a real signal keeps its autoscaled range
    ax_x = plot_states(grasp_plan).axes[0]  # x in W: the grasp carries the block 0.26 m
    assert ax_x.get_ylim()[1] - ax_x.get_ylim()[0] > 0.2


def test_input_figure_draws_the_inputs_and_the_tasks_palm_limits(grasp_plan):
    s = time_series(grasp_plan)
    assert s.palm_limits is not None and s.margins is not None  # the built-in task, by name
    fig = plot_inputs(grasp_plan)
    axes = fig.axes  # (row, col) order: ẍ, |a|, ÿ, |v|, θ̈, |ω|
    ux = axes[0].get_lines()[0]
    np.testing.assert_array_equal(ux.get_ydata()[:-1], grasp_plan.path.palm_accel[:, UX])
    np.testing.assert_array_equal(ux.get_xdata(), grasp_plan.path.times)
    limit = [line for line in axes[1].get_lines() if np.allclose(line.get_ydata(), s.palm_limits.accel)]
    assert limit, "the palm's acceleration limit is drawn on the |a| panel"
    accel = np.hypot(grasp_plan.path.palm_accel[:, UX], grasp_plan.path.palm_accel[:, UY])
    assert accel.max() <= s.palm_limits.accel
    box = [line.get_ydata()[0] for line in axes[0].get_lines() if line.get_linestyle() == ":"]
    assert sorted(box) == [-10.0, 10.0]  # the task's accel_center ± accel_bounds


def test_multi_mode_plan_shades_its_modes_and_marks_its_jump():
    from nonprehensile.planning.hybrid.planner import plan_hybrid

    result = plan_hybrid("grasp-roll-8.3", seed=0)
    s = time_series(result)
    assert s.kind == "multi-mode plan" and s.z.shape[0] == s.u.shape[0] + len(result.segments)
    fs = contact_forces(result)
    assert fs.consistent.all() and set(fs.stick_corner) == {"AB", "A"}
    assert np.all(fs.stick_f <= fs.mu_plan * fs.stick_n * (1 + 1e-9))
    fig = plot_forces(fs)
    jump_lines = [line for line in fig.axes[0].get_lines() if line.get_linestyle() in ("-", "--")
                  and np.allclose(line.get_xdata(), result.jumps[0].t)]
    assert jump_lines
    names = [t.get_text() for t in fig.axes[0].texts]
    assert names == ["FF", "FN"]


def test_execution_file_uses_the_worlds_parameters(tmp_path):
    # an execution file of a block held still, from a plan file of it beside it
    p = Params()
    still = _still_plan(p, flat_rest_state(p, q_m=(0.0, 0.0, 0.2)), "FF", task="grasp-8.2")
    plan_file = tmp_path / "plan.json"
    plan_file.write_text(json.dumps(still.to_json_dict()))
    zs = np.asarray(still.path.z)
    run = {"plan": str(plan_file), "mode_sequence": ["FF"], "mode_sequence_held": True, "feedback": True,
           "world": {"mu": 1.2, "m": 0.09},
           "trajectory": {"t": still.path.times.tolist(), "z": zs.tolist(), "u": np.zeros((5, 3)).tolist(),
                          "combinations": ["FF"] * 5}}
    f = tmp_path / "execution.json"
    f.write_text(json.dumps(run))
    s = time_series(f)
    assert s.kind == "execution" and s.params.mu == 1.2 and s.params.m == 0.09
    assert s.params.I_o == pytest.approx(p.I_o * 0.09 / p.m)
    fs = contact_forces(f)
    assert fs.t.size == 4  # one point per sample with an input held after it
    np.testing.assert_allclose(fs.stick_n, 0.09 * p.g * math.cos(0.2), rtol=1e-9)
    assert fs.mu_plan == pytest.approx(1.2 * 0.8)  # the task's margins, in the world's μ
    plot_states(f), plot_inputs(f), plot_forces(f)


@pytest.mark.parametrize("change, field", [
    (lambda d: d["trajectory"].update(z=[[0.0] * 11] * 5), "trajectory.z"),
    (lambda d: d["trajectory"].update(combinations=["FF", "XX", "FF", "FF", "FF"]), "trajectory.combinations"),
    (lambda d: d["trajectory"].update(t=[0.0, 0.02, 0.01, 0.03, 0.04]), "trajectory.t"),
    (lambda d: d["trajectory"].pop("u"), "trajectory.u"),
])
def test_bad_execution_file_is_one_line_naming_the_field(tmp_path, change, field):
    p = Params()
    z = flat_rest_state(p)
    d = {"trajectory": {"t": [0.0, 0.01, 0.02, 0.03, 0.04], "z": [z.tolist()] * 5, "u": [[0.0] * 3] * 5,
                        "combinations": ["FF"] * 5}}
    change(d)
    f = tmp_path / "execution.json"
    f.write_text(json.dumps(d))
    with pytest.raises(ValueError) as exc:
        time_series(f)
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith(f"{f}: {field}")


def test_forces_of_an_execution_without_its_plan_ask_for_params(tmp_path):
    z = flat_rest_state(Params())
    d = {"plan": str(tmp_path / "gone.json"), "world": {"mu": 1.0, "m": 0.1},
         "trajectory": {"t": [0.0, 0.01], "z": [z.tolist()] * 2, "u": [[0.0] * 3] * 2, "combinations": ["FF"] * 2}}
    f = tmp_path / "execution.json"
    f.write_text(json.dumps(d))
    assert time_series(f).params is None
    with pytest.raises(ValueError, match="^params: "):
        contact_forces(f)
    assert contact_forces(f, params=Params()).t.size == 1


def test_series_arrays_are_read_only(grasp_plan):
    s = time_series(grasp_plan)
    fs = contact_forces(s)
    for a in (s.t, s.z, s.u, s.faces, fs.normal, fs.stick_f, fs.consistent):
        with pytest.raises(ValueError):
            a.flat[0] = 0
    with pytest.raises(ValueError, match="^frame: "):
        plot_states(grasp_plan, frame="B")


def test_an_execution_result_is_a_source_too():
    from nonprehensile.control.execute import ExecutionResult

    p = Params()
    z = flat_rest_state(p, q_m=(0.0, 0.0, 0.25))
    n = 6
    run = ExecutionResult(t=np.arange(n) * 0.001, z=np.tile(z, (n, 1)), u=np.zeros((n, 3)), combinations=("FF",) * n,
                          estimates=np.tile(z, (n, 1)), mode_sequence=("FF",), planned_sequence=("FF",),
                          mode_sequence_held=True, max_tracking_error_m=0.0, final_error_m=0.0,
                          final_angle_error_rad=0.0, transition_time_s=0.0, balance_time_s=0.0, fell=False,
                          world=p, seed=0, feedback=True)
    fs = contact_forces(run)
    assert fs.t.size == n - 1 and fs.mu_plan is None  # no plan given: no task, no margins
    np.testing.assert_allclose(fs.stick_f, p.m * p.g * math.sin(0.25), rtol=1e-9)


def test_multi_mode_plan_picture_keeps_a_flat_angle_readable():
    from nonprehensile.planning.hybrid.planner import plan_hybrid
    from nonprehensile.viz.hybrid_plan import plot_hybrid_plan

    fig = plot_hybrid_plan(plan_hybrid("grasp-roll-8.3", seed=0))
    ax = fig.axes[1]
    lo, hi = ax.get_ylim()
    assert hi - lo >= MIN_SPAN["rad"] and [t.get_text() for t in ax.texts] == ["FF", "FN"]


def test_a_plan_with_no_steps_is_refused_in_one_line():
    failed = plan("grasp-8.2", seed=0, max_samples=1, keep_tree=False)
    assert failed.path.n_steps == 0
    for draw in (plot_states, plot_inputs, plot_forces):
        with pytest.raises(ValueError, match="^source: ") as exc:
            draw(failed)
        assert "\n" not in str(exc.value)


def test_sliding_corners_carry_mu_n_and_no_cone_is_drawn():
    slide = plan("slide-5cm", seed=0, keep_tree=False)
    assert set(slide.path.combinations) <= {"LL", "RR"}
    fs = contact_forces(slide)
    assert np.isnan(fs.stick_f).all() and set(fs.stick_corner) == {""}
    # a sliding corner's friction is μN (the model's sliding law), both corners in contact
    np.testing.assert_allclose(np.abs(fs.tangential), fs.mu * fs.normal, rtol=1e-9)
    assert np.all(fs.normal >= fs.floor_N * (1 - 1e-9))
    labels = [t.get_text() for t in plot_forces(fs).legends[0].get_texts()]
    assert "|f_A| sliding (= μN)" in labels and not any(s.startswith("cone limit") for s in labels)


def test_an_execution_file_draws_its_plan_dashed_beside_it(tmp_path):
    p = Params()
    still = _still_plan(p, flat_rest_state(p, q_m=(0.0, 0.0, 0.2)), "FF", task="grasp-8.2")
    (tmp_path / "plan.json").write_text(json.dumps(still.to_json_dict()))
    zs = np.asarray(still.path.z).copy()
    zs[:, 6] += 0.004  # the palm executed 4 mm to the right of the plan
    run = {"plan": "plan.json", "world": {"mu": 1.5, "m": 0.075},  # found beside the execution file
           "trajectory": {"t": still.path.times.tolist(), "z": zs.tolist(), "u": np.zeros((5, 3)).tolist(),
                          "combinations": ["FF"] * 5}}
    f = tmp_path / "execution.json"
    f.write_text(json.dumps(run))
    s = time_series(f)
    assert s.planned is not None and s.planned.kind == "plan"
    fig = plot_states(f)
    ax = fig.axes[1]  # the palm's x
    ys = [line.get_ydata() for line in ax.get_lines() if line.get_linestyle() == "--" and len(line.get_ydata()) == 5]
    np.testing.assert_allclose(ys[0], still.path.palm[:, 0])
    assert "planned" in [t.get_text() for t in fig.legends[0].get_texts()]
