"""Numba kernels of the palm–object model: the product's only implementation of its physics.

Every formula of the model is written once, here, on flat float arrays whose layouts are
named in :mod:`nonprehensile.model.layout`: the corner kinematics (role corners, offsets,
gaps, relative velocities: :func:`common_into`), the contact solve of a combination
(:func:`solve`), its inequality margins and the wrench-cone tests (:func:`margins_into`,
:func:`consistent`), the plastic impact solve (:func:`impact_all`, :func:`impact`) and the
guard values (:func:`guard_values_into`).  The typed Python API of :mod:`.dynamics`,
:mod:`.guards`, :mod:`.impacts`, :mod:`.geometry` and :mod:`.modes` wraps these; the
independent reference formulations that check them live in ``tests/reference/``.  With
``NUMBA_DISABLE_JIT=1`` everything runs as plain Python (for debugging).

The flow-segment integrator (DOP853 with dense output and event location) is the hybrid
core's, :mod:`nonprehensile.hybrid.compiled`; :func:`flow_adapter` and :func:`guards_adapter`
at the end of this module hand it the model's flow map and guard values.

Conventions: a combination is its index in :data:`~nonprehensile.model.constants.COMBINATIONS`;
corner letters are coded ``0 N, 1 F, 2 L, 3 R`` (:data:`LETTERS`); ``pk`` is
``Params.packed_array`` (``P_*`` slots); ``ws`` is a scratch array from :func:`make_ws`
(``WS_*`` slots; ``ws[WS_CM:]`` holds the common quantities ``CM_*``).

What other packages may call (stable names; the old private ones are kept as aliases):
:data:`LETTERS`, :data:`FF_ID`, :data:`NN_ID`, :func:`make_ws`, :func:`common_into`,
:func:`solve`, :func:`consistent`, :func:`derivative_into`, :func:`guard_values_into` and the
``WS_*`` offsets of :mod:`.layout`.
"""

from __future__ import annotations

import functools
import hashlib
import math
import re
import types
from pathlib import Path
from typing import Any

import numpy as np
from numba import njit as _njit

from .constants import COMBINATIONS, GAP_TOL, IMPACT_GAP_TOL, REL_TOL, REST_SPEED, VEL_TOL
from .layout import (
    CM_ATOL, CM_FTOL, CM_GAP_A, CM_GAP_B, CM_I, CM_M, CM_MU, CM_Q0X, CM_Q0Y, CM_RAX, CM_RAY,
    CM_RBX, CM_RBY, CM_SIZE, CM_T0, CM_THD, CM_VAX, CM_VAY, CM_VBX, CM_VBY, CM_XD, CM_YD,
    F_A, F_B, FORCES_SIZE, G_BOTH, G_CONE, G_FLIP, G_GAP, G_NORMAL, G_PALM_END, G_SLIPV,
    G_TOTAL_NORMAL, GR_CORNER, GR_KIND, GR_SIGN, MG_CONE, MG_GAP, MG_GAP_ACCEL, MG_N, MG_SLIP,
    FACE_SIZE, FC_AX, FC_AY, FC_BX, FC_BY, FC_EXT_CCW, FC_EXT_CW, FC_HEIGHT, FC_REST,
    N_A, N_B, P_G, P_I, P_LM, P_M, P_MU, P_SHAPE, P_WM, SH_FACES, SH_N, SH_REACH, SOL_AT, SOL_AX, SOL_AY, SOL_FORCES,
    STATE_DIM, TH_M, TH_O, THD_M, THD_O, UTH, UX, UY, WS_AM, WS_BV, WS_CM, WS_F4,
    WS_GR, WS_GV, WS_LAM, WS_MC, WS_MK, WS_MT, WS_MV, WS_RN, WS_RR, WS_SIZE, WS_SOL, X_M, X_O,
    XD_M, XD_O, Y_M, Y_O, YD_M, YD_O, GUARD_ROW_SIZE, PI_COMB, PI_FACE, PI_SPEC,
)

#: what other packages (the planner's kernels) may call; scratch offsets are layout.WS_*
__all__ = [
    "source_digest", "cached_njit", "COMPILED_SUBPACKAGES",
    "LETTERS", "FF_ID", "NN_ID", "IMPACT_GAP_TOL", "WS_SOL", "WS_CM", "WS_SIZE",
    "L_N", "L_F", "L_L", "L_R",
    "make_ws", "role_corners", "rest_angle", "rest_height", "exterior_angle",
    "common", "common_into", "solve", "margins_into", "consistent",
    "geometric", "classify_mask", "derivative", "derivative_into", "impact", "impact_all",
    "guard_values", "guard_values_into", "flow_adapter", "guards_adapter",
    "project_into", "project", "jump_map", "JM_CHOSEN", "JM_NONE", "JM_NO_IMPULSE",
    "G_NORMAL", "G_TOTAL_NORMAL", "G_CONE", "G_SLIPV", "G_GAP", "G_PALM_END", "G_FLIP", "G_BOTH",
]

#: corner letter codes
L_N, L_F, L_L, L_R = range(4)
_CODE = {"N": L_N, "F": L_F, "L": L_L, "R": L_R}
#: letters of each combination, (10, 2)
LETTERS = np.array([[_CODE[c] for c in comb] for comb in COMBINATIONS], dtype=np.int64)
FF_ID = COMBINATIONS.index("FF")
NN_ID = COMBINATIONS.index("NN")
N_COMBINATIONS = len(COMBINATIONS)


# ------------------------------------------------------------------- Numba's disk cache
#
# Numba keys a cached function on its own bytecode and its own file's time stamp only: a
# change in a function it calls from another file (or in a constant it froze at compile
# time, such as a layout slot) does not invalidate it, and a stale copy would run the old
# physics.  The rule here: every cached compiled entry point of the package is cached under
# a name that carries :func:`source_digest`, a hash of every ``.py`` file under ``model/`` and
# ``hybrid/`` and of the files under ``planning/`` that hold compiled code (all the code and
# constants compiled code can reach), so an edit of any of them compiles fresh copies (~20 s
# once) and an installed package, whose files never change, always loads its cache.  The
# planner's pure-Python modules (tasks, the hybrid planner, reports) are left out so that
# editing them does not recompile every kernel; compiled planning code imports only from the
# model and from other compiled planning files (tests/model/test_cache_staleness.py checks).

_PACKAGE_DIR = Path(__file__).resolve().parent.parent
#: the subpackages whose sources :func:`source_digest` covers
COMPILED_SUBPACKAGES = ("hybrid", "model", "planning")
#: of these, the ones where only the files that hold compiled code (mention ``njit``) count,
#: with the files of the subpackage they import (whose constants compiled code may freeze)
COMPILED_FILES_ONLY = ("planning",)
# ``from nonprehensile.a.b import c, d`` or ``import nonprehensile.a.b``: the module, then the names
_IMPORT = re.compile(rb"nonprehensile((?:\.\w+)+)(?: import (?:\(([\w,\s]+)\)|([\w, ]+)))?")


def covered_files(sub: str) -> list[Path]:
    """The ``.py`` files of subpackage ``sub`` that :func:`source_digest` covers, sorted."""
    files = sorted((_PACKAGE_DIR / sub).rglob("*.py"))
    if sub not in COMPILED_FILES_ONLY:
        return files

    def read(path: Path) -> bytes:
        try:
            return path.read_bytes()
        except OSError:
            return b"njit"  # an unreadable file counts (by its name)

    # a file by its dotted name inside the package ("planning.palm._mode_kernel")
    by_name = {".".join(f.relative_to(_PACKAGE_DIR).with_suffix("").parts).removesuffix(".__init__"): f for f in files}
    todo = [f for f in files if b"njit" in read(f)]
    keep: set[Path] = set()
    while todo:
        f = todo.pop()
        if f in keep:
            continue
        keep.add(f)
        for m in _IMPORT.finditer(read(f)):
            module = m.group(1).decode().lstrip(".")
            listed = (m.group(2) or m.group(3) or b"").decode()
            names = [n.split()[0] for n in listed.split(",") if n.split()]  # "a as b": a
            for name in [module, *(f"{module}.{n}" for n in names)]:
                if name in by_name:
                    todo.append(by_name[name])
    return sorted(keep)


@functools.cache
def source_digest() -> str:
    """A hash of the sources that the package's compiled code can reach (16 hex digits).

    Every ``.py`` file of :func:`covered_files` of the :data:`COMPILED_SUBPACKAGES`, by
    relative path and content, read once per process; an unreadable file counts by its name
    alone.
    """
    h = hashlib.sha1()
    for sub in COMPILED_SUBPACKAGES:
        for path in covered_files(sub):
            h.update(path.relative_to(_PACKAGE_DIR).as_posix().encode() + b"\0")
            try:
                h.update(path.read_bytes())
            except OSError:  # a file removed while listed: its name still counts
                pass
            h.update(b"\0")
    return h.hexdigest()[:16]


def cached_njit(fn: Any = None, /, **options: Any) -> Any:
    """``njit(cache=True, **options)`` whose disk cache follows :func:`source_digest`.

    Used as ``@cached_njit`` or ``@cached_njit(error_model="numpy")``.  The compiled
    function is a copy of ``fn`` (same code, globals, name and docstring) whose qualified
    name ends in the digest, the name Numba files its cache under; calls from other
    compiled functions go through the module's global, as before.
    """

    def wrap(f: Any) -> Any:
        py = getattr(f, "py_func", f)
        copy = types.FunctionType(py.__code__, py.__globals__, py.__name__, py.__defaults__, py.__closure__)
        copy.__kwdefaults__ = py.__kwdefaults__
        copy.__qualname__ = f"{py.__qualname__}_{source_digest()}"
        copy.__module__ = py.__module__
        copy.__doc__ = py.__doc__
        copy.__dict__.update(py.__dict__)
        return _njit(cache=True, **options)(copy)

    return wrap if fn is None else wrap(fn)


def njit(*, cache: bool = False, **options: Any) -> Any:
    """This module's ``@njit``: NumPy's error model, and ``cache=True`` as :func:`cached_njit`.

    Float division by zero gives inf/nan as in NumPy and SciPy's C code (the reference path)
    instead of raising ZeroDivisionError: an extreme input then ends the run as a solver
    failure or a NaN state, as it does on the reference path.
    """
    options.setdefault("error_model", "numpy")
    return cached_njit(**options) if cache else _njit(**options)

_TWO_PI = 2.0 * math.pi

# force slots relative to SOL_FORCES / WS_F4, per corner i: tangential 2 i, normal 2 i + 1
_FT, _FN = F_A, N_A


# ------------------------------------------------------------------- kinematics

@njit(cache=True)
def make_ws():
    """A scratch array (``WS_SIZE`` floats) for the kernels below."""
    return np.empty(WS_SIZE)


# The object's shape is read from its packed block (``P_SHAPE`` on, layout ``SH_*``/``FC_*``,
# written by model.shape): nothing here knows how many faces it has or what they look like.

@njit(cache=True)
def _face_slot(pk, face):
    """Where face ``face``'s block (``FC_*``) starts in ``pk``: face ``face mod n``."""
    return P_SHAPE + SH_FACES + (face % int(pk[P_SHAPE + SH_N])) * FACE_SIZE


@njit(cache=True)
def role_corners(pk, face):
    """Body-frame coordinates ``(ax, ay, bx, by)`` of the corners playing roles A and B on
    face ``face`` (the shape's corner pair of that face)."""
    b = _face_slot(pk, face)
    return pk[b + FC_AX], pk[b + FC_AY], pk[b + FC_BX], pk[b + FC_BY]


@njit(cache=True)
def rest_angle(pk, face):
    """``θ_o`` at which face ``face`` lies flat: the side's rest angle plus a full turn per
    ``n`` faces."""
    n = int(pk[P_SHAPE + SH_N])
    j = face % n
    return pk[P_SHAPE + SH_FACES + j * FACE_SIZE + FC_REST] + ((face - j) // n) * _TWO_PI


@njit(cache=True)
def rest_height(pk, face):
    """The COM's height above face ``face`` lying flat."""
    return pk[_face_slot(pk, face) + FC_HEIGHT]


@njit(cache=True)
def exterior_angle(pk, face, sign):
    """How far a one-corner roll from face ``face`` turns before the next face lands
    (``sign`` +1: counterclockwise about A, -1: clockwise about B)."""
    return pk[_face_slot(pk, face) + (FC_EXT_CCW if sign > 0 else FC_EXT_CW)]


@njit(cache=True)
def common(pk, z, u, face):
    """:func:`common_into` into a new array (``CM_SIZE``)."""
    out = np.empty(CM_SIZE)
    common_into(pk, z, u, face, out)
    return out


@njit(cache=True)
def common_into(pk, z, u, face, out):
    """The quantities every combination needs at ``(z, u)`` into ``out[CM_*]``.

    Palm-frame free accelerations (no contact force): the object falls with gravity and
    the fictitious accelerations act, ``q̈0 = R_mᵀ g - F_fic/m``, ``θ̈0 = -θ̈_m``; the role
    corners' offsets ``ρ = R(θ_o) c`` from the COM, gaps ``y + ρ_y - w_m`` and velocities
    relative to M ``q̇ + θ̇ J ρ``; the tolerances of the consistency tests.
    """
    m, mu, g, reach = pk[P_M], pk[P_MU], pk[P_G], pk[P_SHAPE + SH_REACH]
    l_m, w_m, I = pk[P_LM], pk[P_WM], pk[P_I]
    x, y, th, xd, yd, thd = z[X_O], z[Y_O], z[TH_O], z[XD_O], z[YD_O], z[THD_O]
    thm, om = z[TH_M], z[THD_M]
    ux, uy, al = u[UX], u[UY], u[UTH]
    c, s = math.cos(thm), math.sin(thm)
    # fictitious acceleration per unit mass (inertial + Coriolis + Euler + centrifugal),
    # F_fic/m = R_mᵀ a_m + 2 ω J q̇ + α J q - ω² q
    ffx = c * ux + s * uy - 2.0 * om * yd - al * y - om * om * x
    ffy = -s * ux + c * uy + 2.0 * om * xd + al * x - om * om * y
    q0x = -g * s - ffx
    q0y = -g * c - ffy
    t0 = -al
    cax, cay, cbx, cby = role_corners(pk, face)
    ct, st = math.cos(th), math.sin(th)
    rAx, rAy = ct * cax - st * cay, st * cax + ct * cay
    rBx, rBy = ct * cbx - st * cby, st * cbx + ct * cby
    gapA = y + rAy - w_m
    gapB = y + rBy - w_m
    vAx, vAy = xd - thd * rAy, yd + thd * rAx
    vBx, vBy = xd - thd * rBy, yd + thd * rBx
    scale = g + abs(ux) + abs(uy) + abs(al) * (l_m + abs(x) + abs(y)) + om * om * (abs(x) + abs(y)) \
        + abs(om * xd) + abs(om * yd) + thd * thd * reach + 1.0
    tol_a = REL_TOL * scale
    out[CM_M] = m
    out[CM_MU] = mu
    out[CM_I] = I
    out[CM_Q0X] = q0x
    out[CM_Q0Y] = q0y
    out[CM_T0] = t0
    out[CM_RAX] = rAx
    out[CM_RAY] = rAy
    out[CM_RBX] = rBx
    out[CM_RBY] = rBy
    out[CM_THD] = thd
    out[CM_GAP_A] = gapA
    out[CM_GAP_B] = gapB
    out[CM_VAX] = vAx
    out[CM_VAY] = vAy
    out[CM_VBX] = vBx
    out[CM_VBY] = vBy
    out[CM_FTOL] = tol_a * m
    out[CM_ATOL] = tol_a
    out[CM_XD] = xd
    out[CM_YD] = yd


# ------------------------------------------------------------------- contact solve

@njit(cache=True)
def _put(ws, j, rx, ry, gx, gy, nx, ny):
    ws[WS_GR + 2 * j] = rx
    ws[WS_GR + 2 * j + 1] = ry
    ws[WS_GV + 2 * j] = gx
    ws[WS_GV + 2 * j + 1] = gy
    ws[WS_RR + 2 * j] = rx
    ws[WS_RR + 2 * j + 1] = ry
    ws[WS_RN + 2 * j] = nx
    ws[WS_RN + 2 * j + 1] = ny


@njit(cache=True)
def _structure(comb, mu, ws):
    """Force generators and constraint rows of a combination into ``ws``; returns their count.

    A unit of unknown ``j`` applies force ``ws[WS_GV + 2j:+2]`` (M axes) at offset
    ``ws[WS_GR + 2j:+2]`` from the COM; row ``i`` says the relative acceleration of the corner
    at ``ws[WS_RR + 2i:+2]`` along ``ws[WS_RN + 2i:+2]`` vanishes.  A fixed corner has two
    rows, a sliding one the normal row with its friction on the cone edge opposing the slip
    (L: ``f = +mu N``, R: ``f = -mu N``).
    """
    rAx, rAy = ws[WS_CM + CM_RAX], ws[WS_CM + CM_RAY]
    rBx, rBy = ws[WS_CM + CM_RBX], ws[WS_CM + CM_RBY]
    if comb == FF_ID:
        _put(ws, 0, rAx, rAy, 1.0, 0.0, 1.0, 0.0)
        _put(ws, 1, rAx, rAy, 0.0, 1.0, 0.0, 1.0)
        _put(ws, 2, rBx, rBy, 0.0, 1.0, 0.0, 1.0)
        # the total tangential force acts along the (common) bottom line; its moment arm is
        # the corners' common palm-normal offset, the midpoint's
        ws[WS_GR] = 0.5 * (rAx + rBx)
        ws[WS_GR + 1] = 0.5 * (rAy + rBy)
        return 3
    n = 0
    for i in range(2):
        letter = LETTERS[comb, i]
        rx = rAx if i == 0 else rBx
        ry = rAy if i == 0 else rBy
        if letter == L_F:
            _put(ws, n, rx, ry, 1.0, 0.0, 1.0, 0.0)
            _put(ws, n + 1, rx, ry, 0.0, 1.0, 0.0, 1.0)
            n += 2
        elif letter == L_L:
            _put(ws, n, rx, ry, mu, 1.0, 0.0, 1.0)
            n += 1
        elif letter == L_R:
            _put(ws, n, rx, ry, -mu, 1.0, 0.0, 1.0)
            n += 1
    return n


@njit(cache=True)
def _solve_small(ws, n):
    """Gaussian elimination with partial pivoting on ``ws[WS_AM]`` (4×4, first ``n``) and
    ``ws[WS_BV]`` into ``ws[WS_LAM]``; False when (numerically) singular."""
    big = 0.0
    for r in range(n):
        for c in range(n):
            v = abs(ws[WS_AM + 4 * r + c])
            if v > big:
                big = v
    if big == 0.0:
        big = 1.0
    for k in range(n):
        p = k
        for r in range(k + 1, n):
            if abs(ws[WS_AM + 4 * r + k]) > abs(ws[WS_AM + 4 * p + k]):
                p = r
        if abs(ws[WS_AM + 4 * p + k]) <= 1e-12 * big:
            return False
        if p != k:
            for c in range(n):
                tmp = ws[WS_AM + 4 * k + c]
                ws[WS_AM + 4 * k + c] = ws[WS_AM + 4 * p + c]
                ws[WS_AM + 4 * p + c] = tmp
            tmp = ws[WS_BV + k]
            ws[WS_BV + k] = ws[WS_BV + p]
            ws[WS_BV + p] = tmp
        for r in range(k + 1, n):
            f = ws[WS_AM + 4 * r + k] / ws[WS_AM + 4 * k + k]
            if f != 0.0:
                for c in range(k, n):
                    ws[WS_AM + 4 * r + c] -= f * ws[WS_AM + 4 * k + c]
                ws[WS_BV + r] -= f * ws[WS_BV + k]
    for k in range(n - 1, -1, -1):
        acc = ws[WS_BV + k]
        for c in range(k + 1, n):
            acc -= ws[WS_AM + 4 * k + c] * ws[WS_LAM + c]
        ws[WS_LAM + k] = acc / ws[WS_AM + 4 * k + k]
    return True


@njit(cache=True)
def _forces(comb, mu, ws):
    """Per-corner forces ``ws[WS_F4 + F_A/N_A/F_B/N_B]`` in M from the unknowns ``ws[WS_LAM]``.

    FF is statically indeterminate in how the tangential force is shared: the total is
    split in proportion to the normals (an admissible split exists iff the total force is
    in the total cone, and the proportional split is one whenever one exists).
    """
    if comb == FF_ID:
        f, nA, nB = ws[WS_LAM], ws[WS_LAM + 1], ws[WS_LAM + 2]
        tot = nA + nB
        if abs(tot) > 0.0:
            ws[WS_F4 + F_A] = f * nA / tot
            ws[WS_F4 + F_B] = f * nB / tot
        else:
            ws[WS_F4 + F_A] = 0.5 * f
            ws[WS_F4 + F_B] = 0.5 * f
        ws[WS_F4 + N_A] = nA
        ws[WS_F4 + N_B] = nB
        return
    k = 0
    for i in range(2):
        letter = LETTERS[comb, i]
        ft, fn = WS_F4 + 2 * i + _FT, WS_F4 + 2 * i + _FN
        if letter == L_F:
            ws[ft] = ws[WS_LAM + k]
            ws[fn] = ws[WS_LAM + k + 1]
            k += 2
        elif letter == L_L:
            ws[ft] = mu * ws[WS_LAM + k]
            ws[fn] = ws[WS_LAM + k]
            k += 1
        elif letter == L_R:
            ws[ft] = -mu * ws[WS_LAM + k]
            ws[fn] = ws[WS_LAM + k]
            k += 1
        else:
            ws[ft] = 0.0
            ws[fn] = 0.0


@njit(cache=True)
def _delassus_rows(comb, ws, m, I, by_inverse):
    """The rows' matrix ``ws[WS_AM]``: constraint ``i``'s response to a unit of unknown ``j``
    (the Delassus matrix of the combination, shared by the contact and the impact solve);
    returns the number of unknowns.  ``by_inverse``: multiply by ``1/m``, ``1/I`` (the
    contact solve) rather than divide by ``m``, ``I`` (the impact solve) — kept apart so
    that both round exactly as they always have."""
    n = _structure(comb, ws[WS_CM + CM_MU], ws)
    inv_m, inv_I = 1.0 / m, 1.0 / I
    for i in range(n):
        nx, ny = ws[WS_RN + 2 * i], ws[WS_RN + 2 * i + 1]
        rix, riy = ws[WS_RR + 2 * i], ws[WS_RR + 2 * i + 1]
        jx, jy = -riy, rix  # J rho_i
        for j in range(n):
            gx, gy = ws[WS_GV + 2 * j], ws[WS_GV + 2 * j + 1]
            if by_inverse:
                tau = (ws[WS_GR + 2 * j] * gy - ws[WS_GR + 2 * j + 1] * gx) * inv_I
                ws[WS_AM + 4 * i + j] = nx * (gx * inv_m + tau * jx) + ny * (gy * inv_m + tau * jy)
            else:
                tau = (ws[WS_GR + 2 * j] * gy - ws[WS_GR + 2 * j + 1] * gx) / I
                ws[WS_AM + 4 * i + j] = nx * (gx / m + tau * jx) + ny * (gy / m + tau * jy)
    return n


@njit(cache=True)
def solve(comb, ws):
    """Dynamics of combination ``comb`` on the common quantities ``ws[WS_CM:]``.

    Newton–Euler in the palm frame reduced to the contact unknowns (a Delassus-type system
    of size <= 3): ``ws[WS_SOL + SOL_AX/AY/AT]`` the object's acceleration relative to M,
    ``ws[WS_SOL + SOL_FORCES + F_A ...]`` the corner forces.  False when singular.
    """
    m, mu, I = ws[WS_CM + CM_M], ws[WS_CM + CM_MU], ws[WS_CM + CM_I]
    q0x, q0y, t0 = ws[WS_CM + CM_Q0X], ws[WS_CM + CM_Q0Y], ws[WS_CM + CM_T0]
    thd = ws[WS_CM + CM_THD]
    if comb == NN_ID:
        ws[WS_SOL + SOL_AX] = q0x
        ws[WS_SOL + SOL_AY] = q0y
        ws[WS_SOL + SOL_AT] = t0
        for k in range(FORCES_SIZE):
            ws[WS_SOL + SOL_FORCES + k] = 0.0
        return True
    inv_m, inv_I, w2 = 1.0 / m, 1.0 / I, thd * thd
    n = _delassus_rows(comb, ws, m, I, True)
    for i in range(n):
        nx, ny = ws[WS_RN + 2 * i], ws[WS_RN + 2 * i + 1]
        rix, riy = ws[WS_RR + 2 * i], ws[WS_RR + 2 * i + 1]
        jx, jy = -riy, rix
        # free relative acceleration of the corner: q̈0 + θ̈0 J ρ - θ̇² ρ
        ws[WS_BV + i] = -(nx * (q0x + t0 * jx - w2 * rix) + ny * (q0y + t0 * jy - w2 * riy))
    if not _solve_small(ws, n):
        return False
    ax, ay, at = q0x, q0y, t0
    for j in range(n):
        gx, gy = ws[WS_GV + 2 * j], ws[WS_GV + 2 * j + 1]
        lj = ws[WS_LAM + j]
        ax += gx * lj * inv_m
        ay += gy * lj * inv_m
        at += (ws[WS_GR + 2 * j] * gy - ws[WS_GR + 2 * j + 1] * gx) * lj * inv_I
    ws[WS_SOL + SOL_AX] = ax
    ws[WS_SOL + SOL_AY] = ay
    ws[WS_SOL + SOL_AT] = at
    _forces(comb, mu, ws)
    for k in range(FORCES_SIZE):
        ws[WS_SOL + SOL_FORCES + k] = ws[WS_F4 + k]
    return True


# The flow map and the guard values are each written once, as a body that Numba inlines
# (``inline="always"``) into both of its entry points: the typed one (derivative_into,
# guard_values_into) and the hybrid core's (flow_adapter, guards_adapter).  An adapter that
# *called* the typed function cost the core's integrator 20-35 % (one more call level per
# stage, with its reference counting), against an integrator specialised to the model.

@njit(inline="always")
def _derivative_body(pk, z, u, comb, face, out, ws):
    """The body of :func:`derivative_into` (inlined into it and into :func:`flow_adapter`)."""
    common_into(pk, z, u, face, ws)
    if solve(comb, ws):
        ax, ay, at = ws[WS_SOL + SOL_AX], ws[WS_SOL + SOL_AY], ws[WS_SOL + SOL_AT]
    else:
        ax = ay = at = math.nan
    out[X_O] = z[XD_O]
    out[Y_O] = z[YD_O]
    out[TH_O] = z[THD_O]
    out[XD_O] = ax
    out[YD_O] = ay
    out[THD_O] = at
    out[X_M] = z[XD_M]
    out[Y_M] = z[YD_M]
    out[TH_M] = z[THD_M]
    out[XD_M] = u[UX]
    out[YD_M] = u[UY]
    out[THD_M] = u[UTH]


@njit(cache=True)
def derivative_into(pk, z, u, comb, face, out, ws):
    """``ż = (q̇_o, q̈_o, q̇_m, u)`` under combination ``comb`` into ``out`` (NaN object
    accelerations when singular)."""
    _derivative_body(pk, z, u, comb, face, out, ws)


@njit(cache=True)
def derivative(pk, z, u, comb, face):
    """:func:`derivative_into` into a new array."""
    out = np.empty(STATE_DIM)
    derivative_into(pk, z, u, comb, face, out, make_ws())
    return out


# ------------------------------------------------------------------------ consistency

@njit(cache=True)
def _touching(cm, i):
    return abs(cm[CM_GAP_A + i]) <= GAP_TOL and abs(cm[CM_VAY + 2 * i]) <= VEL_TOL


@njit(cache=True)
def geometric(cm, comb):
    """Whether the corners ``comb`` puts in contact touch (``|gap| <= GAP_TOL``, ``|normal
    speed| <= VEL_TOL``) and its fixed corners do not slip (``|slip speed| <= VEL_TOL``)."""
    for i in range(2):
        letter = LETTERS[comb, i]
        if letter == L_N:
            continue
        if not _touching(cm, i):
            return False
        if letter == L_F and abs(cm[CM_VAX + 2 * i]) > VEL_TOL:
            return False
    return True


@njit(inline="always")
def _margin(ws, k, value, tol, kind, corner, early):
    """Write margin ``k``; returns ``k + 1``, or ``-1`` when ``early`` and it fails."""
    ws[WS_MV + k] = value
    ws[WS_MT + k] = tol
    ws[WS_MK + k] = kind
    ws[WS_MC + k] = corner
    if early and value < -tol:  # the test of consistent(): a NaN margin is not a failure
        return -1
    return k + 1


@njit(inline="always")
def _margins(cm, comb, ws, early):
    """The one body of :func:`margins_into` and :func:`consistent`: with ``early`` it stops
    at the first failing margin and returns ``-1`` (a constant, folded where inlined)."""
    mu = cm[CM_MU]
    tol_f, tol_a = cm[CM_FTOL], cm[CM_ATOL]
    ax, ay, at = ws[WS_SOL + SOL_AX], ws[WS_SOL + SOL_AY], ws[WS_SOL + SOL_AT]
    w2 = cm[CM_THD] * cm[CM_THD]
    fA, nA = ws[WS_SOL + SOL_FORCES + F_A], ws[WS_SOL + SOL_FORCES + N_A]
    fB, nB = ws[WS_SOL + SOL_FORCES + F_B], ws[WS_SOL + SOL_FORCES + N_B]
    k = 0
    if comb == FF_ID:
        f = fA + fB
        k = _margin(ws, k, nA, tol_f, MG_N, 0, early)
        if k < 0:
            return k
        k = _margin(ws, k, nB, tol_f, MG_N, 1, early)
        if k < 0:
            return k
        return _margin(ws, k, mu * (nA + nB) - abs(f), tol_f, MG_CONE, -1, early)
    for i in range(2):
        letter = LETTERS[comb, i]
        fi = fA if i == 0 else fB
        Ni = nA if i == 0 else nB
        rx, ry = cm[CM_RAX + 2 * i], cm[CM_RAY + 2 * i]
        if letter == L_F:
            k = _margin(ws, k, Ni, tol_f, MG_N, i, early)
            if k < 0:
                return k
            k = _margin(ws, k, mu * Ni - abs(fi), tol_f, MG_CONE, i, early)
        elif letter == L_L or letter == L_R:
            sign = -1.0 if letter == L_L else 1.0  # L: the slip velocity must be <= 0
            k = _margin(ws, k, Ni, tol_f, MG_N, i, early)
            if k < 0:
                return k
            v = cm[CM_VAX + 2 * i]
            if abs(v) > VEL_TOL:
                k = _margin(ws, k, sign * v, 0.0, MG_SLIP, i, early)
            else:
                # at onset the slip must *start* in the direction the friction opposes:
                # the corner's relative acceleration s̈ = q̈ + θ̈ J ρ - θ̇² ρ, along x
                k = _margin(ws, k, sign * (ax - at * ry - w2 * rx), tol_a, MG_SLIP, i, early)
        else:
            gap = cm[CM_GAP_A + i]
            k = _margin(ws, k, gap, GAP_TOL, MG_GAP, i, early)
            if k >= 0 and abs(gap) <= GAP_TOL and abs(cm[CM_VAY + 2 * i]) <= VEL_TOL:
                # at touch: the normal relative acceleration, s̈ along y
                k = _margin(ws, k, ay + at * rx - w2 * ry, tol_a, MG_GAP_ACCEL, i, early)
        if k < 0:
            return k
    return k


@njit(cache=True)
def margins_into(cm, comb, ws):
    """The inequality margins of a solved combination (``ws[WS_SOL]`` from :func:`solve`)
    into ``ws[WS_MV/MT/MK/MC + k]`` (value, tolerance, ``MG_*`` kind, corner); returns their
    count.  A margin holds when ``value >= -tolerance``.

    Normal forces ``N >= 0``; the wrench cone ``mu N - |f| >= 0`` of a fixed corner (FF: of
    the totals); a sliding corner's slip agreeing with its friction (its velocity, or at
    onset its relative acceleration ``s̈ = q̈ + θ̈ J ρ - θ̇² ρ``); a free corner's gap, and
    at touch its normal relative acceleration.
    """
    return _margins(cm, comb, ws, False)


@njit(cache=True)
def consistent(cm, comb, ws):
    """Whether combination ``comb`` is consistent at the common quantities ``cm`` (the
    ``CM_*`` layout; may be ``ws`` itself): :func:`geometric`, then :func:`solve` into
    ``ws``, then the margins of :func:`margins_into` up to the first that fails
    (``contact_dynamics(...).consistent``; the margins after it are not written)."""
    if not geometric(cm, comb):
        return False
    if not solve(comb, ws):
        return False
    return _margins(cm, comb, ws, True) >= 0


_consistent = consistent  # old private name, kept for callers outside the model


@njit(cache=True)
def classify_mask(pk, z, u, face):
    """Per combination: 0 not possible, 1 possible but inconsistent, 2 consistent."""
    ws = make_ws()
    common_into(pk, z, u, face, ws)
    cm = ws[WS_CM:WS_CM + CM_SIZE].copy()
    out = np.zeros(N_COMBINATIONS, dtype=np.int64)
    for c in range(N_COMBINATIONS):
        if geometric(cm, c):
            out[c] = 2 if consistent(cm, c, ws) else 1
    return out


# ---------------------------------------------------------------------------- impacts

@njit(cache=True)
def impact_all(pk, z, face, touch, vel, imp):
    """Every impulse pattern of a plastic frictional impact at the corners ``touch`` (bool,
    per corner).

    For each combination (in :data:`COMBINATIONS` order) whose contact corners all touch,
    solve ``ṡ⁺ = 0`` on its rows (the Delassus matrix of :func:`solve`, right-hand side the
    pre-impact corner velocities) and test the impact conditions: ``P_n >= 0``, a fixed
    impulse in the cone, a sliding one on the cone edge opposing the post-impact slip, a
    free touching corner not closing, and the relative kinetic energy not increasing.
    Writes the post-impact ``(ẋ_o, ẏ_o, θ̇_o)`` into ``vel[comb]`` and the corner impulses
    (``F_A ... N_B`` layout) into ``imp[comb]``; returns the admissible mask.
    """
    ws = make_ws()
    zero3 = np.zeros(3)
    common_into(pk, z, zero3, face, ws)
    cm = ws[WS_CM:WS_CM + CM_SIZE].copy()
    ok_mask = np.zeros(N_COMBINATIONS, dtype=np.bool_)
    m, mu, I = cm[CM_M], cm[CM_MU], cm[CM_I]
    tol = REL_TOL * (1.0 + abs(z[XD_O]) + abs(z[YD_O]) + abs(z[THD_O]) * pk[P_SHAPE + SH_REACH]) + 1e-12
    ptol = tol * pk[P_M]
    e_before = 0.5 * m * (z[XD_O] * z[XD_O] + z[YD_O] * z[YD_O]) + 0.5 * I * z[THD_O] * z[THD_O]
    for comb in range(N_COMBINATIONS):
        skip = False
        for i in range(2):
            if LETTERS[comb, i] != L_N and not touch[i]:
                skip = True
        if skip:
            continue
        xd, yd, thd = cm[CM_XD], cm[CM_YD], cm[CM_THD]
        for k in range(FORCES_SIZE):
            ws[WS_F4 + k] = 0.0
        if comb != NN_ID:
            n = _delassus_rows(comb, ws, m, I, False)
            for i in range(n):
                nx, ny = ws[WS_RN + 2 * i], ws[WS_RN + 2 * i + 1]
                rix, riy = ws[WS_RR + 2 * i], ws[WS_RR + 2 * i + 1]
                # the corner velocity of the row's offset (A first)
                if rix == cm[CM_RAX] and riy == cm[CM_RAY]:
                    v0, v1 = cm[CM_VAX], cm[CM_VAY]
                else:
                    v0, v1 = cm[CM_VBX], cm[CM_VBY]
                ws[WS_BV + i] = -(nx * v0 + ny * v1)
            if not _solve_small(ws, n):
                continue
            for j in range(n):
                gx, gy = ws[WS_GV + 2 * j], ws[WS_GV + 2 * j + 1]
                lj = ws[WS_LAM + j]
                xd += gx * lj / m
                yd += gy * lj / m
                thd += (ws[WS_GR + 2 * j] * gy - ws[WS_GR + 2 * j + 1] * gx) * lj / I
            _forces(comb, mu, ws)
        ok = True
        for i in range(2):
            letter = LETTERS[comb, i]
            Pt, Pn = ws[WS_F4 + 2 * i + _FT], ws[WS_F4 + 2 * i + _FN]
            rx, ry = cm[CM_RAX + 2 * i], cm[CM_RAY + 2 * i]
            vt = xd - thd * ry
            vn = yd + thd * rx
            if letter == L_N:
                if touch[i] and vn < -tol:
                    ok = False
            elif letter == L_F:
                if comb != FF_ID and (Pn < -ptol or mu * Pn - abs(Pt) < -ptol):
                    ok = False
            else:
                if Pn < -ptol:
                    ok = False
                if (letter == L_L and vt > tol) or (letter == L_R and vt < -tol):
                    ok = False
        if comb == FF_ID:
            f, N = ws[WS_F4 + F_A] + ws[WS_F4 + F_B], ws[WS_F4 + N_A] + ws[WS_F4 + N_B]
            if ws[WS_F4 + N_A] < -ptol or ws[WS_F4 + N_B] < -ptol or mu * N - abs(f) < -ptol:
                ok = False
        # a normal impulse negative within the tolerance (a corner already leaving at
        # round-off speed) must not feed energy in through friction
        if 0.5 * m * (xd * xd + yd * yd) + 0.5 * I * thd * thd > e_before * (1.0 + 1e-12) + 1e-15:
            ok = False
        vel[comb, 0] = xd
        vel[comb, 1] = yd
        vel[comb, 2] = thd
        for k in range(FORCES_SIZE):
            imp[comb, k] = ws[WS_F4 + k]
        ok_mask[comb] = ok
    return ok_mask


@njit(cache=True)
def impact(pk, z, face):
    """The impact at the corners within ``IMPACT_GAP_TOL``: ``(z_plus, chosen combination)``,
    the first admissible pattern of :func:`impact_all` (-1 when none is)."""
    ws = make_ws()
    common_into(pk, z, np.zeros(3), face, ws)
    touch = np.zeros(2, dtype=np.bool_)
    for i in range(2):
        touch[i] = ws[WS_CM + CM_GAP_A + i] <= IMPACT_GAP_TOL
    vel = np.empty((N_COMBINATIONS, 3))
    imp = np.empty((N_COMBINATIONS, FORCES_SIZE))
    ok = impact_all(pk, z, face, touch, vel, imp)
    zp = z.copy()
    for comb in range(N_COMBINATIONS):
        if ok[comb]:
            zp[XD_O] = vel[comb, 0]
            zp[YD_O] = vel[comb, 1]
            zp[THD_O] = vel[comb, 2]
            return zp, comb
    return zp, -1


@njit(cache=True)
def put_down(pk, z, face):
    """The resting rule (:data:`~nonprehensile.model.constants.REST_SPEED`), in place: with
    both corners within ``IMPACT_GAP_TOL`` and each moving slower than ``REST_SPEED``
    relative to the palm, the block's relative velocity becomes zero.  Returns whether it did."""
    cm = common(pk, z, np.zeros(3), face)
    if cm[CM_GAP_A] > IMPACT_GAP_TOL or cm[CM_GAP_B] > IMPACT_GAP_TOL:
        return False
    for q in (CM_VAX, CM_VAY, CM_VBX, CM_VBY):
        if abs(cm[q]) > REST_SPEED:
            return False
    z[XD_O] = 0.0
    z[YD_O] = 0.0
    z[THD_O] = 0.0
    return True


# ----------------------------------------------------------------------------- guards

@njit(inline="always")
def _guard_rows_into(pk, z, u, comb, face, rows, r0, n_rows, out, ws):
    """The body of :func:`guard_values_into` on ``n_rows`` guard rows stored flat in ``rows``
    from ``r0`` (row ``k``'s fields at ``r0 + k GUARD_ROW_SIZE + GR_*``); inlined into it and
    into :func:`guards_adapter`, which reads the rows in place from a mode's ``p_i``."""
    common_into(pk, z, u, face, ws)
    solved = False
    ok = False
    mu, l_m = pk[P_MU], pk[P_LM]
    for k in range(n_rows):
        r = r0 + GUARD_ROW_SIZE * k
        kind, i, sign = rows[r + GR_KIND], rows[r + GR_CORNER], rows[r + GR_SIGN]
        if kind <= G_CONE:
            if not solved:
                ok = solve(comb, ws)
                solved = True
            if not ok:
                out[k] = math.nan
            elif kind == G_NORMAL:
                out[k] = ws[WS_SOL + SOL_FORCES + 2 * i + _FN]
            elif kind == G_TOTAL_NORMAL:
                out[k] = ws[WS_SOL + SOL_FORCES + N_A] + ws[WS_SOL + SOL_FORCES + N_B]
            elif i < 0:
                out[k] = mu * (ws[WS_SOL + SOL_FORCES + N_A] + ws[WS_SOL + SOL_FORCES + N_B]) \
                    - sign * (ws[WS_SOL + SOL_FORCES + F_A] + ws[WS_SOL + SOL_FORCES + F_B])
            else:
                out[k] = mu * ws[WS_SOL + SOL_FORCES + 2 * i + _FN] \
                    - sign * ws[WS_SOL + SOL_FORCES + 2 * i + _FT]
        elif kind == G_SLIPV:
            out[k] = sign * ws[WS_CM + CM_VAX + 2 * i]
        elif kind == G_GAP:
            out[k] = ws[WS_CM + CM_GAP_A + i]
        elif kind == G_PALM_END:
            out[k] = l_m - abs(z[X_O] + ws[WS_CM + CM_RAX + 2 * i])
        elif kind == G_FLIP:
            out[k] = exterior_angle(pk, face, sign) - sign * (z[TH_O] - rest_angle(pk, face))
        else:
            out[k] = max(ws[WS_CM + CM_GAP_A], ws[WS_CM + CM_GAP_B])


@njit(cache=True)
def guard_values_into(pk, z, u, comb, face, spec, out, ws):
    """All guards of a combination (rows of ``spec``: ``GR_KIND, GR_CORNER, GR_SIGN``) at
    ``(z, u)`` into ``out``; each is positive while the combination holds.

    ``G_NORMAL`` a corner's normal force, ``G_TOTAL_NORMAL`` their sum, ``G_CONE`` the cone
    edge ``mu N - sign f`` (corner -1: the totals), ``G_SLIPV`` ``sign`` × the slip
    velocity, ``G_GAP`` a gap, ``G_BOTH`` the larger gap, ``G_PALM_END`` ``l_m - |s_x|``,
    ``G_FLIP`` the exterior angle ahead less ``sign (θ_o - θ_rest)``.  Force witnesses are NaN when singular.
    ``spec`` is C-contiguous (as :func:`~nonprehensile.model.guards.guard_spec` makes it).
    """
    _guard_rows_into(pk, z, u, comb, face, spec.reshape(spec.size), 0, spec.shape[0], out, ws)


@njit(cache=True)
def guard_values(pk, z, u, comb, face, spec):
    """:func:`guard_values_into` into a new array."""
    out = np.empty(spec.shape[0])
    guard_values_into(pk, z, u, comb, face, spec, out, make_ws())
    return out


# ------------------------------------------------------ states that match their labels

@njit(cache=True)
def project_into(pk, z, comb, face, out):
    """``z`` projected onto the constraints of combination ``comb`` on face ``face`` into
    ``out`` (the one implementation of :func:`~nonprehensile.model.modes.project_state`).

    Two contacts: the face lies flat (at its rest angle and height, no normal or angular velocity, FF
    also no slip); one contact: the block moved along the palm normal onto the surface (the
    corner's x is kept) and the closest velocity in the kinetic-energy metric, ``q̇⁺ = q̇ -
    M⁻¹ Jᵀ (J M⁻¹ Jᵀ)⁻¹ J q̇`` (the impulse that cancels the violation; it never raises the
    relative kinetic energy), rows of J the corner's normal velocity ``(0, 1, ρx)`` and,
    when fixed, its slip ``(1, 0, -ρy)``, the 1×1 or 2×2 system solved in closed form.
    """
    for q in range(STATE_DIM):
        out[q] = z[q]
    if comb == NN_ID:
        return
    m, w_m, I = pk[P_M], pk[P_WM], pk[P_I]
    a, b = LETTERS[comb, 0], LETTERS[comb, 1]
    if a != L_N and b != L_N:  # FF, LL, RR
        out[TH_O] = rest_angle(pk, face)
        out[Y_O] = w_m + rest_height(pk, face)
        out[YD_O] = 0.0
        out[THD_O] = 0.0
        if comb == FF_ID:
            out[XD_O] = 0.0
        return
    i = 0 if a != L_N else 1
    ws = make_ws()
    common_into(pk, out, np.zeros(3), face, ws)
    out[Y_O] -= ws[WS_CM + CM_GAP_A + i]
    rx, ry = ws[WS_CM + CM_RAX + 2 * i], ws[WS_CM + CM_RAY + 2 * i]
    vx, vy, w = out[XD_O], out[YD_O], out[THD_O]
    im, ii = 1.0 / m, 1.0 / I
    vn = vy + rx * w
    ann = im + rx * rx * ii
    if LETTERS[comb, i] != L_F:
        lam_n, lam_t = vn / ann, 0.0
    else:
        vt = vx - ry * w
        att = im + ry * ry * ii
        atn = -ry * rx * ii
        det = att * ann - atn * atn
        lam_t = (vt * ann - atn * vn) / det
        lam_n = (att * vn - atn * vt) / det
    out[XD_O] = vx - im * lam_t
    out[YD_O] = vy - im * lam_n
    out[THD_O] = w - ii * (rx * lam_n - ry * lam_t)


@njit(cache=True)
def project(pk, z, comb, face):
    """:func:`project_into` into a new array."""
    out = np.empty(STATE_DIM)
    project_into(pk, z, comb, face, out)
    return out


# ------------------------------------------------------------------------ the jump map

#: jump_map's status codes: a combination was chosen; none resolves the state; an impact
#: found no admissible impulse
JM_CHOSEN, JM_NONE, JM_NO_IMPULSE = range(3)


@njit(cache=True)
def _contacts(comb):
    return (LETTERS[comb, 0] != L_N) + (LETTERS[comb, 1] != L_N)


@njit(cache=True)
def _choose(mask, preferred):
    """The consistent combination (``mask == 2``) ranked first by: among ``preferred``
    (a guard's targets, 0/1 per combination), then most contacts, then index; -1 if none."""
    best = -1
    for c in range(N_COMBINATIONS):
        if mask[c] != 2:
            continue
        if best < 0 or (preferred[c] > preferred[best]) or (
                preferred[c] == preferred[best] and _contacts(c) > _contacts(best)):
            best = c
    return best


@njit(cache=True)
def jump_map(pk, x, u, face, with_impact, preferred, z_out):
    """A jump of the palm-object system at ``x`` onto face ``face``: the plastic impact
    (``with_impact``), mode selection at the new state, and projection onto the chosen
    combination; the rules of :mod:`nonprehensile.model.simulator` (its module docstring).

    Classifies (:func:`classify_mask`); exactly one consistent combination is taken,
    several are ranked (:func:`_choose`); none (Painlevé) with a corner within
    ``IMPACT_GAP_TOL`` gives a tangential impact (:func:`impact`) and selection again.
    Writes the projected state (or, when none is chosen, the state after the impact) into
    ``z_out`` and returns ``(status JM_*, chosen or -1, impact pattern or -1, mask (10,),
    tangential impact pattern or -1, mask after it (10,), both corners of x touching)``.
    """
    z = x.copy()
    c_imp = -1
    mask2 = np.zeros(N_COMBINATIONS, dtype=np.int64)
    if with_impact:
        z, c_imp = impact(pk, x, face)
    cm = common(pk, x, np.zeros(3), face)
    both = cm[CM_GAP_A] <= IMPACT_GAP_TOL and cm[CM_GAP_B] <= IMPACT_GAP_TOL
    if with_impact and c_imp < 0:
        for q in range(STATE_DIM):
            z_out[q] = z[q]
        return JM_NO_IMPULSE, -1, c_imp, mask2, -1, mask2, both
    if with_impact:
        put_down(pk, z, face)
    mask = classify_mask(pk, z, u, face)
    chosen = _choose(mask, preferred)
    c_tan = -1
    if chosen < 0:
        cm = common(pk, z, np.zeros(3), face)
        if cm[CM_GAP_A] <= IMPACT_GAP_TOL or cm[CM_GAP_B] <= IMPACT_GAP_TOL:
            z2, c_tan = impact(pk, z, face)
            if c_tan < 0:
                for q in range(STATE_DIM):
                    z_out[q] = z[q]
                return JM_NO_IMPULSE, -1, c_imp, mask, c_tan, mask2, both
            mask2 = classify_mask(pk, z2, u, face)
            chosen = _choose(mask2, preferred)
            if chosen >= 0:
                z = z2
    if chosen < 0:
        for q in range(STATE_DIM):
            z_out[q] = z[q]
        return JM_NONE, -1, c_imp, mask, c_tan, mask2, both
    project_into(pk, z, chosen, face, z_out)
    return JM_CHOSEN, chosen, c_imp, mask, c_tan, mask2, both


# ------------------------------------------------------- adapters for the hybrid core
# The model's flow map and guard values in the signature of nonprehensile.hybrid.compiled
# (its DOP853 segment integrator): p_f is ``pk``, p_i a mode's (comb, face, guard rows), laid
# out as PI_* of :mod:`.layout`.  The time is not used (the model is autonomous under u).

@njit(cache=True)
def flow_adapter(p_f, p_i, t, x, u, out, ws):
    """:func:`derivative_into` of the mode ``p_i`` for :mod:`nonprehensile.hybrid.compiled`."""
    _derivative_body(p_f, x, u, p_i[PI_COMB], p_i[PI_FACE], out, ws)


@njit(cache=True)
def guards_adapter(p_f, p_i, t, x, u, out, ws):
    """:func:`guard_values_into` of the mode ``p_i`` for :mod:`nonprehensile.hybrid.compiled`
    (its ``out.size`` guard rows read in place from ``p_i[PI_SPEC:]``)."""
    _guard_rows_into(p_f, x, u, p_i[PI_COMB], p_i[PI_FACE], p_i, PI_SPEC, out.size, out, ws)
