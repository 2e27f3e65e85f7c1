"""Forward dynamics of the ten contact combinations of the palm–object system.

Every combination is one small linear problem (see docs/model.md): Newton–Euler for
the object with the unknown contact forces, plus one constraint row per contact
direction (a fixed corner has zero relative acceleration in both palm axes, a sliding
corner in the normal axis only, with its friction on the cone edge opposing the slip).
In the palm frame with the fictitious forces it reduces to the contact unknowns only (a
Delassus-type system of size <= 3).

The functions here are thin typed wrappers: the formulas (corner kinematics, the solve,
the inequality margins and the wrench cone) are written once, compiled, in
:mod:`nonprehensile.model._kernels`.  Independent reference formulations (world-frame
Newton–Euler and the thesis's full palm-frame system) check them in ``tests/reference``.

Forces are reported in palm axes M as ``(tangential f, normal N)`` per role corner
("A" left, "B" right, see :mod:`nonprehensile.model.geometry`).  Friction ``f > 0``
points +x on the object.  L (object sliding left, -x) has ``f = +mu N``; R has
``f = -mu N``.

FF is statically indeterminate in how the tangential force is shared between the two
corners: only the total ``f`` and the normals ``N_A, N_B`` (torque balance) are
determined.  We report ``total_force = (f, N_A + N_B)`` and split ``f`` between the
corners in proportion to their normal forces (an admissible split exists iff the total
force is in the total cone, and the proportional split is one whenever one exists).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

# the kernel calls' helpers (the model's other modules import them from here too)
from nonprehensile import checks

from ._kernel_calls import _ZERO3, _kernels, _pk, _vec
from ._kernel_calls import _as_list as _as_list  # re-exported
from ._kernel_calls import _kernel_pk as _kernel_pk
from .constants import COMBINATIONS, CORNERS, GAP_TOL, MODE_OF, MODES, REL_TOL, VEL_TOL
from .geometry import face_index
from .layout import (
    CM_GAP_A,
    CM_GAP_B,
    CM_VAX,
    CM_VAY,
    CM_VBX,
    CM_VBY,
    F_A,
    F_B,
    FORCES_SIZE,
    MARGIN_KIND_NAMES,
    N_A,
    N_B,
    SOL_AT,
    SOL_AX,
    SOL_FORCES,
    STATE_DIM,
    TH_M,
    TH_O,
    THD_M,
    UTH,
    UX,
    UY,
    WS_MC,
    WS_MK,
    WS_MT,
    WS_MV,
    WS_SOL,
    X_O,
    XD_O,
    Y_O,
    YD_O,
)
from .params import Params
from .state import as_input, as_state

__all__ = [
    "COMBINATIONS",
    "MODES",
    "MODE_OF",
    "CORNERS",
    "GAP_TOL",
    "VEL_TOL",
    "REL_TOL",
    "ContactSolution",
    "contact_dynamics",
    "contact_dynamics_palm_frame",
    "state_derivative",
    "object_accel_world_from_relative",
    "fictitious_forces",
    "grasp_normal_forces",
    "geometrically_possible",
    "corner_state",
    "contact_terms",
]


def _face(params, z, face):
    """The face index the kernels take: ``face``, or the one nearest the palm at ``z`` (the
    shape of ``params`` decides)."""
    return face_index(params, float(z[TH_O])) if face is None else int(face)


def _common(params, z, u, face):
    """The common quantities at ``(z, u)`` (``CM_*`` layout, from the kernels); ``params`` a
    ``Params`` (or its packed array with ``face`` given)."""
    z = _vec(z)
    return _kernels().common(_pk(params), z, _vec(u), _face(params, z, face))


def combination_id(combination: str) -> int:
    """Index of a combination in :data:`COMBINATIONS` (the kernels' code for it)."""
    return COMBINATIONS.index(combination)


# ------------------------------------------------------------ checks of public arguments
#
# The public functions below check what a caller hands in (one-line ValueErrors naming the
# argument); the internal helpers (``_common``, ``_solve_fast``, ...) that the guards,
# impacts and the simulator call in loops do not.

def _check_params(params):
    # ``type(...) is`` first: isinstance on a pydantic model goes through ABCMeta (~1 µs)
    if type(params) is not Params and not isinstance(params, Params):
        raise ValueError(f"params: expected a Params, got {type(params).__name__}")
    return params.packed_array


def _check_face(face):
    if face is not None and not checks.is_integer(face):
        raise ValueError(f"face: expected an integer face index or None, got {face!r}")


def _check_number(name, v):
    if not checks.is_number(v):
        raise ValueError(f"{name}: expected a number, got {type(v).__name__}")
    if not math.isfinite(v):
        raise ValueError(f"{name}: must be finite (got {v})")
    return float(v)


def _state_input_arrays(z, u):
    """``(z, u)`` as float arrays, checked: 12 and 3 finite numbers (the exact message from
    :func:`~nonprehensile.model.state.as_state` / ``as_input`` when not)."""
    try:
        za, ua = np.asarray(z, dtype=float), np.asarray(u, dtype=float)
        if za.shape == (STATE_DIM,) and ua.shape == (3,) and np.isfinite(za).all() and np.isfinite(ua).all():
            return za, ua
    except (TypeError, ValueError):
        pass
    return as_state(z, "z"), as_input(u, "u")


# ----------------------------------------------------------------------------- kinematics

def geometrically_possible(params, z, combination, face=None) -> bool:
    """Whether ``combination`` can hold at ``z``: every corner it puts in contact has
    ``|gap| <= GAP_TOL`` and ``|normal speed| <= VEL_TOL``, and fixed corners also have
    ``|slip speed| <= VEL_TOL``.

    Examples
    --------
    >>> from nonprehensile.model.params import Params
    >>> from nonprehensile.model.state import flat_rest_state
    >>> p = Params(); z = flat_rest_state(p)
    >>> geometrically_possible(p, z, "FF"), geometrically_possible(p, z + 0.001, "FF")
    (True, False)
    """
    _check_params(params)
    z = as_state(z, "z")
    _check_combination(combination)
    _check_face(face)
    return bool(_kernels().geometric(_common(params, z, _ZERO3, face), combination_id(combination)))


def corner_state(params, z, face=None) -> dict:
    """Gaps and relative velocities ``(slip, normal)`` of the role corners, as floats.

    Examples
    --------
    >>> from nonprehensile.model.params import Params
    >>> from nonprehensile.model.state import flat_rest_state
    >>> p = Params(); abs(corner_state(p, flat_rest_state(p))["gap_A"]) < 1e-15
    True
    >>> try:
    ...     corner_state(p, [0.0] * 6)
    ... except ValueError as exc:
    ...     print(exc)
    z: expected 12 values (x_o ... thd_m), got shape (6,)
    """
    _check_params(params)
    z = as_state(z, "z")
    _check_face(face)
    cm = _common(params, z, _ZERO3, face).tolist()
    return {
        "gap_A": cm[CM_GAP_A], "gap_B": cm[CM_GAP_B],
        "slip_vel_A": cm[CM_VAX], "normal_vel_A": cm[CM_VAY],
        "slip_vel_B": cm[CM_VBX], "normal_vel_B": cm[CM_VBY],
    }


def _check_combination(combination):
    if not isinstance(combination, str) or combination not in MODE_OF:
        raise ValueError(f"combination: must be one of {', '.join(COMBINATIONS)} (got {combination!r})")



# --------------------------------------------------------------------------- results

@dataclass(frozen=True)
class ContactSolution:
    """Solution of one combination's dynamics at (z, u).

    Attributes
    ----------
    combination : str
    qdd_o : ndarray (3,)
        ``(ẍ_o, ÿ_o, θ̈_o)`` of the object relative to M (NaN when singular).
    object_accel_world : ndarray (3,)
        ``(ẍ, ÿ, φ̈)`` of the object COM in W, ``φ = θ_m + θ_o``.
    forces : Mapping[str, tuple[float, float]]
        ``"A"``/``"B"`` -> ``(f, N)`` in M axes (zero for a free corner).  For FF the
        tangential total is split in proportion to the normals (see module docs).
    total_force : tuple[float, float]
        ``(sum f, sum N)``.
    consistent : bool
        Geometrically possible *and* all inequalities hold (within tolerance).
    geometric : bool
        The contact corners touch (and fixed ones do not slip) at ``z``.
    singular : bool
        The combination's linear system is singular at (z, u).
    margins : Mapping[str, float]
        Inequality margins; each must be >= 0 (up to tolerance): ``N_c`` normal force,
        ``cone_c`` / ``cone`` (FF total) ``mu N - |f|``, ``slip_c`` slip direction
        agreement (velocity, or relative acceleration at onset), ``gap_c`` and
        ``gap_accel_c`` for free corners.
    violations : tuple[str, ...]
        Names of the failed margins (and ``geometry``/``singular``).
    """

    combination: str
    qdd_o: np.ndarray
    object_accel_world: np.ndarray
    forces: Mapping[str, tuple[float, float]]
    total_force: tuple[float, float]
    consistent: bool
    geometric: bool = True
    singular: bool = False
    margins: Mapping[str, float] = field(default_factory=dict)
    violations: tuple[str, ...] = ()

    @property
    def mode(self) -> str:
        """The mode of the combination (grasp, slide, roll, slide-roll, flight)."""
        return MODE_OF[self.combination]


def object_accel_world_from_relative(z, u, qdd_o) -> np.ndarray:
    """World acceleration of the object COM from its palm-relative acceleration.

    ``a_o = a_m + R_m (q̈ + 2 ω J q̇ + α J q - ω² q)``, ``φ̈ = θ̈_m + θ̈_o``.

    Examples
    --------
    >>> from nonprehensile.model.state import make_state
    >>> object_accel_world_from_relative(make_state(), (1.0, 2.0, 3.0), (0.0, 0.0, 0.0))
    array([1., 2., 3.])
    """
    z = as_state(z, "z")
    u = as_input(u, "u")
    qdd = np.asarray(qdd_o, dtype=float) if not isinstance(qdd_o, (str, bytes)) else None
    if qdd is None or qdd.shape != (3,) or not np.all(np.isfinite(qdd)):
        raise ValueError("qdd_o: expected 3 finite numbers (xdd_o, ydd_o, thdd_o)")
    return _object_accel_world(z, u, qdd)


def _object_accel_world(z, u, qdd_o):
    z = np.asarray(z, dtype=float)
    c, s = math.cos(z[TH_M]), math.sin(z[TH_M])
    om, al = z[THD_M], u[UTH]
    x, y, xd, yd = z[X_O], z[Y_O], z[XD_O], z[YD_O]
    rx = qdd_o[0] - 2 * om * yd - al * y - om * om * x
    ry = qdd_o[1] + 2 * om * xd + al * x - om * om * y
    return np.array([u[UX] + c * rx - s * ry, u[UY] + s * rx + c * ry, al + qdd_o[2]])


def _margin_name(kind, corner):
    base = MARGIN_KIND_NAMES[int(kind)]
    return base if corner < 0 else f"{base}_{CORNERS[int(corner)]}"


def _solution(params, z, u, combination, face) -> ContactSolution:
    """The compiled solve of one combination, as a :class:`ContactSolution`."""
    K = _kernels()
    cid = combination_id(combination)
    ws = K.make_ws()
    K.common_into(_pk(params), z, u, _face(params, z, face), ws)
    geometric = bool(K.geometric(ws, cid))
    if not K.solve(cid, ws):
        nan3 = np.full(3, np.nan)
        nan3.flags.writeable = False
        return ContactSolution(combination, nan3, nan3,
                               MappingProxyType({"A": (math.nan, math.nan), "B": (math.nan, math.nan)}),
                               (math.nan, math.nan), False, geometric, True, MappingProxyType({}),
                               ("singular",) + (() if geometric else ("geometry",)))
    n = K.margins_into(ws, cid, ws)
    margins = [(_margin_name(ws[WS_MK + k], ws[WS_MC + k]), float(ws[WS_MV + k]), float(ws[WS_MT + k]))
               for k in range(n)]
    viol = tuple(name for name, v, t in margins if v < -t)
    if not geometric:
        viol = ("geometry",) + viol
    qdd = np.array(ws[WS_SOL + SOL_AX:WS_SOL + SOL_AT + 1])
    f = ws[WS_SOL + SOL_FORCES:WS_SOL + SOL_FORCES + FORCES_SIZE].tolist()
    acc = _object_accel_world(z, u, qdd)
    qdd.flags.writeable = False
    acc.flags.writeable = False
    return ContactSolution(
        combination=combination,
        qdd_o=qdd,
        object_accel_world=acc,
        forces=MappingProxyType({"A": (f[F_A], f[N_A]), "B": (f[F_B], f[N_B])}),
        total_force=(f[F_A] + f[F_B], f[N_A] + f[N_B]),
        consistent=not viol,
        geometric=geometric,
        singular=False,
        margins=MappingProxyType({name: v for name, v, _ in margins}),
        violations=viol,
    )


def contact_terms(comb: str, forces: Mapping[str, Sequence[float]]
                  ) -> tuple[list[tuple[str, float]], list[tuple[str, float, float]]]:
    """What a combination's contact state rests on: ``(corner, N)`` of every corner in
    contact (fixed ``F`` or sliding ``L``/``R``), and ``(corner, f, N)`` of every contact that
    must not slip (a fixed corner; the grasp FF: the totals, corner ``"AB"``).

    ``forces`` maps ``"A"`` and ``"B"`` to ``(f, N)`` in M (a :class:`ContactSolution`'s
    ``forces``).  The FF cone is on the totals because FF is statically indeterminate in the
    split of ``f``.  Read by the plan's contact margins (:mod:`nonprehensile.planning.margins`)
    and its robustness cost (:mod:`nonprehensile.planning.cost`).

    Examples
    --------
    >>> contact_terms("FN", {"A": (0.1, 0.5), "B": (0.0, 0.0)})
    ([('A', 0.5)], [('A', 0.1, 0.5)])
    >>> contact_terms("FF", {"A": (0.1, 0.5), "B": (0.2, 0.25)})[1]
    [('AB', 0.30000000000000004, 0.75)]
    """
    normals = [(c, float(forces[c][1])) for c, letter in zip("AB", comb, strict=True) if letter in "FLR"]
    if comb == "FF":
        (fa, na), (fb, nb) = forces["A"], forces["B"]
        return normals, [("AB", float(fa + fb), float(na + nb))]
    return normals, [(c, float(forces[c][0]), float(forces[c][1]))
                     for c, letter in zip("AB", comb, strict=True) if letter == "F"]


def contact_dynamics(params, z, u, combination: str, face: int | None = None) -> ContactSolution:
    """Dynamics of one contact combination by world-frame Newton–Euler.

    Unknowns: the object's world acceleration ``(a_x, a_y, φ̈)`` and the contact force
    unknowns of the combination.  Equations::

        m a_o   = m (0, -g) + Σ_i R(θ_m) (f_i, N_i)
        I_o φ̈  = Σ_i r_i × R(θ_m) (f_i, N_i)            r_i: corner i from the COM, in W
        s̈_i    = R(θ_m)ᵀ [d̈_i - 2 θ̇_m J ḋ_i - θ̈_m J d_i - θ̇_m² d_i] = 0   (constrained axes)

    with ``d_i = p_i - p_m`` the corner relative to the palm origin in W.  Sliding
    corners carry ``f_i = ±mu N_i`` (L: +, R: -); free corners carry nothing.

    Parameters
    ----------
    params : Params
    z : array_like (12,)
    u : array_like (3,)
        Palm acceleration ``(ẍ_m, ÿ_m, θ̈_m)`` in W.
    combination : str
        One of :data:`COMBINATIONS`.
    face : int, optional
        Face index for the corner roles (default from ``θ_o``).

    Returns
    -------
    ContactSolution

    Examples
    --------
    Horizontal palm at rest, object flat: the palm pushes +x at 4.3 m/s², the grasp holds.

    >>> from nonprehensile.model.params import Params
    >>> from nonprehensile.model.state import flat_rest_state
    >>> p = Params(); z = flat_rest_state(p)
    >>> sol = contact_dynamics(p, z, (4.3, 0.0, 0.0), "FF")
    >>> sol.consistent, (np.round(sol.object_accel_world, 9) + 0.0).tolist()   # + 0.0: no -0.0
    (True, [4.3, 0.0, 0.0])
    """
    _check_params(params)
    z = as_state(z, "z")
    u = as_input(u, "u")
    _check_combination(combination)
    _check_face(face)
    return _solution(params, z, u, combination, face)


def contact_dynamics_palm_frame(params, z, u, combination: str, face: int | None = None) -> ContactSolution:
    """Dynamics of one combination in the palm frame M with fictitious forces.

    The thesis's formulation (chapter 5), corrected::

        m q̈_o            = Σ_i (f_i, N_i) + m R_mᵀ (0, -g) - F_fic
        I_o (θ̈_o + θ̈_m) = Σ_i ρ_i × (f_i, N_i)        ρ_i: corner i from the COM, in M
        s̈_i = q̈_o + θ̈_o J ρ_i - θ̇_o² ρ_i = 0         (constrained axes)

    Moments are taken about the COM (erratum 3); for FF the normals satisfy
    :func:`grasp_normal_forces` (erratum 1).  This is the form the compiled solve reduces to
    the contact unknowns, so this is the same computation as :func:`contact_dynamics`
    (kept under its name for callers); the tests check both against independent world-frame
    and full palm-frame systems.

    Examples
    --------
    >>> from nonprehensile.model.params import Params
    >>> from nonprehensile.model.state import flat_rest_state
    >>> p = Params(); z = flat_rest_state(p); u = (1.0, 0.5, 3.0)
    >>> a = contact_dynamics_palm_frame(p, z, u, "FN").qdd_o
    >>> b = contact_dynamics(p, z, u, "FN").qdd_o
    >>> bool(np.allclose(a, b, atol=1e-12))
    True
    """
    return contact_dynamics(params, z, u, combination, face)


# ---------------------------------------------------------------- the thesis's M form

def fictitious_forces(params, z, u) -> dict[str, np.ndarray]:
    """Fictitious forces on the object in the palm frame M (Appendix A, corrected).

    ``F_ine = m R_mᵀ a_m``, ``F_cor = 2 m θ̇_m J q̇_o`` (erratum 2: no position-angle
    projection), ``F_eul = m θ̈_m J q_o``, ``F_cen = -m θ̇_m² q_o``; the equation of motion
    is ``m q̈_o = F_contact + m R_mᵀ g - (F_ine + F_cor + F_eul + F_cen)``.

    Examples
    --------
    >>> from nonprehensile.model.params import Params
    >>> from nonprehensile.model.state import make_state
    >>> ff = fictitious_forces(Params(), make_state(qd_o=(1.0, 0, 0), qd_m=(0, 0, 2.0)), (0, 0, 0))
    >>> (ff["coriolis"] + 0.0).tolist()          # 2 m ω J q̇ = 2*0.075*2*(0, 1)
    [0.0, 0.3]
    """
    _check_params(params)
    return _fictitious(params, as_state(z, "z"), as_input(u, "u"))


def _fictitious(params, z, u):
    m = params.m
    z = np.asarray(z, dtype=float)
    c, s = math.cos(z[TH_M]), math.sin(z[TH_M])
    q = z[X_O:Y_O + 1]
    om, al = z[THD_M], float(u[UTH])
    Jq = np.array([-z[Y_O], z[X_O]])  # J q: q turned by +90 degrees
    Jqd = np.array([-z[YD_O], z[XD_O]])
    return {
        "inertial": m * np.array([c * u[UX] + s * u[UY], -s * u[UX] + c * u[UY]]),
        "coriolis": 2.0 * m * om * Jqd,
        "euler": m * al * Jq,
        "centrifugal": -m * om * om * q,
    }


def grasp_normal_forces(params, f: float, N: float, thdd_m: float) -> tuple[float, float]:
    """Corner normal forces of a grasp flat on face 0 from the totals (erratum 1, corrected
    (5.18)).

    With face 0's corners A = (a_x, -h), B = (b_x, -h) in B (the object's shape),
    ``N_1 = (b_x N + h f - I_o θ̈_m) / (b_x - a_x)`` at corner A and
    ``N_2 = (-a_x N - h f + I_o θ̈_m) / (b_x - a_x)`` at corner B
    (:func:`nonprehensile.model.grasp_flow.ff_normals`, the one implementation, with the
    body torque ``I_o θ̈_m``); for the rectangle ``(l_o N ± w_o f ∓ I_o θ̈_m) / (2 l_o)``.

    Examples
    --------
    Tipping threshold: with ``f = m a`` and ``N = m g``, ``N_2 = 0`` at ``a = g (-a_x) / h``.

    >>> from nonprehensile.model.params import Params
    >>> p = Params(); a = p.g * -p.shape.face_corners(0)[0][0] / p.shape.rest_height(0)
    >>> abs(grasp_normal_forces(p, p.m * a, p.m * p.g, 0.0)[1]) < 1e-15
    True
    """
    _check_params(params)
    f, N, thdd_m = _check_number("f", f), _check_number("N", N), _check_number("thdd_m", thdd_m)
    # the one formula is the grasp flow's compiled one (imported on use: no Numba at import);
    # the body torque that turns the flat block with the palm is I_o θ̈_m
    from .grasp_flow import ff_normals

    shape = params.shape
    (ax, _), (bx, _) = shape.face_corners(0)
    n_a, n_b = ff_normals(ax, bx, shape.rest_height(0), f, N, shape.inertia * thdd_m)
    return float(n_a), float(n_b)


# ----------------------------------------------------------------------- flow map

def state_derivative(params, z, u, combination: str, face: int | None = None) -> np.ndarray:
    """Time derivative of ``z`` under one combination (fast path, no consistency check).

    ``ż = (q̇_o, q̈_o, q̇_m, u)``.  Returns NaNs for the object accelerations when the
    combination's system is singular.

    Examples
    --------
    >>> from nonprehensile.model.params import Params
    >>> from nonprehensile.model.state import flat_rest_state
    >>> p = Params(); z = flat_rest_state(p)
    >>> zd = state_derivative(p, z, (0.0, 0.0, 0.0), "FF")
    >>> bool(np.allclose(zd, 0.0))
    True
    """
    _check_params(params)
    za, ua = _state_input_arrays(z, u)
    _check_combination(combination)
    _check_face(face)
    return _kernels().derivative(_pk(params), za, ua, combination_id(combination), _face(params, za, face))
