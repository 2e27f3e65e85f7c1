"""Exit statuses: 0 done, 1 did not succeed (reason on one line), 2 bad input, 70 internal
error, 130 interrupted, 141 broken pipe (quietly)."""

from __future__ import annotations

import argparse
import json

import pytest

from nonprehensile.cli import main
from nonprehensile.cli.common import run_command


def test_unsolved_plan_exits_1_with_reason(cli, tmp_path):
    r = cli("plan", "grasp-8.2", "--max-samples", "5", "--out", "p.json", cwd=tmp_path)
    assert r.code == 1
    assert r.err_lines == ["nonprehensile: not solved: approximate after 5 samples, goal distance 0.8 "
                           "(tolerance not met)"]
    assert "approximate after 5 samples" in r.out
    # The plan ran: its file is written all the same.
    assert json.loads((tmp_path / "p.json").read_text())["status"] == "approximate"


def test_unsolved_plan_json_exits_1(capsys):
    assert main(["plan", "grasp-8.2", "--max-samples", "5", "--json"]) == 1
    out = capsys.readouterr()
    assert json.loads(out.out)["solved"] is False
    assert out.err.startswith("nonprehensile: not solved: ") and len(out.err.splitlines()) == 1


def test_solved_plan_exits_0_and_replay_matches(tmp_path, capsys):
    plan_file = tmp_path / "plan.json"
    assert main(["plan", "grasp-8.2", "--seed", "0", "--out", str(plan_file)]) == 0
    out = capsys.readouterr()
    assert "solved after 2129 samples" in out.out and out.err == ""
    assert main(["replay", str(plan_file)]) == 0
    assert "combinations match" in capsys.readouterr().out


def test_diverged_replay_exits_1_with_reason(tmp_path, capsys):
    plan_file = tmp_path / "plan.json"
    assert main(["plan", "grasp-8.2", "--seed", "0", "--out", str(plan_file)]) == 0
    data = json.loads(plan_file.read_text())
    # Spin the palm hard: the block cannot stay in FF, whatever the planner said.
    path = data["segments"][0]["path"]
    path["palm_accel"] = [[0.0, 0.0, 200.0] for _ in path["palm_accel"]]
    bad = tmp_path / "diverged.json"
    bad.write_text(json.dumps(data))
    capsys.readouterr()
    assert main(["replay", str(bad)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("nonprehensile: replay diverged: ")


@pytest.mark.parametrize("content, fragment", [
    ("{not json", "not valid JSON"),
    ('{"dt": NaN}', "NaN"),
    ("[" * 100_000 + "]" * 100_000, "nested"),
    ("[1, 2]", "p.json"),
])
def test_replay_bad_files_exit_2(tmp_path, capsys, content, fragment):
    f = tmp_path / "p.json"
    f.write_text(content)
    assert main(["replay", str(f)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and fragment in err[0]


def test_replay_missing_file_exit_2(tmp_path, capsys):
    assert main(["replay", str(tmp_path / "none.json")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "none.json" in err[0]


# The reader is gone before the writer writes (`false`, `true` exit at once, the interpreter
# takes ~0.2 s to start): the first write fails with EPIPE.
@pytest.mark.parametrize("pipeline", [
    "NP modes --json | false",
    "NP modes --dot | true",
    "NP simulate tip-over --out - 2>/dev/null | true",
    "NP bouncing-ball --bounces 3 --plot - | false",
    "NP --help | false",
])
def test_broken_pipe_ends_quietly_with_141(shell, pipeline):
    status, err = shell(pipeline)
    assert status == 141
    assert err == ""


def test_issue_example_head_c1_is_quiet(shell):
    # The output may all fit in the pipe before `head` exits: 0 or 141, never a traceback.
    status, err = shell("NP simulate tip-over --json | head -c1")
    assert status in (0, 141)
    assert err == ""
    status, err = shell("NP simulate tip-over --out - 2>/dev/null | head -c1")
    assert status in (0, 141)
    assert err == ""


@pytest.fixture(scope="module")
def solved_plan(tmp_path_factory):
    path = tmp_path_factory.mktemp("plan") / "plan.json"
    assert main(["plan", "grasp-8.2", "--seed", "0", "--out", str(path), "--json"]) == 0
    return path


def _ns(func):
    return argparse.Namespace(func=func)


def _raise(exc):
    def func(args):
        raise exc

    return func


def test_interrupt_is_130(capsys):
    assert run_command(_raise(KeyboardInterrupt()), _ns(None)) == 130
    assert capsys.readouterr().err == "nonprehensile: interrupted\n"


@pytest.mark.parametrize("exc, status, fragment", [
    (RecursionError("maximum recursion depth exceeded"), 2, "nested too deeply"),
    (MemoryError(), 2, "out of memory"),
    (ZeroDivisionError("float division by zero"), 70, "ZeroDivisionError: float division by zero "
                                                      "(internal error; please report"),
    (PermissionError(13, "Permission denied", "/x/y"), 2, "/x/y: Permission denied"),
    (OSError(5, "Input/output error", "/x/y"), 1, "/x/y: Input/output error"),
])
def test_unexpected_errors_are_one_line(monkeypatch, capsys, exc, status, fragment):
    monkeypatch.delenv("NONPREHENSILE_DEBUG", raising=False)
    assert run_command(_raise(exc), _ns(None)) == status
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("nonprehensile: error: ") and fragment in err[0]


def test_debug_shows_internal_errors(monkeypatch):
    monkeypatch.setenv("NONPREHENSILE_DEBUG", "1")
    with pytest.raises(ZeroDivisionError):
        run_command(_raise(ZeroDivisionError("x")), _ns(None))


def test_user_errors_stay_one_line_in_debug(monkeypatch, capsys):
    monkeypatch.setenv("NONPREHENSILE_DEBUG", "1")
    assert run_command(_raise(ValueError("goal.x: outside the workspace\nmore")), _ns(None)) == 2
    assert capsys.readouterr().err == "nonprehensile: error: goal.x: outside the workspace\n"


def test_internal_error_as_a_process(cli, tmp_path, one_line):
    # A scenario that is a directory named like a YAML file is bad input, not a crash.
    (tmp_path / "dir.yaml").mkdir()
    r = cli("simulate", "dir.yaml", cwd=tmp_path, env={"NONPREHENSILE_DEBUG": "0"})
    assert r.code == 2
    one_line(r.err, "dir.yaml")


@pytest.mark.parametrize("edit, field", [
    (lambda d: d["segments"][0]["path"].update(combinations=[]), "combinations"),
    (lambda d: d.update(params=[1, 2]), "params"),
    (lambda d: d["segments"][0].update(dt=None), "dt"),
    (lambda d: d.update(version=99), "version"),
    (lambda d: d["segments"][0]["path"].update(palm_accel=[[0.0, 0.0]]), "palm_accel"),
])
def test_replay_malformed_plan_fields_exit_2(tmp_path, capsys, solved_plan, edit, field):
    data = json.loads(solved_plan.read_text())
    assert data["segments"][0]["path"]["combinations"]
    edit(data)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(data))
    capsys.readouterr()
    assert main(["replay", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bad.json" in err[0] and field in err[0], err


def test_rejected_seed_writes_nothing(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exc:
        main(["plan", "grasp-8.2", "--seed", "-3", "--out", "p.json", "--plot", "t.png"])
    assert exc.value.code == 2
    assert list(tmp_path.iterdir()) == []
