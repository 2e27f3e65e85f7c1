"""``nonprehensile plan`` and ``replay`` with multi-mode tasks and plans (issue 9, items 4-5)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from nonprehensile.cli import main

BUILTIN_DIR = Path(__file__).resolve().parents[2] / "src" / "nonprehensile" / "data" / "multi-mode-tasks"


def test_plan_json_then_out_and_replay(tmp_path, capsys):
    out = tmp_path / "plan.json"
    assert main(["plan", "grasp-roll-8.3", "--seed", "0", "--json", "--out", str(out),
                 "--plot", str(tmp_path / "plan.png")]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["format"] == "nonprehensile-plan" and printed["version"] == 2 and printed["level"] == "multi-mode"
    # the task's settings go with the plan
    settings = printed["settings"]
    assert settings["margins"]["normal_floor"] == 0.05 and set(settings["modes"]) >= {"grasp", "roll"}
    assert printed["status"] == "solved" and printed["sequence"][0] == "FF" and printed["sequence"][-1] == "FN"
    # the plan's contact margins and palm peaks are measured from it and printed beside it (the task's 5 % floor)
    margins, peaks = printed.pop("margins"), printed.pop("palm_motion")
    assert set(peaks) >= {"peak_speed_m_s", "peak_accel_m_s2"}
    assert margins["min_normal_fraction"] >= 0.05 - 1e-6 and margins["mu_needed"] <= margins["mu"]
    # --out writes the plan --json prints
    assert json.loads(out.read_text()) == printed
    assert (tmp_path / "plan.png").stat().st_size > 0
    assert main(["replay", str(out), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["jumps_match"] is True and rep["max_object_deviation_m"] < 1e-3
    assert rep["max_jump_time_error_s"] <= 1e-3 and len(rep["segments"]) == len(printed["segments"])


def test_plan_text_summary(capsys):
    assert main(["plan", "grasp-roll-8.3", "--seed", "0"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("rg-rrt grasp-roll-8.3: solved in ")
    for fragment in ("; FF -> ", "  segment 0: FF (grasp), ", " samples", "  jump at ", "guard separation_",
                     "  palm: peak speed ", "  tried: ", "segment attempt(s)",
                     "  replay: matched; "):
        assert fragment in text, fragment


def test_replay_text_of_either_kind(tmp_path, capsys):
    h, s = tmp_path / "h.json", tmp_path / "s.json"
    assert main(["plan", "grasp-roll-8.3", "--out", str(h)]) == 0
    assert main(["plan", "grasp-8.1", "--max-samples", "300", "--out", str(s)]) in (0, 1)
    capsys.readouterr()
    assert main(["replay", str(h)]) == 0
    text = capsys.readouterr().out
    assert text.startswith("matched; max object deviation ") and "jumps match (" in text and "  segment 1: " in text
    main(["replay", str(s), "--json"])
    rep = json.loads(capsys.readouterr().out)
    for key in ("max_object_deviation_m", "jumps_match", "max_jump_time_error_s"):  # single-mode plans too
        assert key in rep


def test_planner_option_applies_to_every_segment(capsys):
    assert main(["plan", "grasp-roll-8.3", "--planner", "rrt", "--json"]) in (0, 1)
    assert json.loads(capsys.readouterr().out)["planner"] == "rrt"


def test_unknown_task_names_both_kinds(capsys, one_line):
    assert main(["plan", "no-such-task"]) == 2
    line = one_line(capsys.readouterr().err, "no-such-task")
    assert "grasp-8.1" in line and "grasp-roll-8.3" in line


@pytest.mark.parametrize("content, field", [
    ("kind: multi-mode\nbudget: {max_samples: 0}\n", "budget.max_samples"),
    ("kind: multi-mode\nstart: {combination: FF, colour: 1}\n", "start.colour"),
    ("kind: multi-mode\nstart: {combination: QQ}\n", "start.combination"),
    ("kind: multi-mode\nmodes: {hover: {}}\n", "modes"),
])
def test_malformed_multi_mode_yaml_is_one_line_exit_2(tmp_path, capsys, one_line, content, field):
    f = tmp_path / "task.yaml"
    f.write_text(content)
    out, pic = tmp_path / "plan.json", tmp_path / "plan.png"
    assert main(["plan", str(f), "--out", str(out), "--plot", str(pic)]) == 2
    one_line(capsys.readouterr().err, field)
    assert not out.exists() and not pic.exists()


def test_nearest_is_refused_for_a_multi_mode_task(tmp_path, capsys, one_line):
    out = tmp_path / "plan.json"
    assert main(["plan", "grasp-roll-8.3", "--nearest", "brute", "--out", str(out)]) == 2
    one_line(capsys.readouterr().err, "--nearest")
    assert not out.exists()


def test_unsolvable_task_exits_1_with_the_reason(tmp_path, capsys, one_line):
    text = (BUILTIN_DIR / "grasp-roll-8.3.yaml").read_text()
    assert "budget: {max_samples: 400000" in text
    f = tmp_path / "tiny.yaml"
    f.write_text(text.replace("budget: {max_samples: 400000", "budget: {max_samples: 3"))
    out = tmp_path / "plan.json"
    assert main(["plan", str(f), "--out", str(out)]) == 1
    got = capsys.readouterr()
    line = one_line(got.err, "not solved (budget): budget: ")
    assert "budget.max_samples" in line and "approximate after" in line
    assert got.out.startswith("rg-rrt grasp-roll-8.3: budget in ")
    data = json.loads(out.read_text())  # the unsolved result is written, as for single-mode tasks
    assert data["status"] == "budget" and data["sequence"] is None and data["segments"] == []
    assert main(["replay", str(out)]) == 1  # nothing to replay: not a plan that replays
    got = capsys.readouterr()
    assert got.out.startswith("empty plan (status budget)")
    one_line(got.err, "the plan is empty (status budget")


def test_max_samples_caps_every_segment(capsys):
    assert main(["plan", "grasp-roll-8.3", "--max-samples", "5", "--json"]) == 1
    got = capsys.readouterr()
    data = json.loads(got.out)
    assert data["status"] != "solved" and all(a["samples"] <= 5 for a in data["diagnostics"]["attempts"])
    assert got.err.startswith("nonprehensile: not solved (")


def test_replay_bad_multi_mode_plan_exit_2(tmp_path, capsys, one_line):
    out = tmp_path / "plan.json"
    assert main(["plan", "grasp-roll-8.3", "--out", str(out)]) == 0
    data = json.loads(out.read_text())
    data["jumps"][0]["source"] = "XY"
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(data))
    capsys.readouterr()
    assert main(["replay", str(bad)]) == 2
    one_line(capsys.readouterr().err, "jumps.0.source")
