"""Write the built-in tasks of the non-rectangular shapes (triangle, hexagon, bar) from their geometry.

Each shape gets a grasp task (the thesis's 8.2 carry), a roll-to-balance task (from a 0.3 rad
tilt on face 0's corner A at rest up to the centre of mass straight above A, at rest), and a
multi-mode task.  The start and goal states with a corner on the palm come from
:mod:`nonprehensile.planning.tasks.shapes` and are written with every digit (``repr``), so a
task file is the same bit for bit as the computed one; nothing is special-cased by name except
which tasks a shape gets.

    PYTHONPATH=src .venv/bin/python tools/write_shape_tasks.py          # write the files
    PYTHONPATH=src .venv/bin/python tools/write_shape_tasks.py --check  # exit 1 if a file differs
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

import yaml

from nonprehensile.model import Params
from nonprehensile.planning.tasks.shapes import balance_angle, pivot_state, rest_state, roll_workspace

ROOT = Path(__file__).resolve().parents[1]
TASKS = ROOT / "src" / "nonprehensile" / "data" / "tasks"
EXAMPLES = ROOT / "examples" / "tasks"
MULTI = ROOT / "src" / "nonprehensile" / "data" / "multi-mode-tasks"
SHAPES = ("triangle", "hexagon", "bar")
START_TILT = 0.3
#: the default block's roll-balance starts 0.548 rad short of its balance (0.3 of 0.848 rad); a
#: shape whose balance is farther up starts as far short of it, no farther (a bar lying at 0.3 rad
#: has its COM 0.42 rad above its pivot: no contact force in the friction cone turns it up)
START_SHORT = 0.8478169733934057 - 0.3
ROLL_TOL = [0.01, 0.01, 0.05, 0.1, 0.1, 0.3]
GRASP_TOL = [0.05, 0.05, 0.17453292519943295, 0.1, 0.1, 0.17453292519943295]
REST = {"x": 0.0, "y": 0.0, "theta": 0.0, "vx": 0.0, "vy": 0.0, "omega": 0.0}


def _state(s: tuple[float, ...]) -> dict[str, float]:
    return dict(zip(("x", "y", "theta", "vx", "vy", "omega"), (float(v) + 0.0 for v in s)))


def start_tilt(p: Params) -> float:
    """The roll-balance start's tilt: 0.3 rad, or :data:`START_SHORT` short of the balance where
    that is higher (rounded to 0.001 rad)."""
    return max(START_TILT, round(balance_angle(p) - START_SHORT, 3))


def grasp_task(shape: str) -> dict[str, Any]:
    base = yaml.safe_load((TASKS / "grasp-8.2.yaml").read_text())
    return {**base, "name": f"grasp-8.2-{shape}",
            "description": f"Thesis 8.2's carry with the built-in {shape}: grasp from rest at the origin to "
                           f"(-0.3 m, 0.1 m, 0) at rest",
            "params": {"polygon": {"name": shape}}}


def roll_task(shape: str) -> dict[str, Any]:
    p = Params(polygon={"name": shape})
    base = yaml.safe_load((TASKS / "roll-balance.yaml").read_text())
    bal = balance_angle(p)
    tilt = start_tilt(p)
    return {**base, "name": f"roll-balance-{shape}",
            "description": f"The built-in {shape} rolled (FN, pivot on face 0's corner A) from a {tilt:g} rad tilt "
                           f"at rest up to the balance angle {bal:.4f} rad at rest (COM above the pivot)",
            "params": {"polygon": {"name": shape}},
            "start": _state(pivot_state(p, tilt)), "goal": _state(pivot_state(p, bal)),
            "workspace": roll_workspace(p, tilt, bal)}


def multi_task(shape: str) -> dict[str, Any]:
    p = Params(polygon={"name": shape})
    base = yaml.safe_load((MULTI / "grasp-roll-8.3.yaml").read_text())
    bal = balance_angle(p)
    return {**base, "name": f"grasp-roll-{shape}",
            "description": f"Thesis 8.3 with the built-in {shape}: grasp from rest, then roll about face 0's corner A "
                           f"up to the balance {bal:.4f} rad (COM above the pivot)",
            "params": {"polygon": {"name": shape}},
            "goal": {**base["goal"], "state": _state(pivot_state(p, bal))},
            "modes": {**base["modes"], "roll": {**base["modes"]["roll"], "workspace": roll_workspace(p, -0.2, bal)}}}


def rollback_task(shape: str) -> dict[str, Any]:
    p = Params(polygon={"name": shape})
    base = yaml.safe_load((MULTI / "roll-back.yaml").read_text())
    tilt = 0.5 * balance_angle(p) + 0.5 * START_TILT * 0  # half way up to the balance
    tilt = round(min(0.5, 0.5 * balance_angle(p) + 0.15), 3)
    return {**base, "name": f"roll-back-{shape}",
            "description": f"The built-in {shape} from a {tilt} rad tilt on face 0's corner A at rest, rolled back "
                           f"down through the impact of B into grasp, at rest",
            "params": {"polygon": {"name": shape}},
            "start": {**base["start"], "state": _state(pivot_state(p, tilt))},
            "goal": {**base["goal"], "state": _state(rest_state(p, 0))},
            "modes": {**base["modes"], "roll": {**base["modes"]["roll"],
                                                "workspace": roll_workspace(p, -0.2, tilt, pad_theta=0.3)}}}


def _dump(d: dict[str, Any], header: str) -> str:
    return header + yaml.safe_dump(d, sort_keys=False, default_flow_style=None, width=110)
