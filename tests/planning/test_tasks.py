import numpy as np
import pytest
import yaml

from nonprehensile.planning.tasks.single_mode import builtin_task_data, builtin_task_names, load_task, task_from_mapping, write_builtin_yaml


def test_builtins_load_and_defaults_are_appendix_c():
    t = load_task("grasp-8.1")
    assert t.max_samples == 10_000 and t.dt == 0.01 and t.goal_bias == 0.3
    assert t.num_inputs == 10 and t.coef == 0.3
    np.testing.assert_allclose(t.weights, [1, 1, 0.5, 1 / 6, 1 / 6, 1 / 6])
    np.testing.assert_allclose(t.tolerance, [0.05, 0.05, np.radians(10), 0.1, 0.1, np.radians(10)])
    np.testing.assert_allclose(t.goal.array(), [-0.2, 0.1, -np.pi / 12, 0, 0, 0])
    np.testing.assert_allclose(load_task("grasp-8.2").goal.array(), [-0.3, 0.1, 0, 0, 0, 0])
    for name in builtin_task_names():
        load_task(name).build()


def test_example_yaml_files_match_builtins(tmp_path):
    from pathlib import Path

    root = Path(__file__).resolve().parents[2] / "examples" / "tasks"
    # sorted by name (a shape's task after the rectangle's of the same name)
    assert builtin_task_names() == ["flight-catch", "grasp-8.1", "grasp-8.2", "grasp-8.2-bar", "grasp-8.2-hexagon",
                                    "grasp-8.2-triangle", "roll-balance", "roll-balance-bar", "roll-balance-hexagon",
                                    "roll-balance-triangle", "slide-5cm", "slide-roll"]
    # examples/tasks/ is a byte-for-byte copy of the package files (nothing more, nothing less)
    assert sorted(p.stem for p in root.glob("*.yaml")) == builtin_task_names()
    written = {p.stem: p for p in write_builtin_yaml(tmp_path)}
    for name in builtin_task_names():
        assert (root / f"{name}.yaml").read_bytes() == written[name].read_bytes()
        assert load_task(root / f"{name}.yaml") == load_task(name)


def test_builtin_task_data_is_a_fresh_copy_and_unknown_names_are_one_line():
    d = builtin_task_data("roll-balance")
    d["goal"]["theta"] = 0.0
    assert builtin_task_data("roll-balance")["goal"]["theta"] != 0.0
    with pytest.raises(ValueError, match="^unknown task 'nope' \\(built-in tasks: flight-catch, "):
        builtin_task_data("nope")


def test_computed_builtin_states_are_exact():
    # The package files write the computed numbers with every digit: corner A exactly on the
    # palm surface, the balance angle atan2(l_o, w_o) (the COM above the pivot).
    import math

    from nonprehensile.model import Params

    p = Params()
    for name, which, theta, x_a, v_a in (("roll-balance", "start", 0.3, -p.l_o, 0.0),
                                         ("roll-balance", "goal", math.atan2(p.l_o, p.w_o), -p.l_o, 0.0),
                                         ("slide-roll", "start", 0.3, -p.l_o, -0.1),
                                         ("slide-roll", "goal", 0.4, -p.l_o - 0.01, -0.1)):
        s = builtin_task_data(name)[which]
        ct, st = math.cos(theta), math.sin(theta)
        rx, ry = ct * p.l_o - st * p.w_o, st * p.l_o + ct * p.w_o
        assert (s["x"], s["y"], s["theta"], s["vx"], s["vy"], s["omega"]) == \
            (x_a + rx, p.w_m + ry, theta, v_a, 0.0, 0.0), (name, which)


@pytest.mark.parametrize("data, message", [
    ({"goal": {"x": 0.7}}, "goal.x: outside the workspace (0.7 > 0.25)"),
    ({"bogus": 1}, "bogus: Extra inputs are not permitted"),
    ({"goal": {"z": 1}}, "goal.z"),
    ({"params": {"mu": -1}}, "params"),
    ({"tolerance": [0, 1, 1, 1, 1, 1]}, "tolerance"),
    ({"mode": "hover"}, "mode"),
])
def test_errors_are_one_line_naming_the_field(data, message):
    with pytest.raises(ValueError) as exc:
        task_from_mapping(data)
    text = str(exc.value)
    assert "\n" not in text and text.startswith(message)


def test_unknown_task_lists_builtins():
    with pytest.raises(ValueError, match="grasp-8.1") as exc:
        load_task("no-such-task")
    assert "\n" not in str(exc.value)


def test_malformed_yaml(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text("mode: grasp\n  goal: [1,\n")
    with pytest.raises(ValueError, match="malformed YAML"):
        load_task(f)


def test_a_task_builds_its_params_once_and_everything_downstream_uses_that_object(monkeypatch):
    from nonprehensile.model import Params

    built = []
    real = Params.model_post_init
    monkeypatch.setattr(Params, "model_post_init", lambda self, ctx: (built.append(1), real(self, ctx))[1])
    for name in ("grasp-8.1", "roll-balance"):
        data = builtin_task_data(name)
        data["params"] = {"mu": 1.2}
        built.clear()
        t = task_from_mapping(data)
        assert len(built) == 1  # validation (the physics checks included) built one Params
        p = t.physical_params
        assert p is t.physical_params and p.mu == 1.2 and t.params == {"mu": 1.2}
        problem, prop = t.build()
        assert prop.params is p and len(built) == 1
        np.testing.assert_array_equal(problem.start_z, t.start_z())


def test_task_params_errors_name_the_parameter():
    for params, message in (({"m": -1}, "params.m: must be > 0"), ([1], "params: expected a mapping (got list)"),
                            ({1: 2}, "params: parameter names must be strings")):
        with pytest.raises(ValueError, match="^" + message.replace("(", r"\(").replace(")", r"\)")):
            task_from_mapping({**builtin_task_data("grasp-8.1"), "params": params})
