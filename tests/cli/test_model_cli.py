"""`modes` and `simulate` on the command line."""

from __future__ import annotations

import json
import subprocess
import sys

from nonprehensile.cli import main


def test_modes_json(capsys):
    assert main(["modes", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    dims = {m: v["dimension"] for m, v in data["modes"].items()}
    assert dims == {"grasp": 10, "slide": 11, "roll": 12, "slide-roll": 13, "free-flight": 15}
    assert all("NN" in data["adjacency"][c] for c in data["adjacency"] if c != "NN")
    assert any(e["impact"] for e in data["edges"])
    assert all("ddim" in e for e in data["edges"])


def test_modes_dot_and_plot(tmp_path, capsys):
    assert main(["modes", "--dot"]) == 0
    assert capsys.readouterr().out.startswith("digraph")
    png = tmp_path / "modes.png"
    assert main(["modes", "--plot", str(png)]) == 0
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_simulate_json_and_outputs(tmp_path, capsys):
    out, png = tmp_path / "traj.json", tmp_path / "traj.png"
    assert main(["simulate", "toss-and-land", "--json", "--out", str(out), "--plot", str(png)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert {"events", "final_combination", "final_state", "termination"} <= set(data)
    assert data["events"][0]["from"] == "FF" and data["events"][0]["to"] == "NN"
    assert all({"t", "from", "to", "guard"} <= set(e) for e in data["events"])
    assert data["final_combination"] == "FF" and len(data["final_state"]) == 12
    saved = json.loads(out.read_text())
    assert len(saved["trajectory"]["t"]) == len(saved["trajectory"]["z"])
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_simulate_bad_input_is_one_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\ninputs: {times: [0], values: [[0,0,0]]}\nduration: 1\nparams: {m: -2}\n")
    out = tmp_path / "never.json"
    for argv in (["simulate", "no-such-scenario"], ["simulate", str(bad), "--out", str(out)]):
        proc = subprocess.run([sys.executable, "-m", "nonprehensile.cli", *argv],
                              capture_output=True, text=True)
        assert proc.returncode != 0
        assert len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr
    assert "params.m" in proc.stderr
    assert not out.exists()
