"""`nonprehensile execute` and `nonprehensile robustness`: the JSON fields, exit statuses,
outputs, the same draw in both commands, and one-line errors that write nothing."""

from __future__ import annotations

import json
import math

import pytest

from cli_runner import run_main


@pytest.fixture(scope="module")
def plan_file(tmp_path_factory):
    from nonprehensile.output import write_json
    from nonprehensile.planning.hybrid.planner import plan_hybrid

    path = tmp_path_factory.mktemp("plan") / "hybrid.json"
    write_json(path, plan_hybrid("grasp-roll-8.3", seed=0).to_json_dict())
    return path


run = run_main


def test_execute_json_fields_and_status(plan_file, capsys):
    code, out, err = run(["execute", plan_file, "--json", "--seed", 3], capsys)
    d = json.loads(out)
    for key in ("mode_sequence_held", "max_tracking_error_m", "final_error", "balance_time_s", "transition_time_s",
                "mode_sequence", "planned_sequence", "fell", "world", "draw", "camera"):
        assert key in d, key
    assert isinstance(d["mode_sequence_held"], bool) and d["planned_sequence"] == ["FF", "FN"]
    assert d["max_tracking_error_m"] >= 0 and d["final_error"] >= 0 and d["balance_time_s"] >= 0
    assert 0.8 <= d["world"]["mu_scale"] <= 1.2 and 0.9 <= d["world"]["m_scale"] <= 1.1
    assert d["camera"]["sigma_position_m"] == pytest.approx(1e-3) and d["camera"]["latency_frames"] == 1
    assert d["plant"] == "simulator" and d["actuator"] is None  # off by default
    assert code == (0 if d["succeeded"] else 1)
    assert (err == "") == d["succeeded"]


def test_execute_text_and_out_dir(plan_file, tmp_path, capsys):
    out_dir = tmp_path / "run"  # created by the command
    code, out, _ = run(["execute", plan_file, "--out", out_dir, "--no-camera", "--mu-error", "0",
                        "--mass-error", "0", "--hold", "0.5"], capsys)
    assert "closed loop, no camera" in out and "modes FF -> FN" in out and "max tracking error" in out
    d = json.loads((out_dir / "execution.json").read_text())
    assert d["camera"] is None and d["world"]["mu_scale"] == 1.0 and d["hold_s"] == 0.5
    traj = d["trajectory"]
    assert len(traj["t"]) == len(traj["z"]) == len(traj["combinations"]) > 100
    assert code == (0 if d["succeeded"] else 1)
    assert (out_dir / "execution.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_robustness_json_out_and_the_same_draw_as_execute(plan_file, tmp_path, capsys):
    code, out, _ = run(["robustness", plan_file, "--runs", 2, "--seed", 11, "--json", "--out", tmp_path], capsys)
    d = json.loads(out)
    assert d["runs"] == d["runs_requested"] == 2 and not d["interrupted"]
    assert d["success_rate"] == d["successes"] / 2
    lo, hi = d["ci95"]
    assert 0 <= lo <= d["success_rate"] <= hi <= 1
    assert code == 0  # --min-rate 0: a finished study never fails on its rate
    full = json.loads((tmp_path / "robustness.json").read_text())
    assert [o["run"] for o in full["outcomes"]] == [0, 1]
    assert (tmp_path / "robustness.png").stat().st_size > 0
    # execute --seed S --run K repeats run K of the study
    one = full["outcomes"][1]
    code, out, _ = run(["execute", plan_file, "--seed", 11, "--run", 1, "--json"], capsys)
    e = json.loads(out)
    assert (e["world"]["mu"], e["world"]["m"]) == (one["draw"]["mu"], one["draw"]["m"])
    assert e["draw"]["camera_seed"] == one["draw"]["camera_seed"]
    assert (e["balance_time_s"], e["max_tracking_error_m"], e["final_error"]) == (
        one["balance_time_s"], one["max_tracking_error_m"], one["final_error"])
    assert e["mode_sequence_held"] == one["mode_sequence_held"]


def test_robustness_text_and_min_rate(plan_file, capsys):
    code, out, err = run(["robustness", plan_file, "--runs", 1, "--seed", 2, "--min-rate", 1, "--no-camera"], capsys)
    assert "1 runs (closed loop, no camera" in out and "95 % Wilson interval" in out and "lowest balance: run 0" in out
    ok = "success 1/1" in out
    assert code == (0 if ok else 1)
    if not ok:
        assert err.strip().splitlines()[-1].startswith("nonprehensile: success rate 0.000 is below --min-rate 1")


def test_the_actuator_is_chosen_and_recorded(plan_file, tmp_path, capsys):
    act = ["--actuator-lag", "0.01", "--actuator-latency", "0.005"]
    code, out, _ = run(["execute", plan_file, "--hold", "0", "--no-camera", "--json", *act], capsys)
    assert json.loads(out)["actuator"] == {"lag_s": 0.01, "latency_s": 0.005}
    code, out, _ = run(["execute", plan_file, "--hold", "0", "--no-camera", *act], capsys)
    assert "palm actuator lag 10 ms, latency 5 ms" in out.splitlines()[0]
    code, out, _ = run(["robustness", plan_file, "--runs", 1, "--hold", "0", "--no-camera", "--out", tmp_path, *act],
                       capsys)
    assert "palm actuator lag 10 ms, latency 5 ms" in out.splitlines()[0]
    full = json.loads((tmp_path / "robustness.json").read_text())
    assert full["actuator"] == {"lag_s": 0.01, "latency_s": 0.005} and full["plant"] == "simulator"
    # both zero is off: recorded as none
    code, out, _ = run(["execute", plan_file, "--hold", "0", "--no-camera", "--json", "--actuator-lag", "0"], capsys)
    assert json.loads(out)["actuator"] is None


def _bad_inputs(tmp_path, plan_file):
    missing = tmp_path / "missing.json"
    broken = tmp_path / "broken.json"
    broken.write_text("{\"format\": ")
    nan = tmp_path / "nan.json"
    d = json.loads(plan_file.read_text())
    nan.write_text(json.dumps(d)[:-1] + ', "t_end": NaN}')  # JSON has no NaN: refused on reading
    wrong = tmp_path / "wrong.json"
    wrong.write_text(json.dumps({**d, "segments": "none"}))
    a_file = tmp_path / "a-file"
    a_file.write_text("x")
    return [
        (["execute", missing], "missing.json"),
        (["execute", broken], "broken.json"),
        (["execute", nan], "NaN"),
        (["execute", wrong], "segments"),
        (["robustness", plan_file, "--runs", 0], "--runs"),
        (["robustness", plan_file, "--runs", -2], "--runs"),
        (["robustness", plan_file], "--runs"),
        (["robustness", plan_file, "--runs", 2, "--workers", 0], "--workers"),
        (["execute", plan_file, "--mu-error", "nan"], "--mu-error"),
        (["execute", plan_file, "--mu-error", "1"], "--mu-error"),
        (["execute", plan_file, "--mass-error", "-0.1"], "--mass-error"),
        (["execute", plan_file, "--noise-mm", "inf"], "--noise-mm"),
        (["execute", plan_file, "--hold", "61"], "--hold"),
        (["execute", plan_file, "--seed", "-1"], "--seed"),
        (["execute", plan_file, "--out", tmp_path / "no" / "such" / "dir"], "--out"),
        (["execute", plan_file, "--out", a_file], "--out"),
        (["robustness", plan_file, "--runs", 1, "--out", a_file / "sub"], "--out"),
        (["robustness", plan_file, "--runs", 1, "--out", "-"], "--out"),
        (["execute", plan_file, "--actuator-lag", "-0.01"], "--actuator-lag"),
        (["execute", plan_file, "--actuator-lag", "nan"], "--actuator-lag"),
        (["execute", plan_file, "--actuator-latency", "2"], "--actuator-latency"),
        (["robustness", plan_file, "--runs", 1, "--actuator-latency", "-1"], "--actuator-latency"),
        (["robustness", plan_file, "--runs", 1, "--actuator-lag", "inf"], "--actuator-lag"),
    ]


def test_bad_input_is_one_line_and_writes_nothing(plan_file, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    cases = _bad_inputs(tmp_path, plan_file)
    before = sorted(p.name for p in tmp_path.rglob("*"))
    for argv, name in cases:
        code, out, err = run(argv, capsys)
        lines = err.strip().splitlines()
        assert code == 2, (argv, err)
        assert len(lines) == 1 and name in lines[0] and "Traceback" not in err, (argv, err)
        assert out == ""
    assert sorted(p.name for p in tmp_path.rglob("*")) == before


def test_caps_match_the_library():
    from nonprehensile.cli import execute as cli_execute
    from nonprehensile.control import robustness

    assert (cli_execute.MAX_RUNS, cli_execute.MAX_WORKERS) == (robustness.MAX_RUNS, robustness.MAX_WORKERS)
    from nonprehensile.control import actuator

    assert cli_execute.MAX_ACTUATOR_S == actuator.MAX_ACTUATOR_S


@pytest.mark.parametrize("name", ["execute", "robustness"])
def test_help(name, capsys):
    code, out, _ = run([name, "--help"], capsys)
    assert code == 0 and "exit status:" in out and "--mu-error" in out and "(default: 0.2)" in out
    assert math.isfinite(len(out))
