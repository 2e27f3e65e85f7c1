"""Lint (ruff) and type check (mypy) of src/: no finding beyond the baseline of today's
(tools/ruff-baseline.txt, tools/mypy-baseline.txt; re-record with
`.venv/bin/python tools/lint_baseline.py --record`). Also the baseline's own logic, on made-up
findings, so that the check itself is seen to fail."""

import importlib.util
import sys
from collections import Counter
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _load(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "tools" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses need the module registered
    spec.loader.exec_module(module)
    return module


lint = _load("lint_baseline")


@pytest.mark.parametrize("tool", ["ruff", "mypy"])
def test_no_finding_beyond_the_baseline(tool):
    # mypy is ~25 s cold on a fresh clone (its cache, .mypy_cache in the repository root, makes it
    # under a second afterwards); ruff well under a second.
    # not a skip: the suite's promise is that lint and type check pass
    assert importlib.util.find_spec(tool), f"{tool} is in the `test` extra: pip install -e '.[test]'"
    findings = lint.RUNNERS[tool]()
    passed, text = lint.report(tool, findings, lint.read_baseline(lint.BASELINES[tool]))
    print(text)
    assert passed, text


def _f(file="src/nonprehensile/a.py", line=1, code="F401", message="`os` imported but unused"):
    return lint.Finding(file, line, code, message)


def test_a_new_finding_fails_and_is_printed_with_its_line():
    baseline = Counter({_f().key: 1})
    passed, _ = lint.report("ruff", [_f(line=7)], baseline)
    assert passed  # moved, not new
    new = _f(line=9, code="E741", message="Ambiguous variable name: `l`")
    passed, text = lint.report("ruff", [_f(line=7), new], baseline)
    assert not passed
    assert "src/nonprehensile/a.py:9: E741: Ambiguous variable name: `l`" in text
    # one more of a key already there is new as well
    passed, _ = lint.report("ruff", [_f(line=7), _f(line=30)], baseline)
    assert not passed


def test_a_fixed_finding_passes_and_says_so():
    baseline = Counter({_f().key: 2})
    passed, text = lint.report("ruff", [_f()], baseline)
    assert passed and "gone" in text


def test_keys_do_not_carry_line_numbers():
    a = lint.Finding("src/x.py", 10, "no-redef", 'Name "roots" already defined on line 413')
    b = lint.Finding("src/x.py", 50, "no-redef", 'Name "roots" already defined on line 460')
    assert a.key == b.key
    long_a = _f(code="E501", message="Line too long (125 > 120)")
    long_b = _f(code="E501", message="Line too long (131 > 120)")
    assert long_a.key == long_b.key


def test_the_baseline_round_trips(tmp_path):
    findings = [_f(line=1), _f(line=2), _f(code="E741", message="Ambiguous variable name: `l`")]
    path = lint.write_baseline("ruff", findings, tmp_path / "b.txt")
    assert lint.read_baseline(path) == Counter(f.key for f in findings)
    assert lint.new_findings(findings, lint.read_baseline(path)) == []
