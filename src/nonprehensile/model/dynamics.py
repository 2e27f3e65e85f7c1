"""Forward dynamics of the ten contact combinations of the palm–object system.

Every combination is one small linear problem (see docs/model.md): Newton–Euler for
the object with the unknown contact forces, plus one constraint row per contact
direction (a fixed corner has zero relative acceleration in both palm axes, a sliding
corner in the normal axis only, with its friction on the cone edge opposing the slip).

Three implementations of the same physics are provided, and tested against each other:

* :func:`contact_dynamics` – the reference: world-frame Newton–Euler, corner relative
  accelerations from world kinematics, full linear system (NumPy).
* :func:`contact_dynamics_palm_frame` – the thesis's form in the palm frame M with the
  fictitious forces (inertial, Coriolis, Euler, centrifugal; with the errata of
  the thesis's equations corrected as listed in docs/model.md).
* :func:`state_derivative` (and the fast path behind :func:`active_combinations`) – the
  same palm-frame equations reduced to the contact unknowns only (a Delassus-type system
  of size <= 3) and written with plain floats, because the simulator and the planners
  call it in hot loops.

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
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from .state import THD_M, THD_O, TH_M, TH_O, X_M, X_O, XD_M, XD_O, Y_M, Y_O, YD_M, YD_O, as_input, as_state
from .geometry import _role_corners_body_tuple
from .params import Params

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
]

from .constants import COMBINATIONS, CORNERS, GAP_TOL, MODE_OF, MODES, REL_TOL, VEL_TOL  # noqa: E402


def _params_tuple(params):
    return params.packed if hasattr(params, "packed") else tuple(params)


def _as_list(x):
    return x.tolist() if isinstance(x, np.ndarray) else list(x)


# ------------------------------------------------------------ checks of public arguments
#
# The public functions below check what a caller hands in (one-line ValueErrors naming the
# argument); the internal helpers (``_common``, ``_solve_fast``, ...) that the guards,
# impacts and the simulator call in loops do not.

def _check_params(params):
    # ``type(...) is`` first: isinstance on a pydantic model goes through ABCMeta (~1 µs)
    if type(params) is not Params and not isinstance(params, Params):
        raise ValueError(f"params: expected a Params, got {type(params).__name__}")
    return params.packed


def _check_face(face):
    if face is not None and (isinstance(face, (bool, np.bool_)) or not isinstance(face, (int, np.integer))):
        raise ValueError(f"face: expected an integer face index or None, got {face!r}")


def _check_number(name, v):
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name}: expected a number, got {type(v).__name__}")
    if not math.isfinite(v):
        raise ValueError(f"{name}: must be finite (got {v})")
    return float(v)


def _state_input_lists(z, u):
    """``(z, u)`` as lists, checked: 12 and 3 finite numbers.  A cheap test first (this runs
    in the reference simulator's flow map); anything it cannot vouch for goes through
    :func:`~nonprehensile.model.state.as_state` / ``as_input`` for the exact message."""
    try:
        zl = _as_list(z)
        ul = _as_list(u)
        if len(zl) == 12 and len(ul) == 3 and math.isfinite(sum(zl) + sum(ul)):
            return zl, ul
    except (TypeError, ValueError):
        pass
    return as_state(z, "z").tolist(), as_input(u, "u").tolist()


# ----------------------------------------------------------------------------- kinematics

def _common(pk, z, u, face):
    """Quantities shared by all combinations at (z, u), as plain floats.

    Palm-frame free accelerations (no contact force): the object falls with gravity and
    the fictitious accelerations act, ``q̈0 = R_mᵀ g - F_fic/m``, ``θ̈0 = -θ̈_m``.
    """
    m, mu, g, l_o, w_o, l_m, w_m, I = pk
    x, y, th, xd, yd, thd = z[0], z[1], z[2], z[3], z[4], z[5]
    thm, om = z[8], z[11]
    ux, uy, al = u[0], u[1], u[2]
    c, s = math.cos(thm), math.sin(thm)
    # fictitious acceleration per unit mass (inertial + Coriolis + Euler + centrifugal),
    # F_fic/m = R_mᵀ a_m + 2 ω J q̇ + α J q - ω² q
    ffx = c * ux + s * uy - 2.0 * om * yd - al * y - om * om * x
    ffy = -s * ux + c * uy + 2.0 * om * xd + al * x - om * om * y
    q0x = -g * s - ffx
    q0y = -g * c - ffy
    t0 = -al
    (cax, cay), (cbx, cby) = _role_corners_body_tuple(l_o, w_o, th, face)
    ct, st = math.cos(th), math.sin(th)
    rAx, rAy = ct * cax - st * cay, st * cax + ct * cay
    rBx, rBy = ct * cbx - st * cby, st * cbx + ct * cby
    gapA = y + rAy - w_m
    gapB = y + rBy - w_m
    # corner velocity relative to M: q̇ + θ̇ J ρ
    vAx, vAy = xd - thd * rAy, yd + thd * rAx
    vBx, vBy = xd - thd * rBy, yd + thd * rBx
    scale = g + abs(ux) + abs(uy) + abs(al) * (l_m + abs(x) + abs(y)) + om * om * (abs(x) + abs(y)) \
        + abs(om * xd) + abs(om * yd) + thd * thd * (l_o + w_o) + 1.0
    tol_a = REL_TOL * scale
    return (m, mu, I, q0x, q0y, t0, rAx, rAy, rBx, rBy, thd, gapA, gapB,
            vAx, vAy, vBx, vBy, tol_a * m, tol_a)


def _solve_small(A, b):
    """Gaussian elimination with partial pivoting for n <= 3 (plain floats).

    Returns None when the matrix is (numerically) singular.
    """
    n = len(b)
    A = [row[:] for row in A]
    b = b[:]
    big = max(abs(v) for row in A for v in row) or 1.0
    for k in range(n):
        p = max(range(k, n), key=lambda r: abs(A[r][k]))
        if abs(A[p][k]) <= 1e-12 * big:
            return None
        if p != k:
            A[k], A[p] = A[p], A[k]
            b[k], b[p] = b[p], b[k]
        for r in range(k + 1, n):
            f = A[r][k] / A[k][k]
            if f:
                for cc in range(k, n):
                    A[r][cc] -= f * A[k][cc]
                b[r] -= f * b[k]
    xs = [0.0] * n
    for k in range(n - 1, -1, -1):
        acc = b[k]
        for cc in range(k + 1, n):
            acc -= A[k][cc] * xs[cc]
        xs[k] = acc / A[k][k]
    return xs


def _structure(combination, mu, rA, rB):
    """Force generators and constraint rows of a combination.

    Returns ``(gens, rows)``: ``gens`` is a list of ``(rho, (gx, gy))`` – a unit of the
    unknown applies force ``(gx, gy)`` (M axes) at offset ``rho`` from the COM; ``rows``
    is a list of ``(rho_i, (nx, ny))`` – the relative acceleration of the corner at
    ``rho_i`` along ``n`` must vanish.
    """
    if combination == "FF":
        mid = (0.5 * (rA[0] + rB[0]), 0.5 * (rA[1] + rB[1]))
        # the total tangential force acts along the (common) bottom line; its moment
        # arm is the corners' common palm-normal offset, the midpoint's.
        gens = [(mid, (1.0, 0.0)), (rA, (0.0, 1.0)), (rB, (0.0, 1.0))]
        rows = [(rA, (1.0, 0.0)), (rA, (0.0, 1.0)), (rB, (0.0, 1.0))]
        return gens, rows
    gens, rows = [], []
    for letter, r in zip(combination, (rA, rB)):
        if letter == "F":
            gens += [(r, (1.0, 0.0)), (r, (0.0, 1.0))]
            rows += [(r, (1.0, 0.0)), (r, (0.0, 1.0))]
        elif letter == "L":
            gens.append((r, (mu, 1.0)))
            rows.append((r, (0.0, 1.0)))
        elif letter == "R":
            gens.append((r, (-mu, 1.0)))
            rows.append((r, (0.0, 1.0)))
    return gens, rows


def _forces_from_lambda(combination, mu, lam):
    """Per-corner (f, N) in M from the unknowns of :func:`_structure`."""
    if combination == "FF":
        f, nA, nB = lam
        tot = nA + nB
        if abs(tot) > 0.0:
            return (f * nA / tot, nA), (f * nB / tot, nB)
        return (0.5 * f, nA), (0.5 * f, nB)
    out = []
    k = 0
    for letter in combination:
        if letter == "F":
            out.append((lam[k], lam[k + 1]))
            k += 2
        elif letter == "L":
            out.append((mu * lam[k], lam[k]))
            k += 1
        elif letter == "R":
            out.append((-mu * lam[k], lam[k]))
            k += 1
        else:
            out.append((0.0, 0.0))
    return out[0], out[1]


def _solve_fast(cm, combination):
    """Fast palm-frame solve.  Returns ``(qddx, qddy, thdd, (fA, NA), (fB, NB), lam)``
    or None when the combination's system is singular."""
    m, mu, I, q0x, q0y, t0, rAx, rAy, rBx, rBy, thd = cm[:11]
    if combination == "NN":
        return q0x, q0y, t0, (0.0, 0.0), (0.0, 0.0), []
    rA, rB = (rAx, rAy), (rBx, rBy)
    gens, rows = _structure(combination, mu, rA, rB)
    inv_m, inv_I, w2 = 1.0 / m, 1.0 / I, thd * thd
    A, b = [], []
    for ri, (nx, ny) in rows:
        jx, jy = -ri[1], ri[0]  # J rho_i
        row = []
        for rj, (gx, gy) in gens:
            tau = (rj[0] * gy - rj[1] * gx) * inv_I
            row.append(nx * (gx * inv_m + tau * jx) + ny * (gy * inv_m + tau * jy))
        A.append(row)
        # free relative acceleration of the corner: q̈0 + θ̈0 J ρ - θ̇² ρ
        b.append(-(nx * (q0x + t0 * jx - w2 * ri[0]) + ny * (q0y + t0 * jy - w2 * ri[1])))
    lam = _solve_small(A, b)
    if lam is None:
        return None
    ax, ay, at = q0x, q0y, t0
    for (rj, (gx, gy)), lj in zip(gens, lam):
        ax += gx * lj * inv_m
        ay += gy * lj * inv_m
        at += (rj[0] * gy - rj[1] * gx) * lj * inv_I
    fa, fb = _forces_from_lambda(combination, mu, lam)
    return ax, ay, at, fa, fb, lam


# ---------------------------------------------------------------------- consistency rules

def _touching(cm, i):
    gap = cm[11 + i]
    vy = cm[14 + 2 * i]
    return abs(gap) <= GAP_TOL and abs(vy) <= VEL_TOL


def _geometric(cm, combination):
    for i, letter in enumerate(combination):
        if letter == "N":
            continue
        if not _touching(cm, i):
            return False
        if letter == "F" and abs(cm[13 + 2 * i]) > VEL_TOL:
            return False
    return True


def _margins(cm, combination, sol):
    """Inequality margins (>= -tolerance means satisfied) of a solved combination.

    Returns a list of ``(name, value, tolerance)``.
    """
    m, mu, I, q0x, q0y, t0, rAx, rAy, rBx, rBy, thd = cm[:11]
    tol_f, tol_a = cm[17], cm[18]
    ax, ay, at, fa, fb = sol[:5]
    out = []
    w2 = thd * thd
    if combination == "FF":
        f = fa[0] + fb[0]
        out.append(("N_A", fa[1], tol_f))
        out.append(("N_B", fb[1], tol_f))
        out.append(("cone", mu * (fa[1] + fb[1]) - abs(f), tol_f))
        return out
    for i, (letter, fN, r) in enumerate(zip(combination, (fa, fb), ((rAx, rAy), (rBx, rBy)))):
        c = CORNERS[i]
        # relative corner acceleration s̈_i = q̈ + θ̈ J ρ - θ̇² ρ
        sax = ax - at * r[1] - w2 * r[0]
        say = ay + at * r[0] - w2 * r[1]
        if letter == "F":
            out.append((f"N_{c}", fN[1], tol_f))
            out.append((f"cone_{c}", mu * fN[1] - abs(fN[0]), tol_f))
        elif letter in "LR":
            sign = -1.0 if letter == "L" else 1.0  # L: slip velocity must be <= 0
            out.append((f"N_{c}", fN[1], tol_f))
            v = cm[13 + 2 * i]
            if abs(v) > VEL_TOL:
                out.append((f"slip_{c}", sign * v, 0.0))
            else:
                # at onset the slip must *start* in the direction the friction opposes
                out.append((f"slip_{c}", sign * sax, tol_a))
        else:
            gap = cm[11 + i]
            out.append((f"gap_{c}", gap, GAP_TOL))
            if abs(gap) <= GAP_TOL and abs(cm[14 + 2 * i]) <= VEL_TOL:
                out.append((f"gap_accel_{c}", say, tol_a))
    return out


def _is_consistent_fast(cm, combination):
    if not _geometric(cm, combination):
        return False
    sol = _solve_fast(cm, combination)
    if sol is None:
        return False
    for _, v, tol in _margins(cm, combination, sol):
        if v < -tol:
            return False
    return True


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
    pk = _check_params(params)
    z = as_state(z, "z")
    _check_combination(combination)
    _check_face(face)
    cm = _common(pk, z.tolist(), (0.0, 0.0, 0.0), face)
    return _geometric(cm, combination)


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
    pk = _check_params(params)
    z = as_state(z, "z")
    _check_face(face)
    cm = _common(pk, z.tolist(), (0.0, 0.0, 0.0), face)
    return {
        "gap_A": cm[11], "gap_B": cm[12],
        "slip_vel_A": cm[13], "normal_vel_A": cm[14],
        "slip_vel_B": cm[15], "normal_vel_B": cm[16],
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
    om, al = z[THD_M], u[2]
    x, y, xd, yd = z[X_O], z[Y_O], z[XD_O], z[YD_O]
    rx = qdd_o[0] - 2 * om * yd - al * y - om * om * x
    ry = qdd_o[1] + 2 * om * xd + al * x - om * om * y
    return np.array([u[0] + c * rx - s * ry, u[1] + s * rx + c * ry, al + qdd_o[2]])


def _finish(params, z, u, combination, qdd, forces_pair, singular, face):
    cm = _common(_params_tuple(params), _as_list(z), _as_list(u), face)
    geometric = _geometric(cm, combination)
    fa, fb = forces_pair
    if singular:
        nan3 = np.full(3, np.nan)
        return ContactSolution(combination, nan3, nan3.copy(),
                               MappingProxyType({"A": (math.nan, math.nan), "B": (math.nan, math.nan)}),
                               (math.nan, math.nan), False, geometric, True, MappingProxyType({}),
                               ("singular",) + (() if geometric else ("geometry",)))
    margins = _margins(cm, combination, (qdd[0], qdd[1], qdd[2], fa, fb))
    viol = tuple(n for n, v, t in margins if v < -t)
    if not geometric:
        viol = ("geometry",) + viol
    qdd = np.asarray(qdd, dtype=float)
    return ContactSolution(
        combination=combination,
        qdd_o=qdd,
        object_accel_world=_object_accel_world(z, u, qdd),
        forces=MappingProxyType({"A": (float(fa[0]), float(fa[1])), "B": (float(fb[0]), float(fb[1]))}),
        total_force=(float(fa[0] + fb[0]), float(fa[1] + fb[1])),
        consistent=not viol,
        geometric=geometric,
        singular=False,
        margins=MappingProxyType({n: float(v) for n, v, _ in margins}),
        violations=viol,
    )


# ------------------------------------------------------------ reference: world frame

def _solve_well_posed(A, b):
    """``solve(A, b)``, or ``None`` when A is singular or ill-conditioned (cond > 1e12)."""
    try:
        if np.linalg.cond(A) > 1e12:
            return None
        return np.linalg.solve(A, b)
    except np.linalg.LinAlgError:
        return None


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
    >>> sol.consistent, np.round(sol.object_accel_world, 9).tolist()
    (True, [4.3, 0.0, 0.0])
    """
    pk = _check_params(params)
    z = as_state(z, "z")
    u = as_input(u, "u")
    _check_combination(combination)
    _check_face(face)
    m, mu, g, l_o, w_o, l_m, w_m, I = pk
    Rm = np.array([[math.cos(z[TH_M]), -math.sin(z[TH_M])], [math.sin(z[TH_M]), math.cos(z[TH_M])]])
    Jm = np.array([[0.0, -1.0], [1.0, 0.0]])
    phi = z[TH_M] + z[TH_O]
    Rphi = np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])
    p_m = z[X_M:Y_M + 1]
    v_m = z[XD_M:YD_M + 1]
    om, al = z[THD_M], u[2]
    a_m = u[:2]
    p_o = p_m + Rm @ z[X_O:Y_O + 1]
    v_o = v_m + Rm @ (z[XD_O:YD_O + 1] + om * (Jm @ z[X_O:Y_O + 1]))
    phid = om + z[THD_O]
    cA, cB = _role_corners_body_tuple(l_o, w_o, z[TH_O], face)
    rW = {"A": Rphi @ np.array(cA), "B": Rphi @ np.array(cB)}

    # generators and rows as in the fast path, but everything in world quantities
    rho_M = {k: Rm.T @ v for k, v in rW.items()}
    gens_M, rows_M = _structure(combination, mu, tuple(rho_M["A"]), tuple(rho_M["B"]))

    def which(rho):  # map an offset back to its world vector (FF midpoint included)
        return Rm @ np.asarray(rho)

    n_lam = len(gens_M)
    n = 3 + n_lam
    A = np.zeros((n, n))
    b = np.zeros(n)
    # Newton: m a - Σ R G λ = m g ;  Euler: I φ̈ - Σ (r × R G) λ = 0
    A[0, 0] = A[1, 1] = m
    A[2, 2] = I
    b[:2] = (0.0, -m * g)
    for j, (rho, gvec) in enumerate(gens_M):
        Fw = Rm @ np.asarray(gvec)
        rw = which(rho)
        A[0:2, 3 + j] = -Fw
        A[2, 3 + j] = -(rw[0] * Fw[1] - rw[1] * Fw[0])
    # constraint rows: nᵀ s̈_i = 0 with s̈_i affine in (a, φ̈)
    for k, (rho, nvec) in enumerate(rows_M):
        rw = which(rho)
        d = p_o + rw - p_m
        dd = v_o + phid * (Jm @ rw) - v_m
        nW = Rm @ np.asarray(nvec)  # nᵀ R_mᵀ x = (R_m n)ᵀ x
        # d̈_i = a + φ̈ J r - φ̇² r - a_m
        const = -phid ** 2 * rw - a_m - 2 * om * (Jm @ dd) - al * (Jm @ d) - om ** 2 * d
        A[3 + k, 0:2] = nW
        A[3 + k, 2] = nW @ (Jm @ rw)
        b[3 + k] = -nW @ const
    xsol = _solve_well_posed(A, b)
    if xsol is None:
        return _finish(params, z, u, combination, None, ((0, 0), (0, 0)), True, face)
    a_o, phidd = xsol[:2], xsol[2]
    lam = list(xsol[3:])
    fa, fb = _forces_from_lambda(combination, mu, lam) if combination != "NN" else ((0.0, 0.0), (0.0, 0.0))
    # relative acceleration of the COM in M: q̈ = R_mᵀ(a_o - a_m) - 2ω J q̇ - α J q + ω² q
    q = z[X_O:Y_O + 1]
    qd = z[XD_O:YD_O + 1]
    qdd_xy = Rm.T @ (a_o - a_m) - 2 * om * (Jm @ qd) - al * (Jm @ q) + om ** 2 * q
    qdd = (qdd_xy[0], qdd_xy[1], phidd - al)
    return _finish(params, z, u, combination, qdd, (fa, fb), False, face)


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
    qd = z[XD_O:YD_O + 1]
    om, al = z[THD_M], float(u[2])
    Jq = np.array([-q[1], q[0]])
    Jqd = np.array([-qd[1], qd[0]])
    return {
        "inertial": m * np.array([c * u[0] + s * u[1], -s * u[0] + c * u[1]]),
        "coriolis": 2.0 * m * om * Jqd,
        "euler": m * al * Jq,
        "centrifugal": -m * om * om * q,
    }


def contact_dynamics_palm_frame(params, z, u, combination: str, face: int | None = None) -> ContactSolution:
    """Dynamics of one combination in the palm frame M with fictitious forces.

    The thesis's formulation (chapter 5), corrected::

        m q̈_o            = Σ_i (f_i, N_i) + m R_mᵀ (0, -g) - F_fic
        I_o (θ̈_o + θ̈_m) = Σ_i ρ_i × (f_i, N_i)        ρ_i: corner i from the COM, in M
        s̈_i = q̈_o + θ̈_o J ρ_i - θ̇_o² ρ_i = 0         (constrained axes)

    Moments are taken about the COM (erratum 3); for FF the normals satisfy
    :func:`grasp_normal_forces` (erratum 1).  Must agree with :func:`contact_dynamics`.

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
    pk = _check_params(params)
    z = as_state(z, "z")
    u = as_input(u, "u")
    _check_combination(combination)
    _check_face(face)
    m, mu, g, l_o, w_o, l_m, w_m, I = pk
    c, s = math.cos(z[TH_M]), math.sin(z[TH_M])
    F_fic = sum(_fictitious(params, z, u).values())
    grav = m * np.array([-s * g, -c * g])  # m R_mᵀ (0, -g)
    cA, cB = _role_corners_body_tuple(l_o, w_o, z[TH_O], face)
    ct, st = math.cos(z[TH_O]), math.sin(z[TH_O])
    Ro = np.array([[ct, -st], [st, ct]])
    rA, rB = tuple(Ro @ cA), tuple(Ro @ cB)
    gens, rows = _structure(combination, mu, rA, rB)
    thd = z[THD_O]
    n = 3 + len(gens)
    A = np.zeros((n, n))
    b = np.zeros(n)
    A[0, 0] = A[1, 1] = m
    A[2, 2] = I
    b[:2] = grav - F_fic
    b[2] = -I * u[2]
    for j, (rho, (gx, gy)) in enumerate(gens):
        A[0, 3 + j] = -gx
        A[1, 3 + j] = -gy
        A[2, 3 + j] = -(rho[0] * gy - rho[1] * gx)
    for k, (rho, (nx, ny)) in enumerate(rows):
        A[3 + k, 0] = nx
        A[3 + k, 1] = ny
        A[3 + k, 2] = nx * (-rho[1]) + ny * rho[0]
        b[3 + k] = thd * thd * (nx * rho[0] + ny * rho[1])
    xsol = _solve_well_posed(A, b)
    if xsol is None:
        return _finish(params, z, u, combination, None, ((0, 0), (0, 0)), True, face)
    lam = list(xsol[3:])
    fa, fb = _forces_from_lambda(combination, mu, lam) if combination != "NN" else ((0.0, 0.0), (0.0, 0.0))
    return _finish(params, z, u, combination, tuple(xsol[:3]), (fa, fb), False, face)


def grasp_normal_forces(params, f: float, N: float, thdd_m: float) -> tuple[float, float]:
    """Corner normal forces of a flat grasp from the totals (erratum 1, corrected (5.18)).

    ``N_1 = (l_o N + w_o f - I_o θ̈_m) / (2 l_o)`` at corner A and
    ``N_2 = (l_o N - w_o f + I_o θ̈_m) / (2 l_o)`` at corner B.

    Examples
    --------
    Tipping threshold: with ``f = m a`` and ``N = m g``, ``N_2 = 0`` at ``a = g l_o / w_o``.

    >>> from nonprehensile.model.params import Params
    >>> p = Params(); a = p.g * p.l_o / p.w_o
    >>> abs(grasp_normal_forces(p, p.m * a, p.m * p.g, 0.0)[1]) < 1e-15
    True
    """
    _check_params(params)
    f, N, thdd_m = _check_number("f", f), _check_number("N", N), _check_number("thdd_m", thdd_m)
    l_o, w_o, I = params.l_o, params.w_o, params.I_o
    return ((l_o * N + w_o * f - I * thdd_m) / (2 * l_o),
            (l_o * N - w_o * f + I * thdd_m) / (2 * l_o))


# ----------------------------------------------------------------------- fast path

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
    pk = _check_params(params)
    zl, ul = _state_input_lists(z, u)
    _check_combination(combination)
    _check_face(face)
    cm = _common(pk, zl, ul, face)
    sol = _solve_fast(cm, combination)
    if sol is None:
        ax = ay = at = math.nan
    else:
        ax, ay, at = sol[0], sol[1], sol[2]
    return np.array([zl[3], zl[4], zl[5], ax, ay, at, zl[9], zl[10], zl[11], ul[0], ul[1], ul[2]])
