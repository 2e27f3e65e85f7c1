"""Issue 17: a scenario's palm acceleration is given from the run's start (t = 0) on; a first
row at a later time is refused with one line naming ``inputs.times``, not run with an input
made up before it."""

from __future__ import annotations

import pytest

from nonprehensile.model.scenarios import load_scenario


@pytest.mark.parametrize("first", ["0.5", "1e-9"])
def test_inputs_times_must_start_at_0(tmp_path, first):
    f = tmp_path / "late.yaml"
    f.write_text(f"name: x\ninputs: {{times: [{first}, 0.6], values: [[1, 0, 0], [0, 0, 0]]}}\nduration: 1\n")
    with pytest.raises(ValueError) as exc:
        load_scenario(f)
    msg = str(exc.value)
    assert "inputs.times: must start at 0" in msg and "\n" not in msg


def test_inputs_times_from_0_are_accepted(tmp_path):
    f = tmp_path / "ok.yaml"
    f.write_text("name: x\ninputs: {times: [0, 0.5], values: [[1, 0, 0], [0, 0, 0]]}\nduration: 1\n")
    assert load_scenario(f).inputs.times == [0.0, 0.5]


def test_the_command_line_refuses_it_with_exit_2(tmp_path, capsys):
    from nonprehensile.cli import main

    f = tmp_path / "late.yaml"
    f.write_text("name: x\ninputs: {times: [0.5], values: [[1, 0, 0]]}\nduration: 1\n")
    assert main(["simulate", str(f)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "inputs.times: must start at 0" in err
