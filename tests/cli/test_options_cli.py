"""Option checks and caps: one line naming the option, exit status 2, nothing written."""

from __future__ import annotations

import contextlib
import io
import json

import pytest

from nonprehensile.cli import main
from nonprehensile.cli.common import MAX_SAMPLES


def bad(capsys, argv, option):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and option in err[0], err
    return err[0]


@pytest.mark.parametrize("argv, option", [
    (["plan", "grasp-8.2", "--max-samples", "1000000000000"], "--max-samples"),
    (["plan", "grasp-8.2", "--max-samples", str(MAX_SAMPLES + 1)], "--max-samples"),
    (["plan", "grasp-8.2", "--max-samples", "0"], "--max-samples"),
    (["plan", "grasp-8.2", "--max-samples", "1.5"], "--max-samples"),
    (["plan", "grasp-8.2", "--seed", str(2**63)], "--seed"),
    (["plan", "grasp-8.2", "--seed", "-1"], "--seed"),
    (["bouncing-ball", "--bounces", "99999999999999999999"], "--bounces"),
    (["bouncing-ball", "--bounces", "10001"], "--bounces"),
    (["bouncing-ball", "--duration", "1e308", "--palm-accel", "0:0"], "--duration"),
    (["bouncing-ball", "--height", "1e308"], "--height"),
    (["bouncing-ball", "--gravity", "1e-300"], "--gravity"),
    (["bouncing-ball", "--height", "nan"], "--height"),
    (["bouncing-ball", "--restitution", "inf"], "--restitution"),
    (["bouncing-ball", "--gravity", "-inf"], "--gravity"),
    (["simulate", "tip-over", "--duration", "nan"], "--duration"),
    (["simulate", "tip-over", "--duration", "1e308"], "--duration"),
    (["simulate", "tip-over", "--duration", "0"], "--duration"),
    (["experiment", "rrt-vs-rgrrt", "--runs", "100000"], "--runs"),
    (["experiment", "rrt-vs-rgrrt", "--samples", "1000000000000"], "--samples"),
    (["experiment", "rrt-vs-rgrrt", "--seed", str(2**63)], "--seed"),
])
def test_caps_and_non_finite_values(capsys, argv, option):
    bad(capsys, argv, option)


def test_experiment_last_seed_below_2_63(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["experiment", "rrt-vs-rgrrt", "--runs", "2", "--seed", str(2**63 - 1), "--out", "r.json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--seed" in err[0]
    assert list(tmp_path.iterdir()) == []


def test_max_samples_cap_is_the_task_files_cap():
    from nonprehensile.planning.tasks.single_mode import load_task, task_from_mapping

    base = load_task("grasp-8.2").to_yaml_dict()
    task_from_mapping({**base, "max_samples": MAX_SAMPLES})
    with pytest.raises(ValueError, match="max_samples"):
        task_from_mapping({**base, "max_samples": MAX_SAMPLES + 1})


@pytest.mark.parametrize("body, fragment", [
    ("0\n0.1\n", "line 1: expected 2 values (t, u), got 1"),
    ("# t, u\n0, 0\n0.1, -19.62, 7\n", "line 3: expected 2 values (t, u), got 3"),
    ("0, 0\n0.1, nan\n", "line 2: values must be finite"),
    ("0, 0\n0.1, inf\n", "line 2: values must be finite"),
    ("0, 0\n0.1, x\n", "line 2: not a number"),
    ("0 0\n0.1 1e300\n", "line 2: |u| must be <="),
    ("0, 0\n0, 1\n", "strictly increasing"),
    ("\n# nothing\n", "empty profile"),
])
def test_palm_accel_file_rows(tmp_path, capsys, body, fragment):
    f = tmp_path / "profile.csv"
    f.write_text(body)
    assert main(["bouncing-ball", "--palm-accel", str(f), "--plot", str(tmp_path / "b.png")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("nonprehensile: error: --palm-accel:") and fragment in err[0], err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["profile.csv"]


@pytest.mark.parametrize("body, fragment", [
    ("[[0, 0], [0.1]]", "row 2"),
    ("[[0, 0, 1]]", "row 1"),
    ('[[0, "a"]]', "row 1"),
    ('{"t": 0}', "JSON list"),
    ("[[0, NaN]]", "NaN"),
    ("[" * 50_000 + "]" * 50_000, "nested"),
])
def test_palm_accel_json_file(tmp_path, capsys, body, fragment):
    f = tmp_path / "profile.json"
    f.write_text(body)
    assert main(["bouncing-ball", "--palm-accel", str(f)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--palm-accel" in err[0] and fragment in err[0], err


@pytest.mark.parametrize("text, fragment", [
    ("0:0,0.1", "item 2: expected 2 values"),
    ("0:0:1", "item 1: expected 2 values (t, u), got 3"),
    ("0:nan", "finite"),
    ("0:1e400", "finite"),
    ("no-such-file.csv", "no such file"),
    ("", "empty profile"),
])
def test_palm_accel_inline(capsys, text, fragment):
    assert main(["bouncing-ball", "--palm-accel", text]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--palm-accel" in err[0] and fragment in err[0], err


def test_palm_accel_file_two_columns_runs(tmp_path, capsys):
    f = tmp_path / "profile.csv"
    f.write_text("# t, u\n0, 0\n0.1; -19.62\n0.2 0\n")
    assert main(["bouncing-ball", "--palm-accel", str(f), "--duration", "1", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["impact_times"][0] == pytest.approx(0.441421356, abs=1e-6)


def test_bounces_20_counts_match_the_listing(capsys):
    assert main(["bouncing-ball", "--bounces", "20"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("ball over fixed ground: 20 impacts, ")
    assert out[1].strip() == "first 10 of 20 impacts listed (--json lists all)"
    assert sum(line.strip().startswith("impact ") for line in out) == 10


def test_bounces_10_lists_all(capsys):
    assert main(["bouncing-ball", "--bounces", "10"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("ball over fixed ground: 10 impacts, ")
    assert sum(line.strip().startswith("impact ") for line in out) == 10
    assert not any("listed" in line for line in out)


def test_bounces_json_lists_every_impact(capsys):
    assert main(["bouncing-ball", "--bounces", "20", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["impacts"] == len(data["impact_times"]) == len(data["apex_heights"]) == 20


def test_zeno_stop_counts_what_was_simulated(capsys):
    # The simulation stops at the Zeno time before 10,000 impacts; the summary says how many.
    assert main(["bouncing-ball", "--bounces", "10000", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    n = data["impacts"]
    assert 10 < n < 10_000 and "Zeno" in data["termination"]
    assert len(data["impact_times"]) == len(data["closed_form"]["impact_times"]) == n


def test_empty_out_is_bad_input(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["plan", "grasp-8.2", "--max-samples", "5", "--out", ""]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--out" in err[0] and "empty" in err[0]
    assert list(tmp_path.iterdir()) == []


def test_simulate_duration_cap_is_the_scenario_files_cap():
    from nonprehensile.cli.model import MAX_DURATION_S
    from nonprehensile.model.scenarios import MAX_DURATION

    assert MAX_DURATION_S == MAX_DURATION


# Found by a review as a new user would use the tool (issue 7): each is one line and exit 2,
# or, for a run that breaks down, exit 1 with the reason.
@pytest.mark.parametrize("argv, name", [
    (["bouncing-ball", "--duration", "5"], "--duration"),
    (["demo", "--out-dir="], "--out-dir"),
    (["simulate", ""], "scenario"),
    (["plan", ""], "task"),
    (["experiment", "rrt-vs-rgrrt", "--task", "nosuch"], "unknown task"),
])
def test_review_findings_are_one_line_errors(argv, name):
    from nonprehensile.cli import main

    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(argv)
    assert code == 2
    assert err.getvalue().count("\n") == 1 and name in err.getvalue(), err.getvalue()


def test_a_simulation_that_breaks_down_exits_1(tmp_path):
    # the palm spun at 500 rad/s^2 for 0.15 s: the run breaks down at 0.175 s (corner B's slip
    # and stick chatter with no time passing: Zeno; a NaN state before the simulator watched a
    # guard that starts a flow a hair beyond zero), which is no result
    from nonprehensile.cli import main

    f = tmp_path / "spin.yaml"
    f.write_text("name: spin\ninputs:\n  times: [0.0, 0.05, 0.2]\n"
                 "  values: [[4.0, 0, 0], [0.0, 0.0, 500], [0, 0, 0]]\nduration: 1.0\n")
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(["simulate", str(f)])
    assert code == 1
    assert err.getvalue().startswith("nonprehensile: simulation failed at t = ") and err.getvalue().count("\n") == 1
    assert float(err.getvalue().split("t = ")[1].split(" s")[0]) < 0.5  # before the run's end
