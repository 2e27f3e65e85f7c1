"""Seeded fuzz test of every entry point: malformed values in, one-line errors out.

Each case below draws definitely-bad input (hypothesis, derandomised by the suite's profile) for
one entry point — a CLI option, a field of a task, scenario or plan file, an argument of a
public model or planning function — and asserts what a user must get: exit status 2 (or a
``ValueError`` / ``TypeError`` in Python) with one line naming what was wrong, no traceback,
and no file left behind in the output folder.  ``FUZZ_COUNTS`` records how many inputs each
case tried; the totals are printed when the module ends.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import stat
from collections import Counter
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from nonprehensile.cli import main

pytestmark = pytest.mark.slow  # see `make check`: the quick tier leaves these out

FUZZ_COUNTS: Counter[str] = Counter()
_SETTINGS = settings(max_examples=250, deadline=None,
                     suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])

#: Values that are wrong for every numeric command-line option.
NOT_A_NUMBER = st.sampled_from(["nan", "NaN", "inf", "-inf", "1e400", "abc", "", " ", "1,5", "0x1p3",
                                "--", "1e", "½", "None", "[1]"])
NEGATIVE = st.sampled_from(["-1", "-0.5", "-1e-300", "-99999999999999999999"])
HUGE_INT = st.sampled_from(["99999999999999999999", "1000000000000", "10**9", "1e12"])


def run_cli(argv: list[str]) -> tuple[int, str, str]:
    """``nonprehensile argv`` in this process: (exit status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse's own errors
            code = exc.code if isinstance(exc.code, int) else 2
    return int(code), out.getvalue(), err.getvalue()


def assert_one_line_error(code: int, err: str, *, names: tuple[str, ...] = (), expect: int = 2) -> None:
    assert code == expect, f"exit {code}, stderr {err!r}"
    assert "Traceback" not in err, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, f"expected one line, got {lines!r}"
    if names:
        assert any(n in lines[0] for n in names), f"{lines[0]!r} names none of {names}"


def assert_no_leftovers(folder: Path, allowed: set[str] = frozenset()) -> None:
    left = sorted(p.name for p in folder.iterdir() if p.name not in allowed)
    assert not left, f"left behind: {left}"


# --------------------------------------------------------------------------- CLI options
#: (argv before the option, option, kinds of bad values it must refuse)
CLI_NUMERIC = [
    (["bouncing-ball"], "--restitution", ("nan", "neg", "unit")),
    (["bouncing-ball"], "--height", ("nan", "neg")),
    (["bouncing-ball"], "--gravity", ("nan", "neg")),
    (["bouncing-ball"], "--bounces", ("nan", "neg", "huge", "frac")),
    (["bouncing-ball", "--palm-accel", "0:0"], "--duration", ("nan", "neg")),
    (["simulate", "tip-over"], "--duration", ("nan", "neg")),
    (["plan", "grasp-8.2"], "--max-samples", ("nan", "neg", "huge", "frac")),
    (["plan", "grasp-8.2"], "--seed", ("nan", "neg", "frac")),
    (["experiment", "rrt-vs-rgrrt"], "--runs", ("nan", "neg", "huge", "frac")),
    (["experiment", "rrt-vs-rgrrt"], "--samples", ("nan", "neg", "huge", "frac")),
    (["experiment", "rrt-vs-rgrrt"], "--seed", ("nan", "neg", "frac")),
]


@st.composite
def bad_cli_number(draw: Any) -> tuple[list[str], str, str]:
    head, option, kinds = draw(st.sampled_from(CLI_NUMERIC))
    kind = draw(st.sampled_from(kinds))
    value = draw({"nan": NOT_A_NUMBER, "neg": NEGATIVE, "huge": HUGE_INT,
                  "frac": st.sampled_from(["1.5", "0.5", "2.000001"]),
                  "unit": st.sampled_from(["1", "1.5", "0", "2"])}[kind])
    return head, option, value


@_SETTINGS
@given(case=bad_cli_number())
def test_fuzz_cli_numeric_options(case: tuple[list[str], str, str], tmp_path: Path) -> None:
    head, option, value = case
    FUZZ_COUNTS["cli options"] += 1
    out = tmp_path / "out"
    out.mkdir(exist_ok=True)
    argv = [*head, f"{option}={value}"]
    if head[0] in ("simulate", "plan", "experiment"):
        argv += ["--out", str(out / "result.json")]
    code, _, err = run_cli(argv)
    assert_one_line_error(code, err, names=(option,))
    assert_no_leftovers(out)


@_SETTINGS
@given(choice=st.sampled_from([("plan", "grasp-8.2", "--planner"), ("plan", "grasp-8.2", "--nearest"),
                               ("experiment", "rrt-vs-rgrrt", "--task"), ("simulate", None, None),
                               ("plan", None, None)]),
       word=st.text(alphabet="abcxyz-_.!/ ", min_size=1, max_size=12))
def test_fuzz_cli_names(choice: tuple[str, str | None, str | None], word: str) -> None:
    """Unknown planners, tasks, scenarios and methods are one-line errors."""
    FUZZ_COUNTS["cli names"] += 1
    command, first, option = choice
    known = {"rg-rrt", "rrt", "grid", "brute", "kdtree", "grasp-8.1", "grasp-8.2", "roll-balance",
             "slide-5cm", "slide-roll", "flight-catch", "tip-over", "tilted-slide", "toss-and-land",
             "roll-back"}
    word = "zz" + word.strip()  # never a built-in name nor an existing file
    assert word not in known
    argv = [command, first, f"{option}={word}"] if option else [command, word]
    code, _, err = run_cli(argv)
    assert_one_line_error(code, err)


PALM_PROFILES = st.one_of(
    st.sampled_from(["", ",", "0", "0:", ":1", "0:1:2", "a:b", "0:nan", "0:inf", "1:0,0:1", "0:0,0:1",
                     "0:1e400", "0;1", "0:0,,1:1"]),
    st.text(alphabet="0123456789:,.-e", min_size=1, max_size=10).filter(
        lambda s: not _valid_profile(s)),
)


def _valid_profile(text: str) -> bool:
    try:
        rows = [tuple(float(v) for v in item.split(":")) for item in text.split(",")]
    except ValueError:
        return False
    if not rows or any(len(r) != 2 or not all(math.isfinite(v) for v in r) for r in rows):
        return False
    times = [r[0] for r in rows]
    return all(b > a for a, b in zip(times, times[1:])) and all(abs(r[1]) < 1e6 for r in rows)


@_SETTINGS
@given(profile=PALM_PROFILES)
def test_fuzz_palm_profile(profile: str) -> None:
    FUZZ_COUNTS["--palm-accel"] += 1
    code, _, err = run_cli(["bouncing-ball", f"--palm-accel={profile}"])
    assert_one_line_error(code, err, names=("--palm-accel",))


@_SETTINGS
@given(columns=st.sampled_from([1, 3, 4]), rows=st.integers(1, 5), suffix=st.sampled_from([".csv", ".txt"]))
def test_fuzz_palm_profile_file(columns: int, rows: int, suffix: str, tmp_path: Path) -> None:
    FUZZ_COUNTS["--palm-accel files"] += 1
    f = tmp_path / f"profile{suffix}"
    f.write_text("".join(",".join(str(0.1 * r + c) for c in range(columns)) + "\n" for r in range(rows)))
    code, _, err = run_cli(["bouncing-ball", "--palm-accel", str(f)])
    assert_one_line_error(code, err, names=("--palm-accel",))


# --------------------------------------------------------------------------- output paths
@pytest.fixture(scope="module")
def special_paths(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    base = tmp_path_factory.mktemp("special")
    regular = base / "regular-file"
    regular.write_text("keep me\n")
    fifo = base / "fifo"
    os.mkfifo(fifo)
    return {"dir": base, "under-file": regular / "x.json", "fifo": fifo,
            "missing-dir": base / "no-such-dir" / "x.json", "sys": Path("/sys/x.json"),
            "proc": Path("/proc/nonprehensile-x.json")}


@_SETTINGS
@given(which=st.sampled_from(["dir", "under-file", "fifo", "missing-dir", "sys", "proc", "empty",
                              "bad-plot-format"]),
       command=st.sampled_from([["simulate", "tip-over"], ["modes"], ["bouncing-ball", "--bounces", "2"],
                                ["plan", "grasp-8.2", "--max-samples", "5"]]),
       option=st.sampled_from(["--out", "--plot"]))
def test_fuzz_output_paths(which: str, command: list[str], option: str, special_paths: dict[str, Path],
                           tmp_path: Path) -> None:
    """Unwritable or special outputs are refused before any work, with nothing written."""
    FUZZ_COUNTS["output paths"] += 1
    if option == "--out" and command[0] in ("modes", "bouncing-ball"):
        option = "--plot"  # those commands write pictures only
    out_dir = tmp_path / "out"
    out_dir.mkdir(exist_ok=True)
    good = out_dir / ("traj.json" if option == "--plot" else "fig.png")
    target = {"empty": "", "bad-plot-format": str(out_dir / "fig.notaformat")}.get(which)
    if target is None:
        target = str(special_paths[which])
    if which == "bad-plot-format":
        option = "--plot"
    argv = [*command, f"{option}={target}"]
    other = "--out" if option == "--plot" else "--plot"
    if command[0] in ("simulate", "plan"):
        argv += [other, str(good)]
    before = special_paths["dir"].stat().st_mtime_ns
    code, _, err = run_cli(argv)
    assert_one_line_error(code, err, names=(option,))
    assert_no_leftovers(out_dir)
    fifo = special_paths["fifo"]
    assert stat.S_ISFIFO(fifo.stat().st_mode), "the FIFO was replaced"
    assert (special_paths["dir"] / "regular-file").read_text() == "keep me\n"
    assert special_paths["dir"].stat().st_mtime_ns == before, "something was written beside the specials"


# --------------------------------------------------------------------------- user files
#: Values that are wrong for any numeric field of a file.
BAD_FILE_NUMBERS = st.sampled_from([float("nan"), float("inf"), float("-inf"), "abc", None, [], [1, [2]],
                                    {"a": 1}, "1e400", True])


def _numeric_leaves(obj: Any, prefix: tuple = ()) -> list[tuple]:
    out: list[tuple] = []
    if isinstance(obj, dict):
        for k, v in obj.items():
            out += _numeric_leaves(v, (*prefix, k))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            out += _numeric_leaves(v, (*prefix, i))
    elif isinstance(obj, (int, float)) and not isinstance(obj, bool):
        out.append(prefix)
    return out


def _set(obj: Any, path: tuple, value: Any) -> Any:
    obj = json.loads(json.dumps(obj))
    node = obj
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return obj


def _task_mappings() -> dict[str, dict]:
    from nonprehensile.planning.tasks.single_mode import builtin_task_names, load_task

    return {n: load_task(n).to_yaml_dict() for n in builtin_task_names()}


def _scenario_mappings() -> dict[str, dict]:
    from nonprehensile.files import read_yaml
    from nonprehensile.model.scenarios import builtin_scenarios

    return {n: read_yaml(p) for n, p in builtin_scenarios().items()}


TASKS = _task_mappings()
SCENARIOS = _scenario_mappings()
TASK_LEAVES = [(n, leaf) for n, d in TASKS.items() for leaf in _numeric_leaves(d)]
SCENARIO_LEAVES = [(n, leaf) for n, d in SCENARIOS.items() for leaf in _numeric_leaves(d)]


def _write_yaml(path: Path, data: Any) -> None:
    path.write_text(yaml.safe_dump(data, sort_keys=False, allow_unicode=True))


@_SETTINGS
@given(leaf=st.sampled_from(TASK_LEAVES), value=BAD_FILE_NUMBERS)
def test_fuzz_task_files(leaf: tuple[str, tuple], value: Any, tmp_path: Path) -> None:
    name, path = leaf
    # a palm limit of +inf is a valid value: no limit
    assume(not (path[0] == "palm_limits" and isinstance(value, float) and value == float("inf")))
    FUZZ_COUNTS["task files"] += 1
    f = tmp_path / "task.yaml"
    _write_yaml(f, _set(TASKS[name], path, value))
    out = tmp_path / "out"
    out.mkdir(exist_ok=True)
    code, _, err = run_cli(["plan", str(f), "--max-samples", "3", "--out", str(out / "plan.json")])
    assert_one_line_error(code, err, names=(str(path[0]),))
    assert_no_leftovers(out)


@_SETTINGS
@given(name=st.sampled_from(sorted(TASKS)), key=st.sampled_from(["bogus", "maxsamples", "Goal", "start_z"]),
       where=st.sampled_from([(), ("start",), ("goal",), ("workspace",)]))
def test_fuzz_task_unknown_keys(name: str, key: str, where: tuple, tmp_path: Path) -> None:
    FUZZ_COUNTS["task files"] += 1
    data = json.loads(json.dumps(TASKS[name]))
    node = data
    for k in where:
        node = node[k]
    node[key] = 1.0
    f = tmp_path / "task.yaml"
    _write_yaml(f, data)
    code, _, err = run_cli(["plan", str(f), "--max-samples", "3"])
    assert_one_line_error(code, err, names=(key,))


@_SETTINGS
@given(leaf=st.sampled_from(SCENARIO_LEAVES), value=BAD_FILE_NUMBERS)
def test_fuzz_scenario_files(leaf: tuple[str, tuple], value: Any, tmp_path: Path) -> None:
    FUZZ_COUNTS["scenario files"] += 1
    name, path = leaf
    f = tmp_path / "scenario.yaml"
    _write_yaml(f, _set(SCENARIOS[name], path, value))
    out = tmp_path / "out"
    out.mkdir(exist_ok=True)
    code, _, err = run_cli(["simulate", str(f), "--out", str(out / "traj.json")])
    assert_one_line_error(code, err, names=(str(path[0]),))
    assert_no_leftovers(out)


@_SETTINGS
@given(text=st.one_of(st.sampled_from(["", "- 1\n- 2\n", "name: [unclosed\n", "a: &x [*x]\n", "\x00\x01",
                                       ": :\n", "name: x\ninputs: 3\n", "{{{{", "name: !!python/object:os.system x\n"]),
                      st.binary(min_size=1, max_size=40).map(lambda b: b.decode("latin-1"))),
       kind=st.sampled_from(["task", "scenario"]))
def test_fuzz_malformed_yaml(text: str, kind: str, tmp_path: Path) -> None:
    FUZZ_COUNTS["malformed files"] += 1
    f = tmp_path / f"{kind}.yaml"
    f.write_bytes(text.encode("latin-1", errors="replace"))
    argv = ["plan", str(f), "--max-samples", "3"] if kind == "task" else ["simulate", str(f)]
    code, _, err = run_cli(argv)
    assert_one_line_error(code, err)


@pytest.fixture(scope="module")
def plan_dict(tmp_path_factory: pytest.TempPathFactory) -> dict:
    # a version-1 single-mode file (`plan --out` writes version 2; version 1 must still be read
    # as strictly): the single-mode planner's own record, written as that version was
    from nonprehensile.output import to_jsonable
    from nonprehensile.planning.registry import plan

    d = json.loads(json.dumps(to_jsonable(plan("grasp-8.2", max_samples=400, seed=1).to_json_dict())))
    assert d["schema_version"] == 1 and "format" not in d
    assert len(d["path"]["combinations"]) >= 2  # every mutation below is then a wrong file
    return d


PLAN_MUTATIONS = st.sampled_from(["drop", "nan", "string", "null", "list", "nested", "empty", "short",
                                  "long", "negative"])
PLAN_FIELDS = st.sampled_from(["schema_version", "status", "planner", "mode", "samples", "dt", "goal",
                               "tolerance", "start_z", "params", "path", "path.times", "path.palm_accel",
                               "path.object_world", "path.object_palm", "path.palm", "path.contact_forces",
                               "path.combinations", "params.m", "params.mu"])


def _mutate_plan(d: dict, field: str, how: str) -> dict:
    d = json.loads(json.dumps(d))
    keys = field.split(".")
    node = d
    for k in keys[:-1]:
        node = node[k]
    k = keys[-1]
    cur = node.get(k)
    if how == "drop":
        del node[k]
    elif how == "nan":
        node[k] = float("nan")
    elif how == "string":
        node[k] = "zz-not-valid"
    elif how == "null":
        node[k] = None
    elif how == "list":
        node[k] = [1, 2]
    elif how == "nested":
        node[k] = json.loads("[" * 200 + "]" * 200)
    elif how == "empty":
        node[k] = [] if not isinstance(cur, dict) else {"zz": []}
    elif how == "short":
        node[k] = cur[:-1] if isinstance(cur, list) and cur else -7
    elif how == "long":
        node[k] = [*cur, cur[-1]] if isinstance(cur, list) and cur else [cur, cur]
    elif how == "negative":
        node[k] = -abs(cur) - 1 if isinstance(cur, (int, float)) and not isinstance(cur, bool) else "-1"
    return d


@_SETTINGS
@given(field=PLAN_FIELDS, how=PLAN_MUTATIONS)
def test_fuzz_plan_files(plan_dict: dict, field: str, how: str, tmp_path: Path) -> None:
    FUZZ_COUNTS["plan files"] += 1
    if how == "negative" and field in ("goal", "start_z", "status", "planner", "mode", "path", "params",
                                       "path.times", "path.palm_accel", "path.object_world",
                                       "path.object_palm", "path.palm", "path.contact_forces",
                                       "path.combinations", "tolerance"):
        how = "nan" if field not in ("status", "planner", "mode") else "list"
    if how == "drop" and field.startswith("params."):
        how = "string"  # a parameter left out is the default, a legitimate file
    if how == "string" and field == "planner":
        how = "null"  # any one-word name is a planner's (one registered in another process)
    d = _mutate_plan(plan_dict, field, how)
    f = tmp_path / "plan.json"
    f.write_text(json.dumps(d))  # NaN written as the NaN literal: refused too
    code, _, err = run_cli(["replay", str(f)])
    assert_one_line_error(code, err, names=(str(f), "plan", field.split(".")[-1]))


# --------------------------------------------------------------------------- Python API
BAD_VECTORS = st.one_of(
    st.sampled_from([None, "abc", 3.0, [], [[0.0] * 12], {"x": 1}]),
    st.integers(0, 20).filter(lambda n: n != 12).map(lambda n: [0.0] * n),
    st.tuples(st.integers(0, 11), st.sampled_from([float("nan"), float("inf"), -float("inf")])).map(
        lambda t: [t[1] if i == t[0] else 0.0 for i in range(12)]),
)
BAD_INPUTS = st.one_of(
    st.sampled_from([None, "abc", [], [0.0, 0.0], [0.0] * 4, [[0.0, 0.0, 0.0]]]),
    st.tuples(st.integers(0, 2), st.sampled_from([float("nan"), float("inf")])).map(
        lambda t: [t[1] if i == t[0] else 0.0 for i in range(3)]),
)


def _one_line(exc: BaseException) -> None:
    text = str(exc).strip()
    assert text and "\n" not in text, repr(exc)


@_SETTINGS
@given(z=BAD_VECTORS, which=st.sampled_from(["active_combinations", "contact_dynamics", "state_derivative"]))
def test_fuzz_model_functions_state(z: Any, which: str) -> None:
    from nonprehensile import model

    FUZZ_COUNTS["model API"] += 1
    fn = getattr(model, which)
    args = (model.Params(), z, (0.0, 0.0, 0.0)) + (() if which == "active_combinations" else ("FF",))
    with pytest.raises((ValueError, TypeError)) as info:
        fn(*args)
    _one_line(info.value)
    assert "z" in str(info.value).split(":")[0]


@_SETTINGS
@given(u=BAD_INPUTS, which=st.sampled_from(["active_combinations", "contact_dynamics", "state_derivative"]))
def test_fuzz_model_functions_input(u: Any, which: str) -> None:
    from nonprehensile import model

    FUZZ_COUNTS["model API"] += 1
    fn = getattr(model, which)
    p = model.Params()
    args = (p, model.flat_rest_state(p), u) + (() if which == "active_combinations" else ("FF",))
    with pytest.raises((ValueError, TypeError)) as info:
        fn(*args)
    _one_line(info.value)
    assert "u" in str(info.value).split(":")[0]


@_SETTINGS
@given(field=st.sampled_from(["m", "mu", "g", "l_o", "w_o", "l_m", "w_m", "I_o"]),
       value=st.sampled_from([float("nan"), float("inf"), -1.0, 0.0, "abc", None, [1.0], 1e308]))
def test_fuzz_params(field: str, value: Any) -> None:
    from nonprehensile.model import Params

    FUZZ_COUNTS["params"] += 1
    if value == 0.0 and field == "mu":
        value = -0.1  # a frictionless palm is a legitimate model
    with pytest.raises((ValueError, TypeError)) as info:
        Params(**{field: value})
    assert field in str(info.value)


@_SETTINGS
@given(arg=st.sampled_from(["max_samples", "seed", "planner", "nearest", "keep_tree"]),
       value=st.sampled_from([0, -1, 1.5, "abc", [1], float("nan"), 10**12, True, 2**64]))
def test_fuzz_plan_function(arg: str, value: Any) -> None:
    from nonprehensile.planning.registry import plan

    FUZZ_COUNTS["plan API"] += 1
    if arg == "keep_tree" and value in (0, True):
        value = "yes"
    if arg == "seed" and value == 0:
        value = -5
    if arg == "seed" and value is True:
        value = 1.5
    if arg == "seed" and value == 10**12:
        value = 2**63  # 10**12 is a valid seed; the first invalid one
    with pytest.raises((ValueError, TypeError)) as info:
        plan("grasp-8.2", **{arg: value})
    assert arg in str(info.value)


@_SETTINGS
@given(z0=st.one_of(BAD_VECTORS, st.just(None)), t_final=st.sampled_from([1.0, float("nan"), -1.0, 0.0, "x", 1e300]))
def test_fuzz_simulate_function(z0: Any, t_final: Any) -> None:
    from nonprehensile.hybrid import PiecewiseConstantInput
    from nonprehensile.model import Params
    from nonprehensile.model.simulator import simulate

    FUZZ_COUNTS["simulate API"] += 1
    u = PiecewiseConstantInput([0.0], [[0.0, 0.0, 0.0]])
    with pytest.raises((ValueError, TypeError)) as info:
        simulate(Params(), z0, u, t_final)
    _one_line(info.value)


@pytest.fixture(scope="module", autouse=True)
def _fuzz_totals():
    """The number of inputs each case tried, printed when the module ends (``pytest -s``), for
    the record. (No test checks the totals: that would depend on the other tests having run,
    and in a shuffled or partial run they need not have.)"""
    yield
    if FUZZ_COUNTS:
        print(f"\nfuzz: {sum(FUZZ_COUNTS.values())} inputs tried: {dict(sorted(FUZZ_COUNTS.items()))}")
