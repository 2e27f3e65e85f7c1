"""``nonprehensile plot``: pictures of plan and execution files, from the file alone."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from nonprehensile.cli import main


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """A single-mode plan with its tree, the same without, a multi-mode plan, an execution."""
    from nonprehensile.model import Params
    from nonprehensile.model.state import flat_rest_state
    from nonprehensile.planning.hybrid.planner import plan_hybrid
    from nonprehensile.planning.registry import plan

    d = tmp_path_factory.mktemp("plot")
    single = plan("grasp-8.2", seed=0)
    (d / "tree.json").write_text(json.dumps(single.to_json_dict(include_tree=True)))
    (d / "plan.json").write_text(json.dumps(single.to_json_dict()))
    (d / "multi.json").write_text(json.dumps(plan_hybrid("grasp-roll-8.3", seed=0).to_json_dict()))
    assert main(["plan", "roll-balance", "--planner", "sst", "--cost", "effort", "--max-samples", "1500",
                 "--out", str(d / "sst.json")]) == 0
    z = flat_rest_state(Params(), q_m=(0.0, 0.0, 0.1)).tolist()
    run = {"plan": str(d / "plan.json"), "mode_sequence": ["FF"], "mode_sequence_held": True,
           "world": {"mu": 1.4, "m": 0.08},
           "trajectory": {"t": [0.0, 0.001, 0.002, 0.003], "z": [z] * 4, "u": [[0.0, 0.0, 0.0]] * 4,
                          "combinations": ["FF"] * 4}}
    (d / "execution.json").write_text(json.dumps(run))
    return d


def _png(path):
    with Image.open(path) as im:
        assert im.format == "PNG" and im.size[0] > 600 and im.size[1] > 300
        return np.asarray(im.convert("L"))


@pytest.mark.parametrize("source, what", [
    ("plan.json", "states"), ("plan.json", "inputs"), ("plan.json", "forces"), ("plan.json", "paths"),
    ("tree.json", "tree"),
    ("multi.json", "inputs"), ("multi.json", "forces"), ("multi.json", "paths"), ("multi.json", "modes"),
    ("execution.json", "states"), ("execution.json", "forces"), ("sst.json", "anytime"),
])
def test_every_picture_of_every_kind_of_file(files, tmp_path, capsys, source, what):
    out = tmp_path / f"{what}.png"
    assert main(["plot", str(files / source), "--out", str(out), "--what", what]) == 0
    pixels = _png(out)
    assert pixels.std() > 5  # a picture, not a blank page
    assert f"to {out}" in capsys.readouterr().out


def test_formats_follow_the_suffix_and_stdout_takes_the_picture(files, tmp_path, capsysbinary):
    svg = tmp_path / "forces.svg"
    assert main(["plot", str(files / "plan.json"), "--out", str(svg), "--what", "forces"]) == 0
    assert svg.read_text().lstrip().startswith("<?xml")
    capsysbinary.readouterr()
    assert main(["plot", str(files / "plan.json"), "--out", "-", "--what", "inputs"]) == 0
    captured = capsysbinary.readouterr()
    assert captured.out.startswith(b"\x89PNG") and b"standard output" in captured.err


@pytest.mark.parametrize("args, fragment", [
    (["plan.json", "--what", "tree"], "plan.json: tree: the plan file holds no tree"),
    (["multi.json", "--what", "tree"], "multi.json: a multi-mode plan keeps no trees"),
    (["execution.json", "--what", "paths"], "--what paths: applies to plan files"),
    (["plan.json", "--what", "anytime"], "plan.json: anytime: the plan file holds no anytime curve"),
    (["missing.json"], "missing.json: no such file"),
    (["plan.json", "--task", "no-such-task"], "--task: "),
])
def test_bad_input_is_one_line_and_writes_nothing(files, tmp_path, capsys, args, fragment):
    out = tmp_path / "x.png"
    assert main(["plot", str(files / args[0]), *args[1:], "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and fragment in err, err
    assert not out.exists()


@pytest.mark.parametrize("option", [["--what", "everything"], ["--max-edges", "-1"], ["--frame", "B"]])
def test_bad_options_are_refused_by_the_parser(files, tmp_path, capsys, option):
    out = tmp_path / "x.png"
    with pytest.raises(SystemExit) as exc:
        main(["plot", str(files / "plan.json"), *option, "--out", str(out)])
    assert exc.value.code == 2 and option[0] in capsys.readouterr().err and not out.exists()


def test_a_failed_drawing_leaves_an_existing_picture_untouched(files, tmp_path, capsys):
    out = tmp_path / "keep.png"
    out.write_bytes(b"old")
    assert main(["plot", str(files / "plan.json"), "--what", "tree", "--out", str(out)]) == 2
    assert out.read_bytes() == b"old"
    assert main(["plot", str(files / "plan.json"), "--out", str(tmp_path / "bad.xyz")]) == 2
    assert "unsupported picture format" in capsys.readouterr().err


def test_bad_plan_file_names_the_field(tmp_path, capsys):
    f = tmp_path / "plan.json"
    f.write_text(json.dumps({"schema_version": 1, "status": "solved"}))
    assert main(["plot", str(f), "--out", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(f) in err
