"""The MuJoCo model holds a pivot (issue 22 item 2): a roll-balance plan replayed open loop
keeps its pivot corner in place, a block rolling on corner A of face 0 reads FN (corner roles
from the face, slip at the contact point), and a tilted start's corner sphere touches the palm
at the sharp corner.  Skipped only when MuJoCo itself is not installed."""

from __future__ import annotations

import numpy as np
import pytest

try:
    import mujoco
except ModuleNotFoundError as exc:  # only a missing MuJoCo skips; a broken install fails
    if exc.name != "mujoco":
        raise
    pytest.skip("mujoco is not installed", allow_module_level=True)

from nonprehensile.model.layout import STATE_DIM, TH_O, THD_O, X_O, XD_O, Y_O, YD_O  # noqa: E402
from nonprehensile.validation import mujoco_model as mm  # noqa: E402


def _rot(th):
    c, s = np.cos(th), np.sin(th)
    return np.array([[c, -s], [s, c]])


def _on_corner_a(p, theta_o, thetad_o=0.0):
    """z of the block tilted by ``theta_o`` on face 0's corner A (sharp corner on the palm
    surface, at x_M = 0), turning at ``thetad_o`` about it, on a palm at rest."""
    a = _rot(theta_o) @ p.shape.face_corners(0)[0]  # COM -> A, in M
    z = np.zeros(STATE_DIM)
    z[X_O], z[Y_O], z[TH_O] = -a[0], p.w_m - a[1], theta_o
    z[XD_O], z[YD_O] = thetad_o * a[1], -thetad_o * a[0]  # θ̇ J (COM - A)
    z[THD_O] = thetad_o
    return z


def _corner_a_in_palm(p, z):
    """Face 0's sharp corner A in M (along, normal) from the state z."""
    return z[X_O:Y_O + 1] + _rot(z[TH_O]) @ p.shape.face_corners(0)[0]


@pytest.fixture(scope="module")
def params():
    return mm.SystemParams()


@pytest.fixture(scope="module")
def roll_balance():
    from nonprehensile.planning.plan import as_plan
    from nonprehensile.planning.registry import plan

    return as_plan(plan("roll-balance", seed=0))


def test_roll_balance_plan_keeps_its_pivot_open_loop(roll_balance):
    """The plan's palm accelerations replayed open loop from its start: corner A stays within
    0.1 mm of where it started on the palm, in contact, the block rolling on it (FN)."""
    pl = roll_balance
    p = mm.as_params(pl.params)
    z0 = np.asarray(pl.start_z, dtype=float)
    profile = mm.piecewise_constant_profile(pl.step_times, pl.palm_accel)
    r = mm.PalmBlockSim(p).run(z0, profile, pl.duration, sample_dt=1e-3, face=pl.segments[0].face)
    corner = np.array([_corner_a_in_palm(p, z) for z in r.z])
    start = _corner_a_in_palm(p, z0)
    travel = np.max(np.abs(corner[:, 0] - start[0]))
    assert travel < 1e-4, f"pivot travel {travel * 1e3:.3f} mm"
    assert np.max(np.abs(corner[:, 1] - p.w_m)) < 1e-5  # on the surface (10 µm spheres)
    assert set(r.faces.tolist()) == {0}
    assert r.dominant_combination(0.0)[0] == "FN"
    assert r.z[-1, TH_O] > z0[TH_O] + 0.3  # it did roll up towards the balance


@pytest.mark.parametrize("theta_o", [0.3, 0.84])
def test_block_rolling_on_corner_a_reads_fn(params, theta_o):
    """A block on face 0's corner A rolling at 3 rad/s on a level palm at rest reads FN, also
    past the midway to face 1 (0.84 rad > π/4, where corner D is lower than B, and the start on
    face 0 given): the roles are face 0's A and B (not "the two lowest"), kept while A's
    contact lasts, and a pivot's slip is measured at the contact point (~0), not at the
    sphere's centre (r θ̇)."""
    z0 = _on_corner_a(params, theta_o, 3.0)
    r = mm.PalmBlockSim(params).run(z0, [0.0, 0.0, 0.0], 0.005, sample_dt=1e-3, face=0)
    assert r.combination[1:] == ["FN"] * 5
    assert set(r.faces.tolist()) == {0}
    # the pivot creeps (MuJoCo's soft friction: 0.15 mm/s at 0.3 rad), well under the 1 mm/s
    # slip threshold
    assert np.all(np.abs(r.corners["A"].slip_velocity[1:]) < 0.3 * r.thresholds.slip_speed)
    assert np.all(r.corners["A"].normal_force_mean[1:] > 0.0)


def test_tilted_start_corner_on_the_surface(params):
    """At a 0.3 rad tilted start on corner A the sphere's lowest point is the sharp corner:
    it touches the palm within 1 µm (the spheres inset along B's y axis put it 22 µm below
    with 0.5 mm spheres)."""
    sim = mm.PalmBlockSim(params)
    z0 = _on_corner_a(params, 0.3)
    sim.start(z0)
    mujoco.mj_forward(sim.model, sim.data)
    a = sim.face_roles(0)[0]
    r = sim.settings.corner_radius
    centre_w = sim.data.geom_xpos[sim.model.geom(f"corner_{a}").id][:2]
    lowest = centre_w - np.array([0.0, r])  # the palm is level, at rest at the origin
    assert np.allclose(lowest, _corner_a_in_palm(params, z0), atol=1e-6)
    gap = sim._corner_kinematics(sim.object_world(), sim.palm_world())[a][0][1]
    assert abs(gap) < 1e-6
