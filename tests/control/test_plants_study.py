"""The same robustness study on several plants (issue 22 item 4, ``robustness --plants``): the
paired table and its disagreements, the failing run drawn on every plant, one-line errors.
The simulator alone here (MuJoCo's: tests/control/test_mujoco_plant.py)."""

from __future__ import annotations

import json

import pytest

from cli_runner import run_main
from nonprehensile.control.plants_study import check_plants, comparison_text, plants_comparison
from nonprehensile.control.robustness import RobustnessResult, RunOutcome


def _outcome(k: int, ok: bool, final: float = 1e-3) -> RunOutcome:
    return RunOutcome(k, 1.5, 0.075, 1.0, 1.0, k, ("FF",) if ok else ("FF", "FN"), ok, float("nan"), 0.0, 1e-4,
                      final, 0.01, not ok, ok)


def _result(oks: list[bool], finals: list[float] | None = None, seed: int = 0) -> RobustnessResult:
    finals = finals or [1e-3] * len(oks)
    runs = tuple(_outcome(k, ok, f) for k, (ok, f) in enumerate(zip(oks, finals, strict=True)))
    return RobustnessResult(runs, len(runs), False, ("FF",), False, seed, 0.2, 0.1, 0.0, True, None, 3.0, 2.0, None)


def test_the_table_pairs_the_runs_and_names_the_disagreements():
    a = _result([True, True, False, True], [1e-3, 2e-3, 8e-3, 4e-3])
    b = _result([True, False, False])  # fewer runs: three are paired
    cmp = plants_comparison({"simulator": a, "mujoco": b})
    sim, muj = cmp["plants"]["simulator"], cmp["plants"]["mujoco"]
    assert (sim["runs"], sim["successes"], sim["within_final_error"], sim["failures"]) == (4, 3, 3, [2])
    assert sim["median_final_error_m"] == 4e-3 and sim["balanced"] is None
    assert (muj["runs"], muj["successes"], muj["failures"]) == (3, 1, [1, 2])
    assert cmp["runs_paired"] == 3
    assert [d["run"] for d in cmp["disagree"]] == [1]
    assert cmp["disagree"][0]["outcomes"]["simulator"]["success"] is True
    assert cmp["disagree"][0]["outcomes"]["mujoco"]["success"] is False
    text = comparison_text(cmp)
    assert text[0].startswith("  simulator  success 3/4") and "disagree on 1 of 3" in text[-1]
    assert "agree on all 3" in comparison_text(plants_comparison({"simulator": b, "mujoco": b}))[-1]


def test_the_plants_must_have_run_the_same_study():
    with pytest.raises(ValueError, match="^results: the plants ran different studies \\(seed differs\\)"):
        plants_comparison({"simulator": _result([True]), "mujoco": _result([True], seed=1)})
    with pytest.raises(ValueError, match="^plants: distinct names"):
        check_plants(["simulator", "simulator"])
    with pytest.raises(ValueError, match="^plants: distinct names"):
        check_plants(["bullet"])


@pytest.fixture(scope="module")
def grasp_file(tmp_path_factory):
    from nonprehensile.output import write_json
    from nonprehensile.planning.plan import as_plan
    from nonprehensile.planning.plan_file import plan_to_json_dict
    from nonprehensile.planning.registry import plan

    path = tmp_path_factory.mktemp("plan") / "grasp.json"
    write_json(path, plan_to_json_dict(as_plan(plan("grasp-8.2", seed=0))))
    return path


def test_robustness_plants_writes_the_table(grasp_file, tmp_path, capsys):
    out = tmp_path / "out"
    code, text, err = run_main(["robustness", grasp_file, "--runs", "2", "--plants", "simulator", "--hold", "0.1",
                                "--out", out], capsys)
    assert code == 0, err
    assert "simulator  success 2/2" in text and "agree on all 2 paired runs" in text
    d = json.loads((out / "plants.json").read_text())
    assert d["failure_run"] is None and d["comparison"]["plants"]["simulator"]["failures"] == []
    assert d["results"]["simulator"]["plant"] == "simulator" and len(d["results"]["simulator"]["outcomes"]) == 2
    assert not list(out.glob("failure_*.png"))  # nothing failed: nothing drawn


def test_a_failing_run_is_re_executed_and_drawn_on_every_plant(grasp_file):
    """Run 1 recorded as failed: it is the one re-executed (its draw and camera seed) and drawn."""
    from nonprehensile.control.plants_study import failure_runs, plot_failure
    from nonprehensile.control.robustness import run_world
    from nonprehensile.planning.plan_file import load_plan

    plan = load_plan(grasp_file)
    rec = _result([True, False])
    found = failure_runs(plan, {"simulator": rec})
    assert found is not None
    k, runs = found
    world, _ = run_world(plan.params, 0, 1)
    assert k == 1 and set(runs) == {"simulator"} and runs["simulator"].world.mu == world.mu
    assert runs["simulator"].t[-1] == pytest.approx(plan.duration + rec.hold_s, abs=2e-3)
    figs = plot_failure(plan, k, runs)
    assert "run 1 on simulator" in figs["simulator"].texts[0].get_text()
    assert failure_runs(plan, {"simulator": _result([True, True])}) is None


@pytest.mark.parametrize("argv, field", [(["--plants", "simulator,simulator"], "--plants"),
                                         (["--plants", "bullet"], "--plants"),
                                         (["--plants", "simulator", "--plant", "mujoco"], "--plant")])
def test_robustness_plants_bad_input_is_one_line(grasp_file, capsys, argv, field):
    code, text, err = run_main(["robustness", grasp_file, "--runs", "1", *argv], capsys)
    assert code == 2 and text == ""
    assert len(err.strip().splitlines()) == 1 and field in err, err
