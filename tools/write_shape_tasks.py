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
    return dict(zip(("x", "y", "theta", "vx", "vy", "omega"), (float(v) + 0.0 for v in s), strict=True))


def start_tilt(p: Params) -> float:
    """The roll-balance start's tilt: 0.3 rad, or :data:`START_SHORT` short of the balance where
    that is higher (rounded to 0.001 rad)."""
    return max(START_TILT, round(balance_angle(p) - START_SHORT, 3))


def tips_before_sliding(shape: str) -> bool:
    """Whether the shape, flat on face 0 in a level palm, tips about corner A under a palm
    acceleration along the palm before it slides: the centroid's horizontal offset from A over
    its height below μ less grasp-roll-8.3's friction margin (10 %).  Only such a shape gets a
    grasp-then-roll task: the triangle (offset/height √3 = 1.73) and the bar (8) slide at
    μ = 1.5 long before they tip, and a flat grasp cannot hand them to a roll by translation."""
    p = Params(polygon={"name": shape})
    a = _corner_a(p)
    return abs(a[0]) / abs(a[1]) < p.mu * (1.0 - 0.1)


def _corner_a(p: Params) -> Any:
    return p.shape.face_corners(0)[0]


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


def _rise(p: Params, tilt: float) -> float:
    """How far the centre of mass stands above its rest height at ``tilt`` on face 0's corner A."""
    return pivot_state(p, tilt)[1] - rest_state(p, 0)[1]


def rollback_tilt(p: Params) -> float:
    """The roll-back start's tilt (rounded to 0.001 rad): 0.5 rad as roll-back's block, but at
    most half way to the balance plus 0.15 rad (the hexagon balances at 0.52 rad) and at most
    the tilt at which the centre of mass stands as far above its rest as the default block's
    does at 0.5 rad (9.5 mm: the same fall per unit mass to catch at the landing).  The bar at
    0.5 rad stands 23 mm up, and its roll down from there was not planned in 2 of 2 seeds (the
    pivot's friction cone left 1 draw in 100 consistent); at 0.2 rad it was in both."""
    block = Params()
    most = _rise(block, 0.5)
    lo, hi = 0.0, min(0.5, 0.5 * balance_angle(p) + 0.15)
    if _rise(p, hi) <= most:
        return round(hi, 3)
    for _ in range(60):  # the rise grows with the tilt below the balance: bisect
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _rise(p, mid) <= most else (lo, mid)
    return math.floor(lo * 1000.0) / 1000.0


#: roll-back's friction margin per shape where it is not roll-back's default (20 %), as
#: grasp-roll-8.3 plans with 10 % (the closed loop keeps the pivot under mu - 20 %,
#: docs/control.md).  At 20 %, of seeds 0-19: the bar's 6, 8, 16 and 17 were not planned (its
#: long lever about the pivot leaves few palm inputs in the reduced cone: 2,000,000 draws,
#: fewer than 1,000 consistent in three of them), at 10 % those four were.  The hexagon's 8, 9,
#: 12, 16, 18 and 19 were not (budget) at 20 %, and at 10 % seven seeds were not: it keeps 20 %.
#: The triangle's were all planned at 20 %.
ROLLBACK_FRICTION_MARGIN = {"bar": 0.1}


def rollback_task(shape: str) -> dict[str, Any]:
    p = Params(polygon={"name": shape})
    base = yaml.safe_load((MULTI / "roll-back.yaml").read_text())
    tilt = rollback_tilt(p)
    margins = ({"margins": {"friction": ROLLBACK_FRICTION_MARGIN[shape], "normal_floor": 0.05}}
               if shape in ROLLBACK_FRICTION_MARGIN else {})
    return {**base, **margins, "name": f"roll-back-{shape}",
            "description": f"The built-in {shape} from a {tilt} rad tilt on face 0's corner A at rest, rolled back "
                           f"down through the impact of B into grasp, at rest",
            "params": {"polygon": {"name": shape}},
            "start": {**base["start"], "state": _state(pivot_state(p, tilt))},
            "goal": {**base["goal"], "state": _state(rest_state(p, 0))},
            "modes": {**base["modes"], "roll": {**base["modes"]["roll"],
                                                "workspace": roll_workspace(p, -0.2, tilt, pad_theta=0.3)}}}


def _dump(d: dict[str, Any], header: str) -> str:
    return header + yaml.safe_dump(d, sort_keys=False, default_flow_style=None, width=110)


#: (directory, file name, mapping, header) of every task this tool writes
def tasks() -> list[tuple[Path, str, dict[str, Any], str]]:
    out = []
    head = ("# Written by tools/write_shape_tasks.py from the shape's geometry (planning/tasks/shapes.py);\n"
            "# the states with a corner on the palm carry every digit. Edit the tool, not this file.\n")
    for shape in SHAPES:
        for d in (TASKS, EXAMPLES):
            out.append((d, f"grasp-8.2-{shape}.yaml", grasp_task(shape), head))
            out.append((d, f"roll-balance-{shape}.yaml", roll_task(shape), head))
        out.append((MULTI, f"roll-back-{shape}.yaml", rollback_task(shape), head))
        if tips_before_sliding(shape):
            out.append((MULTI, f"grasp-roll-{shape}.yaml", multi_task(shape), head))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="exit 1 if a written file differs from its computed text")
    args = ap.parse_args(argv)
    bad = 0
    for d, name, data, head in tasks():
        text = _dump(data, head)
        path = d / name
        if args.check:
            if not path.exists() or path.read_text() != text:
                print(f"{path.relative_to(ROOT)}: differs from its computed text")
                bad += 1
        else:
            path.write_text(text)
            print(f"wrote {path.relative_to(ROOT)}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
