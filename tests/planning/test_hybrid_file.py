"""Multi-mode plan files: plan -> JSON -> load -> replay round trip, and one-line errors naming the field."""

from __future__ import annotations

import copy
import json
from dataclasses import replace

import pytest

from nonprehensile.output import to_jsonable, write_json
from nonprehensile.planning.hybrid.planner import HybridPlanResult, plan_hybrid
from nonprehensile.planning.hybrid.result_file import hybrid_plan_from_json_dict, load_hybrid_plan
from nonprehensile.planning.plan import Plan, as_plan
from nonprehensile.planning.plan_file import load_plan
from nonprehensile.planning.replay import replay


def _text(result) -> str:
    # the file's text: NaN (forces not recorded) is written as null
    return json.dumps(to_jsonable(result.to_json_dict()), indent=2)


@pytest.fixture(scope="module")
def solved():
    r = plan_hybrid("grasp-roll-8.3", seed=0)
    assert r.status and len(r.segments) == 2 and r.jumps
    return r


@pytest.fixture(scope="module")
def with_impacts():
    # a flow edge: a bridged segment, impacts with impulses, a coasting step without forces
    r = plan_hybrid("roll-back", seed=0)
    assert r.status and any(j.impact for j in r.jumps)
    return r


@pytest.fixture(scope="module")
def plan_dict(solved):
    return json.loads(_text(solved))


def test_round_trip_through_a_file(tmp_path, solved, with_impacts):
    for r in (solved, with_impacts):
        f = tmp_path / "plan.json"
        write_json(f, r.to_json_dict())
        back = load_hybrid_plan(f)
        assert isinstance(back, HybridPlanResult)
        assert _text(back) == _text(r)  # the reloaded plan's JSON is identical
        assert replay(back) == replay(r)  # and it replays to the same report
        assert replay(back).ok and replay(back).jumps_match
        assert back.replay == r.replay  # the recorded report, rebuilt
        assert back.params == r.params
        assert any(s.bridged for s in back.segments) == any(s.bridged for s in r.segments)


def test_params_built_once(plan_dict, monkeypatch):
    from nonprehensile.model import Params

    built = []
    original = Params.from_mapping.__func__

    def counting(cls, values):
        built.append(values)
        return original(cls, values)

    monkeypatch.setattr(Params, "from_mapping", classmethod(counting))
    back = hybrid_plan_from_json_dict(copy.deepcopy(plan_dict))
    assert len(built) == 1 and isinstance(back.params, Params) and back.params == Params()


def test_load_plan_reads_both_version_1_kinds(tmp_path, solved):
    from nonprehensile.planning.registry import plan

    h, s = tmp_path / "h.json", tmp_path / "s.json"
    write_json(h, solved.to_json_dict())
    single = plan("grasp-8.1", seed=1, max_samples=300)
    write_json(s, single.to_json_dict())
    back_h, back_s = load_plan(h), load_plan(s)
    # a version-1 file carries no task settings
    assert isinstance(back_h, Plan) and back_h.level == "multi-mode" and back_h.settings is None
    assert isinstance(back_s, Plan) and back_s.level == "single-mode" and back_s.settings is None
    assert back_h == replace(as_plan(solved), settings=None) and back_s == replace(as_plan(single), settings=None)


def _set(*keys_value):
    *keys, value = keys_value

    def edit(d):
        for k in keys[:-1]:
            d = d[k]
        d[keys[-1]] = value
    return edit


def _pop(*keys):
    def edit(d):
        for k in keys[:-1]:
            d = d[k]
        d.pop(keys[-1])
    return edit


@pytest.mark.parametrize("edit, fragment", [
    (_set("version", 2), "version: unknown version 2 (this program reads version 1)"),
    (_set("format", "gcode"), "format: unknown plan format 'gcode'"),
    (_pop("segments", 0, "path"), "segments.0.path: Field required"),
    (_pop("segments", 1, "combination"), "segments.1.combination: Field required"),
    (_set("segments", 0, "path", "palm", [[0.0] * 5]), "segments.0.path.palm.0.5: Field required"),
    (_set("segments", 0, "path", "times", []), "segments.0.path.times: expected "),
    (_set("segments", 0, "path", "combinations", 0, "XX"), "segments.0.path.combinations.0: unknown combination"),
    (_set("segments", 0, "path", "combinations", 0, "FN"),
     "segments.0.path.combinations.0: FN is not a combination of mode grasp"),
    (_set("segments", 0, "path", "contact_forces", 0, [None, 1.0, 0.0, 0.0]),
     "segments.0.path.contact_forces.0: four numbers"),
    (_set("segments", 1, "path", "times", 0, 0.001), "segments.1.path.times.0: 0.001 is not where segment 0 ends"),
    (_set("segments", 1, "mode", "grasp"), "segments.1.mode: FN is a combination of mode roll, not grasp"),
    (_set("jumps", 0, "source", "QQ"), "jumps.0.source: unknown combination 'QQ'"),
    (_set("jumps", 0, "target", "NN"), "jumps.0.target: NN is not the last segment's combination (FN)"),
    (_set("jumps", 0, "source", "NN"), "jumps.0.source: NN does not follow FF (the first segment)"),
    (_set("jumps", 0, "kind", "teleport"), "jumps.0.kind: expected a guard's kind, one of 'separation'"),
    (_set("jumps", 0, "impact", True), "jumps.0.impulse: an impact records its impulse"),
    (_set("jumps", 0, "t", 99.0), "jumps.0.t: 99.0 is after the plan's end"),
    (_set("jumps", []), "jumps: 2 segments need the jumps between them"),
    (_set("sequence", ["FF", "NN", "FN"]), "segments: their combinations (FF FN) are not the sequence (FF NN FN)"),
    (_set("sequence", None), "sequence: null but the status is solved"),
    (_set("start_z", [0.0] * 11), "start_z.11: Field required"),
    (_set("start_z", 1, 0.5), "start_z.1: 0.5 differs from the first node"),
    (_set("duration_s", 5.0), "duration_s: 5.0 is not where the last segment ends"),
    (_set("samples", 1), "samples: 1 is not the attempts' total"),
    (_set("iterations", 1), "iterations: 1 is not the attempts' total"),
    (_set("time_limited", True), "time_limited: true, but the plan is solved"),
    (_set("jumps", 0, "kind", "impact"), "jumps.0.kind: 'impact', but separation_B of FF is a separation guard"),
    (_set("palm_motion", "peak_speed_m_s", 123.0), "palm_motion.peak_speed_m_s: 123.0 is not the segments'"),
    (_pop("palm_motion", "peak_speed_m_s"), "palm_motion: expected the keys"),
    (_set("params", "m", -1.0), "params.m: must be > 0"),
    (_set("params", "l_o", None), "params.l_o: must be a number"),
    (_set("attempts", 0, "samples", -1), "attempts.0.samples: Input should be greater than or equal to 0"),
    (_set("replay", "termination", "gave up"), "replay.termination: unknown termination 'gave up'"),
    (_set("status", "maybe"), "status: Input should be"),
    (_set("planner", "two words"), "planner: expected a planner's name (one word), got 'two words'"),
    (_set("colour", 1), "colour: Extra inputs are not permitted"),
])
def test_bad_fields_are_one_line_naming_the_field(tmp_path, plan_dict, edit, fragment):
    d = copy.deepcopy(plan_dict)
    edit(d)
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(d))
    with pytest.raises(ValueError) as exc:
        load_plan(f)
    msg = str(exc.value)
    assert len(msg.splitlines()) == 1 and msg.startswith(f"{f}: "), msg
    assert fragment in msg, msg


def test_nan_literal_is_refused(tmp_path, plan_dict):
    f = tmp_path / "nan.json"
    f.write_text(json.dumps(plan_dict).replace('"time_s": ', '"time_s": NaN, "x": ', 1))
    with pytest.raises(ValueError, match="non-finite number NaN"):
        load_plan(f)


def test_null_where_a_number_is_required(tmp_path, plan_dict):
    d = copy.deepcopy(plan_dict)
    d["segments"][0]["path"]["palm_accel"][0][0] = None  # only contact forces may be unrecorded
    with pytest.raises(ValueError, match=r"segments\.0\.path\.palm_accel\.0\.0: "):
        hybrid_plan_from_json_dict(d)


def test_unknown_format_and_not_an_object(tmp_path):
    f = tmp_path / "p.json"
    f.write_text("[1, 2]")
    with pytest.raises(ValueError, match="a plan must be a JSON object"):
        load_plan(f)
    with pytest.raises(ValueError, match="a plan must be a JSON object"):
        hybrid_plan_from_json_dict([1, 2])


def test_an_older_file_without_guard_kinds_reads_back_with_them(tmp_path, solved, with_impacts):
    # files written before the jumps recorded their guard's kind hold how the edge was taken,
    # copied onto every jump of a bridge ("flow" on a separation), and no draws
    for r in (solved, with_impacts):
        d = json.loads(_text(r))
        for j in d["jumps"]:
            j["kind"] = "input" if j["guard"].startswith(("separation", "slip")) and not j["impact"] else "flow"
        d["jumps"][0]["kind"] = "flow"  # the old bug: the edge's kind on a jump of another kind
        for a in d["attempts"]:
            a.pop("iterations")
        d.pop("iterations"), d.pop("time_limited")
        f = tmp_path / "old.json"
        f.write_text(json.dumps(d))
        back = load_hybrid_plan(f)
        assert [j.kind for j in back.jumps] == [j.kind for j in r.jumps]
        assert all(a.iterations == 0 for a in back.attempts) and not back.time_limited
