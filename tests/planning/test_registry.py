"""The planner registry: a planner written in this file only — a random-input tree, which
extends a node drawn uniformly from the tree with one random input — is registered for a test,
offered by ``plan --help``, the studies and the task and plan files, and plans; nothing is left
registered after the test (tests run in any order)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from numba import njit

from nonprehensile.cli import main
from nonprehensile.planning import registry
from nonprehensile.planning.search.interface import RG_RRT, RRT, Strategy

TASK = "slide-5cm"
CAP = 300


@njit(cache=True)
def _random_node(variant, rng, q, near, dnear, n, reach, wn):
    # any node of the tree, uniformly; the sample's nearest node is not used
    return min(int(rng.random() * n), n - 1)


#: one input an extension from the node drawn: the step is a random input's
RANDOM_TREE = Strategy("random-tree", _random_node, inputs=1)
SPEC = registry.PlannerSpec("random-tree", "a test's random-input tree: a random node, one random input",
                            strategy=RANDOM_TREE)


@pytest.fixture
def random_tree():
    with registry.registered(SPEC):
        yield SPEC
    assert "random-tree" not in registry.names()


def _help(argv, capsys) -> str:
    with pytest.raises(SystemExit) as exc:
        main([*argv, "--help"])
    assert exc.value.code == 0
    return capsys.readouterr().out


def _flat(text: str) -> str:
    # one line, the help's wrapping undone (argparse also breaks lines after a hyphen)
    return " ".join(text.split()).replace("- ", "-")


# ------------------------------------------------------------------------------ offered
def test_a_registered_planner_is_offered_by_plan_help(random_tree, capsys):
    text = _help(["plan"], capsys)
    flat = _flat(text)
    assert "one of rg-rrt, rrt, sst, ompl-rrt, ompl-kpiece1, ompl-est, random-tree (default: rg-rrt" in flat
    line = next(ln for ln in text.splitlines() if ln.strip().startswith("random-tree "))
    assert line.split(None, 1)[1] == SPEC.summary  # a tree planner: multi-mode tasks too, no extra


def test_without_it_the_help_does_not_name_it(capsys):
    assert "random-tree" not in _help(["plan"], capsys)
    assert "random-tree" not in registry.names()


def test_the_studies_offer_it(random_tree, capsys):
    from nonprehensile.experiments.planners import ALL_PLANNERS, OURS, planners_study, study_planners
    from nonprehensile.experiments.sweep import sweep_study

    assert study_planners()[-1] == "random-tree" and ALL_PLANNERS == study_planners()
    assert "random-tree" in OURS
    assert SPEC.summary in _flat(_help(["experiment", "planners"], capsys))
    assert "one of rg-rrt, rrt, sst, ompl-rrt, ompl-kpiece1, ompl-est, random-tree" in _flat(
        _help(["experiment", "sweep"], capsys))
    study = planners_study(TASK, ("rg-rrt", "random-tree"), 2, max_samples=CAP, time_limit_s=60)
    assert [r.key for r in study.runs][2:] == [f"planners:{TASK}:random-tree:0", f"planners:{TASK}:random-tree:1"]
    assert sweep_study(TASK, "mu", [0.5], 1, planner="random-tree", max_samples=CAP).runs[0].planner == "random-tree"


def test_task_files_take_it_while_it_is_registered(random_tree):
    from nonprehensile.planning.tasks.multi_mode import hybrid_task_from_mapping, load_hybrid_task

    data = load_hybrid_task("grasp-roll-8.3").to_yaml_dict()
    assert hybrid_task_from_mapping({**data, "planner": "random-tree"}).planner == "random-tree"
    with pytest.raises(ValueError, match="planner: Input should be 'rg-rrt', 'rrt', 'sst' or 'random-tree'"):
        hybrid_task_from_mapping({**data, "planner": "ompl-rrt"})  # OMPL's: single-mode tasks only


def test_the_registry_refuses_what_it_cannot_offer():
    with pytest.raises(ValueError, match="registered already"):
        registry.register(registry.PlannerSpec("rrt", "again", strategy=RRT))
    with pytest.raises(ValueError, match="differs from the planner's 'rrt2'"):
        registry.PlannerSpec("rrt2", "a strategy named otherwise", strategy=RRT)
    with pytest.raises(ValueError, match="give a strategy"):
        registry.PlannerSpec("nothing", "neither a strategy nor a factory")
    with pytest.raises(ValueError, match=r"^planner: expected one of rg-rrt, rrt, sst, ompl-rrt, ompl-kpiece1, ompl-est, "
                                         r"got 'random-tree'$"):
        registry.get("random-tree")
    with registry.registered(SPEC):
        pass
    assert "random-tree" not in registry.names()  # the with block undoes it, also after an error
    with pytest.raises(RuntimeError), registry.registered(SPEC):
        raise RuntimeError
    assert "random-tree" not in registry.names()


# ------------------------------------------------------------------------------ it plans
def _depths(parent: np.ndarray) -> np.ndarray:
    depth = np.zeros(parent.size, dtype=int)
    for i in range(1, parent.size):  # parents come before their children
        depth[i] = depth[parent[i]] + 1
    return depth


def test_it_plans_through_the_registry_the_same_for_the_same_seed(random_tree, tmp_path, capsys):
    from nonprehensile.planning.plan_file import load_plan
    from nonprehensile.planning.registry import plan

    a = plan(TASK, planner="random-tree", seed=3, max_samples=CAP)
    b = plan(TASK, planner="random-tree", seed=3, max_samples=CAP)
    c = plan(TASK, planner="random-tree", seed=4, max_samples=CAP)
    assert a.planner == "random-tree" and a.samples > CAP // 2  # the tree grows
    assert a.stats["rg_rejections"] == 0  # the strategy never refuses a sample
    assert a.samples == b.samples and a.iterations == b.iterations
    np.testing.assert_array_equal(a.tree.parent, b.tree.parent)
    np.testing.assert_array_equal(a.path.palm_accel, b.path.palm_accel)
    assert not np.array_equal(a.tree.states, c.tree.states)
    # a random recursive tree: node i's depth is 1 + the depth of a uniform earlier node, so the
    # mean depth of n nodes is about H_n - 1 (5.3 for 300); RRT's trees, grown towards the
    # samples from their nearest nodes, are several times deeper
    for r in (a, c):
        harmonic = sum(1 / k for k in range(1, r.samples + 1))
        assert abs(_depths(r.tree.parent).mean() - (harmonic - 1)) < 1.5
    # the plan file records it, and reads back while it is registered
    out = tmp_path / "plan.json"
    assert main(["plan", TASK, "--planner", "random-tree", "--seed", "3", "--max-samples", str(CAP),
                 "--json", "--out", str(out)]) in (0, 1)
    s = json.loads(capsys.readouterr().out)
    assert (s["planner"], s["samples"], s["nearest"]) == ("random-tree", a.samples, "grid")
    assert load_plan(out).planner == "random-tree"
    registry.unregister("random-tree")  # gone (the fixture's exit allows it): its plans are still read
    assert load_plan(out).planner == "random-tree"


def test_rrt_trees_reach_farther_than_random_ones(random_tree):
    # the same task, seeds and cap, grown to the cap: only the strategy differs.  RRT's Voronoi
    # bias (the nearest node to a sample) pushes the tree out; a uniformly drawn node does not
    # (measured, seeds 0-2: 1.8-2.0 times as far, 1.45-1.7 times as deep)
    from nonprehensile.planning.search.interface import Termination
    from nonprehensile.planning.tasks.single_mode import load_task

    task = load_task(TASK)
    problem, prop = task.build()
    for seed in range(3):
        options = registry.PlannerOptions(seed=seed, max_samples=CAP, goal_bias=task.goal_bias)
        grown = {name: registry.build(name, problem, prop, options).solve(Termination(stop_at_goal=False))
                 for name in ("random-tree", "rrt")}
        assert grown["random-tree"].samples == grown["rrt"].samples == CAP
        far = {k: problem.space.distance(r.tree.states, r.tree.states[0]).max() for k, r in grown.items()}
        deep = {k: _depths(r.tree.parent).mean() for k, r in grown.items()}
        assert far["rrt"] > 1.3 * far["random-tree"] and deep["rrt"] > 1.2 * deep["random-tree"], (seed, far, deep)


def test_strategies_share_one_compiled_select():
    assert RRT.select is RG_RRT.select and RRT.variant != RG_RRT.variant
    assert (RRT.reach, RG_RRT.reach, RANDOM_TREE.reach, RANDOM_TREE.inputs) == (False, True, False, 1)


@pytest.mark.slow
def test_the_documented_planner_registers_and_plans(tmp_path):
    # docs/planning.md's "Adding a planner", run as written: a script of its own (the registry
    # is per process, and its select compiles and caches beside its file)
    import subprocess
    import sys
    from pathlib import Path

    text = (Path(__file__).parents[2] / "docs" / "planning.md").read_text()
    start = text.index("```python\nfrom numba import njit\nfrom nonprehensile.planning import registry")
    code = text[start + len("```python\n"): text.index("```", start + 10)]
    script = tmp_path / "random_tree.py"
    script.write_text(code + "\nr = registry.plan('slide-5cm', planner='random-tree', seed=0, max_samples=300)\n"
                             "print(r.planner, r.samples)\n")
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    name, samples = out.stdout.split()[-2:]
    assert name == "random-tree" and 1 <= int(samples) <= 300, out.stdout
