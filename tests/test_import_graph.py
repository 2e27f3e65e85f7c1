"""tools/import_graph.py: import circles found in a tiny package written here, each import of the
right kind (module-level, function-level, TYPE_CHECKING, by string), and src/ read without error."""

import importlib.util
import json
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _load(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "tools" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


ig = _load("import_graph")


def _package(tmp_path: Path) -> Path:
    files = {
        "__init__.py": "",
        # a <-> b through a function-level import only
        "a.py": "from . import b\nx = 1\n",
        "b.py": "def f():\n    from .a import x\n    return x\n",
        # c <-> d at module level, one absolute and one relative import
        "c.py": "import pkg.d\nthing = 2\n",
        "d.py": "from pkg import c\n",
        # e names a under TYPE_CHECKING (no edge that runs) and d by a string
        "e.py": textwrap.dedent("""\
            from typing import TYPE_CHECKING
            if TYPE_CHECKING:
                from .a import x
            REACH = "pkg.d:thing"
            NAME = "pkg"
            """),
        "sub/__init__.py": "",
        "sub/m.py": "from .. import a\nfrom ..c import thing\nimport os\n",
    }
    for rel, text in files.items():
        path = tmp_path / "pkg" / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return tmp_path / "pkg"


def test_circles_in_a_tiny_package(tmp_path):
    result = ig.analyse(_package(tmp_path))
    assert result["modules"] == 8
    assert [c["modules"] for c in result["circles_module_level"]] == [["pkg.c", "pkg.d"]]
    assert [c["modules"] for c in result["circles_with_function_level"]] == [["pkg.a", "pkg.b"], ["pkg.c", "pkg.d"]]
    kinds = {(e["source"], e["target"]): e["kind"] for e in result["edges"]}
    assert kinds == {
        ("pkg.a", "pkg.b"): "module",
        ("pkg.b", "pkg.a"): "function",
        ("pkg.c", "pkg.d"): "module",
        ("pkg.d", "pkg.c"): "module",
        ("pkg.e", "pkg.a"): "type_checking",
        ("pkg.e", "pkg.d"): "string",
        ("pkg.sub.m", "pkg.a"): "module",
        ("pkg.sub.m", "pkg.c"): "module",
    }
    assert result["imports"] == {"module": 5, "function": 1, "type_checking": 1, "string": 1}
    edge = result["circles_module_level"][0]["edges"][0]
    assert (edge["file"], edge["line"]) == ("pkg/c.py", 1)


def test_the_command_line(tmp_path, capsys):
    pkg = _package(tmp_path)
    assert ig.main([str(pkg), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["circles_module_level"]) == 1 and "edges" not in out
    assert ig.main([str(pkg), "--fail-on-circle"]) == 1
    text = capsys.readouterr().out
    assert "import circles, module-level imports only: 1" in text
    assert "pkg.c <-> pkg.d" in text and "pkg.a <-> pkg.b" in text
    (pkg / "d.py").write_text("def f():\n    from pkg import c\n")
    assert ig.main([str(pkg), "--fail-on-circle"]) == 0


def test_the_package_has_no_module_level_circle():
    # the circles the issue names go through deferred (function-level) imports; none at module level
    result = ig.analyse(ROOT / "src" / "nonprehensile")
    assert result["modules"] > 50 and result["imports"]["module"] > 100
    assert result["circles_module_level"] == [], json.dumps(result["circles_module_level"], indent=1)
    for circle in result["circles_with_function_level"]:
        assert len(circle["modules"]) > 1 and circle["edges"]


def test_the_package_has_no_import_circle_even_through_deferred_imports():
    # issue 19 item 7: the five circles through function-level imports (controllers <-> tvlqr,
    # dynamics <-> geometry, hybrid <-> replay, store <-> study, hybrid_plan <-> time_plots) are cut
    result = ig.analyse(ROOT / "src" / "nonprehensile")
    assert result["circles_with_function_level"] == [], json.dumps(result["circles_with_function_level"], indent=1)


def test_the_study_engine_reaches_no_layer_above_it_by_string():
    # the study kinds register themselves (nonprehensile.studies.kinds): no importlib reach from
    # studies/ into the experiments or the controllers
    result = ig.analyse(ROOT / "src" / "nonprehensile")
    upward = [e for e in result["string_references"] if e["source"].startswith("nonprehensile.studies")
              and e["target"].startswith(("nonprehensile.experiments", "nonprehensile.control"))]
    assert upward == [], upward


def test_the_study_engine_imports_no_experiment_nor_controller():
    # the engine (study, store, runner, and the JSON they share) imports neither, at any level;
    # only the list of built-in kinds (studies/kinds.py) sits above them
    result = ig.analyse(ROOT / "src" / "nonprehensile")
    engine = {f"nonprehensile.studies.{m}" for m in ("study", "store", "runner", "canonical")}
    upward = [e for e in result["edges"] if e["source"] in engine
              and e["target"].startswith(("nonprehensile.experiments", "nonprehensile.control"))]
    assert upward == [], upward
