"""The object as a shape (model.shape): a rectangle written through the shape type only drives
the model, and its tip-over threshold is the closed form; the rectangle's invariants; the
general polygon's formulas agree with the rectangle's closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nonprehensile.errors import InputError
from nonprehensile.model import Params, active_combinations, flat_rest_state, make_state
from nonprehensile.model.layout import (
    FACE_SIZE,
    FC_AX,
    FC_BY,
    FC_EXT_CCW,
    FC_EXT_CW,
    FC_HEIGHT,
    FC_REST,
    P_SHAPE,
    SH_FACES,
    SH_N,
    SH_REACH,
)
from nonprehensile.model.shape import ConvexPolygon, Rectangle

# a block 0.01 m wide and 0.04 m tall standing on its narrow face, and the same block lying on
# its long face: half-sizes l (along the palm at θ_o = 0) and w (normal to it)
L, W, M = 0.005, 0.02, 0.05


def _threshold(p: Params, z: np.ndarray, face: int, sign: float) -> float:
    """The smallest palm acceleration along ±x (sign) at which FF stops being the active
    combination, by bisection on the model's consistency test."""
    lo, hi = 0.0, 100.0
    assert active_combinations(p, z, (sign * lo, 0.0, 0.0), face) == ["FF"]
    assert active_combinations(p, z, (sign * hi, 0.0, 0.0), face) != ["FF"]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if active_combinations(p, z, (sign * mid, 0.0, 0.0), face) == ["FF"]:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def test_tip_over_threshold_of_a_shape_written_here_is_g_l_over_w():
    p = Params().with_shape(Rectangle(L, W, M))
    assert p.shape == Rectangle(L, W, M)
    a_tip = p.g * L / W  # 0.958 m/s²: below μ g, so it tips before it could slide
    assert a_tip < p.mu * p.g
    z = flat_rest_state(p)
    assert _threshold(p, z, 0, +1.0) == pytest.approx(a_tip, rel=1e-6)  # to the consistency test's tolerance
    assert _threshold(p, z, 0, -1.0) == pytest.approx(a_tip, rel=1e-6)  # to the consistency test's tolerance
    # beyond it the block rolls counterclockwise about A (FN), or clockwise about B (NF)
    assert active_combinations(p, z, (1.01 * a_tip, 0.0, 0.0)) == ["FN"]
    assert active_combinations(p, z, (-1.01 * a_tip, 0.0, 0.0)) == ["NF"]


def test_tip_over_threshold_on_another_face_follows_the_shape():
    # the flat block (w < l) turned onto its short side, face 1: it stands w wide and l tall
    p = Params().with_shape(Rectangle(W, L, M))
    s = p.shape
    z = make_state((0.0, p.w_m + s.rest_height(1), s.rest_angle(1)), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                   (0.0, 0.0, 0.0))
    assert active_combinations(p, z, (0.0, 0.0, 0.0), 1) == ["FF"]
    assert _threshold(p, z, 1, +1.0) == pytest.approx(p.g * L / W, rel=1e-6)


def test_rectangle_invariants():
    r = Rectangle(0.02, 0.005, M)
    hl, w = 0.02, 0.005
    assert r.n_faces == 4
    v = r.vertices
    assert v.tolist() == [[-hl, -w], [hl, -w], [hl, w], [-hl, w]]
    # counterclockwise: positive area by the shoelace sum
    area = 0.5 * float(np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]))
    assert area == pytest.approx(4 * hl * w)
    # faces in landing order: face k rests at θ_o = k π/2, its corners A (left) and B (right)
    expected = {0: ([-hl, -w], [hl, -w]), 1: ([-hl, w], [-hl, -w]), 2: ([hl, w], [-hl, w]), 3: ([hl, -w], [hl, w])}
    for k, (a, b) in expected.items():
        assert r.face_corners(k).tolist() == [a, b]
        assert r.face_corners(k + 4).tolist() == [a, b] == r.face_corners(k - 8).tolist()
        n = r.normals()[k]
        assert math.hypot(*n) == pytest.approx(1.0)
        # outward: the COM is behind the face, at its rest height
        assert float(np.dot(n, a)) == pytest.approx(r.rest_height(k))
        assert float(np.dot(n, b)) == pytest.approx(r.rest_height(k))
        # turned to its rest angle the face is the bottom one, normal straight down
        c, s = math.cos(r.rest_angle(k)), math.sin(r.rest_angle(k))
        assert np.allclose([c * n[0] - s * n[1], s * n[0] + c * n[1]], [0.0, -1.0], atol=1e-15)
        assert r.exterior_angle(k, 1) == r.exterior_angle(k, -1) == 0.5 * math.pi
    assert [r.rest_height(k) for k in range(4)] == [w, hl, w, hl]
    assert [r.rest_angle(k) for k in range(-5, 6)] == [k * 0.5 * math.pi for k in range(-5, 6)]
    assert r.inertia == pytest.approx(M * (hl * hl + w * w) / 3.0, rel=1e-15)
    assert r.reach == hl + w


def test_face_index_from_angle():
    r = Rectangle(0.02, 0.005, M)
    cases = {0.0: 0, 0.3: 0, 0.78: 0, 0.79: 1, 1.4: 1, math.pi: 2, -0.9: -1, -2.0: -1, -2.4: -2, 7.0: 4}
    for th, k in cases.items():
        assert r.face_index(th) == k, th
        assert ConvexPolygon.face_index(r, th) == k, th  # the general rule: the nearest rest angle


def test_the_general_polygon_formulas_give_the_rectangle():
    r = Rectangle(0.02, 0.005, M)
    g = ConvexPolygon(r.vertices, M)  # no inertia given: a uniform polygon's
    assert g.inertia == pytest.approx(r.inertia, rel=1e-12)
    assert [g.rest_angle(k) for k in range(-4, 8)] == [r.rest_angle(k) for k in range(-4, 8)]
    assert [g.rest_height(k) for k in range(4)] == [r.rest_height(k) for k in range(4)]
    assert np.array_equal(g.packed(), r.packed())
    for th in np.linspace(-7.0, 7.0, 2001):
        assert g.face_index(th) == r.face_index(th)


def test_a_triangle_through_the_general_rules():
    # an equilateral triangle of side 2a, face 0 along +x: its faces land 120° apart
    a = 0.01
    h = a / math.sqrt(3.0)  # the centroid's height above a side
    t = ConvexPolygon([[-a, -h], [a, -h], [0.0, 2.0 * h]], M)
    assert t.n_faces == 3
    assert [t.rest_height(k) for k in range(3)] == pytest.approx([h] * 3)
    assert [t.rest_angle(k) for k in range(4)] == pytest.approx([0.0, 2 * math.pi / 3, 4 * math.pi / 3, 2 * math.pi])
    assert t.exterior_angle(0, 1) == pytest.approx(2 * math.pi / 3)
    assert t.inertia == pytest.approx(M * (2 * a) ** 2 / 12.0)  # a uniform equilateral triangle: m s²/12
    # rolling counterclockwise about face 0's corner A lands face 1, whose corner B is that A
    assert t.face_corners(1)[1].tolist() == t.face_corners(0)[0].tolist()
    assert t.face_index(1.0) == 0 and t.face_index(1.1) == 1 and t.face_index(-1.1) == -1


def test_packed_layout_read_by_the_kernels():
    p = Params()
    s = p.shape
    pk = np.array(p.packed)
    block = pk[P_SHAPE:]
    assert np.array_equal(block, s.packed())
    assert block[SH_N] == 4 and block[SH_REACH] == p.l_o + p.w_o
    for k in range(4):
        b = SH_FACES + k * FACE_SIZE
        assert block[b + FC_AX] == s.face_corners(k)[0][0] and block[b + FC_BY] == s.face_corners(k)[1][1]
        assert block[b + FC_HEIGHT] == s.rest_height(k) and block[b + FC_REST] == s.rest_angle(k)
        assert block[b + FC_EXT_CCW] == block[b + FC_EXT_CW] == 0.5 * math.pi
    assert not s.packed().flags.writeable


@pytest.mark.parametrize("vertices, field", [
    ([[0.0, 0.0], [1.0, 0.0]], "vertices"),                                    # two points
    ([[-1.0, -1.0], [-1.0, 1.0], [1.0, 1.0], [1.0, -1.0]], "vertices"),        # clockwise
    ([[1.0, 1.0], [2.0, 1.0], [2.0, 2.0], [1.0, 2.0]], "vertices"),            # COM outside
    ([[-1.0, -1.0], [1.0, -0.5], [1.0, 1.0], [-1.0, 1.0]], "vertices"),        # face 0 not along +x
])
def test_bad_polygons_are_input_errors_naming_the_field(vertices, field):
    with pytest.raises(InputError, match=f"^{field}: "):
        ConvexPolygon(vertices, M)


def test_bad_rectangle_and_params_shape():
    with pytest.raises(InputError, match="^w: must be > 0"):
        Rectangle(0.01, -0.01, M)
    with pytest.raises(InputError, match="^mass: must be > 0"):
        Rectangle(0.01, 0.01, 0.0)
    with pytest.raises(InputError, match="^shape: expected a ConvexPolygon"):
        Params().with_shape("triangle")
    with pytest.raises(ValueError, match="^polygon: the object .* must fit the palm"):
        Params().with_shape(ConvexPolygon([[-1.0, -1.0], [1.0, -1.0], [0.0, 1.0]], M))
