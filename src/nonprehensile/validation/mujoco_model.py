"""Independent MuJoCo model of the planar palm–block system.

The plane of the air table is modelled as MuJoCo's x–y plane with gravity (0, -g, 0)
(g = in-plane gravity, 9.81·sin 23° by default).  Both bodies are constrained to the plane by
slide-x / slide-y / hinge-z joints, so ``qpos`` of each body is directly (x, y, θ) in W.

* Palm frame (default, ``MujocoSettings.frame="palm"``): MuJoCo's frame *is* M; the palm is
  static and the block receives gravity and the inertial forces of the moving frame
  (translation, Euler, centrifugal, Coriolis; torque -I_o θ̈_m) as generalized forces, with the
  palm's W state integrated from u(t).  Exact for a planar rigid body, and free of the contact
  chatter that MuJoCo shows for a heavy *rotating* palm body (docs/validation.md).
* World frame (``frame="world"``) — palm: a box of half-sizes (l_m, w_m) whose top face
  (y_M = w_m) is the contact surface.  It is driven *kinematically*: it has a huge mass and inertia, receives the feed-forward
  generalized force ``M_palm·u(t)`` (plus its own weight), and after every step its state is
  overwritten with the prescribed one (the profile integrated with the same semi-implicit Euler
  scheme MuJoCo uses for the block).  The pre-overwrite deviation is recorded as the tracking
  error; the reaction of the block on the palm changes its acceleration by ~|F|/M_palm ≈ 1e-5.
* Block: the object's shape (:mod:`nonprehensile.model.shape`, ``SystemParams.shape``): its
  mass and rotational inertia about the COM set explicitly (``inertial``), with contact points
  only at its vertices, modelled as small spheres of radius ``corner_radius`` (10 µm) whose
  lowest point along the palm normal is the geometric corner at the start's tilt
  (:meth:`PalmBlockSim.start` places them; the block flat on face 0 in the MJCF).  Point
  contacts at the corners are
  exactly what the analytic model assumes (box–box contact in a plane produces extra, noisy
  contact points and is not used).  The outline is kept as a visual geom without collisions: a
  box for an axis-aligned rectangle, else a prism mesh.
* Contacts: explicit corner–palm ``<pair>``s, ``cone="elliptic"``, ``impratio`` 100, condim 3,
  time step 1e-4 s, stiff ``solref``/``solimp`` and a friction ``solreffriction`` of 2 ms, stiff
  enough to hold a pivot near the cone edge and soft enough that a slide just above its onset
  reads as one (see :class:`MujocoSettings`).

Contact classification (per corner, per sample; thresholds in :class:`ClassifyThresholds`):
  * in contact  ⇔ the corner's normal force averaged over the sample interval (or the
                  instantaneous one, ``use_mean_force=False``) > ``normal_force_rel``·m·g (1e-3);
  * sliding     ⇔ in contact and the slip velocity at its contact point (the block's point at the
                  sphere's lowest point, relative to the palm surface, along x_M), averaged over
                  the sample interval (``use_mean_slip``), exceeds ``slip_speed`` (1e-3 m/s):
                  sign < 0 → "L", > 0 → "R";
  * otherwise   "F" when in contact, "N" when not.
Corners A and B are the corner pair (``shape.face_corners(face)``) of the face the block rests
on: at the start the given face or the one nearest the palm (``shape.face_index(θ_o)``), kept,
as in the model, while its contact lasts (a roll past the midway keeps its pivot as A), and
changed to the nearest one when none of its corners touches (a toss) or both of the nearest
one's do (a landing): :meth:`PalmBlockSim.track_face`.  The spheres are named by vertex,
``corner_A``, ``corner_B``, ... in the shape's vertex order (vertices 0 and 1 are face 0's A and
B).
"""

from __future__ import annotations

import math
import string
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

# the array layouts by name and the object's shape: only these are shared with the model, not
# its physics
from nonprehensile.model.layout import (
    BODY_DIM, BW_POS, BW_POSE, BW_TH, BW_THD, BW_TWIST, BW_VEL, INPUT_DIM, PALM, Q_O, QD_O,
    STATE_DIM, TH_M, TH_O, THD_M, THD_O, UTH, UX, UY, X_M, X_O, XD_M, XD_O, Y_M, Y_O, YD_M, YD_O,
)
from nonprehensile.model.shape import ConvexPolygon, Rectangle

try:  # MuJoCo is an optional dependency (extra "validation").
    import mujoco
except ImportError:  # pragma: no cover - exercised only without mujoco
    mujoco = None

G_INPLANE = 9.81 * np.sin(np.deg2rad(23.0))

COMBINATIONS = ("FF", "LL", "RR", "FN", "NF", "LN", "NL", "RN", "NR", "NN")


# --------------------------------------------------------------------------------------
# parameters and settings
# --------------------------------------------------------------------------------------
#: the fields that describe the object when no ``shape`` is given (a rectangle's)
_OBJECT_FIELDS = ("m", "l_o", "w_o", "I_o")
_FIELDS = ("m", "mu", "g", "l_o", "w_o", "l_m", "w_m", "I_o")


@dataclass(frozen=True)
class SystemParams:
    """Plain-float parameters (lengths in metres) and the object's shape.  Duck-type
    compatible with ``nonprehensile.model.Params``.

    Parameters
    ----------
    m, mu, g : float
        Block mass [kg], friction coefficient, in-plane gravity [m/s^2].
    l_o, w_o : float
        Half-sizes of a rectangular block [m], used only to build ``shape`` when none is given.
    l_m, w_m : float
        The palm's half-sizes [m]: its top face ``y_M = w_m`` is the contact surface.
    I_o : float, optional
        Inertia about the COM [kg m^2], used only with ``l_o``, ``w_o``; default the uniform
        rectangle's.
    shape : ConvexPolygon, optional
        The object (:mod:`nonprehensile.model.shape`); default ``Rectangle(l_o, w_o, m, I_o)``.
        When given it is the object: ``m`` and ``I_o`` become its mass and inertia, and
        ``l_o``, ``w_o`` its half-sizes if it is a :class:`Rectangle` (``nan`` otherwise).
    """

    m: float = 0.075
    mu: float = 1.5
    g: float = G_INPLANE
    l_o: float = 0.051 / 2
    w_o: float = 0.045 / 2
    l_m: float = 0.10
    w_m: float = 0.01
    I_o: float | None = None
    #: never None after construction (built from the fields when not given)
    shape: ConvexPolygon = None  # type: ignore[assignment]

    def __post_init__(self) -> None:
        # the fields are how callers have always passed sizes: they build the one shape, read
        # by everything below; a given shape wins, and the fields mirror it
        shape = self.shape
        if shape is None:
            shape = Rectangle(self.l_o, self.w_o, self.m, self.I_o)
            object.__setattr__(self, "shape", shape)
        elif not isinstance(shape, ConvexPolygon):
            raise TypeError(f"shape: expected a ConvexPolygon, got {type(shape).__name__}")
        elif isinstance(shape, Rectangle):
            object.__setattr__(self, "l_o", shape.l)
            object.__setattr__(self, "w_o", shape.w)
        else:  # no half-sizes describe it
            object.__setattr__(self, "l_o", math.nan)
            object.__setattr__(self, "w_o", math.nan)
        object.__setattr__(self, "m", shape.mass)
        object.__setattr__(self, "I_o", shape.inertia)


def as_params(params: Any = None, **overrides: Any) -> SystemParams:
    """Turn ``None`` (defaults), a duck-typed params object, a mapping or a shape into
    SystemParams.

    Parameters
    ----------
    params : SystemParams, nonprehensile.model.Params, mapping, ConvexPolygon or None
        A params-like object (its ``shape`` is taken when it has one), a mapping of
        :class:`SystemParams` fields, or the object's shape alone (the other fields default).
    **overrides
        Fields to set; one of ``m``, ``l_o``, ``w_o``, ``I_o`` without ``shape`` rebuilds the
        rectangle from the fields rather than keep the inherited shape.

    Returns
    -------
    SystemParams
    """
    if params is None:
        base: dict[str, Any] = {}
    elif isinstance(params, SystemParams):
        base = {k: getattr(params, k) for k in (*_FIELDS, "shape")}
    elif isinstance(params, ConvexPolygon):
        base = {"shape": params}
    elif isinstance(params, dict):
        base = dict(params)
    else:
        base = {}
        for k in _FIELDS:
            if hasattr(params, k):
                base[k] = float(getattr(params, k))
        if isinstance(getattr(params, "shape", None), ConvexPolygon):
            base["shape"] = params.shape
    if "shape" not in overrides and any(k in overrides for k in _OBJECT_FIELDS):
        base.pop("shape", None)  # the overridden fields describe the object now
    base.update(overrides)
    return SystemParams(**base)


def corner_names(shape: ConvexPolygon) -> list[str]:
    """The corner spheres' names, one per vertex in the shape's order: ``A``, ``B``, ...
    (vertices 0 and 1 are face 0's corners A and B), then ``V26``, ``V27``, ... past ``Z``.

    Examples
    --------
    >>> corner_names(Rectangle(0.02, 0.01, 0.1))
    ['A', 'B', 'C', 'D']
    """
    letters = string.ascii_uppercase
    return [letters[i] if i < len(letters) else f"V{i}" for i in range(shape.n_faces)]


def corner_centres(shape: ConvexPolygon, radius: float, theta_o: float = 0.0) -> np.ndarray:
    """The corner spheres' centres in B, one row per vertex, for a block at orientation
    ``theta_o`` relative to the palm.

    Each vertex is moved by ``radius`` along the palm's normal (``y_M``, seen from B at
    ``theta_o``), so that every sphere's lowest point along that normal is its vertex: at that
    orientation a corner on the palm surface touches it with its sphere, with no penetration
    or gap.  :meth:`PalmBlockSim.start` places the spheres for the start's ``theta_o``; as the
    block turns by Δθ from there the lowest point moves off the sharp corner by
    ``radius·(1 - cos Δθ)`` along the normal and ``radius·sin Δθ`` along the palm (0.33 µm
    and 1 µm for Δθ = 0.5 rad with the default 10 µm spheres).

    Parameters
    ----------
    shape : ConvexPolygon
        The object.
    radius : float
        The spheres' radius [m].
    theta_o : float
        The block's orientation relative to the palm [rad] (0: flat on face 0).

    Returns
    -------
    numpy.ndarray, shape (n, 2)

    Examples
    --------
    >>> corner_centres(Rectangle(0.5, 0.25, 1.0), 0.125).tolist()
    [[-0.5, -0.125], [0.5, -0.125], [0.5, 0.375], [-0.5, 0.375]]
    """
    up = _rot(-float(theta_o)) @ np.array([0.0, 1.0])  # the palm's normal, in B
    return np.array(shape.vertices, dtype=float) + radius * up


def _box_half_sizes(shape: ConvexPolygon) -> tuple[float, float] | None:
    """``(a, b)`` when the outline is the axis-aligned box ``[-a, a] x [-b, b]`` (a MuJoCo
    ``box`` geom draws it exactly), else None."""
    v = np.abs(shape.vertices)
    if shape.n_faces == 4 and np.all(v[:, 0] == v[0, 0]) and np.all(v[:, 1] == v[0, 1]):
        return float(v[0, 0]), float(v[0, 1])
    return None


@dataclass(frozen=True)
class MujocoSettings:
    """The MuJoCo model's settings (docs/validation.md, "MuJoCo model and settings").

    Friction (issue 22 item 2): MuJoCo's friction is a soft constraint, so a "fixed" contact
    creeps at a speed that grows with the friction row's time constant ``solreffriction[0]``
    (and with the tangential acceleration it has to cancel).  The former 0.3 s let every pivot
    slip within 10–170 ms (a roll-balance plan replayed open loop: corner A travelled 4.9 mm;
    2.3 mm with 10 µm spheres).  Measured on that replay (pivot travel over 0.35 s, 10 µm
    spheres): 0.3 s 2.3 mm, 0.03 s 0.61 mm, 0.01 s 0.24 mm, 0.005 s 0.12 mm, **0.002 s 0.050 mm**,
    0.001 s 0.025 mm, 0.0005 s 0.013 mm.  ``impratio`` (1 or 1000 instead of 100),
    ``noslip_iterations`` (10, 50) and a 5e-5 s time step change it by a few per cent at most
    (0.0126 mm at 0.5 ms: 0.0130 with impratio 1, 0.0134 at 5e-5 s, the same with noslip).
    Stiffer than
    2 ms, a slide 3 % above its onset reads FF for most of its first 10 ms (the slip builds up
    more slowly than with the soft friction and the 4 ms window's mean sits at the 1 mm/s
    threshold), which breaks ``test_tilted_slide_threshold_matches_analytic``'s LL above the
    onset at 0.0005 s (it reads FF): 2 ms is the stiffest setting measured that keeps it.
    """

    timestep: float = 1e-4
    impratio: float = 100.0
    #: contact solref (time constant, damping ratio): stiff, critically damped
    solref: tuple[float, float] = (0.0005, 1.0)
    #: friction-row solref of the corner–palm contact pairs ((0, 0): same as solref): 2 ms, the
    #: stiffest that keeps the slide-onset classification (see the class docstring)
    solreffriction: tuple[float, float] = (0.002, 1.0)
    #: contact solimp (d0, dwidth, width, midpoint, power)
    solimp: tuple[float, float, float, float, float] = (0.99, 0.999, 1e-4, 0.5, 2.0)
    #: the corner spheres' radius: small, so that the pivot a rolling sphere makes stays at the
    #: sharp corner (it moves by radius·Δθ) and a tilted block's lowest point with it
    corner_radius: float = 1e-5
    palm_mass: float = 1e5
    palm_inertia: float = 1e3
    iterations: int = 200
    tolerance: float = 1e-12
    noslip_iterations: int = 0
    #: "palm": simulate in the palm frame M (palm static in MuJoCo, inertial forces of the moving
    #: frame applied to the block); "world": palm as a heavy joint-driven body in W (see docs)
    frame: str = "palm"
    #: MuJoCo's friction cone: "elliptic" or "pyramidal"
    cone: str = "elliptic"


@dataclass(frozen=True)
class ClassifyThresholds:
    #: normal force (fraction of m·g) above which a corner counts as in contact
    normal_force_rel: float = 1e-3
    #: tangential slip speed (m/s) above which a corner in contact counts as sliding
    slip_speed: float = 1e-3
    #: classify contact on the normal force averaged over the sample interval (the impulse
    #: per unit time, robust to MuJoCo's micro-bouncing of sliding contacts) instead of the
    #: instantaneous force at the sample
    use_mean_force: bool = True
    #: classify sliding on the contact point's slip velocity averaged over the sample interval
    #: (its mean over the steps, about the slip distance per unit time) instead of the
    #: instantaneous one: a stiffly held or slowly sliding contact micro-bounces and its
    #: instantaneous slip flickers around the threshold
    use_mean_slip: bool = True
    #: gap (m) under which a corner counts as touching the palm when the face the block rests
    #: on is tracked (:meth:`PalmBlockSim.track_face`), whatever its force
    touch_gap: float = 1e-6


# --------------------------------------------------------------------------------------
# MJCF
# --------------------------------------------------------------------------------------
def build_mjcf(params: Any = None, settings: MujocoSettings | None = None) -> str:
    """MJCF text of the palm–block model (see module docstring).

    Parameters
    ----------
    params : SystemParams, nonprehensile.model.Params, mapping, ConvexPolygon or None
        See :func:`as_params`; the block is ``as_params(params).shape``.
    settings : MujocoSettings, optional

    Returns
    -------
    str
        The MJCF document.
    """
    p = as_params(params)
    shape = p.shape
    s = settings or MujocoSettings()
    r = s.corner_radius
    names = corner_names(shape)
    thick = 0.02  # out-of-plane half thickness, irrelevant (no motion out of the plane)
    solref = f"{s.solref[0]:.9g} {s.solref[1]:.9g}"
    solimp = " ".join(f"{v:.9g}" for v in s.solimp)
    if s.frame not in ("palm", "world"):
        raise ValueError(f"frame must be 'palm' or 'world', got {s.frame!r}")
    if s.cone not in ("elliptic", "pyramidal"):
        raise ValueError(f"cone must be 'elliptic' or 'pyramidal', got {s.cone!r}")
    palm_frame = s.frame == "palm"
    grav = 0.0 if palm_frame else -p.g  # palm frame: gravity applied with the frame forces
    palm_joints = "" if palm_frame else (
        '<joint name="palm_x" type="slide" axis="1 0 0" damping="0" armature="0"/>\n'
        '      <joint name="palm_y" type="slide" axis="0 1 0" damping="0" armature="0"/>\n'
        '      <joint name="palm_th" type="hinge" axis="0 0 1" damping="0" armature="0"/>\n'
        f'      <inertial pos="0 0 0" mass="{s.palm_mass:.9g}"'
        f' diaginertia="{s.palm_inertia:.9g} {s.palm_inertia:.9g} {s.palm_inertia:.9g}"/>')
    corners = []
    for name, (cx, cy) in zip(names, corner_centres(shape, r), strict=True):
        corners.append(
            f'<geom name="corner_{name}" type="sphere" size="{r:.9g}" pos="{cx:.9g} {cy:.9g} 0"'
            f' friction="{p.mu:.9g} 0 0" condim="3" solref="{solref}" solimp="{solimp}"'
            f' contype="0" conaffinity="0" mass="0"/>'
        )
    corners_xml = "\n        ".join(corners)
    srf = f"{s.solreffriction[0]:.9g} {s.solreffriction[1]:.9g}"
    pairs = "\n    ".join(
        f'<pair geom1="corner_{name}" geom2="palm_box" condim="3" friction="{p.mu:.9g} {p.mu:.9g} 0 0 0"'
        f' solref="{solref}" solreffriction="{srf}" solimp="{solimp}"/>'
        for name in names)
    box = _box_half_sizes(shape)
    asset = ""
    if box is not None:  # the rectangle: a box, exactly as before the shape was general
        block_geom = f'type="box" size="{box[0]:.9g} {box[1]:.9g} {thick:.9g}"'
    else:  # any other outline: its prism, drawn only (no collisions, no mass)
        verts = " ".join(f"{x:.9g} {y:.9g} {z:.9g}" for x, y in shape.vertices for z in (-thick, thick))
        asset = f'\n  <asset>\n    <mesh name="block_mesh" vertex="{verts}"/>\n  </asset>'
        block_geom = 'type="mesh" mesh="block_mesh"'
    inertia = shape.inertia
    return f"""<mujoco model="palm_block_planar">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="{s.timestep:.9g}" gravity="0 {grav:.12g} 0" cone="{s.cone}"
          impratio="{s.impratio:.9g}" integrator="Euler" iterations="{s.iterations}"
          tolerance="{s.tolerance:.3g}" noslip_iterations="{s.noslip_iterations}">
    <flag energy="disable"/>
  </option>{asset}
  <worldbody>
    <body name="palm" pos="0 0 0">
      {palm_joints}
      <geom name="palm_box" type="box" size="{p.l_m:.9g} {p.w_m:.9g} {thick:.9g}"
            friction="{p.mu:.9g} 0 0" condim="3" solref="{solref}" solimp="{solimp}"
            contype="0" conaffinity="0"/>
    </body>
    <body name="block" pos="0 0 0">
      <joint name="block_x" type="slide" axis="1 0 0" damping="0" armature="0"/>
      <joint name="block_y" type="slide" axis="0 1 0" damping="0" armature="0"/>
      <joint name="block_th" type="hinge" axis="0 0 1" damping="0" armature="0"/>
      <inertial pos="0 0 0" mass="{shape.mass:.12g}" diaginertia="{inertia:.12g} {inertia:.12g} {inertia:.12g}"/>
      <geom name="block_box" {block_geom}
            contype="0" conaffinity="0" mass="0" rgba="0.8 0.3 0.2 0.5"/>
        {corners_xml}
    </body>
  </worldbody>
  <contact>
    {pairs}
  </contact>
</mujoco>
"""


def build_model(params: Any = None, settings: MujocoSettings | None = None):
    """Compile the MJCF; returns ``mujoco.MjModel``."""
    if mujoco is None:  # pragma: no cover
        raise ImportError("mujoco is required for nonprehensile.validation (extra 'validation')")
    return mujoco.MjModel.from_xml_string(build_mjcf(params, settings))


# --------------------------------------------------------------------------------------
# planar kinematics helpers
# --------------------------------------------------------------------------------------
def _rot(th: float) -> np.ndarray:
    c, s = np.cos(th), np.sin(th)
    return np.array([[c, -s], [s, c]])


_J = np.array([[0.0, -1.0], [1.0, 0.0]])

# parts of the state z: the object's position and velocity in M, the palm's in W
_S, _SD = slice(X_O, Y_O + 1), slice(XD_O, YD_O + 1)
_PM, _PMD = slice(X_M, Y_M + 1), slice(XD_M, YD_M + 1)
#: the palm's translational acceleration (ẍ_m, ÿ_m) in an input u
_U_LIN = slice(UX, UY + 1)
#: components of a vector in the palm's axes M (a corner's position, velocity or force):
#: along the palm (x_M, tangential) and normal to it (y_M)
_ALONG, _NORMAL = 0, 1
#: mj_contactForce's 6-vector: the force (normal, then the two tangential) then the torque
_CONTACT_FORCE = slice(0, 3)


def object_world_from_z(z: Sequence[float] | np.ndarray, params: Any = None) -> np.ndarray:
    """Block pose/velocity in W (x, y, θ, ẋ, ẏ, θ̇) from the 12-vector z."""
    z = np.asarray(z, dtype=float)
    s, sd = z[_S], z[_SD]
    pm, pmd = z[_PM], z[_PMD]
    thm, thmd = z[TH_M], z[THD_M]
    R = _rot(thm)
    out = np.empty(BODY_DIM)
    out[BW_POS] = pm + R @ s
    out[BW_TH] = z[TH_O] + thm
    out[BW_VEL] = pmd + R @ sd + thmd * _J @ (R @ s)
    out[BW_THD] = z[THD_O] + thmd
    return out


def z_from_world(obj: np.ndarray, palm: np.ndarray) -> np.ndarray:
    """12-vector z from world-frame block and palm states (x, y, θ, ẋ, ẏ, θ̇)."""
    R = _rot(palm[BW_TH])
    z = np.empty(STATE_DIM)
    z[_S] = s = R.T @ (obj[BW_POS] - palm[BW_POS])
    z[TH_O] = obj[BW_TH] - palm[BW_TH]
    z[_SD] = R.T @ (obj[BW_VEL] - palm[BW_VEL]) - palm[BW_THD] * _J @ s
    z[THD_O] = obj[BW_THD] - palm[BW_THD]
    z[PALM] = palm[:BODY_DIM]
    return z


def flat_rest_z(params: Any = None, theta_m: float = 0.0, x_o: float = 0.0, face: int = 0) -> np.ndarray:
    """z of the block lying flat on face ``face`` on a palm at rest at the origin with
    orientation θ_m: ``θ_o`` the face's rest angle (``shape.rest_angle(face)``; 0 for face 0,
    the shape's convention), the COM at the face's rest height above the palm surface
    ``y_M = w_m``.

    Examples
    --------
    >>> z = flat_rest_z(Rectangle(0.02, 0.01, 0.1), face=1)
    >>> round(float(z[Y_O]), 6), round(float(z[TH_O]), 6)
    (0.03, 1.570796)
    """
    p = as_params(params)
    z = np.zeros(STATE_DIM)
    z[X_O] = x_o
    z[Y_O] = p.w_m + p.shape.rest_height(face)
    z[TH_O] = p.shape.rest_angle(face)
    z[TH_M] = theta_m
    return z


# --------------------------------------------------------------------------------------
# acceleration profiles
# --------------------------------------------------------------------------------------
AccelProfile = Callable[[float], Sequence[float]]


def constant_profile(u: Sequence[float]) -> AccelProfile:
    u = np.asarray(u, dtype=float)
    return lambda t: u


def piecewise_constant_profile(times: Sequence[float], values: Sequence[Sequence[float]]):
    """u(t) = values[k] for times[k] <= t < times[k+1] (last value held)."""
    times = np.asarray(times, dtype=float)
    values = np.asarray(values, dtype=float)

    def u(t: float) -> np.ndarray:
        k = int(np.searchsorted(times, t, side="right") - 1)
        return values[max(0, min(k, len(values) - 1))]

    return u


def along_palm_profile(theta0: float, a_along: float, alpha: float, a_normal: float = 0.0):
    """Palm accelerating a_along (and a_normal) along its own axes while rotating with constant
    angular acceleration α from rest at orientation θ0: u(t) in W."""

    def u(t: float) -> np.ndarray:
        th = theta0 + 0.5 * alpha * t * t
        a = _rot(th) @ np.array([a_along, a_normal])
        u_t = np.empty(INPUT_DIM)
        u_t[_U_LIN] = a
        u_t[UTH] = alpha
        return u_t

    return u


# --------------------------------------------------------------------------------------
# simulation
# --------------------------------------------------------------------------------------
@dataclass
class CornerInfo:
    in_contact: np.ndarray
    normal_force: np.ndarray  # N, in M (≥ 0)
    tangential_force: np.ndarray  # N, along palm x (on the block)
    normal_force_mean: np.ndarray  # N, averaged over the interval ending at the sample
    tangential_force_mean: np.ndarray
    slip_velocity: np.ndarray  # m/s, along palm x, the block's point at the contact relative to
    # the palm surface (the mean over the interval ending at the sample; see ClassifyThresholds)
    gap: np.ndarray  # m, distance of the corner's lowest point above the palm surface (<0: pen.)
    label: list[str]


@dataclass
class MujocoResult:
    t: np.ndarray
    z: np.ndarray  # (n, 12) our state convention
    q_o: np.ndarray  # (n, 3) block pose relative to M
    qd_o: np.ndarray  # (n, 3)
    palm: np.ndarray  # (n, 6) palm pose/vel in W (prescribed)
    u: np.ndarray  # (n, 3) palm acceleration applied at each sample
    corners: dict[str, CornerInfo]  # keys "A", "B": the corners of the face at each sample
    combination: list[str]
    tracking_error: dict[str, float] = field(default_factory=dict)
    thresholds: ClassifyThresholds = field(default_factory=ClassifyThresholds)
    #: (n,) the face the block rests on at each sample (which corners play A and B)
    faces: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))

    def dominant_combination(self, t_from: float = 0.0, t_to: float | None = None) -> tuple[str, float]:
        """Most frequent combination among samples with t_from < t <= t_to, and its share."""
        t_to = self.t[-1] if t_to is None else t_to
        sel = [c for t, c in zip(self.t, self.combination) if t_from < t <= t_to + 1e-12]
        if not sel:
            return self.combination[-1], 1.0
        best = max(set(sel), key=sel.count)
        return best, sel.count(best) / len(sel)

    def combination_at(self, t: float) -> str:
        k = int(np.argmin(np.abs(self.t - t)))
        return self.combination[k]

    @property
    def final_combination(self) -> str:
        return self.combination[-1]


class PeriodMean:
    """The corner forces applied during each MuJoCo step and the contact points' slip at its
    end, summed over the steps of one sample period: what the classifier reads as the
    period's mean (:meth:`PalmBlockSim.classify`)."""

    def __init__(self, corners: Any) -> None:
        self.corners = list(corners)
        self._forces = np.zeros((len(self.corners), 2))
        self._slips = np.zeros((len(self.corners), 2))
        self.n = 0

    def add(self, sim: PalmBlockSim) -> None:
        """Add the step ``sim`` has just taken."""
        self._forces += sim.corner_force_array()
        self._slips += sim.corner_slip_array()
        self.n += 1

    def take(self) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
        """The means (forces, slips) over the steps added, and a fresh start (``n`` > 0)."""
        f, v = self._forces / self.n, self._slips / self.n
        mean = ({k: f[i] for i, k in enumerate(self.corners)}, {k: v[i] for i, k in enumerate(self.corners)})
        self._forces = np.zeros_like(self._forces)
        self._slips = np.zeros_like(self._slips)
        self.n = 0
        return mean


class PalmBlockSim:
    """Stateful MuJoCo simulator; one instance can be reused for many runs (bisection)."""

    def __init__(self, params: Any = None, settings: MujocoSettings | None = None,
                 thresholds: ClassifyThresholds | None = None):
        self.params = as_params(params)
        self.settings = settings or MujocoSettings()
        self.thresholds = thresholds or ClassifyThresholds()
        self.model = build_model(self.params, self.settings)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.palm_frame = self.settings.frame == "palm"
        if not self.palm_frame:
            self._palm_q = np.array([m.jnt_qposadr[m.joint(n).id] for n in ("palm_x", "palm_y", "palm_th")])
            self._palm_v = np.array([m.jnt_dofadr[m.joint(n).id] for n in ("palm_x", "palm_y", "palm_th")])
        self._palm_state = np.zeros(BODY_DIM)  # palm state in W (palm frame mode)
        self._face = 0  # the face the block rests on (track_face)
        self._blk_q = np.array([m.jnt_qposadr[m.joint(n).id] for n in ("block_x", "block_y", "block_th")])
        self._blk_v = np.array([m.jnt_dofadr[m.joint(n).id] for n in ("block_x", "block_y", "block_th")])
        # the corner spheres, named by vertex, and their centres in B (the geoms' positions)
        self._corners = corner_names(self.params.shape)
        self._centres = corner_centres(self.params.shape, self.settings.corner_radius)
        self._corner_geom = {k: m.geom(f"corner_{k}").id for k in self._corners}
        self._geom_corner = {v: k for k, v in self._corner_geom.items()}
        self._geom_index = {self._corner_geom[k]: i for i, k in enumerate(self._corners)}
        self._palm_geom = m.geom("palm_box").id
        self._Mdiag = np.array([self.settings.palm_mass, self.settings.palm_mass,
                                self.settings.palm_inertia])
        self._force6 = np.zeros(6)

    # ---- state access ------------------------------------------------------------------
    def place_corners(self, theta_o: float) -> None:
        """Put the corner spheres where their lowest points are the sharp corners for a block
        at ``theta_o`` relative to the palm (:func:`corner_centres`)."""
        self._centres = corner_centres(self.params.shape, self.settings.corner_radius, theta_o)
        for k, c in zip(self._corners, self._centres, strict=True):
            self.model.geom_pos[self._corner_geom[k], :2] = c

    def _set_state(self, obj_w: np.ndarray, palm_w: np.ndarray) -> None:
        d = self.data
        if self.palm_frame:
            self._palm_state = np.array(palm_w, dtype=float).copy()
            z = z_from_world(obj_w, palm_w)
            d.qpos[self._blk_q] = z[Q_O]
            d.qvel[self._blk_v] = z[QD_O]
            return
        d.qpos[self._palm_q] = palm_w[BW_POSE]
        d.qvel[self._palm_v] = palm_w[BW_TWIST]
        d.qpos[self._blk_q] = obj_w[BW_POSE]
        d.qvel[self._blk_v] = obj_w[BW_TWIST]

    def object_world(self) -> np.ndarray:
        """The block's state in W (x, y, θ, ẋ, ẏ, θ̇) from MuJoCo's body (and the palm's, in
        the palm frame)."""
        d = self.data
        if self.palm_frame:
            z = np.concatenate([d.qpos[self._blk_q], d.qvel[self._blk_v], self._palm_state])
            return object_world_from_z(z)
        return np.concatenate([d.qpos[self._blk_q], d.qvel[self._blk_v]])

    def palm_world(self) -> np.ndarray:
        """The palm's state in W (x, y, θ, ẋ, ẏ, θ̇)."""
        d = self.data
        if self.palm_frame:
            return self._palm_state.copy()
        return np.concatenate([d.qpos[self._palm_q], d.qvel[self._palm_v]])

    def corner_forces(self) -> dict[str, np.ndarray]:
        """The contact force on each corner sphere now, in M (tangential x, normal y), by vertex."""
        f = self.corner_force_array()
        return {k: f[i] for i, k in enumerate(self._corners)}

    def corner_force_array(self) -> np.ndarray:
        """:meth:`corner_forces` as an ``(n, 2)`` array in the shape's vertex order."""
        d, m = self.data, self.model
        out = np.zeros((len(self._corners), 2))
        if d.ncon == 0:
            return out
        R = np.eye(2) if self.palm_frame else _rot(d.qpos[self._palm_q[BW_TH]])
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = int(c.geom1), int(c.geom2)
            if g1 in self._geom_index:
                corner, sign = self._geom_index[g1], -1.0
            elif g2 in self._geom_index:
                corner, sign = self._geom_index[g2], 1.0
            else:
                continue
            mujoco.mj_contactForce(m, d, i, self._force6)
            frame = np.asarray(c.frame).reshape(3, 3)
            fw = frame.T @ self._force6[_CONTACT_FORCE]  # force on geom2, world
            out[corner] += R.T @ (sign * fw[:2])
        return out

    def _corner_kinematics(self, obj: np.ndarray, palm: np.ndarray):
        """Per corner, at its contact point (the sphere's lowest point along the palm normal):
        (its position in M as (along the palm, gap above the surface ``y_M = w_m``), the
        velocity in M of the block's material point there relative to the palm surface).

        The slip is the velocity of the block's point *at the contact*, not of the sphere's
        centre: a sphere rolling on the palm without sliding (the block pivoting) has zero slip
        there while its centre moves at ``r·θ̇``.
        """
        pos, vel = self._corner_arrays(obj, palm)
        return {k: (pos[i], vel[i]) for i, k in enumerate(self._corners)}

    def _corner_arrays(self, obj: np.ndarray, palm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`_corner_kinematics` for every corner at once, as two ``(n, 2)`` arrays in the
        shape's vertex order: the contact points' (along the palm, gap) and their slip
        velocities in M (one vectorised evaluation: the plant calls it every MuJoCo step)."""
        r = self.settings.corner_radius
        Rm = _rot(palm[BW_TH])
        Rb = _rot(obj[BW_TH])
        down = Rm @ np.array([0.0, -r])  # centre -> lowest point, in W
        arms = self._centres @ Rb.T + down  # COM -> contact point, in W, one row per corner
        vw = obj[BW_VEL] + obj[BW_THD] * (arms @ _J.T)
        sM = (obj[BW_POS] + arms - palm[BW_POS]) @ Rm  # rows Rmᵀ (...)
        sdM = (vw - palm[BW_VEL]) @ Rm - palm[BW_THD] * (sM @ _J.T)
        sM[:, _NORMAL] -= self.params.w_m
        return sM, sdM

    def corner_slip_array(self) -> np.ndarray:
        """:meth:`corner_slips` as an ``(n, 2)`` array in the shape's vertex order.  In the palm
        frame MuJoCo's block state is already relative to M: the contact points' slip is
        ``ṡ + θ̇_o J (R(θ_o) c + (0, -r))`` (the same as :meth:`_corner_arrays`, cheaper)."""
        if not self.palm_frame:
            return self._corner_arrays(self.object_world(), self.palm_world())[1]
        d = self.data
        q, v = d.qpos[self._blk_q], d.qvel[self._blk_v]
        arms = self._centres @ _rot(q[BW_TH]).T
        arms[:, _NORMAL] -= self.settings.corner_radius
        return v[BW_POS] + v[BW_TH] * (arms @ _J.T)

    def corner_slips(self) -> dict[str, np.ndarray]:
        """Each corner's slip velocity now, in M, at its contact point (the block's point at
        the sphere's lowest point relative to the palm surface; :meth:`_corner_kinematics`), by
        vertex."""
        _, vel = self._corner_arrays(self.object_world(), self.palm_world())
        return {k: vel[i] for i, k in enumerate(self._corners)}

    # ---- corner roles -----------------------------------------------------------------------
    def face_roles(self, face: int) -> tuple[str, str]:
        """The corner spheres playing A and B on face ``face``: the shape's face corner pair
        (``shape.face_corners(face)``), named by vertex."""
        v = self.params.shape.vertices
        pair = self.params.shape.face_corners(face)
        idx = [int(np.flatnonzero(np.all(v == c, axis=1))[0]) for c in pair]
        return self._corners[idx[0]], self._corners[idx[1]]

    @property
    def face(self) -> int:
        """The face the block rests on now (which corners play A and B; see
        :meth:`track_face`)."""
        return self._face

    def track_face(self, mean: dict[str, np.ndarray] | None = None) -> int:
        """Update :attr:`face` from the contacts now (``mean``: the corner forces averaged
        over the interval ending now, default the instantaneous ones) and return it.

        The face is the one nearest the palm, ``shape.face_index(θ_o)`` with θ_o relative to
        the palm, but, as in the model, a contact keeps its face until the contact changes: a
        roll past the midway keeps its pivot corner as A of the face it started on.  So the
        face changes to the nearest one only when none of its own two corners touches the palm
        (a toss) or when both corners of the nearest face do (it landed); a corner touches when
        its normal force is above ``normal_force_rel``·m·g or its gap is under
        ``ClassifyThresholds.touch_gap`` (a start whose contact forces have not built up yet).
        """
        forces = self.corner_forces() if mean is None else mean
        n_min = self.thresholds.normal_force_rel * self.params.m * self.params.g
        obj, palm = self.object_world(), self.palm_world()
        z = z_from_world(obj, palm)
        nearest = int(self.params.shape.face_index(float(z[TH_O])))
        if nearest != self._face:
            kin = self._corner_kinematics(obj, palm)
            touching = {k for k, f in forces.items()
                        if f[_NORMAL] > n_min or kin[k][0][_NORMAL] < self.thresholds.touch_gap}
            own = set(self.face_roles(self._face))
            landed = set(self.face_roles(nearest)) <= touching
            if landed or not (own & touching):
                self._face = nearest
        return self._face

    # ---- run -------------------------------------------------------------------------------
    def run(self, z0: Sequence[float] | np.ndarray, accel_profile: AccelProfile | Sequence[float],
            t_final: float, sample_dt: float | None = 1e-3, settle: float = 0.0,
            stop: Callable[[float, np.ndarray, dict], bool] | None = None,
            reset_palm: bool = True, face: int | None = None) -> MujocoResult:
        """Simulate from z0 (our 12-vector) under palm acceleration u(t) for t in [0, t_final].

        ``settle`` > 0 (and a palm at rest in z0) first lets the contact forces build up with
        the palm held at z0's palm state (the block state is then restored except for its small penetration) so that the
        step in acceleration at t = 0 acts on a loaded contact.  ``stop(t, z, corners)`` may end
        the run early (used by the bisections).  ``face``: the face the block starts on (whose
        corners play A and B, :meth:`track_face`), default the one nearest the palm.
        """
        if not callable(accel_profile):
            accel_profile = constant_profile(accel_profile)
        m, d = self.model, self.data
        h = m.opt.timestep
        palm = self.start(z0, settle, face=face)
        n_steps = int(round(t_final / h))
        every = max(1, int(round((sample_dt or h) / h)))
        ts, zs_, us, corners_log = [], [], [], []
        max_pos_err = 0.0
        max_vel_err = 0.0

        period = PeriodMean(self._corners)

        def sample(t, u):
            obj_w = self.object_world()
            palm_w = self.palm_world()
            z = z_from_world(obj_w, palm_w)
            forces = self.corner_forces()
            kin = self._corner_kinematics(obj_w, palm_w)
            if period.n:
                mean, mean_slip = period.take()
            else:  # the start: nothing to average yet
                mean = {k: v.copy() for k, v in forces.items()}
                mean_slip = {k: v.copy() for k, (_, v) in kin.items()}
            face = self.track_face(mean)
            ts.append(t)
            zs_.append(z)
            us.append(np.array(u, dtype=float))
            corners_log.append((forces, kin, mean, mean_slip, face))
            return z, forces, kin, mean, mean_slip

        u = np.asarray(accel_profile(0.0), dtype=float)
        mujoco.mj_forward(m, d)
        z, forces, kin, mean, mean_slip = sample(0.0, u)
        for k in range(1, n_steps + 1):
            t = (k - 1) * h
            u = np.asarray(accel_profile(t), dtype=float)
            palm, pos_err, vel_err = self.substep(palm, u, reset_palm=reset_palm)
            period.add(self)
            max_pos_err = max(max_pos_err, pos_err)
            max_vel_err = max(max_vel_err, vel_err)
            if k % every == 0 or k == n_steps:
                mujoco.mj_forward(m, d)
                z, forces, kin, mean, mean_slip = sample(k * h, u)
                if stop is not None and stop(k * h, z, self._corner_summary(forces, kin, mean, mean_slip)):
                    break
        return self._make_result(np.array(ts), np.array(zs_), np.array(us), corners_log,
                                 max_pos_err, max_vel_err, accel_profile)

    # ---- the pieces of a run (also :class:`~.mujoco_plant.MujocoPlant`'s) -----------------------
    def start(self, z0: Sequence[float] | np.ndarray, settle: float = 0.0, *,
              settle_moving: bool = False, face: int | None = None) -> np.ndarray:
        """Reset MuJoCo to ``z0`` (our 12-vector) at time 0; returns the palm's state in W (6,).

        ``settle`` > 0 first lets the contact forces build up with the palm held still at
        z0's palm pose, then restores z0 but for the block's settled penetration (``y_o``).  A
        palm moving in z0 is settled only with ``settle_moving`` (held still for the settling,
        the block's velocity zeroed meanwhile; z0's velocities are restored after).  ``face``:
        the face the block starts on (:attr:`face`), default the one nearest the palm.
        """
        p = self.params
        m, d = self.model, self.data
        h = m.opt.timestep
        z = np.asarray(z0, dtype=float)
        self._face = int(p.shape.face_index(float(z[TH_O]))) if face is None else int(face)
        self.place_corners(float(z[TH_O]))
        mujoco.mj_resetData(m, d)
        palm = z[PALM].copy()
        moving = bool(np.any(palm[BW_TWIST]))
        still = z
        if moving and settle_moving:
            still = z.copy()
            still[QD_O] = 0.0
            still[XD_M:THD_M + 1] = 0.0  # the palm's twist
        hold = still[PALM].copy()
        self._set_state(object_world_from_z(still, p), hold)

        def lowest_gap() -> float:  # the lowest corner's gap above the palm surface
            kin = self._corner_kinematics(self.object_world(), self.palm_world())
            return min(pos[_NORMAL] for pos, _ in kin.values())

        if settle > 0 and (not moving or settle_moving):
            gap0 = lowest_gap()
            n_settle = int(round(settle / h))
            zero = np.zeros(3)
            for _ in range(n_settle):
                self._apply_drive(hold, zero)
                mujoco.mj_step(m, d)
                if not self.palm_frame:
                    d.qpos[self._palm_q] = hold[BW_POSE]
                    d.qvel[self._palm_v] = hold[BW_TWIST]
            # keep the settled penetration of the lowest corner only (z0 lowered by it, along
            # the palm normal): a block started tilted on a corner, not in equilibrium, turns
            # and drops a little while it settles, and its settled y_o would sink the corner
            z_start = z.copy()
            z_start[Y_O] += lowest_gap() - gap0
            self._set_state(object_world_from_z(z_start, p), palm)
        elif still is not z:
            self._set_state(object_world_from_z(z, p), palm)
        d.time = 0.0
        return palm

    def substep(self, palm: np.ndarray, u: np.ndarray, *, reset_palm: bool = True) -> tuple[np.ndarray, float, float]:
        """One MuJoCo time step with the palm in state ``palm`` (W) accelerating ``u``.

        Returns the palm's prescribed state after the step (the same semi-implicit Euler as
        MuJoCo's integrator) and, in the world frame, the heavy palm's deviation from it
        before it is overwritten (position, velocity; 0 in the palm frame).
        """
        m, d = self.model, self.data
        h = m.opt.timestep
        u = np.asarray(u, dtype=float)
        self._apply_drive(palm, u)
        mujoco.mj_step(m, d)
        pv = palm[BW_TWIST] + h * u
        pq = palm[BW_POSE] + h * pv
        pos_err = vel_err = 0.0
        if self.palm_frame:
            self._palm_state = np.concatenate([pq, pv])
        else:
            pos_err = float(np.max(np.abs(d.qpos[self._palm_q] - pq)))
            vel_err = float(np.max(np.abs(d.qvel[self._palm_v] - pv)))
            if reset_palm:
                d.qpos[self._palm_q] = pq
                d.qvel[self._palm_v] = pv
        return np.concatenate([pq, pv]), pos_err, vel_err

    def classify(self, mean: dict[str, np.ndarray] | None = None,
                 mean_slip: dict[str, np.ndarray] | None = None) -> str:
        """The contact combination now (after ``mujoco.mj_forward``), from MuJoCo's contacts:
        corners A and B of the face the block rests on (:meth:`track_face`, updated here)
        classified (:meth:`classify_corner`); ``mean`` the corner forces and ``mean_slip`` the
        contact points' slip velocities averaged over the interval ending now (default the
        instantaneous ones)."""
        forces = self.corner_forces()
        mean = forces if mean is None else mean
        self.track_face(mean)
        kin = self._corner_kinematics(self.object_world(), self.palm_world())
        return self._combination(self._corner_summary(forces, kin, mean, mean_slip))

    def _combination(self, summ: dict[str, dict[str, float]]) -> str:
        return "".join(self.classify_corner(summ[role]) for role in ("A", "B"))

    def _apply_drive(self, palm: np.ndarray, u: np.ndarray) -> None:
        """Generalized forces for one step with the palm in state ``palm`` (W) and input u.

        world frame: feed-forward force on the heavy palm (plus its weight).
        palm frame: gravity and the inertial forces of the moving frame M on the block,
            F = m Rᵀ(g_W - a_m) - m θ̈_m J s + m θ̇_m² s - 2 m θ̇_m J ṡ  (at the COM, in M),
            τ = -I_o θ̈_m  (I_o the shape's inertia),
        with s, ṡ the block COM position / velocity in M (MuJoCo's block qpos / qvel).
        """
        d, p = self.data, self.params
        if not self.palm_frame:
            d.qfrc_applied[self._palm_v] = self._Mdiag * (u + np.array([0.0, p.g, 0.0]))
            return
        s = d.qpos[self._blk_q[BW_POS]]
        sd = d.qvel[self._blk_v[BW_POS]]
        R = _rot(palm[BW_TH])
        w, al = palm[BW_THD], u[UTH]
        F = p.shape.mass * (R.T @ (np.array([0.0, -p.g]) - u[_U_LIN]) - al * (_J @ s) + w * w * s
                   - 2.0 * w * (_J @ sd))
        d.qfrc_applied[self._blk_v] = (F[_ALONG], F[_NORMAL], -p.shape.inertia * al)

    def _corner_summary(self, forces, kin, mean=None, mean_slip=None, face=None) -> dict[str, dict[str, Any]]:
        """Corners A and B of ``face`` (default :attr:`face`) with their force and kinematics:
        ``slip`` the one classified (the mean over the interval where ``mean_slip`` is given
        and ``ClassifyThresholds.use_mean_slip``), ``slip_now`` the instantaneous one."""
        roles = self.face_roles(self._face if face is None else face)
        use_mean = mean_slip is not None and self.thresholds.use_mean_slip
        out = {}
        for role, k in zip(("A", "B"), roles, strict=True):
            pos, vel = kin[k]
            mk = forces[k] if mean is None else mean[k]
            slip = mean_slip[k] if use_mean else vel
            out[role] = {"corner": k, "gap": float(pos[_NORMAL]), "slip": float(slip[_ALONG]),
                         "slip_now": float(vel[_ALONG]),
                         "normal": float(forces[k][_NORMAL]), "tangential": float(forces[k][_ALONG]),
                         "normal_mean": float(mk[_NORMAL]), "tangential_mean": float(mk[_ALONG])}
        return out

    def classify_corner(self, info: dict[str, float]) -> str:
        n_min = self.thresholds.normal_force_rel * self.params.m * self.params.g
        key = "normal_mean" if self.thresholds.use_mean_force else "normal"
        if info[key] <= n_min:
            return "N"
        if info["slip"] < -self.thresholds.slip_speed:
            return "L"
        if info["slip"] > self.thresholds.slip_speed:
            return "R"
        return "F"

    def _make_result(self, t, z, u, corners_log, pos_err, vel_err, profile) -> MujocoResult:
        n = len(t)
        cols = {role: {key: np.zeros(n) for key in ("gap", "slip", "normal", "tangential",
                                                    "normal_mean", "tangential_mean")}
                for role in ("A", "B")}
        labels = {"A": [], "B": []}
        combos = []
        faces = np.zeros(n, dtype=np.int64)
        for i, (forces, kin, mean, mean_slip, face) in enumerate(corners_log):
            faces[i] = face
            summ = self._corner_summary(forces, kin, mean, mean_slip, face)
            combo = ""
            for role in ("A", "B"):
                for key in cols[role]:
                    cols[role][key][i] = summ[role][key]
                lab = self.classify_corner(summ[role])
                labels[role].append(lab)
                combo += lab
            combos.append(combo)
        corners = {
            role: CornerInfo(
                in_contact=np.array([lab != "N" for lab in labels[role]]),
                normal_force=cols[role]["normal"],
                tangential_force=cols[role]["tangential"],
                normal_force_mean=cols[role]["normal_mean"],
                tangential_force_mean=cols[role]["tangential_mean"],
                slip_velocity=cols[role]["slip"],
                gap=cols[role]["gap"],
                label=labels[role],
            )
            for role in ("A", "B")
        }
        return MujocoResult(
            t=t, z=z, q_o=z[:, 0:3].copy(), qd_o=z[:, 3:6].copy(), palm=z[:, 6:12].copy(), u=u,
            corners=corners, combination=combos,
            tracking_error={"max_position": pos_err, "max_velocity": vel_err},
            thresholds=self.thresholds, faces=faces,
        )


def simulate_mujoco(params: Any, z0: Sequence[float], accel_profile: AccelProfile | Sequence[float],
                    t_final: float, *, settings: MujocoSettings | None = None,
                    thresholds: ClassifyThresholds | None = None, sample_dt: float | None = 1e-3,
                    settle: float = 0.005) -> MujocoResult:
    """Simulate the palm–block system in MuJoCo (see module docstring).

    params: SystemParams, ``nonprehensile.model.Params``, any object with the attributes
    m, mu, g, l_m, w_m and a ``shape`` (or l_o, w_o and optionally I_o), a mapping, or a shape
    (see :func:`as_params`); z0: our 12-vector; accel_profile: a callable
    u(t) -> (ẍ_m, ÿ_m, θ̈_m) in W, or a constant 3-vector.
    """
    sim = PalmBlockSim(params, settings, thresholds)
    return sim.run(z0, accel_profile, t_final, sample_dt=sample_dt, settle=settle)
