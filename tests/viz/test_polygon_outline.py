"""The pictures draw the object's own outline (issue 20): any convex polygon of the result's
params, not a 2 l_o x 2 w_o box.

Each drawn outline is read back from its artist and compared with the shape's corners placed in
W by a second formulation (complex numbers: the body-frame corner turned by the object's angle
in W, ``θ_m + θ_o``, and moved to its COM, the palm's pose applied to the COM in M).  A
rectangle drawn in the hexagon's place would have 4 corners, not 6, and fail every check.
The hexagon comes from the built-in scenario ``hexagon-roll``, through ``simulate --out`` and
the file alone where the command line draws it.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from cli_runner import run_main

from nonprehensile.model import Params
from nonprehensile.model.layout import TH_M, TH_O, X_M, X_O, Y_M, Y_O
from nonprehensile.model.scenarios import load_scenario
from nonprehensile.model.shape import builtin_shape
from nonprehensile.model.simulator import simulate
from nonprehensile.viz.animation import Animator, frame_at, load_motion, motion_of

HEXAGON = Params(polygon={"name": "hexagon"})


def _placed(vertices, z) -> np.ndarray:
    """The body-frame corners in W at state z, as complex numbers (a second formulation)."""
    palm = complex(z[X_M], z[Y_M])
    turn_m = complex(math.cos(z[TH_M]), math.sin(z[TH_M]))
    com = palm + turn_m * complex(z[X_O], z[Y_O])
    phi = z[TH_M] + z[TH_O]
    turn = complex(math.cos(phi), math.sin(phi))
    pts = [com + turn * complex(x, y) for x, y in vertices]
    return np.array([[p.real, p.imag] for p in pts])


def _corners(xy) -> np.ndarray:
    """A patch's vertices without the closing repeat of the first."""
    xy = np.asarray(xy, dtype=float)
    return xy[:-1] if len(xy) > 1 and np.allclose(xy[0], xy[-1]) else xy


@pytest.fixture(scope="module")
def hexagon_roll():
    sc = load_scenario("hexagon-roll")
    traj = simulate(sc.model_params, sc.initial_state(), sc.palm_input, sc.duration, sample_dt=0.01)
    return sc.model_params, traj


def test_the_scenario_is_the_hexagon_rolling_over_two_faces_on_the_palm(hexagon_roll):
    p, traj = hexagon_roll
    assert p.shape == builtin_shape("hexagon")
    assert [e.guard for e in traj.events[:2]] == ["roll_over_A", "roll_over_A"]
    assert "NN" not in traj.combinations                  # never in flight
    assert sorted(set(traj.faces.tolist())) == [0, 1, 2] and traj.final_combination == "FF"


def test_the_animation_draws_the_hexagon_where_the_state_puts_it(hexagon_roll):
    p, traj = hexagon_roll
    motion = motion_of(traj, params=p, title="hexagon-roll")
    anim = Animator(motion, dpi=40)
    try:
        for k in (0, 5, 12, 30, 60, len(traj.t) - 1):
            anim.draw(float(traj.t[k]))
            drawn = _corners(anim.block.get_xy())
            assert drawn.shape == (6, 2)
            assert np.allclose(drawn, _placed(p.shape.vertices, motion.state_at(float(traj.t[k]))), atol=1e-12)
            # the drawn hexagon touches the palm's surface and never sinks into it
            surface = traj.z[k, Y_M] + p.w_m      # the palm is level here
            assert drawn[:, 1].min() == pytest.approx(surface, abs=1e-9)
    finally:
        anim.close()
    # between two samples: the interpolated state's hexagon, the same shape (its area)
    t = 0.5 * float(traj.t[20] + traj.t[21])
    block = frame_at(motion, t).block
    x, y = block[:, 0], block[:, 1]
    area = 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    side = np.linalg.norm(p.shape.vertices[1] - p.shape.vertices[0])
    assert area == pytest.approx(1.5 * math.sqrt(3) * side ** 2, rel=1e-12)   # counterclockwise, regular


def test_the_snapshots_draw_the_hexagon(hexagon_roll):
    from nonprehensile.viz.trajectory import plot_trajectory

    p, traj = hexagon_roll
    fig = plot_trajectory(traj, p, snapshots=5)
    ax = fig.axes[0]
    idx = np.unique(np.linspace(0, len(traj.t) - 1, 5).astype(int))
    fills = [_corners(patch.get_xy()) for patch in ax.patches]
    assert len(fills) == len(idx)
    for k, drawn in zip(idx, fills, strict=True):
        assert np.allclose(drawn, _placed(p.shape.vertices, traj.z[k]), atol=1e-12)


def test_the_multi_mode_plans_picture_draws_the_params_shape():
    from nonprehensile.planning.hybrid.planner import plan_hybrid
    from nonprehensile.viz.hybrid_plan import plot_hybrid_plan

    plan = plan_hybrid("grasp-roll-8.3", seed=0)
    for params in (plan.params, HEXAGON):  # the rectangle as before, and the same poses as a hexagon
        fig = plot_hybrid_plan(dataclasses.replace(plan, params=params))
        shots = [seg.path.z[0] for seg in plan.segments] + [plan.segments[-1].path.z[-1]]
        fills = [_corners(patch.get_xy()) for patch in fig.axes[0].patches]
        assert len(fills) == len(shots)
        for z, drawn in zip(shots, fills, strict=True):
            assert np.allclose(drawn, _placed(params.shape.vertices, z), atol=1e-12)
    # the rectangle's corners are those of its 2 l_o x 2 w_o box, counterclockwise from (-l_o, -w_o)
    p = plan.params
    assert np.allclose(p.shape.vertices, [[-p.l_o, -p.w_o], [p.l_o, -p.w_o], [p.l_o, p.w_o], [-p.l_o, p.w_o]])


def test_a_simulation_file_is_animated_from_its_own_params(tmp_path, capsys):
    out = tmp_path / "hex.json"
    assert run_main(["simulate", "hexagon-roll", "--out", out], capsys)[0] == 0
    data = json.loads(out.read_text())
    assert data["format"] == "nonprehensile-simulation" and data["version"] == 1
    assert data["params"]["polygon"] == {"name": "hexagon"}
    motion, _ = load_motion(out)
    assert motion.kind == "simulation" and motion.params.shape == builtin_shape("hexagon")
    assert [j for j in motion.jumps if j[1]][:2] == [(e["t"], True) for e in data["events"][:2]]
    assert frame_at(motion, 0.2).block.shape == (6, 2)
    code, printed, _ = run_main(["animate", out, "--out", tmp_path / "hex.gif", "--max-frames", "4", "--dpi", "30"],
                                capsys)
    assert code == 0 and "simulation, 1.500 s; wrote 4 frames" in printed
    assert run_main(["report", out, "--out", tmp_path / "hex.html", "--max-frames", "3", "--dpi", "30"], capsys)[0] == 0
    html = (tmp_path / "hex.html").read_text()
    assert "hexagon: 6 faces" in html and "faces 0, 1, 2" in html
    # plot has no picture of a simulation file: one line saying what draws it
    code, _, err = run_main(["plot", out, "--out", tmp_path / "x.png"], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "a simulation file" in err and "simulate SCENARIO --plot" in err


@pytest.mark.parametrize("change, words", [
    (lambda d: d.pop("params"), "params: missing"),
    (lambda d: d.update(version=7), "version: expected 1 (got 7)"),
    (lambda d: d["params"].update(polygon={"name": "circle"}), "params.polygon.name: unknown shape 'circle'"),
    (lambda d: d["trajectory"].update(events=[{"t": "soon"}]), "trajectory.events: expected a list"),
])
def test_a_bad_simulation_file_is_refused_in_one_line(tmp_path, capsys, change, words):
    from nonprehensile.viz.data import read_simulation

    good = tmp_path / "good.json"
    assert run_main(["simulate", "tip-over", "--out", good, "--duration", "0.05"], capsys)[0] == 0
    data = json.loads(good.read_text())
    read_simulation(data)  # the file as written is read
    change(data)
    with pytest.raises(ValueError) as exc:
        read_simulation(data, "f.json: ")
    assert str(exc.value).startswith("f.json: ") and words in str(exc.value) and "\n" not in str(exc.value)
