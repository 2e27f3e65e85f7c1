"""Issue 20, "thresholds against closed forms and an independent engine": every built-in shape
on every face tips about a vertex at the palm acceleration and slides at the palm tilt that
the closed forms give, in our model to 1e-9 and in MuJoCo to within 2 %.

The closed forms are written here, from the vertices alone (the face's corners are the edge
from vertex ``(-k) mod n`` to vertex ``(-k + 1) mod n``, the shape's landing order; the centroid
is the shoelace one computed here): in the frame of face k resting on the palm, the centroid
lies ``d_A`` along the face from corner A, ``d_B`` from corner B, at height ``h`` above it.
On a palm at orientation θ_m accelerating ``a`` along its own x-axis the block feels
``m (-g sin θ_m - a, -g cos θ_m)`` (g the in-plane gravity of the 23° table); its moment about
A turns counterclockwise, lifting B, once ``h (a + g sin θ_m) > d_A g cos θ_m``:

    tip about A:  a* = g (d_A cos θ_m / h - sin θ_m)      (level palm: g d_A / h)
    tip about B:  a* = -g (d_B cos θ_m / h + sin θ_m)
    slide (palm at rest, tilted): tan θ_m* = μ

The grasp needs the friction ``f/N = d_A/h`` at the tip, ``tan θ_m`` on the tilt, so a tip is
the first onset only where ``μ > d/h`` and a slide only where ``μ < d_A/h``: each face is tipped
with ``μ = max(1.5, 2 d/h)`` and slid with ``μ = min(1.5, d_A/(2 h))`` (1.5 the default).

* Our model: the onset is the root of the grasp's (FF's) normal force at the lifting corner /
  of its friction cone margin in the model's compiled contact solve, bisected to round-off;
  the combinations ``active_combinations`` reports switch within its consistency tolerance
  (``REL_TOL``·scale, about 1e-9 of the accelerations in play) on either side of it: FF alone
  below, the roll (FN about A, NF about B) or the slide (LL) alone above.
* MuJoCo (:mod:`nonprehensile.validation.mujoco_model`, the block built from the polygon:
  10 µm spheres at every vertex, the shape's mass and inertia, placed on the face): bisection
  on "a corner lifts 1 µm within 0.1 s" / "a corner in contact slips at 50 µm/s within 30 ms".
  Skipped, with the reason, when MuJoCo is not installed.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from nonprehensile.model.layout import TH_O, Y_O
from nonprehensile.model.shape import BUILTIN_SHAPES, ConvexPolygon, builtin_shape
from nonprehensile.validation import mujoco_model as mm
from nonprehensile.validation import thresholds as th

G = 9.81 * math.sin(math.radians(23.0))
MU = 1.5
#: a scalene triangle, so that d_A != d_B on every face (the built-ins are symmetric per face)
SCALENE = ConvexPolygon.uniform([[0.0, 0.0], [0.07, 0.0], [0.02, 0.045]], 0.06)
SHAPES = {name: builtin_shape(name) for name in BUILTIN_SHAPES} | {"scalene": SCALENE}
FACES = [(name, k) for name, shape in SHAPES.items() for k in range(shape.n_faces)]
TILTS = (0.0, -0.2, 0.2)


# ------------------------------------------------------------------------------ closed forms
def centroid(v):
    x, y = v[:, 0], v[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    return np.array([((x + xn) * cross).sum(), ((y + yn) * cross).sum()]) / (3.0 * cross.sum())


def face_terms(shape, k):
    """(d_A, d_B, h) of face k from the vertices: the centroid's offsets along the face from
    A and from B, and its height above the face."""
    v = np.asarray(shape.vertices, dtype=float)
    n = len(v)
    c = centroid(v)
    a, b = v[(-k) % n] - c, v[(-k + 1) % n] - c
    t = (b - a) / np.linalg.norm(b - a)
    h = a[0] * t[1] - a[1] * t[0]  # t x (c - a), c = 0: the centroid's height left of the edge
    return float(-(a @ t)), float(b @ t), float(h)


def tip_closed_form(shape, k, corner, theta_m):
    d_a, d_b, h = face_terms(shape, k)
    c, s = math.cos(theta_m), math.sin(theta_m)
    return G * (d_a * c / h - s) if corner == "A" else -G * (d_b * c / h + s)


def tip_mu(shape, k, corner):
    d_a, d_b, h = face_terms(shape, k)
    return max(MU, 2.0 * (d_a if corner == "A" else d_b) / h)


def slide_mu(shape, k):
    d_a, _, h = face_terms(shape, k)
    return min(MU, 0.5 * d_a / h)


def test_the_faces_rest_where_the_closed_forms_put_them():
    """The corners of face k (from the vertices here) lie at (-d_A, -h) and (d_B, -h) once
    the block is turned to the face's rest angle, the shape's rest height is h, and the
    centroid is the body frame's origin: the state every threshold below starts from."""
    for name, shape in SHAPES.items():
        assert np.allclose(centroid(np.asarray(shape.vertices)), 0.0, atol=1e-15), name
        n = shape.n_faces
        for k in range(n):
            d_a, d_b, h = face_terms(shape, k)
            assert d_a > 0 and d_b > 0 and h > 0
            z = mm.flat_rest_z(mm.SystemParams(shape=shape), face=k)
            c, s = math.cos(z[TH_O]), math.sin(z[TH_O])
            rot = np.array([[c, -s], [s, c]])
            a, b = rot @ shape.vertices[(-k) % n], rot @ shape.vertices[(-k + 1) % n]
            assert np.allclose([a, b], [[-d_a, -h], [d_b, -h]], rtol=0, atol=1e-15), (name, k)
            assert z[Y_O] == pytest.approx(0.01 + h, rel=0, abs=1e-15)
            assert th.face_geometry(shape, k) == pytest.approx((-d_a, d_b, h), rel=0, abs=1e-15)


# ------------------------------------------------------------------------------ our model
def _ordered(edges, root, sign):
    # along the drive (sign +1: increasing), the roll's / slide's onset, the exact root, FF's end
    return sign * edges["onset"] <= sign * root <= sign * edges["threshold"]


@pytest.mark.parametrize("name,k", FACES, ids=[f"{n}-{k}" for n, k in FACES])
def test_model_tips_about_either_corner_at_the_closed_form(name, k):
    shape = SHAPES[name]
    for corner in "AB":
        p = mm.SystemParams(shape=shape, mu=tip_mu(shape, k, corner))
        for theta_m in TILTS:
            expected = tip_closed_form(shape, k, corner, theta_m)
            got = th.model_tip_threshold(p, face=k, corner=corner, theta_m=theta_m, tol=1e-13)
            where = (name, k, corner, theta_m)
            assert abs(got["root"] - expected) <= 1e-9 * abs(expected), where
            # the combinations switch within the model's consistency tolerance of the root
            sign = 1.0 if corner == "A" else -1.0
            assert _ordered(got, got["root"], sign), (where, got)
            scale = G + abs(expected) + 1.0
            for edge in ("onset", "threshold"):
                assert abs(got[edge] - expected) <= 2e-7 * scale, (where, edge, got)
            assert got["below"] == ["FF"], where
            assert got["above"] == ["FN" if corner == "A" else "NF"], where


@pytest.mark.parametrize("name,k", FACES, ids=[f"{n}-{k}" for n, k in FACES])
def test_model_slides_at_the_tilt_whose_tangent_is_mu(name, k):
    shape = SHAPES[name]
    mu = slide_mu(shape, k)
    p = mm.SystemParams(shape=shape, mu=mu)
    got = th.model_slide_tilt(p, face=k, tol=1e-14)
    expected = math.atan(mu)
    assert abs(got["root"] - expected) <= 1e-9 * expected
    assert abs(math.tan(got["root"]) - mu) <= 1e-9 * mu
    assert _ordered(got, got["root"], 1.0), got
    for edge in ("onset", "threshold"):
        assert abs(got[edge] - expected) <= 2e-7, (edge, got)
    assert got["below"] == ["FF"] and got["above"] == ["LL"]
    ana = th.analytic_slide_tilt(p, face=k)
    assert ana["valid"] and ana["theta_m"] == pytest.approx(expected, rel=1e-15)


def test_the_product_closed_forms_are_these():
    """thresholds.analytic_* (what the MuJoCo measurements report as ``analytic``) agree with
    the forms written here."""
    for name, k in FACES:
        shape = SHAPES[name]
        for corner in "AB":
            for theta_m in TILTS:
                assert th.analytic_tip_threshold(shape, face=k, corner=corner, theta_m=theta_m) == \
                    pytest.approx(tip_closed_form(shape, k, corner, theta_m), rel=1e-13), (name, k)


# ------------------------------------------------------------------------------ MuJoCo
@pytest.fixture(scope="module")
def mujoco():
    return pytest.importorskip("mujoco", reason="mujoco is not installed (extra 'validation')")


@pytest.mark.parametrize("name", list(SHAPES))
def test_mujoco_block_is_the_polygon(mujoco, name):
    """The MuJoCo block is built from the polygon: a sphere at every vertex, the shape's mass
    and inertia, its outline a box (the rectangles) or a mesh of its vertices."""
    shape = SHAPES[name]
    settings = mm.MujocoSettings()
    model = mm.build_model(mm.SystemParams(shape=shape), settings)
    spheres = [model.geom(f"corner_{c}") for c in mm.corner_names(shape)]
    assert len(spheres) == shape.n_faces
    for g, (x, y) in zip(spheres, shape.vertices, strict=True):
        assert g.type[0] == mujoco.mjtGeom.mjGEOM_SPHERE and g.size[0] == settings.corner_radius
        assert np.allclose(g.pos[:2], [x, y + settings.corner_radius], rtol=0, atol=1e-10)
    body = model.body("block")
    assert body.mass[0] == pytest.approx(shape.mass, rel=1e-11)
    assert np.allclose(body.inertia, shape.inertia, rtol=1e-11, atol=0)
    kind = model.geom("block_box").type[0]
    if name in ("rectangle", "bar"):
        assert kind == mujoco.mjtGeom.mjGEOM_BOX
    else:
        assert kind == mujoco.mjtGeom.mjGEOM_MESH
        mesh = model.mesh("block_mesh")
        assert mesh.vertnum[0] == 2 * shape.n_faces


@pytest.mark.parametrize("name,k", FACES, ids=[f"{n}-{k}" for n, k in FACES])
def test_mujoco_block_rests_on_any_face(mujoco, name, k):
    """Placed on face k (level palm at rest) the block stays there: its two corners on the
    palm holding the weight by the lever rule N_A = d_B m g / (d_A + d_B), FF throughout."""
    shape = SHAPES[name]
    p = mm.SystemParams(shape=shape)
    z0 = mm.flat_rest_z(p, face=k)
    r = mm.PalmBlockSim(p).run(z0, [0.0, 0.0, 0.0], 0.02, sample_dt=2e-3, settle=0.005, face=k)
    d_a, d_b, _ = face_terms(shape, k)
    weight = shape.mass * G
    n_a, n_b = r.corners["A"].normal_force[-1], r.corners["B"].normal_force[-1]
    assert set(r.combination) == {"FF"} and set(r.faces.tolist()) == {k}
    assert abs(r.corners["A"].gap[-1]) < 1e-7 and abs(r.corners["B"].gap[-1]) < 1e-7
    assert abs(r.z[-1, Y_O] - z0[Y_O]) < 1e-7 and abs(r.z[-1, TH_O] - z0[TH_O]) < 1e-5
    assert n_a + n_b == pytest.approx(weight, rel=1e-3)
    assert n_a == pytest.approx(d_b * weight / (d_a + d_b), rel=1e-2)


#: the built-in face measured in the quick tier (a face other than 0 of a shape that is not a
#: rectangle, ~10 s); the others are marked slow
_QUICK = {("hexagon", 2)}
_BUILTIN_FACES = [pytest.param(n, k, id=f"{n}-{k}", marks=() if (n, k) in _QUICK else pytest.mark.slow)
                  for n, k in FACES if n != "scalene"]


@pytest.mark.parametrize("name,k", _BUILTIN_FACES)
def test_mujoco_tip_and_slide_on_every_face(mujoco, name, k):
    """MuJoCo's tip (level palm, about A) and slide (palm at rest, tilted) onsets on face k
    within 2 % of the closed forms, with the combinations either side: FF below, FN (corner B
    lifting, the block turning counterclockwise on the face it started on) / LL above."""
    shape = SHAPES[name]
    tip = th.mujoco_tip_threshold(mm.SystemParams(shape=shape, mu=tip_mu(shape, k, "A")), face=k,
                                  lift=1e-6)
    expected = tip_closed_form(shape, k, "A", 0.0)
    assert abs(tip.mujoco - expected) <= 0.02 * expected, (tip.mujoco, expected)
    assert (tip.combination_below, tip.combination_above) == ("FF", "FN")
    assert tip.details["lifted_corner"] == "B" and tip.details["theta_o_sign_above"] > 0
    assert tip.details["faces_above"] == [k]

    mu = slide_mu(shape, k)
    slide = th.mujoco_slide_tilt(mm.SystemParams(shape=shape, mu=mu), face=k)
    assert abs(slide.mujoco - math.atan(mu)) <= 0.02 * math.atan(mu), (slide.mujoco, math.atan(mu))
    assert abs(math.tan(slide.mujoco) - mu) <= 0.02 * mu
    assert (slide.combination_below, slide.combination_above) == ("FF", "LL")


@pytest.mark.slow
@pytest.mark.parametrize("name", list(SHAPES))
def test_mujoco_tips_about_b_on_a_tilted_palm(mujoco, name):
    """Face 1 of every shape (the scalene triangle's d_B != d_A included) on a palm tilted
    0.2 rad, accelerated backwards: it tips clockwise about B (NF) within 2 % of
    -g (d_B cos θ_m / h + sin θ_m)."""
    shape = SHAPES[name]
    p = mm.SystemParams(shape=shape, mu=tip_mu(shape, 1, "B"))
    tip = th.mujoco_tip_threshold(p, face=1, corner="B", theta_m=0.2, lift=1e-6)
    expected = tip_closed_form(shape, 1, "B", 0.2)
    assert abs(tip.mujoco - expected) <= 0.02 * abs(expected), (tip.mujoco, expected)
    assert (tip.combination_below, tip.combination_above) == ("FF", "NF")
    assert tip.details["lifted_corner"] == "A" and tip.details["theta_o_sign_above"] < 0
