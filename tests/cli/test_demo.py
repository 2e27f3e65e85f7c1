"""The demo warms every compiled kernel before it times anything."""

from nonprehensile.cli import main


def test_demo_times_no_compilation(tmp_path, capsys):
    assert main(["demo", "--out-dir", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    warm = [i for i, line in enumerate(lines) if line.startswith("0. compiled kernels")]
    timed = [i for i, line in enumerate(lines) if line.startswith(("2. ", "3. "))]
    assert warm and timed and warm[0] < min(timed)  # compilation first, on its own line
    # the kernel was loaded by the warm-up, so the timed plan compiled nothing
    assert "(planning only; compilation 0.00 s)" in out
    assert "plan reproduced" in out
    assert (tmp_path / "tip-over.png").stat().st_size > 0 and (tmp_path / "grasp-8.2-tree.png").stat().st_size > 0
    # the two-level planner: grasp, then roll, replayed through the same jump
    assert "4. two-level planner on grasp-roll-8.3 (seed 0): FF -> FN" in out and "same jumps" in out
    assert (tmp_path / "grasp-roll-8.3.png").stat().st_size > 0
    assert '"format": "nonprehensile-hybrid-plan"' in (tmp_path / "grasp-roll-8.3-plan.json").read_text()
