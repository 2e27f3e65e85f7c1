"""Study kinds (issue 19 item 7): a kind registered from a test file is summarised and drawn from
the store like a built-in one; the built-in kinds are known as soon as the studies are imported,
their modules loaded only when summarised; errors name the argument, not a CLI flag."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from nonprehensile.studies import KINDS, ResultsStore, RunSpec, Study, StudyKind, register_kind, run_study
from nonprehensile.studies.study import plot_study, summarize, summary_lines


def cube_run(context, spec):
    return {"status": "ok", "metrics": {"cube": spec.seed ** 3}, "time_s": 0.0, "compile_s": 0.0}


def _summary(entry, rows):
    return {"runs": len(rows), "sum_of_cubes": sum(r["metrics"]["cube"] for r in rows)}


def _text(entry, s):
    return [f"{entry['name']}: {s['runs']} runs, cubes {s['sum_of_cubes']}"]


def _figure(entry, rows):
    return ("figure", len(rows))


CUBES = register_kind(StudyKind("test-cubes", _summary, _text, _figure))


def test_a_kind_registered_here_is_summarised_from_the_store(tmp_path):
    study = Study("cubes", "test-cubes", {"task": "t"}, tuple(RunSpec("cubes", "t", None, k) for k in range(4)),
                  cube_run)
    with ResultsStore(tmp_path / "c.sqlite") as store:
        assert run_study(study, store, workers=0, progress=False).done == 4
        s = store.summary("cubes")
        entry, rows = store.study("cubes"), store.rows("cubes")
    assert s == {"study": "cubes", "kind": "test-cubes", "runs": 4, "sum_of_cubes": 36}
    assert summary_lines(entry, rows) == ["cubes: 4 runs, cubes 36"]
    assert plot_study(entry, rows) == ("figure", 4)
    assert KINDS["test-cubes"] is CUBES and "test-cubes" in KINDS


def test_registering_checks_the_kind():
    with pytest.raises(ValueError, match="^kind: expected a StudyKind"):
        register_kind("test-cubes")
    with pytest.raises(ValueError, match="^kind: a study kind named 'test-cubes' is registered already"):
        register_kind(StudyKind("test-cubes", _text, _text, _text))  # other functions under the same name
    assert register_kind(StudyKind("test-cubes", _summary, _text, _figure)).name == "test-cubes"  # the same ones
    with pytest.raises(ValueError, match="^name:"):
        StudyKind("a:b", _summary, _text, _figure)
    with pytest.raises(ValueError, match="^figure: expected a function"):
        StudyKind("x", _summary, _text, None)
    with pytest.raises(TypeError):
        KINDS["x"] = CUBES  # read-only: register_kind adds one


def test_an_unknown_kind_names_the_entry_not_a_flag():
    entry = {"name": "odd", "kind": "nosuch", "definition": {}}
    for f in (summarize, summary_lines, plot_study):
        with pytest.raises(ValueError, match=r"^entry: study 'odd' has an unknown kind 'nosuch' \(registered: "):
            f(entry, [])


def test_the_built_in_kinds_come_with_the_studies_and_load_their_modules_on_use():
    # a fresh process: importing the study engine registers the built-in kinds without importing
    # a planner or a controller; summarising a demo study loads the demo's module only
    code = (
        "import json, sys\n"
        "import nonprehensile.studies.study as s\n"
        "before = sorted(m for m in sys.modules if m.startswith(('nonprehensile.experiments', "
        "'nonprehensile.control', 'nonprehensile.planning', 'nonprehensile.studies.demo')))\n"
        "e = {'name': 'demo', 'kind': 'demo', 'definition': {'task': 'demo'}}\n"
        "rows = [{'seed': 2, 'metrics': {'square': 4}, 'version': 'v'}]\n"
        "lines = s.summary_lines(e, rows)\n"
        "after = sorted(m for m in sys.modules if m.startswith(('nonprehensile.experiments', 'nonprehensile.control')))\n"
        "print(json.dumps([list(s.KINDS), before, lines, after, 'nonprehensile.studies.demo' in sys.modules]))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    kinds, before, lines, after, demo = json.loads(out.stdout.strip().splitlines()[-1])
    assert kinds == ["rrt-vs-rgrrt", "planners", "sweep", "demo", "robustness"]
    assert before == [] and after == [] and demo
    assert lines == ["demo: 1 runs (seeds 2-2), sum of the squares 4"]
