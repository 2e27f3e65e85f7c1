"""Plan files: load_plan validates everything (one line naming the file and the field)."""

import copy
import json

import pytest

from nonprehensile.planning.palm.result import PlanResult, load_plan
from nonprehensile.planning.registry import plan


@pytest.fixture(scope="module")
def plan_dict():
    r = plan("grasp-8.1", seed=1, max_samples=1000)
    assert r.path.n_steps >= 10  # the edits below need steps
    return json.loads(json.dumps(r.to_json_dict(include_tree=True)))


def _write(tmp_path, d, name="plan.json"):
    f = tmp_path / name
    f.write_text(json.dumps(d))
    return f


def test_round_trip_through_a_file(tmp_path, plan_dict):
    r = load_plan(_write(tmp_path, plan_dict))
    assert r.to_json_dict(include_tree=True) == plan_dict
    assert PlanResult.from_json_dict(plan_dict).to_json_dict(include_tree=True) == plan_dict


def test_older_files_without_compile_time_load(tmp_path, plan_dict):
    d = copy.deepcopy(plan_dict)
    del d["compile_time_s"]
    assert load_plan(_write(tmp_path, d)).compile_time_s == 0.0


def _set(*keys_value):
    *keys, value = keys_value

    def edit(d):
        for k in keys[:-1]:
            d = d[k]
        d[keys[-1]] = value
    return edit


def _pop(key):
    return lambda d: d.pop(key)


@pytest.mark.parametrize("edit, fragment", [
    (_set("path", "combinations", []), "path.times: expected 1 rows for 0 combinations (one per step), got "),
    (_set("params", [1, 2]), "params: Input should be a valid dictionary"),
    (_set("params", {"m": -1.0}), "params.m: must be > 0"),
    (_set("params", {"l_o": None}), "params.l_o: must be a number"),
    (_set("params", {"colour": 1.0}), "params.colour: unknown parameter"),
    (_pop("status"), "status: Field required"),
    (_pop("path"), "path: Field required"),
    (_set("samples", "12"), "samples: Input should be a valid integer"),
    (_set("samples", 12.0), "samples: Input should be a valid integer"),
    (_set("seed", True), "seed: Input should be a valid integer"),
    (_set("dt", "0.01"), "dt: Input should be a valid number"),
    (_set("dt", 0.0), "dt: Input should be greater than 0"),
    (_set("dt", 0.02), "path.times.1: expected k dt"),
    (_set("schema_version", 2), "schema_version: expected 1, got 2"),
    (_set("colour", "red"), "colour: Extra inputs are not permitted"),
    (_set("status", "maybe"), "status: Input should be"),
    (_set("path", "combinations", 3, "XY"), "path.combinations.3: unknown combination 'XY'"),
    (_set("path", "combinations", 3, "LL"), "path.combinations.3: LL is not a combination of mode grasp"),
    (_set("path", "palm_accel", 2, [0.0, 1.0]), "path.palm_accel.2.2: Field required"),
    (_set("path", "object_world", 0, "x"), "path.object_world.0: Input should be a valid tuple"),
    (_set("start_z", [0.0] * 11), "start_z.11: Field required"),
    (_set("tolerance", [0.0] * 6), "tolerance: every component must be > 0"),
    (_set("tree", "parent", 5, 9), "tree.parent.5: must be an earlier node"),
    (_set("time_s", -1.0), "time_s: Input should be greater than or equal to 0"),
])
def test_bad_plan_files(tmp_path, plan_dict, edit, fragment):
    d = copy.deepcopy(plan_dict)
    edit(d)
    f = _write(tmp_path, d)
    with pytest.raises(ValueError) as exc:
        load_plan(f)
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith(f"{f}: ") and fragment in msg, msg
    # the same check without a file: the message starts with the field
    with pytest.raises(ValueError) as exc2:
        PlanResult.from_json_dict(d)
    assert str(exc2.value) == msg.removeprefix(f"{f}: ")


@pytest.mark.parametrize("text, fragment", [
    ('{"dt": NaN}', "non-finite number NaN"),
    ('{"dt": Infinity}', "non-finite number Infinity"),
    ("[" * 100_000 + "]" * 100_000, "nested too deeply"),
    ('{"params": ' + "[" * 50_000 + "]" * 50_000 + "}", "nested too deeply"),
    ('{"status": "solved",', "not valid JSON"),
    ("[1, 2]", "a plan must be a JSON object"),
])
def test_malformed_json(tmp_path, text, fragment):
    f = tmp_path / "p.json"
    f.write_text(text)
    with pytest.raises(ValueError) as exc:
        load_plan(f)
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith(f"{f}: ") and fragment in msg, msg


def test_nan_given_in_python_is_refused(plan_dict):
    d = copy.deepcopy(plan_dict)
    d["dt"] = float("nan")
    with pytest.raises(ValueError, match=r"^dt: Input should be a finite number"):
        PlanResult.from_json_dict(d)
    d = copy.deepcopy(plan_dict)
    d["path"]["contact_forces"][0][1] = float("inf")
    with pytest.raises(ValueError, match=r"^path.contact_forces.0.1: Input should be a finite number"):
        PlanResult.from_json_dict(d)


def test_missing_file(tmp_path):
    with pytest.raises(ValueError, match="no such file"):
        load_plan(tmp_path / "none.json")


# ------------------------------------------------------------------ immutable results
def test_every_array_of_a_result_is_read_only(tmp_path, plan_dict):
    import numpy as np

    from nonprehensile.model import Params
    from nonprehensile.planning.palm.result import PlanStatus

    for r in (load_plan(_write(tmp_path, plan_dict)), plan("grasp-8.1", seed=1, max_samples=200)):
        arrays = {"goal": r.goal, "tolerance": r.tolerance, "start_z": r.start_z, "path.z": r.path.z,
                  **{f"path.{k}": getattr(r.path, k) for k in ("times", "object_world", "object_palm", "palm",
                                                              "palm_accel", "contact_forces")},
                  "tree.states": r.tree.states, "tree.parent": r.tree.parent}
        for name, a in arrays.items():
            assert isinstance(a, np.ndarray) and not a.flags.writeable, name
            with pytest.raises(ValueError, match="read-only"):
                a.flat[0] = 1.0
        assert r.path.z is r.path.z  # made once
        assert isinstance(r.status, PlanStatus) and isinstance(r.params, Params)
        assert isinstance(r.path.combinations, tuple)


def test_a_plan_file_builds_its_params_once_and_replay_uses_them(tmp_path, plan_dict, monkeypatch):
    from nonprehensile.model import Params
    from nonprehensile.planning import replay as replay_module

    built = []
    real = Params.model_post_init
    monkeypatch.setattr(Params, "model_post_init", lambda self, ctx: (built.append(1), real(self, ctx))[1])
    r = load_plan(_write(tmp_path, plan_dict))
    assert len(built) == 1 and r.params == Params.from_mapping(plan_dict["params"])
    seen = []
    from nonprehensile.model import simulator

    monkeypatch.setattr(simulator, "simulate", lambda params, *a, **k: (seen.append(params), 1 / 0))
    with pytest.raises(ZeroDivisionError):
        replay_module.replay(r)
    assert seen[0] is r.params and len(built) == 2  # the second one: Params.from_mapping above


def test_status_values_in_files_are_the_enum_values(plan_dict):
    from nonprehensile.planning.palm.result import PlanStatus

    r = PlanResult.from_json_dict(plan_dict)
    assert r.status is PlanStatus(plan_dict["status"]) and r.to_json_dict()["status"] == plan_dict["status"]
    # the last two: the multi-mode planner's (one status type for every plan)
    assert [s.value for s in PlanStatus] == ["solved", "approximate", "failed", "budget", "no-sequence"]


def test_palm_accel_over_the_cap_and_a_start_off_the_path_are_refused(tmp_path):
    # (a review's findings) the scenario files' cap on a palm input holds for plans too, and
    # start_z must be the path's first node: replay simulates from it.
    from nonprehensile.planning.palm.result import load_plan
    from nonprehensile.planning.registry import plan

    d = plan("grasp-8.2", seed=0, max_samples=2000, keep_tree=False).to_json_dict()
    assert d["path"]["palm_accel"]
    bad = json.loads(json.dumps(d))
    bad["path"]["palm_accel"][0] = [1e300, 0.0, 0.0]
    f = tmp_path / "a.json"
    f.write_text(json.dumps(bad))
    with pytest.raises(ValueError, match=r"path\.palm_accel\.0\.0: must be within ±10000"):
        load_plan(f)
    bad = json.loads(json.dumps(d))
    bad["start_z"][0] = 0.5
    f.write_text(json.dumps(bad))
    with pytest.raises(ValueError, match=r"start_z\.0: 0\.5 differs from the path's first node"):
        load_plan(f)
