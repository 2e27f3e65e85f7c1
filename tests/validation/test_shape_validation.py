"""The validation reads the object from its shape (nonprehensile.model.shape): the closed-form
thresholds from face 0's corners and rest height, and the MuJoCo model's corner spheres, rest
height and inertia from the vertices, for a rectangle given only as a shape and for polygons
that are not rectangles."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nonprehensile.model.layout import TH_O, Y_O
from nonprehensile.model.shape import ConvexPolygon, Rectangle
from nonprehensile.validation import mujoco_model as mm
from nonprehensile.validation import thresholds as th

G = mm.G_INPLANE
#: a 2 l x 2 w block other than the default, with an inertia of its own
RECT = Rectangle(0.04, 0.015, 0.1, 3.1e-5)
#: a triangle with its centroid at the origin: face 0 from A = (-0.03, -0.01) to B = (0.02, -0.01)
TRIANGLE = ConvexPolygon([[-0.03, -0.01], [0.02, -0.01], [0.01, 0.02]], 0.08)
#: a trapezoid (bottom 0.06 m, top 0.03 m, height 0.03 m) with its centroid at the origin
_H = 0.03 * (0.03 + 2 * 0.015) / (3 * (0.03 + 0.015))
TRAPEZOID = ConvexPolygon([[-0.03, -_H], [0.03, -_H], [0.015, 0.03 - _H], [-0.015, 0.03 - _H]], 0.07)


def test_polygons_have_their_centroid_at_the_origin():
    for shape in (TRIANGLE, TRAPEZOID):
        v = shape.vertices
        x, y = v[:, 0], v[:, 1]
        cross = x * np.roll(y, -1) - np.roll(x, -1) * y
        cx = float(((x + np.roll(x, -1)) * cross).sum()) / (3 * cross.sum())
        cy = float(((y + np.roll(y, -1)) * cross).sum()) / (3 * cross.sum())
        assert abs(cx) < 1e-15 and abs(cy) < 1e-15


def test_a_rectangle_given_as_a_shape_tips_at_g_l_over_w():
    # the same through SystemParams, the shape alone, and the four vertices as a ConvexPolygon
    quad = ConvexPolygon(RECT.vertices, RECT.mass, RECT.inertia)
    for params in (mm.SystemParams(shape=RECT), RECT, quad, mm.SystemParams(shape=quad)):
        assert th.analytic_tip_threshold(params) == pytest.approx(G * 0.04 / 0.015, rel=0, abs=1e-12)
    p = mm.SystemParams(shape=RECT)
    assert (p.l_o, p.w_o, p.m, p.I_o) == (0.04, 0.015, 0.1, 3.1e-5)  # the fields mirror the shape


def test_a_rectangle_from_its_fields_or_its_shape_is_the_same_system():
    by_fields = mm.SystemParams(l_o=0.04, w_o=0.015, m=0.1, I_o=3.1e-5)
    assert by_fields == mm.SystemParams(shape=RECT) and by_fields.shape == RECT
    assert mm.build_mjcf(by_fields) == mm.build_mjcf(RECT)
    # an override of a field rebuilds the rectangle rather than keep the inherited shape
    assert mm.as_params(by_fields, w_o=0.01).shape == Rectangle(0.04, 0.01, 0.1, 3.1e-5)


@pytest.mark.parametrize("shape", [TRIANGLE, TRAPEZOID], ids=["triangle", "trapezoid"])
def test_a_polygon_tips_at_g_minus_ax_over_h(shape):
    (ax, ay), _ = shape.face_corners(0)
    assert ay < 0 < -ax
    expected = {id(TRIANGLE): G * 0.03 / 0.01, id(TRAPEZOID): G * 0.03 / _H}[id(shape)]
    assert th.analytic_tip_threshold(mm.SystemParams(shape=shape)) == pytest.approx(expected, rel=0, abs=1e-12)
    assert th.analytic_tip_threshold(shape) == pytest.approx(G * (-ax) / -ay, rel=0, abs=1e-12)
    p = mm.SystemParams(shape=shape)
    assert math.isnan(p.l_o) and math.isnan(p.w_o) and (p.m, p.I_o) == (shape.mass, shape.inertia)


@pytest.mark.parametrize("shape", [RECT, TRIANGLE, TRAPEZOID], ids=["rectangle", "triangle", "trapezoid"])
@pytest.mark.parametrize("alpha", [0.0, 150.0])
def test_corner_normal_forces_balance_the_block(shape, alpha):
    """The two-corner split satisfies the two equations it solves: N_A + N_B = N and the moment
    about the COM, I α = a_x N_A + b_x N_B + h f."""
    p = mm.SystemParams(shape=shape)
    ana = th.analytic_tilted_slide(p, theta_m=-0.3, alpha=alpha)
    (ax, ay), (bx, _) = shape.face_corners(0)
    h = -ay
    assert ana["N_A"] + ana["N_B"] == pytest.approx(ana["N"], rel=1e-12)
    assert ax * ana["N_A"] + bx * ana["N_B"] + h * ana["f"] == pytest.approx(shape.inertia * alpha, abs=1e-15)
    assert ana["a_star"] == pytest.approx(p.mu * G * math.cos(-0.3) - G * math.sin(-0.3) + alpha * (p.w_m + h))


def test_the_rectangles_normal_forces_are_the_closed_form():
    ana = th.analytic_tilted_slide(mm.SystemParams(shape=RECT), theta_m=-0.3, alpha=150.0)
    hl, hw, inertia, n, f = 0.04, 0.015, RECT.inertia, ana["N"], ana["f"]
    assert ana["N_A"] == pytest.approx((hl * n + hw * f - inertia * 150.0) / (2 * hl), rel=1e-14)
    assert ana["N_B"] == pytest.approx((hl * n - hw * f + inertia * 150.0) / (2 * hl), rel=1e-14)


@pytest.mark.parametrize("shape", [RECT, TRIANGLE, TRAPEZOID], ids=["rectangle", "triangle", "trapezoid"])
def test_rest_height_is_the_shapes(shape):
    p = mm.SystemParams(shape=shape)
    assert mm.flat_rest_z(p)[Y_O] == p.w_m + shape.rest_height(0)


def test_the_default_rectangle_is_still_a_box_of_the_half_sizes():
    xml = mm.build_mjcf(mm.SystemParams())
    assert '<geom name="block_box" type="box" size="0.0255 0.0225 0.02"' in xml
    assert "<mesh" not in xml


# ----------------------------------------------------------------------------- MuJoCo
@pytest.fixture(scope="module")
def mujoco():
    return pytest.importorskip("mujoco")


@pytest.mark.parametrize("shape", [RECT, TRIANGLE, TRAPEZOID], ids=["rectangle", "triangle", "trapezoid"])
def test_mujoco_spheres_sit_at_the_vertices(mujoco, shape):
    settings = mm.MujocoSettings()
    r = settings.corner_radius
    model = mm.build_model(mm.SystemParams(shape=shape), settings)
    names = mm.corner_names(shape)
    assert len(names) == shape.n_faces
    for name, (x, y) in zip(names, shape.vertices, strict=True):
        g = model.geom(f"corner_{name}")
        assert g.size[0] == pytest.approx(r)
        # raised by r along the palm's normal for the block flat on face 0 (θ_o = 0): every
        # sphere's lowest point is its vertex (PalmBlockSim.start places them again for the
        # start's θ_o; the MJCF writes positions to 9 significant digits)
        assert np.allclose(g.pos, [x, y + r, 0.0], rtol=0, atol=1e-10)
    body = model.body("block")
    # the MJCF writes mass and inertia to 12 significant digits
    assert body.mass[0] == pytest.approx(shape.mass, rel=1e-11)
    assert np.allclose(body.inertia, shape.inertia, rtol=1e-11, atol=0)
    kind = model.geom("block_box").type[0]
    is_box = isinstance(shape, Rectangle)
    assert kind == (mujoco.mjtGeom.mjGEOM_BOX if is_box else mujoco.mjtGeom.mjGEOM_MESH)
    if is_box:
        assert np.allclose(model.geom("block_box").size[:2], [0.04, 0.015], rtol=0, atol=1e-10)


@pytest.mark.parametrize("shape", [RECT, TRIANGLE], ids=["rectangle", "triangle"])
def test_mujoco_block_rests_on_face_0(mujoco, shape):
    """At rest on face 0 the block stays flat at its rest height, the weight split between A and B
    by the lever rule N_A = b_x m g / (b_x - a_x)."""
    p = mm.SystemParams(shape=shape)
    z0 = mm.flat_rest_z(p)
    res = mm.simulate_mujoco(p, z0, [0.0, 0.0, 0.0], 0.02)
    (ax, _), (bx, _) = shape.face_corners(0)
    weight = shape.mass * p.g
    n_a, n_b = res.corners["A"].normal_force[-1], res.corners["B"].normal_force[-1]
    assert res.corners["A"].gap[-1] == pytest.approx(0.0, abs=1e-7)
    assert res.corners["B"].gap[-1] == pytest.approx(0.0, abs=1e-7)
    assert abs(res.z[-1, Y_O] - z0[Y_O]) < 1e-7 and abs(res.z[-1, TH_O]) < 1e-5
    assert n_a + n_b == pytest.approx(weight, rel=1e-3)
    assert n_a == pytest.approx(bx * weight / (bx - ax), rel=1e-2)
    assert set(res.combination) == {"FF"}
