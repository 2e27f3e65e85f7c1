"""Objects as any convex polygon (issue 20, item 1): exact mass properties of an outline in any
frame (ConvexPolygon.uniform), the built-in shapes, Params holding a polygon, and the
simulator rolling a hexagon over its faces, rocking triangles to rest and turning a flung
polygon onto the face that lands (its lowest corner watched in the air)."""

from __future__ import annotations

import math
import pickle
import re

import numpy as np
import pytest

from nonprehensile.errors import InputError
from nonprehensile.hybrid import PiecewiseConstantInput
from nonprehensile.model import Params, corner_state, guards, make_state, relative_kinetic_energy
from nonprehensile.model.modes import constraint_residuals
from nonprehensile.model.shape import BUILTIN_SHAPES, ConvexPolygon, Rectangle, builtin_shape
from nonprehensile.model.simulator import _faces, simulate

M = 0.075


def _moved(v, angle=0.7, offset=(0.31, -0.12)):
    """The outline ``v`` turned by ``angle`` and shifted: a frame that is not the body's."""
    c, s = math.cos(angle), math.sin(angle)
    return np.asarray(v, float) @ np.array([[c, s], [-s, c]]) + np.asarray(offset)


def _check(v_in, centroid, inertia):
    """uniform(v_in) is v_in moved rigidly so that ``centroid`` is the origin, face 0 along +x,
    with the uniform ``inertia``: to 1e-12 (relative to the outline's size)."""
    shape = ConvexPolygon.uniform(v_in, M)
    v = shape.vertices
    size = float(np.ptp(np.asarray(v_in), axis=0).max())
    # a rigid motion taking the closed-form centroid to the origin: distances kept
    np.testing.assert_allclose(np.hypot(v[:, 0], v[:, 1]),
                               np.hypot(*(np.asarray(v_in) - centroid).T), rtol=0, atol=1e-12 * size)
    np.testing.assert_allclose(np.linalg.norm(np.roll(v, -1, 0) - v, axis=1),
                               np.linalg.norm(np.roll(v_in, -1, 0) - v_in, axis=1), rtol=0, atol=1e-12 * size)
    assert v[0, 1] == v[1, 1] and v[1, 0] > v[0, 0]                  # face 0 along +x, exactly
    assert shape.inertia == pytest.approx(inertia, rel=1e-12, abs=0)
    assert shape.mass == M and shape.n_faces == len(v_in)
    return shape


def test_right_triangle():
    a, b = 0.06, 0.03                                # legs along x and y from the right angle
    v = np.array([[0.0, 0.0], [a, 0.0], [0.0, b]])
    s = _check(v, np.array([a / 3, b / 3]), M * (a * a + b * b) / 18.0)
    np.testing.assert_allclose(s.vertices, v - [a / 3, b / 3], rtol=0, atol=1e-15)  # no turn needed
    _check(_moved(v), _moved([[a / 3, b / 3]])[0], M * (a * a + b * b) / 18.0)


def test_equilateral_triangle():
    side = 0.05
    v = np.array([[0.0, 0.0], [side, 0.0], [0.5 * side, 0.5 * math.sqrt(3.0) * side]])
    c = np.array([0.5 * side, side / (2.0 * math.sqrt(3.0))])
    _check(v, c, M * side * side / 12.0)
    _check(_moved(v, 2.0), _moved([c], 2.0)[0], M * side * side / 12.0)


@pytest.mark.parametrize("n", [5, 6])
def test_regular_polygon(n):
    # circumradius R: I = m R^2 (1 + 2 cos^2(pi/n)) / 6 (the n isosceles triangles from the
    # centre, each of apex 2 pi / n; n = 3 gives m s^2 / 12, n = 4 m s^2 / 6, n = 6 5 m R^2 / 12)
    r, centre = 0.03, np.array([0.2, 0.1])
    ang = 0.4 + 2.0 * math.pi * np.arange(n) / n     # face 0 not along +x: uniform turns it
    v = centre + r * np.column_stack([np.cos(ang), np.sin(ang)])
    i_closed = M * r * r * (1.0 + 2.0 * math.cos(math.pi / n) ** 2) / 6.0
    if n == 6:
        assert i_closed == pytest.approx(5.0 / 12.0 * M * r * r, rel=1e-15)
    s = _check(v, centre, i_closed)
    assert all(h == pytest.approx(r * math.cos(math.pi / n), rel=1e-12) for h in
               (s.rest_height(k) for k in range(n)))
    assert all(s.exterior_angle(k, 1) == pytest.approx(2.0 * math.pi / n, rel=1e-12) for k in range(n))


def test_rectangle_outline_is_the_rectangle():
    l, w = 0.0255, 0.0225  # noqa: E741
    v = np.array([[0.0, 0.0], [2 * l, 0.0], [2 * l, 2 * w], [0.0, 2 * w]])
    _check(v, np.array([l, w]), M * ((2 * l) ** 2 + (2 * w) ** 2) / 12.0)
    _check(_moved(v, -1.1), _moved([[l, w]], -1.1)[0], M * ((2 * l) ** 2 + (2 * w) ** 2) / 12.0)
    s = ConvexPolygon.uniform(v, M)
    np.testing.assert_allclose(s.vertices, Rectangle(l, w, M).vertices, rtol=0, atol=1e-15)


@pytest.mark.parametrize("vertices, words", [
    ([[0, 0], [0, 1], [1, 0]], "clockwise"),
    ([[0, 0], [2, 0], [1, 0.5], [2, 2], [0, 2]], "not strictly convex"),   # a reflex corner
    ([[0, 0], [1, 0], [2, 0], [1, 1]], "not strictly convex"),             # three in a line
    ([[0, 0], [1, 0]], "at least 3"),
    ([[0, 0], [1, 0], [math.nan, 1]], "finite"),
    ([[0, 0], [1, 1], [2, 2]], "zero area"),
    ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], "pairs"),
])
def test_bad_outlines_are_refused_with_one_line(vertices, words):
    with pytest.raises(InputError) as err:
        ConvexPolygon.uniform(vertices, M)
    msg = str(err.value)
    assert msg.startswith("vertices: ") and words in msg and "\n" not in msg


def test_bad_mass_is_refused():
    with pytest.raises(InputError, match=r"^mass: "):
        ConvexPolygon.uniform([[0, 0], [1, 0], [0, 1]], -1.0)


@pytest.mark.parametrize("name", BUILTIN_SHAPES)
def test_builtin_shapes_fit_the_default_palm(name):
    s = builtin_shape(name)
    p = Params(polygon={"name": name})
    assert p.shape == s and p.m == M and p.I_o == s.inertia
    assert float(np.ptp(s.vertices[:, 0])) < 2 * p.l_m and p.l_o < p.l_m
    assert (p.l_o, p.w_o) == (float(abs(s.vertices[:, 0]).max()), float(abs(s.vertices[:, 1]).max()))
    assert s.n_faces == {"triangle": 3, "pentagon": 5, "hexagon": 6}.get(name, 4)
    assert _faces(p) == range(-s.n_faces, s.n_faces + 1)
    if name in ("triangle", "pentagon", "hexagon"):            # the default block's area
        x, y = s.vertices.T
        assert 0.5 * float((x * np.roll(y, -1) - np.roll(x, -1) * y).sum()) == pytest.approx(0.051 * 0.045, rel=1e-12)


def test_the_builtin_rectangle_is_the_default_block():
    assert builtin_shape("rectangle") == Params().shape
    assert Params(polygon={"name": "rectangle"}).shape == Params().shape
    assert Params().packed == Params.from_mapping(Params().to_dict()).packed
    assert "polygon" not in Params().to_dict()
    assert _faces(Params()) == range(-4, 5)


def test_params_round_trip_a_polygon():
    outline = _moved([[0.0, 0.0], [0.05, 0.0], [0.06, 0.03], [0.01, 0.04]], 0.3)
    for p in (Params(polygon={"name": "hexagon", "size": 0.05}, mu=0.8),
              Params(polygon={"vertices": outline.tolist()}, m=0.1),
              Params().with_shape(builtin_shape("pentagon", 0.05)),
              Params(polygon={"name": "triangle"}, I_o=3e-5)):
        q = Params.from_mapping(p.to_dict())
        assert q == p and q.shape == p.shape and q.packed == p.packed and hash(q) == hash(p)
        assert pickle.loads(pickle.dumps(p)) == p
        assert Params(**p.model_dump()) == p
    assert Params(polygon={"name": "triangle"}, I_o=3e-5).shape.inertia == 3e-5
    t = builtin_shape("triangle", 0.05)
    assert Params().with_shape(t).shape == t and Params().with_shape(t).m == 0.05


def test_params_polygon_is_read_only(tmp_path):
    import json

    import yaml

    outline = [[0.0, 0.0], [0.05, 0.0], [0.06, 0.03], [0.01, 0.04]]
    given = {"vertices": [list(v) for v in outline]}
    p = Params(polygon=given, m=0.1)
    shape, packed = p.shape, p.packed
    given["vertices"][0][0] = 0.02                      # the caller's dict is not Params' own
    assert p.shape == shape and p.packed == packed and p == Params(polygon={"vertices": outline}, m=0.1)
    with pytest.raises(TypeError):
        p.polygon["vertices"] = [[0, 0], [1, 0], [0, 1]]  # type: ignore[index]
    with pytest.raises(TypeError):
        p.polygon["vertices"][0][0] = 1.0
    with pytest.raises(AttributeError):
        p.polygon._items = ()
    with pytest.raises(ValueError):
        p.polygon = {"name": "hexagon"}  # type: ignore[misc]
    assert p.polygon == {"vertices": outline} and hash(p.polygon) == hash(Params(polygon={"vertices": outline}).polygon)
    # the file forms are plain copies, and round-trip
    for plain in (p.to_dict()["polygon"], p.model_dump()["polygon"]):
        assert type(plain) is dict and plain == {"vertices": outline} and type(plain["vertices"][0]) is list
        plain["vertices"][0][0] = 0.02
        assert p.shape == shape
    assert Params.from_mapping(json.loads(json.dumps(p.to_dict()))) == p
    assert Params.model_validate_json(p.model_dump_json()) == p
    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(p.to_dict()))
    assert Params.from_yaml(path) == p and Params.from_yaml(path).shape == shape


@pytest.mark.parametrize("data, start", [
    ({"polygon": {"name": "bar", "size": 0.25}}, "polygon: the object"),
    ({"polygon": {"name": "hexagon"}, "l_m": 0.02}, "polygon: the object"),
    ({"polygon": {"name": "hexagon"}, "l_o": 0.01}, "l_o: set by polygon"),
    ({"polygon": {"name": "circle"}}, "polygon.name: unknown"),
    ({"polygon": {"vertices": [[0, 0], [0, 1], [1, 0]]}}, "polygon.vertices: the corners run clockwise"),
    ({"polygon": {"vertices": [[0, 0], [1, 0]], "name": "hexagon"}}, "polygon: give exactly one"),
    ({"polygon": {"name": "hexagon", "size": "big"}}, "polygon.size: "),
    ({"polygon": {"vertices": [[0, 0], [1, 0], [0, 1]], "size": 1}}, "polygon.size: only"),
    ({"polygon": {"colour": "red"}}, "polygon.colour: unknown"),
    ({"polygon": [1, 2]}, "polygon: expected a mapping"),
])
def test_bad_polygons_in_params_are_one_line(data, start):
    with pytest.raises(ValueError) as err:
        Params.from_mapping(data)
    assert str(err.value).startswith(start) and "\n" not in str(err.value), str(err.value)


# ------------------------------------------------------------------ simulation

_ZERO = PiecewiseConstantInput([0.0], np.zeros((1, 3)))


def _on_corner_a(p, theta, omega):
    """The object on a level palm at rest, tilted by ``theta`` on face 0's corner A, turning
    about A at ``omega`` (A's velocity zero)."""
    a = p.shape.face_corners(0)[0]
    c, s = math.cos(theta), math.sin(theta)
    r = -np.array([[c, -s], [s, c]]) @ a                 # from A (at (0, w_m)) to the COM
    return make_state((r[0], p.w_m + r[1], theta), (-omega * r[1], omega * r[0], omega), (0, 0, 0), (0, 0, 0))


def _check_events(p, traj):
    for e in traj.events:
        ks = np.flatnonzero(traj.t == e.t)
        pre, post = ks[0], ks[-1]
        face = int(traj.faces[pre])
        g = {gg.name: gg for gg in guards(p, e.source, face=face)}[e.guard]
        assert abs(g.function(traj.z[pre], traj.u[pre])) <= 1e-9, e                 # on the guard
        if e.impact:
            assert relative_kinetic_energy(p, traj.z[post]) <= relative_kinetic_energy(p, traj.z[pre]) + 1e-15
        res = constraint_residuals(p, traj.z[post], traj.combinations[post], int(traj.faces[post]))
        assert max([abs(v) for v in res.values()] or [0.0]) <= 1e-12, (e, res)


def _at_rest_on(p, traj, face):
    assert traj.termination.name == "END_TIME" and traj.final_combination == "FF"
    z = traj.final_state
    cs = corner_state(p, z, face)
    assert abs(cs["gap_A"]) <= 1e-9 and abs(cs["gap_B"]) <= 1e-9
    assert np.abs(z[3:6]).max() <= 1e-9
    assert z[2] == pytest.approx(p.shape.rest_angle(face), abs=1e-9)
    k = int(np.flatnonzero(np.array(traj.combinations) != "FF")[-1]) + 1      # after the last impact
    assert np.abs(traj.z[k:, 3:6]).max() <= 1e-9
    assert np.all(traj.faces[k:] == face)


def test_a_hexagon_rolls_over_two_faces_and_comes_to_rest():
    # 8 rad/s about A from a 0.3 rad tilt: each landing (plastic) keeps 0.419 of the energy
    # ((I + m R^2 cos 60°)^2 / ((I + m R^2) I_A)); enough to roll over face 1, not face 2
    p = Params(polygon={"name": "hexagon"})
    traj = simulate(p, _on_corner_a(p, 0.3, 8.0), _ZERO, 3.0)
    rolls = [e for e in traj.events if e.guard == "roll_over_A"]
    assert len(rolls) == 2 and [e.impact for e in rolls] == [True, True]
    landed = [int(traj.faces[np.flatnonzero(traj.t == e.t)[-1]]) for e in rolls]
    assert landed == [1, 2]
    for e, face in zip(rolls, landed):
        pre = np.flatnonzero(traj.t == e.t)[0]
        assert traj.z[pre, 2] == pytest.approx(p.shape.rest_angle(face), abs=1e-9) == face * math.pi / 3
        ratio = relative_kinetic_energy(p, traj.z[np.flatnonzero(traj.t == e.t)[-1]]) \
            / relative_kinetic_energy(p, traj.z[pre])
        r2, i = p.shape.vertices[0] @ p.shape.vertices[0], p.I_o
        assert ratio == pytest.approx((i + M * r2 * 0.5) ** 2 / ((i + M * r2) ** 2), rel=1e-6)
    _check_events(p, traj)
    assert traj.faces[0] == 0 and set(traj.faces.tolist()) == {0, 1, 2}
    _at_rest_on(p, traj, 2)


def _thd_jumps(traj):
    """``(event, theta_o rate before, after)`` of each impact."""
    out = []
    for e in traj.events:
        if e.impact:
            pre, post = np.flatnonzero(traj.t == e.t)[[0, -1]]
            out.append((e, traj.z[pre, 5], traj.z[post, 5]))
    return out


def test_a_hexagon_tipped_by_the_palm_rolls_over_two_faces_and_comes_to_rest():
    # Pushed at 4 m/s^2 (above the tipping threshold g x / h = g tan 30° = 2.21 m/s^2 of a
    # hexagon on a face) for 0.15 s, then the palm coasts: the hexagon tips about A at once and
    # rolls over two faces, then rocks on face 2 to rest.
    p = Params(polygon={"name": "hexagon"})
    assert 4.0 > p.g * math.tan(math.pi / 6)
    u = PiecewiseConstantInput([0.0, 0.15], [[4.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    traj = simulate(p, make_state((0.0, p.w_m + p.shape.rest_height(0), 0.0)), u, 3.0)
    assert traj.combinations[0] == "FN"
    rolls = [e for e in traj.events if e.guard == "roll_over_A"]
    assert [(e.source, e.target) for e in rolls] == [("FN", "FN")] * 2
    for e, face in zip(rolls, (1, 2)):
        pre, post = np.flatnonzero(traj.t == e.t)[[0, -1]]
        assert (traj.faces[pre], traj.faces[post]) == (face - 1, face)
        assert traj.z[pre, 2] == pytest.approx(face * math.pi / 3, abs=1e-9)
    assert np.all(np.diff(traj.faces) >= 0) and traj.faces[-1] == 2
    # every impact (after the push) is a pivot onto the next corner, sticking: angular
    # momentum about it is kept, (I + m r_old . r_new) w- = (I + m R^2) w+, r_old . r_new = R^2 / 2
    # (a roll-over and each rock alike), until the last puts it down at rest
    r2 = float(p.shape.vertices[0] @ p.shape.vertices[0])
    ratio = (p.I_o + M * r2 / 2) / (p.I_o + M * r2)
    assert ratio == pytest.approx(11 / 17, rel=1e-12)
    jumps = _thd_jumps(traj)
    assert len(jumps) >= 4 and all(e.t > 0.15 for e, _, _ in jumps)
    for e, before, after in jumps[:-1]:
        assert after == pytest.approx(ratio * before, rel=1e-6), e
    assert jumps[-1][0].target == "FF" and jumps[-1][2] == 0.0
    _check_events(p, traj)
    _at_rest_on(p, traj, 2)


def test_a_triangle_rocked_to_rest_stays_at_rest_for_10_s():
    p = Params(polygon={"name": "triangle"})
    traj = simulate(p, _on_corner_a(p, 0.3, 0.0), _ZERO, 10.0)
    # B lands: for an equilateral triangle the plastic impact's angular momentum about B,
    # (I + m r_A . r_B) w = (1/4 - 1/2) m R^2 w, turns the other way, so it sticks flat at once
    assert [(e.source, e.target, e.guard) for e in traj.events] == [("FN", "FF", "impact_B")]
    assert set(traj.faces.tolist()) == {0}
    _check_events(p, traj)
    _at_rest_on(p, traj, 0)


@pytest.mark.parametrize("fast", [True, False], ids=["compiled", "reference"])
def test_a_tall_triangle_rocks_to_rest_and_stays_at_rest_for_10_s(fast):
    # An isosceles triangle of base 2 l and height H = 4 l rocks: landing on the other corner
    # keeps the angular momentum about it, w+ / w- = (I + m r_A . r_B) / (I + m r_B^2)
    # = (3 H^2 - 15 l^2) / (21 l^2 + 3 H^2) = 33 / 69 > 0 (I = m (3 l^2 + H^2) / 18,
    # r_A . r_B = H^2 / 9 - l^2); an equilateral one (H = sqrt(3) l) does not, above.
    l, H = 0.015, 0.06  # noqa: E741
    p = Params(polygon={"vertices": [[-l, 0.0], [l, 0.0], [0.0, H]]})
    assert p.I_o == pytest.approx(M * (3 * l * l + H * H) / 18, rel=1e-12)
    traj = simulate(p, _on_corner_a(p, 0.3, 0.0), _ZERO, 10.0, fast=fast)
    jumps = _thd_jumps(traj)
    assert len(jumps) >= 3
    assert [e.guard for e, _, _ in jumps] == [("impact_B", "impact_A")[k % 2] for k in range(len(jumps))]
    for e, before, after in jumps[:-1]:
        assert after == pytest.approx(before * 33 / 69, rel=1e-6), e
    assert jumps[-1][0].target == "FF" and jumps[-1][2] == 0.0
    assert set(traj.faces.tolist()) == {0}
    _check_events(p, traj)
    _at_rest_on(p, traj, 0)
    assert traj.t[-1] - jumps[-1][0].t > 9.0                     # at rest for over 9 s


def _heights(p, z):
    """Every vertex's height above the palm surface at ``z`` (from the outline, in M)."""
    c, s = math.cos(z[2]), math.sin(z[2])
    return z[1] + (np.array([[c, -s], [s, c]]) @ p.shape.vertices.T)[1] - p.w_m


def _check_faces_follow_the_turn(p, traj):
    """At every sample no vertex is below the palm and the sample's face has the lowest vertex
    among its corners A and B (the corners the guards watch); every turn in flight is a jump
    NN -> NN to the neighbouring face at its rest angle, with no impulse."""
    for z, face in zip(traj.z, traj.faces):
        h = _heights(p, z)
        assert h.min() >= -1e-9, (z, face, h)
        c, s = math.cos(z[2]), math.sin(z[2])
        role = z[1] + (np.array([[c, -s], [s, c]]) @ p.shape.face_corners(int(face)).T)[1] - p.w_m
        assert role.min() <= h.min() + 1e-12, (z, face, role, h)
    for e in traj.events:
        if e.kind != "turn" or e.note.endswith("the run ends"):
            continue
        pre, post = np.flatnonzero(traj.t == e.t)[[0, -1]]
        step = 1 if e.guard == "turn_over_A" else -1
        assert (e.source, e.target, e.impact) == ("NN", "NN", False)
        assert traj.faces[post] == traj.faces[pre] + step
        assert traj.z[pre, 2] == pytest.approx(p.shape.rest_angle(int(traj.faces[post])), abs=1e-9)
        np.testing.assert_array_equal(traj.z[post], traj.z[pre])


def _mirrored(z):
    """``z`` reflected in the palm normal through the palm's centre (x, theta and their rates
    change sign); the palm here is level and at rest."""
    z = np.array(z, dtype=float)
    z[[0, 2, 3, 5]] *= -1.0
    return z


_SWAP = str.maketrans("AB", "BA")


def test_a_hexagon_flung_off_its_corner_never_sinks_into_the_palm():
    # 12 rad/s about A: w^2 r > g, it leaves the palm at once (NN) and turns past 60° before landing
    p = Params(polygon={"name": "hexagon"})
    traj = simulate(p, _on_corner_a(p, 0.2, 12.0), _ZERO, 2.0)
    deepest = min(float(_heights(p, z).min()) for z in traj.z)
    assert deepest >= -1e-9, deepest                   # found: -0.0495 m (corner 4) at t = 0.2 s
    _check_faces_follow_the_turn(p, traj)
    # in the air it turns onto face 1, then lands on that face's corner A (the lowest vertex)
    first = [(e.source, e.target, e.guard) for e in traj.events[:2]]
    assert first == [("NN", "NN", "turn_over_A"), ("NN", "FN", "impact_A")]
    landing = np.flatnonzero(traj.t == traj.events[1].t)[0]
    assert traj.faces[landing] == 1 and np.argmin(_heights(p, traj.z[landing])) == 5  # face 1's A: vertex -1
    assert all(traj.combinations[k] == "NN" for k in range(1, landing))              # airborne until then
    _check_events(p, traj)
    _at_rest_on(p, traj, int(traj.faces[-1]))
    assert traj.faces[-1] >= 2


@pytest.mark.parametrize("name", ["triangle", "hexagon"])
def test_a_mirrored_fling_is_the_mirror_image(name):
    # a regular polygon is its own mirror image: flung clockwise off corner B, it turns and
    # lands as the counterclockwise fling reflected (faces -k, corners A <-> B, same times)
    p = Params(polygon={"name": name})
    z0 = _on_corner_a(p, 0.2, 12.0)
    ccw, cw = simulate(p, z0, _ZERO, 0.6), simulate(p, _mirrored(z0), _ZERO, 0.6)
    assert any(e.guard == "turn_over_B" for e in cw.events)
    assert [(_mirror_combination(e.source), _mirror_combination(e.target), _mirror_guard(e.guard))
            for e in ccw.events] == [(e.source, e.target, e.guard) for e in cw.events]
    np.testing.assert_allclose([e.t for e in cw.events], [e.t for e in ccw.events], rtol=0, atol=1e-9)
    np.testing.assert_array_equal(cw.faces[[0, -1]], -ccw.faces[[0, -1]])
    np.testing.assert_allclose(cw.final_state, _mirrored(ccw.final_state), rtol=0, atol=1e-9)
    for traj in (ccw, cw):
        _check_faces_follow_the_turn(p, traj)
        _check_events(p, traj)


def _mirror_combination(comb):
    """A combination seen in the mirror: the corners swap roles, sliding left is sliding right."""
    return comb[::-1].translate(str.maketrans("LR", "RL"))


def _mirror_guard(name):
    """A guard's (or change's) name seen in the mirror: corner A <-> B (AB stays), left <-> right."""
    name = re.sub(r"_(A|B)(?=_|\+|$)", lambda m: "_" + m.group(1).translate(_SWAP), name)
    return re.sub(r"left|right", lambda m: "right" if m.group(0) == "left" else "left", name)


@pytest.mark.parametrize("name", BUILTIN_SHAPES)
def test_a_flung_polygon_lands_on_the_vertex_that_meets_the_palm_first(name):
    # thrown up, spinning either way, from just clear of the palm (at rest): in the air for
    # 0.19 to 0.27 s, turning 2 to 4.5 rad (more than a face of every shape, less than a full turn)
    p = Params(polygon={"name": name})
    turned = 0
    for theta, v, omega in ((0.3, 0.3, 10.0), (-0.2, 0.3, -16.0), (0.1, 0.2, 12.0)):
        z0 = make_state((0.0, p.w_m + p.shape.reach + 0.005, theta), (0.0, v, omega), (0, 0, 0), (0, 0, 0))
        traj = simulate(p, z0, _ZERO, 0.6)
        assert traj.termination.name == "END_TIME"
        _check_faces_follow_the_turn(p, traj)
        _check_events(p, traj)
        turned += sum(e.kind == "turn" for e in traj.events)
        first_contact = next(e for e in traj.events if e.kind == "impact")
        k = np.flatnonzero(traj.t == first_contact.t)[0]
        h = _heights(p, traj.z[k])
        assert h.min() == pytest.approx(0.0, abs=1e-9)
    assert turned >= 3


def test_a_spin_past_a_full_turn_ends_the_run_and_says_so():
    # the run's faces are a full turn either way (-n .. n): turning further in the air ends it
    p = Params(polygon={"name": "hexagon"})
    z0 = _on_corner_a(p, 0.05, 0.0)
    z0[1] += 1e-4
    z0[4], z0[5] = 0.7, 30.0
    traj = simulate(p, z0, _ZERO, 0.5)
    assert traj.termination.name == "TERMINAL_EVENT"
    assert [e.guard for e in traj.events] == ["turn_over_A"] * 7 and traj.faces[-1] == 6
    assert traj.events[-1].note == "face 7 is beyond a full turn (faces -6..6): the run ends"
    _check_faces_follow_the_turn(p, traj)


def test_a_scenario_names_a_polygon():
    from nonprehensile.model.scenarios import Scenario

    def scenario(theta):
        return Scenario.model_validate({
            "name": "hexagon-rocks", "params": {"polygon": {"name": "hexagon"}},
            "initial": {"object": {"rest_on": "A", "theta": theta}},
            "inputs": {"times": [0.0], "values": [[0.0, 0.0, 0.0]]}, "duration": 1.0})

    sc = scenario(0.3)
    assert sc.model_params.shape == builtin_shape("hexagon")
    traj = simulate(sc.model_params, sc.initial_state(), sc.palm_input, sc.duration)
    _check_events(sc.model_params, traj)
    _at_rest_on(sc.model_params, traj, 0)
    with pytest.raises(ValueError, match=r"initial.object.theta: a tilt on corner A must be less than the exterior angle 1.0472"):
        scenario(1.2)


def test_the_hexagon_roll_compiled_matches_the_reference():
    p = Params(polygon={"name": "hexagon"})
    z0 = _on_corner_a(p, 0.3, 8.0)
    fast, ref = simulate(p, z0, _ZERO, 1.0, fast=True), simulate(p, z0, _ZERO, 1.0, fast=False)
    assert [(e.source, e.target, e.guard) for e in fast.events] == [(e.source, e.target, e.guard) for e in ref.events]
    assert max(abs(a.t - b.t) for a, b in zip(fast.events, ref.events)) <= 1e-9
    np.testing.assert_allclose(fast.final_state, ref.final_state, atol=1e-9, rtol=0)
    np.testing.assert_array_equal(fast.faces[[0, -1]], ref.faces[[0, -1]])
