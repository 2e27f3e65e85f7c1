"""Issue 17: a non-finite number in a plan file is refused with its field and its line and
column, not only "non-finite number NaN"."""

from __future__ import annotations

import json

import pytest

from nonprehensile.files import read_json


@pytest.fixture(scope="module")
def plan_text():
    from nonprehensile.planning.registry import plan

    return json.dumps(plan("grasp-8.2", seed=0, keep_tree=False).to_json_dict(), indent=1)


def put(text, field, literal):
    """``text`` with the number at ``field`` (a dotted path) written as ``literal``."""
    marker = 123456.654321
    d = json.loads(text)
    node = d
    keys = [int(k) if k.isdigit() else k for k in field.split(".")]
    for k in keys[:-1]:
        node = node[k]
    node[keys[-1]] = marker
    out = json.dumps(d, indent=1)
    assert out.count(repr(marker)) == 1
    k = out.index(repr(marker))
    line = out.count("\n", 0, k) + 1
    column = k - (out.rfind("\n", 0, k) + 1) + 1
    return out.replace(repr(marker), literal), line, column


@pytest.mark.parametrize("field, literal", [("path.object_world.3.2", "NaN"), ("path.times.5", "-Infinity"),
                                            ("goal_distance", "1e999"), ("params.mu", "Infinity")])
def test_a_non_finite_number_in_a_plan_file_names_its_field_and_position(tmp_path, plan_text, field, literal):
    from nonprehensile.planning.plan_file import load_plan

    text, line, column = put(plan_text, field, literal)
    f = tmp_path / "plan.json"
    f.write_text(text)
    with pytest.raises(ValueError) as exc:
        load_plan(f)
    assert str(exc.value) == (f"{f}: {field}: non-finite number {literal}, not valid JSON "
                              f"(line {line}, column {column})")


def test_a_multi_mode_plan_names_the_segment(tmp_path):
    doc = {"format": "nonprehensile-hybrid-plan", "task": "NaN Infinity", "note": "a \"NaN\" in a string",
           "segments": [{"path": {"object_world": [[0.0, 1.0]]}},
                        {"path": {"object_world": [[0.0] * 4 for _ in range(12)] + [[0.0, 1.0, 2.0, "X"]]}}]}
    text = json.dumps(doc, indent=2).replace('"X"', "NaN")
    f = tmp_path / "hybrid.json"
    f.write_text(text)
    with pytest.raises(ValueError) as exc:
        read_json(f)
    k = text.index("NaN,") if "NaN," in text else text.index("NaN\n")
    line, column = text.count("\n", 0, k) + 1, k - text.rfind("\n", 0, k)
    assert str(exc.value) == (f"{f}: segments.1.path.object_world.12.3: non-finite number NaN, not valid JSON "
                              f"(line {line}, column {column})")


def test_the_command_line_says_it_in_one_line_with_exit_2(tmp_path, plan_text, capsys):
    from nonprehensile.cli import main

    text, line, column = put(plan_text, "path.palm_accel.2.1", "NaN")
    f = tmp_path / "plan.json"
    f.write_text(text)
    assert main(["replay", str(f)]) == 2
    err = capsys.readouterr().err
    assert err == (f"nonprehensile: error: {f}: path.palm_accel.2.1: non-finite number NaN, not valid JSON "
                   f"(line {line}, column {column})\n")


def test_finite_files_read_as_before(tmp_path):
    f = tmp_path / "ok.json"
    f.write_text('{"a": 1e300, "b": [1.5, -2e-300, 10], "c": "NaN"}')
    assert read_json(f) == {"a": 1e300, "b": [1.5, -2e-300, 10], "c": "NaN"}
