"""Numba's disk cache follows every source the package's compiled code reaches.

Numba keys a cached function on its own file only, so a compiled entry point that calls code in
another file (the simulator's segment integrator on the model's flow map, the planner's one
loop on a propagator's kernels) would load a stale copy after that other file changed.  The
package caches such entry points under :func:`nonprehensile.model._kernels.source_digest`
instead; this test copies the package, warms its cache, changes a constant in a file each
entry point calls and checks that a fresh process computes with the new values (~100 s: two
processes that compile the simulator and the planner from an empty cache).
"""

import json
import os
import re
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import nonprehensile

pytestmark = pytest.mark.slow  # see `make check`: the quick tier leaves these out

# runs the simulator's compiled segments (model/simulator.py's _model_segment) and the planner's
# compiled loop (planning/search/_loop.py) in a fresh process and prints what they computed
_PROBE = textwrap.dedent("""
    import json
    from nonprehensile.model import _kernels as K
    from nonprehensile.model.scenarios import load_scenario
    from nonprehensile.model.simulator import simulate
    from nonprehensile.planning.registry import plan
    sc = load_scenario("tip-over")
    traj = simulate(sc.model_params, sc.initial_state(), sc.palm_input, sc.duration)
    r = plan("slide-5cm", seed=0, max_samples=300, keep_tree=False)
    print(json.dumps({"file": K.__file__, "digest": K.source_digest(),
                      "events": [e.t for e in traj.events], "goal_distance": r.goal_distance}))
""")


def _probe(root: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(root), NUMBA_CACHE_DIR=str(root / "numba-cache"))
    env.pop("NUMBA_DISABLE_JIT", None)
    out = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True,
                         timeout=600, cwd=root)
    assert out.returncode == 0, out.stderr[-3000:]
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_a_change_in_a_called_file_recompiles_the_entry_points(tmp_path):
    package = Path(nonprehensile.__file__).resolve().parent
    shutil.copytree(package, tmp_path / "nonprehensile", ignore=shutil.ignore_patterns("__pycache__"))
    kernels = tmp_path / "nonprehensile" / "model" / "_kernels.py"
    integrator = tmp_path / "nonprehensile" / "hybrid" / "compiled.py"
    tree = tmp_path / "nonprehensile" / "planning" / "search" / "_tree_kernel.py"

    before = _probe(tmp_path)  # compiles, and fills the copy's cache
    assert Path(before["file"]).resolve() == kernels.resolve()
    assert before["events"] and before["goal_distance"] > 0.0

    # one constant in a file that _model_segment (model/simulator.py) compiles into itself, the
    # core's step-size growth factor, and one in a file that the loop (planning/search/_loop.py) compiles
    # into itself, its uniform samples' range: neither is a propagator's file, and neither
    # function is compiled on its own in the second process (where a fresh copy of a called
    # function can stand in for the cached one's by its symbol name and hide a stale cache)
    for path, old, new in ((integrator, r"factor = 0\.9 \* error_norm", "factor = 0.85 * error_norm"),
                           (tree, r"q\[i\] = lo\[i\] \+ \(hi\[i\] - lo\[i\]\) \* rng.random\(\)",
                            "q[i] = lo[i] + 0.99 * (hi[i] - lo[i]) * rng.random()")):
        edited, n = re.subn(old, new, path.read_text())
        assert n == 1, f"the constant the test changes in {path.name} moved: update the test"
        path.write_text(edited)

    after = _probe(tmp_path)
    assert after["digest"] != before["digest"]
    assert after["events"] != before["events"], "the simulator's compiled segments were stale"
    assert after["goal_distance"] != before["goal_distance"], "the planner's compiled loop was stale"


def test_the_digest_covers_every_compiled_subpackage():
    from nonprehensile.model import _kernels as K

    assert re.fullmatch(r"[0-9a-f]{16}", K.source_digest())
    assert set(K.COMPILED_SUBPACKAGES) == {"hybrid", "model", "planning"}
    assert K.solve.py_func.__qualname__ == f"solve_{K.source_digest()}"
    assert K.solve.__name__ == "solve"  # the name users see is unchanged
    json.dumps(K.source_digest())



def test_the_digest_covers_the_compiled_planning_files_and_what_they_import():
    from nonprehensile.model import _kernels as K

    names = {p.relative_to(Path(K.__file__).parent.parent / "planning").as_posix() for p in K.covered_files("planning")}
    # compiled files in both folders, what they import (state_space by goals and interface;
    # the layouts of both layers), followed through dotted imports
    assert {"search/_loop.py", "palm/_mode_kernel.py", "palm/_grasp_kernel.py", "palm/_palm_limits.py",
            "search/_tree_kernel.py", "search/goals.py", "search/interface.py", "search/state_space.py",
            "search/layout.py", "palm/layout.py"} <= names
    # pure-Python planning (tasks, the hybrid planner, files, reports) is left out
    assert not names & {"tasks/single_mode.py", "tasks/multi_mode.py", "hybrid/planner.py", "hybrid/result_file.py",
                        "hybrid/sequences.py", "replay.py", "palm/propagators.py", "registry.py"}
    assert len(K.covered_files("model")) == len(list((Path(K.__file__).parent).glob("*.py")))
