"""The import graph of a package, read with `ast` (nothing is imported), and its import circles.

Every ``import``/``from ... import`` inside the package is an edge from the importing module to the
imported one (``from pkg import name`` points at ``pkg.name`` where that is a module, else at
``pkg``; parent packages are not added). Each edge has a kind, counted and reported apart:

- ``module``: runs when the module is imported (module body, class bodies, ``if``/``try`` blocks);
- ``function``: inside a function or method body (a deferred import);
- ``type_checking``: under ``if TYPE_CHECKING:`` (never runs);
- ``string``: a string constant naming a module of the package (``"pkg.mod"`` or
  ``"pkg.mod:attr"``), as ``importlib.import_module`` reaches take them.

The circles are the strongly connected components of more than one module, found twice: among
``module`` edges only (the circles Python meets at import time) and among ``module`` and
``function`` edges (every circle of run-time dependencies).

    .venv/bin/python tools/import_graph.py                   # src/nonprehensile, as text
    .venv/bin/python tools/import_graph.py --json            # the same as JSON
    .venv/bin/python tools/import_graph.py --edges           # also list every edge
    .venv/bin/python tools/import_graph.py path/to/package   # another package
"""

from __future__ import annotations

import argparse
import ast
import json
import re
import sys
from collections import Counter
from dataclasses import asdict, dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_PACKAGE = ROOT / "src" / "nonprehensile"
KINDS = ("module", "function", "type_checking", "string")


@dataclass(frozen=True)
class Edge:
    source: str  # importing module, dotted
    target: str  # imported module, dotted
    kind: str  # one of KINDS
    file: str  # the importing file, relative to the package's parent
    line: int


def module_names(package: Path) -> dict[str, Path]:
    """Dotted module name -> file, for every .py file under ``package`` (a folder with __init__.py)."""
    package = package.resolve()
    names = {}
    for path in sorted(package.rglob("*.py")):
        rel = path.relative_to(package.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts.pop()
        names[".".join(parts)] = path
    return names


def _is_package(name: str, modules: dict[str, Path]) -> bool:
    return modules[name].name == "__init__.py"


def _resolve_from(module: str, node: ast.ImportFrom, modules: dict[str, Path]) -> str | None:
    """The absolute module named by ``from X import ...`` inside ``module``."""
    if node.level == 0:
        return node.module
    base = module.split(".") if _is_package(module, modules) else module.split(".")[:-1]
    if node.level > 1:
        base = base[: len(base) - (node.level - 1)]
    if not base:
        return None
    return ".".join(base + ([node.module] if node.module else []))


def _target(name: str, modules: dict[str, Path]) -> str | None:
    """``name`` or its longest prefix that is a module of the package; None if outside it."""
    parts = name.split(".")
    while parts:
        candidate = ".".join(parts)
        if candidate in modules:
            return candidate
        parts.pop()
    return None


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


class _Visitor(ast.NodeVisitor):
    def __init__(self, module: str, file: str, modules: dict[str, Path], top: str) -> None:
        self.module, self.file, self.modules, self.top = module, file, modules, top
        self.kind_stack = ["module"]
        self.edges: list[Edge] = []
        # "pkg.mod" or "pkg.mod:attr"; the bare package name (a logger's, a distribution's) is not a reach
        self._string = re.compile(rf"^{re.escape(top)}(\.[A-Za-z_]\w*)+(:[A-Za-z_]\w*)?$")

    def _add(self, name: str | None, line: int, kind: str | None = None) -> None:
        if not name:
            return
        target = _target(name, self.modules)
        if target is not None and target != self.module:
            self.edges.append(Edge(self.module, target, kind or self.kind_stack[-1], self.file, line))

    # scopes
    def _function(self, node: ast.AST) -> None:
        self.kind_stack.append("type_checking" if self.kind_stack[-1] == "type_checking" else "function")
        self.generic_visit(node)
        self.kind_stack.pop()

    visit_FunctionDef = visit_AsyncFunctionDef = visit_Lambda = _function

    def visit_If(self, node: ast.If) -> None:
        if _is_type_checking(node.test):
            self.kind_stack.append("type_checking")
            for child in node.body:
                self.visit(child)
            self.kind_stack.pop()
            for child in node.orelse:
                self.visit(child)
        else:
            self.generic_visit(node)

    # imports
    def visit_Import(self, node: ast.Import) -> None:
        for alias in node.names:
            self._add(alias.name, node.lineno)

    def visit_ImportFrom(self, node: ast.ImportFrom) -> None:
        base = _resolve_from(self.module, node, self.modules)
        if base is None:
            return
        for alias in node.names:
            sub = f"{base}.{alias.name}"
            self._add(sub if sub in self.modules else base, node.lineno)

    def visit_Constant(self, node: ast.Constant) -> None:
        if isinstance(node.value, str) and self._string.match(node.value):
            self._add(node.value.split(":")[0], node.lineno, "string")


def edges(package: Path) -> list[Edge]:
    package = package.resolve()
    modules = module_names(package)
    out: list[Edge] = []
    for name, path in modules.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        visitor = _Visitor(name, path.relative_to(package.parent).as_posix(), modules, package.name)
        visitor.visit(tree)
        out.extend(dict.fromkeys(visitor.edges))  # one edge per statement and target, in order
    return out


def strongly_connected(nodes: list[str], graph: dict[str, set[str]]) -> list[list[str]]:
    """Tarjan's strongly connected components (iterative), each sorted, in sorted order."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    comps: list[list[str]] = []
    counter = 0
    for root in nodes:
        if root in index:
            continue
        work = [(root, iter(sorted(graph.get(root, ()))))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            v, children = work[-1]
            for w in children:
                if w not in index:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(graph.get(w, ())))))
                    break
                if w in on_stack:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[v])
                if low[v] == index[v]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on_stack.discard(w)
                        comp.append(w)
                        if w == v:
                            break
                    comps.append(sorted(comp))
    return sorted(comps)


def circles(all_edges: list[Edge], kinds: tuple[str, ...], modules: list[str]) -> list[dict]:
    """The import circles (components of > 1 module) among edges of ``kinds``, each with its edges."""
    graph: dict[str, set[str]] = {}
    for e in all_edges:
        if e.kind in kinds:
            graph.setdefault(e.source, set()).add(e.target)
    out = []
    for comp in strongly_connected(modules, graph):
        if len(comp) < 2:
            continue
        members = set(comp)
        inner = [e for e in all_edges if e.kind in kinds and e.source in members and e.target in members]
        out.append({"modules": comp, "edges": [asdict(e) for e in sorted(inner, key=lambda e: (e.file, e.line))]})
    return out


def analyse(package: Path) -> dict:
    package = Path(package)
    modules = sorted(module_names(package))
    all_edges = edges(package)
    return {
        "package": package.resolve().name,
        "modules": len(modules),
        "imports": {k: Counter(e.kind for e in all_edges)[k] for k in KINDS},
        "circles_module_level": circles(all_edges, ("module",), modules),
        "circles_with_function_level": circles(all_edges, ("module", "function"), modules),
        "string_references": [asdict(e) for e in all_edges if e.kind == "string"],
        "edges": [asdict(e) for e in all_edges],
    }


def _text(result: dict, show_edges: bool) -> str:
    counts = result["imports"]
    lines = [
        f"{result['package']}: {result['modules']} modules; imports inside the package: "
        + ", ".join(f"{counts[k]} {k}-level" if k != "string" else f"{counts[k]} by string" for k in KINDS)
    ]
    for title, key in (("module-level imports only", "circles_module_level"),
                       ("module- and function-level imports", "circles_with_function_level")):
        found = result[key]
        lines.append(f"\nimport circles, {title}: {len(found)}")
        for i, c in enumerate(found, 1):
            lines.append(f"  {i}. " + " <-> ".join(c["modules"]))
            for e in c["edges"]:
                lines.append(f"       {e['source']} -> {e['target']}  ({e['kind']}, {e['file']}:{e['line']})")
    strings = result["string_references"]
    if strings:
        lines.append(f"\nmodules named by strings (importlib reaches): {len(strings)}")
        lines.extend(f"  {e['source']} -> {e['target']}  ({e['file']}:{e['line']})" for e in strings)
    if show_edges:
        lines.append("\nedges:")
        lines.extend(
            f"  {e['source']} -> {e['target']}  ({e['kind']}, {e['file']}:{e['line']})" for e in result["edges"]
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument(
        "package", nargs="?", type=Path, default=DEFAULT_PACKAGE, help="package folder (default: %(default)s)"
    )
    ap.add_argument("--json", action="store_true", help="print the result as JSON")
    ap.add_argument("--edges", action="store_true", help="also list every edge (text output)")
    ap.add_argument("--fail-on-circle", action="store_true", help="exit 1 when a module-level circle exists")
    args = ap.parse_args(argv)
    if not (args.package / "__init__.py").is_file():
        ap.error(f"{args.package} is not a package (no __init__.py)")
    result = analyse(args.package)
    if args.json:
        if not args.edges:
            result = {k: v for k, v in result.items() if k != "edges"}
        print(json.dumps(result, indent=2))
    else:
        print(_text(result, args.edges))
    return 1 if args.fail_on_circle and result["circles_module_level"] else 0


if __name__ == "__main__":
    sys.exit(main())
