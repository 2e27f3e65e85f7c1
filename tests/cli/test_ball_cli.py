"""The `bouncing-ball` and `demo` commands, run in-process."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from nonprehensile.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_ball_json_matches_closed_form(capsys):
    code, out, _ = run(capsys, "bouncing-ball", "--restitution", "0.8", "--height", "0.5",
                       "--bounces", "10", "--json")
    assert code == 0
    data = json.loads(out)
    assert data["jumps"] == 10
    assert data["termination"] == "jump cap reached"
    assert data["impact_times"][:3] == pytest.approx([0.3192754, 0.8301161, 1.2387887], abs=1e-6)
    assert len(data["apex_heights"]) == 10
    assert data["apex_heights"][0] == pytest.approx(0.5 * 0.8**2, rel=1e-9)


def test_ball_plot_written(tmp_path, capsys):
    target = tmp_path / "ball.png"
    code, _, _ = run(capsys, "bouncing-ball", "--bounces", "5", "--plot", str(target))
    assert code == 0
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_palm_profile(capsys):
    code, out, _ = run(capsys, "bouncing-ball", "--palm-accel", "0:0,0.1:-19.62,0.2:0",
                       "--duration", "1", "--json")
    assert code == 0
    data = json.loads(out)
    assert data["mode_changes"][0]["to"] == "free flight"
    assert data["impact_times"][0] == pytest.approx(0.441421356, abs=1e-6)


@pytest.mark.parametrize(
    "argv, option",
    [(["--restitution", "1.5"], "--restitution"),
     (["--height", "-1"], "--height"),
     (["--bounces", "abc"], "--bounces"),
     (["--gravity", "nan"], "--gravity"),
     (["--palm-accel", "0:x"], "--palm-accel")],
)
def test_bad_input_one_line_error(argv, option, tmp_path):
    # Run as a real process: exit status, and no traceback on stderr.
    plot = tmp_path / "never.png"
    proc = subprocess.run([sys.executable, "-m", "nonprehensile.cli", "bouncing-ball", *argv,
                           "--plot", str(plot)], capture_output=True, text=True)
    assert proc.returncode != 0
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert option in lines[0]
    assert "Traceback" not in proc.stderr
    assert not plot.exists()


def test_demo_prints_summary(capsys, tmp_path):
    code, out, _ = run(capsys, "demo", "--out-dir", str(tmp_path))
    assert code == 0
    assert "0.3192754" in out
    assert "FF → FN" in out and "final FF" in out
    assert "solved with" in out and "plan reproduced" in out
    assert (tmp_path / "tip-over.png").exists() and (tmp_path / "grasp-8.2-tree.png").exists()


def test_version(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert "nonprehensile" in capsys.readouterr().out
