"""The demo warms every compiled kernel before it times anything, and does the whole job:
plan grasp-roll-8.3, execute it closed loop with camera noise in a drawn world, the arm's
joint trajectory; its outputs exist and parse, and the summary's fields are there."""

import csv
import json
import re

import pytest

from nonprehensile.cli import main

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo") / "new-folder"  # created by the demo

    import io
    from contextlib import redirect_stdout

    buf = io.StringIO()
    with redirect_stdout(buf):
        code = main(["demo", "--out", str(out)])
    return code, buf.getvalue(), out


def test_demo_times_no_compilation(demo):
    code, out, tmp_path = demo
    assert code == 0
    lines = out.splitlines()
    warm = [i for i, line in enumerate(lines) if line.startswith("0. compiled kernels")]
    timed = [i for i, line in enumerate(lines) if line.startswith(("2. ", "3. ", "5. "))]
    assert warm and timed and warm[0] < min(timed)  # compilation first, on its own line
    # the kernel was loaded by the warm-up, so the timed plan compiled nothing
    assert "(planning only; compilation 0.00 s)" in out
    assert "plan reproduced" in out
    assert (tmp_path / "tip-over.png").stat().st_size > 0 and (tmp_path / "grasp-8.2-tree.png").stat().st_size > 0
    # the two-level planner: grasp, then roll, replayed through the same jump
    assert "4. two-level planner on grasp-roll-8.3 (seed 0): FF -> FN" in out and "same jumps" in out
    assert (tmp_path / "grasp-roll-8.3.png").stat().st_size > 0
    assert re.search(r"^steps 1-6 took \d+\.\d s \(compilation apart\)$", out, flags=re.M)


def test_demo_executes_closed_loop_and_says_so(demo):
    code, out, _ = demo
    step5 = next(line for line in out.splitlines() if line.startswith("5. closed loop"))
    assert "camera 250 Hz, 1 mm / 1 deg, one frame late" in step5 and "world mu" in step5 and "drawn with seed 0" in step5
    assert "transition to FN at" in out and "balanced" in out and "tracking error max" in out
    assert re.search(r"^6\. 3R arm .*peak joint speeds [\d.]+, [\d.]+, [\d.]+ rad/s", out, flags=re.M)


def test_demo_outputs_parse(demo):
    from nonprehensile.arm import COLUMNS
    from nonprehensile.planning.plan_file import load_plan

    _, out, d = demo
    plan = load_plan(d / "grasp-roll-8.3-plan.json")
    assert plan.sequence == ("FF", "FN") and plan.settings is not None
    with open(d / "grasp-roll-8.3-joints.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == COLUMNS and len(rows) > 10 and all(len(r) == len(COLUMNS) for r in rows)
    [float(v) for v in rows[1]]
    joints = json.loads((d / "grasp-roll-8.3-joints.json").read_text())
    assert joints["trajectory"]["columns"] == list(COLUMNS) and len(joints["trajectory"]["rows"]) == len(rows) - 1
    for name in ("grasp-roll-8.3.png", "grasp-roll-8.3-execution.png", "tip-over.png"):
        assert (d / name).read_bytes()[:8] == PNG, name
    s = json.loads((d / "summary.json").read_text())
    for key in ("sequence", "mode_sequence", "mode_sequence_held", "transition_time_s", "planned_transition_time_s",
                "balance_time_s", "max_tracking_error_m", "final_error", "world", "camera", "arm", "steps_wall_s"):
        assert key in s, key
    assert s["sequence"] == ["FF", "FN"] and s["camera"]["rate_hz"] == 250.0 and s["camera"]["latency_frames"] == 1
    assert 0.8 <= s["world"]["mu_scale"] <= 1.2 and 0.9 <= s["world"]["m_scale"] <= 1.1
    assert len(s["arm"]["peak_qd"]) == 3 and all(v >= 0 for v in s["arm"]["peak_qd"])
    assert s["max_tracking_error_m"] >= 0 and s["balance_time_s"] >= 0
    assert f"balanced {s['balance_time_s']:.2f} s after it" in out  # the text is the file's
    for name in ("grasp-roll-8.3-plan.json", "grasp-roll-8.3-joints.csv", "grasp-roll-8.3-joints.json", "summary.json"):
        assert str(d / name) in out  # the last lines list every file
