"""Numba kernels of the palm–object fast simulation path.

Compiled twins of the plain-float fast path of :mod:`nonprehensile.model.dynamics`
(``_common``, ``_solve_fast``, ``_margins``), of the guards of
:mod:`nonprehensile.model.guards`, of the impact map of :mod:`nonprehensile.model.impacts`
and a Dormand–Prince 8(5,3) flow-segment integrator (a port of SciPy's ``DOP853`` stepper:
same tableau, step-size control and dense output) with the event location of
:func:`nonprehensile.hybrid.simulate` (sign changes root-found with a port of SciPy's
``brentq`` on the dense output).  The same operations are done in the same order as the
Python code, so results agree to round-off; ``tests/model/test_simulator_speedpath.py``
checks fast and reference paths against each other.

Conventions: a combination is its index in :data:`~nonprehensile.model.dynamics.COMBINATIONS`;
corner letters are coded ``0 N, 1 F, 2 L, 3 R``; ``pk`` is ``Params.packed`` as an array.
"""

from __future__ import annotations

import math

import functools

import numpy as np
from numba import njit as _njit
from scipy.integrate._ivp import dop853_coefficients as _dc

from .dynamics import COMBINATIONS, GAP_TOL, REL_TOL, VEL_TOL
from .layout import (WS_AM, WS_BV, WS_CM, WS_F4, WS_GR, WS_GV, WS_LAM, WS_RN, WS_RR, WS_SIZE,
                     WS_SOL)

#: what other packages (the planner's kernels) may call; scratch offsets are layout.WS_*
__all__ = [
    "LETTERS", "FF_ID", "NN_ID", "IMPACT_GAP_TOL", "WS_SOL", "WS_CM", "WS_SIZE",
    "make_ws", "common", "common_into", "solve", "consistent", "classify_mask",
    "derivative", "derivative_into", "impact", "guard_values", "guard_values_into",
    "segment", "look_ahead",
    "G_NORMAL", "G_TOTAL_NORMAL", "G_CONE", "G_SLIPV", "G_GAP", "G_PALM_END", "G_FLIP", "G_BOTH",
]

_CODE = {"N": 0, "F": 1, "L": 2, "R": 3}
#: letters of each combination, (10, 2)
LETTERS = np.array([[_CODE[c] for c in comb] for comb in COMBINATIONS], dtype=np.int64)
FF_ID = COMBINATIONS.index("FF")
NN_ID = COMBINATIONS.index("NN")
IMPACT_GAP_TOL = 1e-6

# Float division by zero gives inf/nan as in NumPy and SciPy's C code (the reference path)
# instead of raising ZeroDivisionError: an extreme input then ends the run as a solver
# failure or a NaN state, as it does on the reference path.
njit = functools.partial(_njit, error_model="numpy")

# guard kinds of guard_spec rows
G_NORMAL, G_TOTAL_NORMAL, G_CONE, G_SLIPV, G_GAP, G_PALM_END, G_FLIP, G_BOTH = range(8)

_HALF_PI = 0.5 * math.pi

# DOP853 tableau (SciPy's)
_NS = _dc.N_STAGES
_NSE = _dc.N_STAGES_EXTENDED
_A = np.ascontiguousarray(_dc.A)
_B = np.ascontiguousarray(_dc.B)
_C = np.ascontiguousarray(_dc.C)
_E3 = np.ascontiguousarray(_dc.E3)
_E5 = np.ascontiguousarray(_dc.E5)
_D = np.ascontiguousarray(_dc.D)
_IP = _dc.INTERPOLATOR_POWER


# ------------------------------------------------------------------- contact dynamics

# the flat scratch array ``ws`` (one allocation per kernel call or segment): layout.WS_*;
# the old private names stay as aliases for callers outside the model
_CM, _SOL, _GR, _GV, _RR, _RN, _AM, _BV, _LAM, _F4 = (WS_CM, WS_SOL, WS_GR, WS_GV, WS_RR, WS_RN,
                                                      WS_AM, WS_BV, WS_LAM, WS_F4)
_WS = WS_SIZE


@njit(cache=True)
def make_ws():
    return np.empty(_WS)


@njit(cache=True)
def common(pk, z, u, face):
    """``_common`` of dynamics.py as an array (21,); entries 19, 20 are ẋ_o, ẏ_o."""
    out = np.empty(21)
    common_into(pk, z, u, face, out)
    return out


@njit(cache=True)
def common_into(pk, z, u, face, out):
    m, mu, g, l_o, w_o, l_m, w_m, I = pk[0], pk[1], pk[2], pk[3], pk[4], pk[5], pk[6], pk[7]
    x, y, th, xd, yd, thd = z[0], z[1], z[2], z[3], z[4], z[5]
    thm, om = z[8], z[11]
    ux, uy, al = u[0], u[1], u[2]
    c, s = math.cos(thm), math.sin(thm)
    ffx = c * ux + s * uy - 2.0 * om * yd - al * y - om * om * x
    ffy = -s * ux + c * uy + 2.0 * om * xd + al * x - om * om * y
    q0x = -g * s - ffx
    q0y = -g * c - ffy
    t0 = -al
    km = face % 4
    if km == 0:
        cax, cay, cbx, cby = -l_o, -w_o, l_o, -w_o
    elif km == 1:
        cax, cay, cbx, cby = -l_o, w_o, -l_o, -w_o
    elif km == 2:
        cax, cay, cbx, cby = l_o, w_o, -l_o, w_o
    else:
        cax, cay, cbx, cby = l_o, -w_o, l_o, w_o
    ct, st = math.cos(th), math.sin(th)
    rAx, rAy = ct * cax - st * cay, st * cax + ct * cay
    rBx, rBy = ct * cbx - st * cby, st * cbx + ct * cby
    gapA = y + rAy - w_m
    gapB = y + rBy - w_m
    vAx, vAy = xd - thd * rAy, yd + thd * rAx
    vBx, vBy = xd - thd * rBy, yd + thd * rBx
    scale = g + abs(ux) + abs(uy) + abs(al) * (l_m + abs(x) + abs(y)) + om * om * (abs(x) + abs(y)) \
        + abs(om * xd) + abs(om * yd) + thd * thd * (l_o + w_o) + 1.0
    tol_a = REL_TOL * scale
    out[0] = m
    out[1] = mu
    out[2] = I
    out[3] = q0x
    out[4] = q0y
    out[5] = t0
    out[6] = rAx
    out[7] = rAy
    out[8] = rBx
    out[9] = rBy
    out[10] = thd
    out[11] = gapA
    out[12] = gapB
    out[13] = vAx
    out[14] = vAy
    out[15] = vBx
    out[16] = vBy
    out[17] = tol_a * m
    out[18] = tol_a
    out[19] = xd
    out[20] = yd


@njit(cache=True)
def _put(ws, j, rx, ry, gx, gy, nx, ny):
    ws[_GR + 2 * j] = rx
    ws[_GR + 2 * j + 1] = ry
    ws[_GV + 2 * j] = gx
    ws[_GV + 2 * j + 1] = gy
    ws[_RR + 2 * j] = rx
    ws[_RR + 2 * j + 1] = ry
    ws[_RN + 2 * j] = nx
    ws[_RN + 2 * j + 1] = ny


@njit(cache=True)
def _structure(comb, mu, ws):
    """Generators (offset GR, direction GV) and rows (offset RR, normal RN) of a
    combination (``_structure`` of dynamics.py) into ``ws``; returns their count."""
    rAx, rAy, rBx, rBy = ws[_CM + 6], ws[_CM + 7], ws[_CM + 8], ws[_CM + 9]
    if comb == FF_ID:
        _put(ws, 0, rAx, rAy, 1.0, 0.0, 1.0, 0.0)
        _put(ws, 1, rAx, rAy, 0.0, 1.0, 0.0, 1.0)
        _put(ws, 2, rBx, rBy, 0.0, 1.0, 0.0, 1.0)
        # the total tangential force acts at the corners' midpoint
        ws[_GR] = 0.5 * (rAx + rBx)
        ws[_GR + 1] = 0.5 * (rAy + rBy)
        return 3
    n = 0
    for i in range(2):
        letter = LETTERS[comb, i]
        rx = rAx if i == 0 else rBx
        ry = rAy if i == 0 else rBy
        if letter == 1:
            _put(ws, n, rx, ry, 1.0, 0.0, 1.0, 0.0)
            _put(ws, n + 1, rx, ry, 0.0, 1.0, 0.0, 1.0)
            n += 2
        elif letter == 2:
            _put(ws, n, rx, ry, mu, 1.0, 0.0, 1.0)
            n += 1
        elif letter == 3:
            _put(ws, n, rx, ry, -mu, 1.0, 0.0, 1.0)
            n += 1
    return n


@njit(cache=True)
def _solve_small(ws, n):
    """``_solve_small`` of dynamics.py on ws[AM] (4×4, first n), ws[BV] → ws[LAM]."""
    big = 0.0
    for r in range(n):
        for c in range(n):
            v = abs(ws[_AM + 4 * r + c])
            if v > big:
                big = v
    if big == 0.0:
        big = 1.0
    for k in range(n):
        p = k
        for r in range(k + 1, n):
            if abs(ws[_AM + 4 * r + k]) > abs(ws[_AM + 4 * p + k]):
                p = r
        if abs(ws[_AM + 4 * p + k]) <= 1e-12 * big:
            return False
        if p != k:
            for c in range(n):
                tmp = ws[_AM + 4 * k + c]
                ws[_AM + 4 * k + c] = ws[_AM + 4 * p + c]
                ws[_AM + 4 * p + c] = tmp
            tmp = ws[_BV + k]
            ws[_BV + k] = ws[_BV + p]
            ws[_BV + p] = tmp
        for r in range(k + 1, n):
            f = ws[_AM + 4 * r + k] / ws[_AM + 4 * k + k]
            if f != 0.0:
                for c in range(k, n):
                    ws[_AM + 4 * r + c] -= f * ws[_AM + 4 * k + c]
                ws[_BV + r] -= f * ws[_BV + k]
    for k in range(n - 1, -1, -1):
        acc = ws[_BV + k]
        for c in range(k + 1, n):
            acc -= ws[_AM + 4 * k + c] * ws[_LAM + c]
        ws[_LAM + k] = acc / ws[_AM + 4 * k + k]
    return True


@njit(cache=True)
def _forces(comb, mu, ws):
    """Per-corner ``(fA, NA, fB, NB)`` into ws[F4] from ws[LAM] (``_forces_from_lambda``)."""
    if comb == FF_ID:
        f, nA, nB = ws[_LAM], ws[_LAM + 1], ws[_LAM + 2]
        tot = nA + nB
        if abs(tot) > 0.0:
            ws[_F4] = f * nA / tot
            ws[_F4 + 2] = f * nB / tot
        else:
            ws[_F4] = 0.5 * f
            ws[_F4 + 2] = 0.5 * f
        ws[_F4 + 1] = nA
        ws[_F4 + 3] = nB
        return
    k = 0
    for i in range(2):
        letter = LETTERS[comb, i]
        if letter == 1:
            ws[_F4 + 2 * i] = ws[_LAM + k]
            ws[_F4 + 2 * i + 1] = ws[_LAM + k + 1]
            k += 2
        elif letter == 2:
            ws[_F4 + 2 * i] = mu * ws[_LAM + k]
            ws[_F4 + 2 * i + 1] = ws[_LAM + k]
            k += 1
        elif letter == 3:
            ws[_F4 + 2 * i] = -mu * ws[_LAM + k]
            ws[_F4 + 2 * i + 1] = ws[_LAM + k]
            k += 1
        else:
            ws[_F4 + 2 * i] = 0.0
            ws[_F4 + 2 * i + 1] = 0.0


@njit(cache=True)
def solve(comb, ws):
    """``_solve_fast`` on ws[CM]: ws[SOL] = (ax, ay, at, fA, NA, fB, NB); False when singular."""
    m, mu, I = ws[_CM], ws[_CM + 1], ws[_CM + 2]
    q0x, q0y, t0, thd = ws[_CM + 3], ws[_CM + 4], ws[_CM + 5], ws[_CM + 10]
    if comb == NN_ID:
        ws[_SOL] = q0x
        ws[_SOL + 1] = q0y
        ws[_SOL + 2] = t0
        for k in range(3, 7):
            ws[_SOL + k] = 0.0
        return True
    n = _structure(comb, mu, ws)
    inv_m, inv_I, w2 = 1.0 / m, 1.0 / I, thd * thd
    for i in range(n):
        nx, ny = ws[_RN + 2 * i], ws[_RN + 2 * i + 1]
        rix, riy = ws[_RR + 2 * i], ws[_RR + 2 * i + 1]
        jx, jy = -riy, rix
        for j in range(n):
            gx, gy = ws[_GV + 2 * j], ws[_GV + 2 * j + 1]
            tau = (ws[_GR + 2 * j] * gy - ws[_GR + 2 * j + 1] * gx) * inv_I
            ws[_AM + 4 * i + j] = nx * (gx * inv_m + tau * jx) + ny * (gy * inv_m + tau * jy)
        ws[_BV + i] = -(nx * (q0x + t0 * jx - w2 * rix) + ny * (q0y + t0 * jy - w2 * riy))
    if not _solve_small(ws, n):
        return False
    ax, ay, at = q0x, q0y, t0
    for j in range(n):
        gx, gy = ws[_GV + 2 * j], ws[_GV + 2 * j + 1]
        lj = ws[_LAM + j]
        ax += gx * lj * inv_m
        ay += gy * lj * inv_m
        at += (ws[_GR + 2 * j] * gy - ws[_GR + 2 * j + 1] * gx) * lj * inv_I
    ws[_SOL] = ax
    ws[_SOL + 1] = ay
    ws[_SOL + 2] = at
    _forces(comb, mu, ws)
    for k in range(4):
        ws[_SOL + 3 + k] = ws[_F4 + k]
    return True


@njit(cache=True)
def derivative_into(pk, z, u, comb, face, out, ws):
    common_into(pk, z, u, face, ws)
    if solve(comb, ws):
        ax, ay, at = ws[_SOL], ws[_SOL + 1], ws[_SOL + 2]
    else:
        ax = ay = at = math.nan
    out[0] = z[3]
    out[1] = z[4]
    out[2] = z[5]
    out[3] = ax
    out[4] = ay
    out[5] = at
    out[6] = z[9]
    out[7] = z[10]
    out[8] = z[11]
    out[9] = u[0]
    out[10] = u[1]
    out[11] = u[2]


@njit(cache=True)
def derivative(pk, z, u, comb, face):
    """``state_derivative(params, z, u, COMBINATIONS[comb], face)``."""
    out = np.empty(12)
    derivative_into(pk, z, u, comb, face, out, make_ws())
    return out


# ------------------------------------------------------------------------ consistency

@njit(cache=True)
def _touching(cm, i):
    return abs(cm[11 + i]) <= GAP_TOL and abs(cm[14 + 2 * i]) <= VEL_TOL


@njit(cache=True)
def _geometric(cm, comb):
    for i in range(2):
        letter = LETTERS[comb, i]
        if letter == 0:
            continue
        if not _touching(cm, i):
            return False
        if letter == 1 and abs(cm[13 + 2 * i]) > VEL_TOL:
            return False
    return True


@njit(cache=True)
def consistent(cm, comb, ws):
    """Whether combination ``comb`` is consistent at the common quantities ``cm`` (the
    ``CM_*`` layout; may be ``ws`` itself): geometry, then the solve into ``ws``, then the
    force and acceleration signs (``contact_dynamics(...).consistent``)."""
    if not _geometric(cm, comb):
        return False
    if not solve(comb, ws):
        return False
    sol = ws[_SOL:_SOL + 7]
    mu = cm[1]
    tol_f, tol_a = cm[17], cm[18]
    ax, ay, at = sol[0], sol[1], sol[2]
    w2 = cm[10] * cm[10]
    if comb == FF_ID:
        f = sol[3] + sol[5]
        if sol[4] < -tol_f or sol[6] < -tol_f:
            return False
        if mu * (sol[4] + sol[6]) - abs(f) < -tol_f:
            return False
        return True
    for i in range(2):
        letter = LETTERS[comb, i]
        fi, Ni = sol[3 + 2 * i], sol[4 + 2 * i]
        rx, ry = cm[6 + 2 * i], cm[7 + 2 * i]
        sax = ax - at * ry - w2 * rx
        say = ay + at * rx - w2 * ry
        if letter == 1:
            if Ni < -tol_f or mu * Ni - abs(fi) < -tol_f:
                return False
        elif letter == 2 or letter == 3:
            sign = -1.0 if letter == 2 else 1.0
            if Ni < -tol_f:
                return False
            v = cm[13 + 2 * i]
            if abs(v) > VEL_TOL:
                if sign * v < 0.0:
                    return False
            elif sign * sax < -tol_a:
                return False
        else:
            gap = cm[11 + i]
            if gap < -GAP_TOL:
                return False
            if abs(gap) <= GAP_TOL and abs(cm[14 + 2 * i]) <= VEL_TOL:
                if say < -tol_a:
                    return False
    return True


_consistent = consistent  # old private name, kept for callers outside the model


@njit(cache=True)
def classify_mask(pk, z, u, face):
    """Per combination: 0 not possible, 1 possible but inconsistent, 2 consistent."""
    ws = make_ws()
    common_into(pk, z, u, face, ws)
    cm = ws[:21].copy()
    out = np.zeros(len(LETTERS), dtype=np.int64)
    for c in range(len(LETTERS)):
        if _geometric(cm, c):
            out[c] = 2 if consistent(cm, c, ws) else 1
    return out


# ---------------------------------------------------------------------------- impacts

@njit(cache=True)
def impact(pk, z, face):
    """``impact(params, z, corners=None, face=face)``: (z_plus, chosen combination or -1)."""
    ws = make_ws()
    common_into(pk, z, np.zeros(3), face, ws)
    cm = ws[:21].copy()
    touch = np.zeros(2, dtype=np.bool_)
    for i in range(2):
        touch[i] = cm[11 + i] <= IMPACT_GAP_TOL
    m, mu, I = cm[0], cm[1], cm[2]
    tol = REL_TOL * (1.0 + abs(z[3]) + abs(z[4]) + abs(z[5]) * (pk[3] + pk[4])) + 1e-12
    ptol = tol * pk[0]
    e_before = 0.5 * m * (z[3] * z[3] + z[4] * z[4]) + 0.5 * I * z[5] * z[5]
    zp = z.copy()
    for comb in range(len(LETTERS)):
        skip = False
        for i in range(2):
            if LETTERS[comb, i] != 0 and not touch[i]:
                skip = True
        if skip:
            continue
        xd, yd, thd = cm[19], cm[20], cm[10]
        for k in range(4):
            ws[_F4 + k] = 0.0
        if comb != NN_ID:
            n = _structure(comb, mu, ws)
            for i in range(n):
                nx, ny = ws[_RN + 2 * i], ws[_RN + 2 * i + 1]
                rix, riy = ws[_RR + 2 * i], ws[_RR + 2 * i + 1]
                jx, jy = -riy, rix
                for j in range(n):
                    gx, gy = ws[_GV + 2 * j], ws[_GV + 2 * j + 1]
                    tau = (ws[_GR + 2 * j] * gy - ws[_GR + 2 * j + 1] * gx) / I
                    ws[_AM + 4 * i + j] = nx * (gx / m + tau * jx) + ny * (gy / m + tau * jy)
                # the corner velocity of the row's offset (A first, as the dict lookup does)
                if rix == cm[6] and riy == cm[7]:
                    v0, v1 = cm[13], cm[14]
                else:
                    v0, v1 = cm[15], cm[16]
                ws[_BV + i] = -(nx * v0 + ny * v1)
            if not _solve_small(ws, n):
                continue
            for j in range(n):
                gx, gy = ws[_GV + 2 * j], ws[_GV + 2 * j + 1]
                lj = ws[_LAM + j]
                xd += gx * lj / m
                yd += gy * lj / m
                thd += (ws[_GR + 2 * j] * gy - ws[_GR + 2 * j + 1] * gx) * lj / I
            _forces(comb, mu, ws)
        ok = True
        for i in range(2):
            letter = LETTERS[comb, i]
            Pt, Pn = ws[_F4 + 2 * i], ws[_F4 + 2 * i + 1]
            rx, ry = cm[6 + 2 * i], cm[7 + 2 * i]
            vt = xd - thd * ry
            vn = yd + thd * rx
            if letter == 0:
                if touch[i] and vn < -tol:
                    ok = False
            elif letter == 1:
                if comb != FF_ID and (Pn < -ptol or mu * Pn - abs(Pt) < -ptol):
                    ok = False
            else:
                if Pn < -ptol:
                    ok = False
                if (letter == 2 and vt > tol) or (letter == 3 and vt < -tol):
                    ok = False
        if comb == FF_ID:
            f, N = ws[_F4] + ws[_F4 + 2], ws[_F4 + 1] + ws[_F4 + 3]
            if ws[_F4 + 1] < -ptol or ws[_F4 + 3] < -ptol or mu * N - abs(f) < -ptol:
                ok = False
        # a normal impulse negative within the tolerance must not feed energy in
        if 0.5 * m * (xd * xd + yd * yd) + 0.5 * I * thd * thd > e_before * (1.0 + 1e-12) + 1e-15:
            ok = False
        if ok:
            zp[3] = xd
            zp[4] = yd
            zp[5] = thd
            return zp, comb
    return zp, -1


# ----------------------------------------------------------------------------- guards

@njit(cache=True)
def guard_values_into(pk, z, u, comb, face, spec, out, ws):
    """All guards of a combination (rows of ``spec``: kind, corner, sign) at (z, u)."""
    common_into(pk, z, u, face, ws)
    cm = ws
    sol = ws[_SOL:_SOL + 7]
    solved = False
    ok = False
    mu, l_m = pk[1], pk[5]
    for k in range(spec.shape[0]):
        kind, i, sign = spec[k, 0], spec[k, 1], spec[k, 2]
        if kind <= G_CONE:
            if not solved:
                ok = solve(comb, ws)
                solved = True
            if not ok:
                out[k] = math.nan
            elif kind == G_NORMAL:
                out[k] = sol[4 + 2 * i]
            elif kind == G_TOTAL_NORMAL:
                out[k] = sol[4] + sol[6]
            elif i < 0:
                out[k] = mu * (sol[4] + sol[6]) - sign * (sol[3] + sol[5])
            else:
                out[k] = mu * sol[4 + 2 * i] - sign * sol[3 + 2 * i]
        elif kind == G_SLIPV:
            out[k] = sign * cm[13 + 2 * i]
        elif kind == G_GAP:
            out[k] = cm[11 + i]
        elif kind == G_PALM_END:
            out[k] = l_m - abs(z[0] + cm[6 + 2 * i])
        elif kind == G_FLIP:
            out[k] = 0.5 * math.pi - sign * (z[2] - face * 0.5 * math.pi)
        else:
            out[k] = max(cm[11], cm[12])


@njit(cache=True)
def guard_values(pk, z, u, comb, face, spec):
    out = np.empty(spec.shape[0])
    guard_values_into(pk, z, u, comb, face, spec, out, make_ws())
    return out


# ------------------------------------------------------------------ segment integrator

@njit(cache=True)
def _rms(v):
    return math.sqrt(np.sum(v * v) / v.size)


@njit(cache=True)
def _dense_eval(F, y_old, t_old, h, t, out):
    x = (t - t_old) / h
    for k in range(out.size):
        out[k] = 0.0
    for i in range(_IP):
        f = F[_IP - 1 - i]
        for k in range(out.size):
            out[k] += f[k]
            if i % 2 == 0:
                out[k] *= x
            else:
                out[k] *= 1 - x
    for k in range(out.size):
        out[k] += y_old[k]


@njit(cache=True)
def _g_at(pk, u, comb, face, spec, k, F, y_old, t_old, h, t, ybuf, gbuf, ws):
    _dense_eval(F, y_old, t_old, h, t, ybuf)
    guard_values_into(pk, ybuf, u, comb, face, spec, gbuf, ws)
    return gbuf[k]


@njit(cache=True)
def _brentq(pk, u, comb, face, spec, k, F, y_old, t_old, h, xa, xb, xtol, rtol, ybuf, gbuf, ws):
    """SciPy's ``brentq`` (scipy/optimize/Zeros/brentq.c) on guard ``k`` of the dense output."""
    xpre, xcur = xa, xb
    xblk, fblk, spre, scur = 0.0, 0.0, 0.0, 0.0
    fpre = _g_at(pk, u, comb, face, spec, k, F, y_old, t_old, h, xpre, ybuf, gbuf, ws)
    fcur = _g_at(pk, u, comb, face, spec, k, F, y_old, t_old, h, xcur, ybuf, gbuf, ws)
    if fpre == 0.0:
        return xpre
    if fcur == 0.0:
        return xcur
    for _ in range(100):
        if fpre != 0.0 and fcur != 0.0 and (math.copysign(1.0, fpre) != math.copysign(1.0, fcur)):
            xblk = xpre
            fblk = fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre = xcur
            xcur = xblk
            xblk = xpre
            fpre = fcur
            fcur = fblk
            fblk = fpre
        delta = (xtol + rtol * abs(xcur)) / 2
        sbis = (xblk - xcur) / 2
        if fcur == 0.0 or abs(sbis) < delta:
            return xcur
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2 * abs(stry) < min(abs(spre), 3 * abs(sbis) - delta):
                spre = scur
                scur = stry
            else:
                spre = sbis
                scur = sbis
        else:
            spre = sbis
            scur = sbis
        xpre = xcur
        fpre = fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0 else -delta
        fcur = _g_at(pk, u, comb, face, spec, k, F, y_old, t_old, h, xcur, ybuf, gbuf, ws)
    return xcur


@njit(cache=True)
def _stage(pk, u, comb, face, K, y, h, s, ytmp, ws):
    """Runge–Kutta stage ``s``: K[s] = f(y + h Σ_{r<s} A[s, r] K[r]) (DOP853 step and dense output)."""
    for q in range(y.size):
        acc = 0.0
        for r in range(s):
            acc += K[r, q] * _A[s, r]
        ytmp[q] = y[q] + acc * h
    derivative_into(pk, ytmp, u, comb, face, K[s], ws)


@njit(cache=True)
def segment(pk, comb, face, spec, t0, x0, u, t_stop, rtol, atol, max_step, first_step,
            event_tol, guard_tol):
    """Integrate one flow segment under constant ``u`` until ``t_stop`` or an event.

    The guards (rows of ``spec``, all with direction −1) are watched on every accepted
    step exactly as :func:`nonprehensile.hybrid.simulate` does. Returns ``(status, ts, xs,
    t_end, x_end, roots_t, roots_k, roots_v)``; status 0: reached ``t_stop``; 1: event
    (``roots_*`` sorted by time then guard index; ``x_end`` the dense state at the first);
    2: step size too small; 3: non-finite derivative (the step size collapsed).
    ``ts, xs``: accepted steps (for an event, those before the event's step).
    """
    n = x0.size
    ng = spec.shape[0]
    ws = make_ws()
    y = x0.copy()
    t = t0
    f = np.empty(n)
    derivative_into(pk, y, u, comb, face, f, ws)
    nonfinite = not np.all(np.isfinite(f))
    K = np.empty((_NSE, n))
    ytmp = np.empty(n)
    ybuf = np.empty(n)
    gbuf = np.empty(ng)
    prev = np.empty(ng)
    curr = np.empty(ng)
    guard_values_into(pk, y, u, comb, face, spec, prev, ws)
    on_boundary = np.empty(ng, dtype=np.bool_)
    for k in range(ng):
        on_boundary[k] = abs(prev[k]) <= guard_tol
    interval = abs(t_stop - t0)
    error_exponent = -1.0 / (7 + 1)
    # initial step (select_initial_step)
    if first_step > 0.0:
        h_abs = first_step
    else:
        scale = atol + np.abs(y) * rtol
        d0 = _rms(y / scale)
        d1 = _rms(f / scale)
        if d0 < 1e-5 or d1 < 1e-5:
            h0 = 1e-6
        else:
            h0 = 0.01 * d0 / d1
        h0 = min(h0, interval)
        y1 = y + h0 * f
        f1 = np.empty(n)
        derivative_into(pk, y1, u, comb, face, f1, ws)
        if not np.all(np.isfinite(f1)):
            nonfinite = True
        d2 = _rms((f1 - f) / scale) / h0
        if d1 <= 1e-15 and d2 <= 1e-15:
            h1 = max(1e-6, h0 * 1e-3)
        else:
            h1 = (0.01 / max(d1, d2)) ** (1.0 / (7 + 1))
        h_abs = min(100 * h0, h1, interval, max_step)
    cap = 64
    ts = np.empty(cap)
    xs = np.empty((cap, n))
    nsteps = 0
    F = np.empty((_IP, n))
    roots_t = np.empty(ng)
    roots_k = np.empty(ng, dtype=np.int64)
    roots_v = np.empty(ng)
    y_new = np.empty(n)
    f_new = np.empty(n)
    while True:
        # ---- one step (RungeKutta._step_impl)
        min_step = 10 * abs(np.nextafter(t, np.inf) - t)
        if h_abs > max_step:
            h_abs = max_step
        elif not h_abs >= min_step:  # also a NaN step size (non-finite initial estimate)
            h_abs = min_step
        step_rejected = False
        while True:
            if not h_abs >= min_step:
                return (3 if nonfinite else 2), ts[:nsteps], xs[:nsteps], t, y, roots_t[:0], roots_k[:0], roots_v[:0]
            h = h_abs
            t_new = t + h
            if t_new - t_stop > 0:
                t_new = t_stop
            h = t_new - t
            h_abs = abs(h)
            K[0] = f
            for s in range(1, _NS):
                _stage(pk, u, comb, face, K, y, h, s, ytmp, ws)
            for q in range(n):
                acc = 0.0
                for r in range(_NS):
                    acc += K[r, q] * _B[r]
                y_new[q] = y[q] + h * acc
            derivative_into(pk, y_new, u, comb, face, f_new, ws)
            K[_NS] = f_new
            e5 = 0.0
            e3 = 0.0
            for q in range(n):
                sc = atol + max(abs(y[q]), abs(y_new[q])) * rtol
                a5 = 0.0
                a3 = 0.0
                for r in range(_NS + 1):
                    a5 += K[r, q] * _E5[r]
                    a3 += K[r, q] * _E3[r]
                e5 += (a5 / sc) ** 2
                e3 += (a3 / sc) ** 2
            if e5 == 0 and e3 == 0:
                error_norm = 0.0
            else:
                error_norm = abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n)
            if error_norm < 1:
                if error_norm == 0:
                    factor = 10.0
                else:
                    factor = 0.9 * error_norm ** error_exponent
                    if not factor < 10.0:
                        factor = 10.0
                if step_rejected and factor > 1.0:
                    factor = 1.0
                h_abs *= factor
                break
            fac = 0.9 * error_norm ** error_exponent
            if not fac > 0.2:
                fac = 0.2
            if not np.all(np.isfinite(y_new)) or not np.all(np.isfinite(f_new)):
                nonfinite = True
            h_abs *= fac
            step_rejected = True
        t_old = t
        y_old = y.copy()
        if not np.all(np.isfinite(y_new)):
            return 3, ts[:nsteps], xs[:nsteps], t_new, y_new.copy(), roots_t[:0], roots_k[:0], roots_v[:0]
        # ---- events on this step
        guard_values_into(pk, y_new, u, comb, face, spec, curr, ws)
        have_dense = False
        nroots = 0
        for k in range(ng):
            before, after = prev[k], curr[k]
            t_lo, t_hi = t_old, t_new
            if on_boundary[k]:
                if abs(after) > guard_tol:
                    on_boundary[k] = False
                if not after < -guard_tol:
                    continue
                if not have_dense:
                    _dense_prepare(pk, u, comb, face, K, y_old, y_new, f, f_new, t_old, h, F, ytmp, ws)
                    have_dense = True
                # the grid of the generic core: last point on the allowed side
                step_g = (t_hi - t_lo) / 32
                i_last = -1
                v0 = 0.0
                for i in range(33):
                    s_ = t_lo + i * step_g if i < 32 else t_hi
                    v = _g_at(pk, u, comb, face, spec, k, F, y_old, t_old, h, s_, ybuf, gbuf, ws)
                    if i == 0:
                        v0 = v
                    if v > 0.0:
                        i_last = i
                if i_last < 0:
                    roots_t[nroots] = t_lo
                    roots_k[nroots] = k
                    roots_v[nroots] = v0
                    nroots += 1
                    continue
                t_lo = t_lo + i_last * step_g if i_last < 32 else t_hi
            elif not (before > 0.0 and 0.0 >= after):
                continue
            if not have_dense:
                _dense_prepare(pk, u, comb, face, K, y_old, y_new, f, f_new, t_old, h, F, ytmp, ws)
                have_dense = True
            if after == 0.0:
                root = t_hi
            else:
                root = _brentq(pk, u, comb, face, spec, k, F, y_old, t_old, h, t_lo, t_hi,
                               event_tol, 4 * 2.220446049250313e-16, ybuf, gbuf, ws)
            roots_t[nroots] = root
            roots_k[nroots] = k
            roots_v[nroots] = _g_at(pk, u, comb, face, spec, k, F, y_old, t_old, h, root, ybuf, gbuf, ws)
            nroots += 1
        if nroots > 0:
            # sort by (time, guard index)
            for a in range(1, nroots):
                b_ = a
                while b_ > 0 and (roots_t[b_] < roots_t[b_ - 1] or
                                  (roots_t[b_] == roots_t[b_ - 1] and roots_k[b_] < roots_k[b_ - 1])):
                    tt = roots_t[b_]
                    roots_t[b_] = roots_t[b_ - 1]
                    roots_t[b_ - 1] = tt
                    kk = roots_k[b_]
                    roots_k[b_] = roots_k[b_ - 1]
                    roots_k[b_ - 1] = kk
                    vv = roots_v[b_]
                    roots_v[b_] = roots_v[b_ - 1]
                    roots_v[b_ - 1] = vv
                    b_ -= 1
            x_ev = np.empty(n)
            _dense_eval(F, y_old, t_old, h, roots_t[0], x_ev)
            return 1, ts[:nsteps], xs[:nsteps], roots_t[0], x_ev, roots_t[:nroots], roots_k[:nroots], roots_v[:nroots]
        if nsteps == cap:
            cap *= 2
            ts2 = np.empty(cap)
            xs2 = np.empty((cap, n))
            ts2[:nsteps] = ts[:nsteps]
            xs2[:nsteps] = xs[:nsteps]
            ts, xs = ts2, xs2
        ts[nsteps] = t_new
        xs[nsteps] = y_new
        nsteps += 1
        t = t_new
        y = y_new.copy()
        f = f_new.copy()
        for k in range(ng):
            prev[k] = curr[k]
        if t_new - t_stop >= 0:
            return 0, ts[:nsteps], xs[:nsteps], t, y, roots_t[:0], roots_k[:0], roots_v[:0]


@njit(cache=True)
def _dense_prepare(pk, u, comb, face, K, y_old, y_new, f_old, f_new, t_old, h, F, ytmp, ws):
    """DOP853's dense output: the three extra stages and the interpolant's coefficients."""
    n = y_old.size
    for s in range(_NS + 1, _NSE):
        _stage(pk, u, comb, face, K, y_old, h, s, ytmp, ws)
    for q in range(n):
        dy = y_new[q] - y_old[q]
        F[0, q] = dy
        F[1, q] = h * f_old[q] - dy
        F[2, q] = 2 * dy - h * (f_new[q] + f_old[q])
        for p in range(_IP - 3):
            acc = 0.0
            for r in range(_NSE):
                acc += _D[p, r] * K[r, q]
            F[3 + p, q] = h * acc


@njit(cache=True)
def look_ahead(pk, comb, face, spec, x, u, k, lookahead, ambiguity_tol):
    """The core's ``_look_ahead`` for guard ``k`` under constant ``u``: RK4 steps of growing
    length ``lookahead * 10**i`` (i < 4) until the guard value exceeds ``ambiguity_tol``."""
    n = x.size
    ws = make_ws()
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    xt = np.empty(n)
    g = np.empty(spec.shape[0])
    ahead = 0.0
    for i in range(4):
        h = lookahead * 10.0 ** i
        derivative_into(pk, x, u, comb, face, k1, ws)
        for q in range(n):
            xt[q] = x[q] + h / 2 * k1[q]
        derivative_into(pk, xt, u, comb, face, k2, ws)
        for q in range(n):
            xt[q] = x[q] + h / 2 * k2[q]
        derivative_into(pk, xt, u, comb, face, k3, ws)
        for q in range(n):
            xt[q] = x[q] + h * k3[q]
        derivative_into(pk, xt, u, comb, face, k4, ws)
        for q in range(n):
            xt[q] = x[q] + h / 6 * (k1[q] + 2 * k2[q] + 2 * k3[q] + k4[q])
        guard_values_into(pk, xt, u, comb, face, spec, g, ws)
        ahead = g[k]
        if abs(ahead) > ambiguity_tol:
            return ahead
    return ahead
