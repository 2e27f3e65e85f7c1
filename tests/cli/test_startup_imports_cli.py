"""Start-up: the command line imports a heavy library only where a command needs it."""

from __future__ import annotations

import json
import subprocess
import sys

HEAVY = ("scipy", "matplotlib", "networkx", "rich", "mujoco", "numba", "importlib.metadata",
         "nonprehensile.hybrid", "nonprehensile.model", "nonprehensile.planning")


def _loaded_after(code: str) -> list[str]:
    probe = f"import sys, json\n{code}\nprint(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_building_the_parser_imports_no_heavy_library():
    # every sub-command registered, nothing run: none of the libraries the commands use
    assert _loaded_after("from nonprehensile.cli import build_parser\nbuild_parser()") == []


def test_the_version_is_looked_up_only_when_asked():
    assert _loaded_after("import nonprehensile") == []
    code = "import nonprehensile\nassert nonprehensile.__version__.count('.') >= 2"
    assert _loaded_after(code) == ["importlib.metadata"]
