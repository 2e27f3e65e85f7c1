import numpy as np
import pytest
import yaml

from nonprehensile.planning.tasks import BUILTIN_TASKS, load_task, task_from_mapping


def test_builtins_load_and_defaults_are_appendix_c():
    t = load_task("grasp-8.1")
    assert t.max_samples == 10_000 and t.dt == 0.01 and t.goal_bias == 0.3
    assert t.num_inputs == 10 and t.coef == 0.3
    np.testing.assert_allclose(t.weights, [1, 1, 0.5, 1 / 6, 1 / 6, 1 / 6])
    np.testing.assert_allclose(t.tolerance, [0.05, 0.05, np.radians(10), 0.1, 0.1, np.radians(10)])
    np.testing.assert_allclose(t.goal.array(), [-0.2, 0.1, -np.pi / 12, 0, 0, 0])
    np.testing.assert_allclose(load_task("grasp-8.2").goal.array(), [-0.3, 0.1, 0, 0, 0, 0])
    for name in BUILTIN_TASKS:
        load_task(name).build()


def test_example_yaml_files_match_builtins():
    from pathlib import Path

    root = Path(__file__).resolve().parents[2] / "examples" / "tasks"
    for name in BUILTIN_TASKS:
        assert load_task(root / f"{name}.yaml") == load_task(name)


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
