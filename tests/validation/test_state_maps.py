"""The validation's state maps (no MuJoCo run needed): world <-> z, and the projection of a
MuJoCo state onto the model's contact manifold."""

from __future__ import annotations

import numpy as np
import pytest

from nonprehensile.model import Params, corner_state
from nonprehensile.model.layout import PALM, Q_O, QD_O, X_M, X_O, Y_O
from nonprehensile.validation import mujoco_model as mm
from nonprehensile.validation import thresholds as th


def test_world_and_palm_frame_states_round_trip():
    rng = np.random.default_rng(3)
    for _ in range(20):
        z = rng.normal(size=12) * 0.4
        obj = mm.object_world_from_z(z)
        back = mm.z_from_world(obj, z[PALM])
        assert np.allclose(back, z, rtol=0, atol=1e-12)
    # the object's COM in W: palm origin + R(θ_m) s
    z = mm.flat_rest_z(None, theta_m=np.pi / 2, x_o=0.01)
    assert np.allclose(mm.object_world_from_z(z)[:2], [-z[Y_O], z[X_O]], atol=1e-15)
    assert z[X_M] == 0.0


@pytest.mark.parametrize("combination", ["FF", "LL", "FN", "NF", "RN", "NL"])
def test_projection_puts_contact_corners_on_the_palm(combination):
    rng = np.random.default_rng(4)
    p = mm.SystemParams()
    P = Params(m=p.m, mu=p.mu, g=p.g, l_o=p.l_o, w_o=p.w_o, l_m=p.l_m, w_m=p.w_m, I_o=p.I_o)
    z = mm.flat_rest_z(p, x_o=0.01)
    z[Q_O] += rng.normal(size=3) * 1e-4  # a soft contact's small errors
    z[QD_O] += rng.normal(size=3) * 1e-3
    zp = th.project_to_contacts(z, combination, p)
    cs = corner_state(P, zp, 0)
    # one linearised least-squares step: what is left is second order in the 1e-4 errors
    for c, letter in zip("AB", combination):
        if letter != "N":
            assert abs(cs[f"gap_{c}"]) < 1e-8 and abs(cs[f"normal_vel_{c}"]) < 1e-8
        if letter == "F":
            assert abs(cs[f"slip_vel_{c}"]) < 1e-8
    assert np.array_equal(zp[PALM], z[PALM])  # the palm is not touched
