"""Reference contact dynamics (tests only): world frame and palm frame, NumPy.

Both return a :class:`RefSolution`; the tests compare :func:`nonprehensile.model.contact_dynamics`
(the compiled solve) with them to 1e-9.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nonprehensile.model.constants import CORNERS, GAP_TOL, REL_TOL, VEL_TOL
from nonprehensile.model.layout import THD_M, THD_O, TH_M, TH_O, X_M, X_O, XD_M, XD_O, Y_M, Y_O, YD_M, YD_O

__all__ = ["RefSolution", "world_frame_contact_dynamics", "palm_frame_contact_dynamics",
           "corner_quantities", "structure", "forces_from_lambda", "solve_small"]


@dataclass(frozen=True)
class RefSolution:
    qdd_o: np.ndarray
    object_accel_world: np.ndarray
    forces: dict
    singular: bool
    geometric: bool
    margins: dict
    consistent: bool


def fields(params):
    """``(m, mu, g, l_o, w_o, l_m, w_m, I_o)`` of a rectangular block's ``Params``, read from its
    fields (not the kernels' packed array)."""
    return (params.m, params.mu, params.g, params.l_o, params.w_o, params.l_m, params.w_m, params.I_o)


def role_corners(l_o, w_o, theta_o, face=None):
    # the face nearest the palm: a quarter turn per face
    k = int(round(theta_o / (math.pi / 2))) if face is None else int(face)
    # the bottom corners of face k: rotate (-L, -W), (L, -W) back by -k pi/2
    L, W = (l_o, w_o) if k % 2 == 0 else (w_o, l_o)
    c, s = math.cos(-k * math.pi / 2), math.sin(-k * math.pi / 2)
    out = []
    for x, y in ((-L, -W), (L, -W)):
        out.append((round(c * x - s * y, 15), round(s * x + c * y, 15)))
    return out[0], out[1]


def corner_quantities(pk, z, face=None):
    """Offsets (M), gaps and relative velocities of the role corners, with NumPy."""
    m, mu, g, l_o, w_o, l_m, w_m, I = pk
    cA, cB = role_corners(l_o, w_o, z[TH_O], face)
    R = np.array([[math.cos(z[TH_O]), -math.sin(z[TH_O])], [math.sin(z[TH_O]), math.cos(z[TH_O])]])
    out = {}
    for name, cb in zip(CORNERS, (cA, cB)):
        rho = R @ np.array(cb)
        out[name] = {"rho": rho, "gap": z[Y_O] + rho[1] - w_m,
                     "v": np.array([z[XD_O] - z[THD_O] * rho[1], z[YD_O] + z[THD_O] * rho[0]])}
    return out


def solve_small(A, b):
    """Gaussian elimination with partial pivoting (plain floats); None when singular."""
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


def structure(combination, mu, rA, rB):
    """Force generators ``(rho, g)`` and constraint rows ``(rho, n)`` of a combination."""
    if combination == "FF":
        mid = (0.5 * (rA[0] + rB[0]), 0.5 * (rA[1] + rB[1]))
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


def forces_from_lambda(combination, mu, lam):
    """Per-corner (f, N) in M from the unknowns of :func:`structure`."""
    if combination == "NN":
        return (0.0, 0.0), (0.0, 0.0)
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
        elif letter in "LR":
            out.append(((mu if letter == "L" else -mu) * lam[k], lam[k]))
            k += 1
        else:
            out.append((0.0, 0.0))
    return out[0], out[1]


def _tolerances(pk, z, u):
    m, mu, g, l_o, w_o, l_m = pk[:6]
    x, y, xd, yd, thd = z[X_O], z[Y_O], z[XD_O], z[YD_O], z[THD_O]
    om, al = z[THD_M], u[2]
    scale = g + abs(u[0]) + abs(u[1]) + abs(al) * (l_m + abs(x) + abs(y)) + om * om * (abs(x) + abs(y)) \
        + abs(om * xd) + abs(om * yd) + thd * thd * (l_o + w_o) + 1.0
    return REL_TOL * scale * m, REL_TOL * scale


def margins(pk, z, u, combination, qdd, fa, fb, face=None):
    """Inequality margins ``{name: (value, tolerance)}`` of a solved combination."""
    mu = pk[1]
    tol_f, tol_a = _tolerances(pk, z, u)
    cq = corner_quantities(pk, z, face)
    ax, ay, at = qdd
    w2 = z[THD_O] ** 2
    out = {}
    if combination == "FF":
        out["N_A"], out["N_B"] = (fa[1], tol_f), (fb[1], tol_f)
        out["cone"] = (mu * (fa[1] + fb[1]) - abs(fa[0] + fb[0]), tol_f)
        return out
    for letter, c, fN in zip(combination, CORNERS, (fa, fb)):
        r, v, gap = cq[c]["rho"], cq[c]["v"], cq[c]["gap"]
        sa = (ax - at * r[1] - w2 * r[0], ay + at * r[0] - w2 * r[1])
        if letter == "F":
            out[f"N_{c}"] = (fN[1], tol_f)
            out[f"cone_{c}"] = (mu * fN[1] - abs(fN[0]), tol_f)
        elif letter in "LR":
            sign = -1.0 if letter == "L" else 1.0
            out[f"N_{c}"] = (fN[1], tol_f)
            out[f"slip_{c}"] = (sign * v[0], 0.0) if abs(v[0]) > VEL_TOL else (sign * sa[0], tol_a)
        else:
            out[f"gap_{c}"] = (gap, GAP_TOL)
            if abs(gap) <= GAP_TOL and abs(v[1]) <= VEL_TOL:
                out[f"gap_accel_{c}"] = (sa[1], tol_a)
    return out


def geometric(pk, z, combination, face=None):
    cq = corner_quantities(pk, z, face)
    for letter, c in zip(combination, CORNERS):
        if letter == "N":
            continue
        if abs(cq[c]["gap"]) > GAP_TOL or abs(cq[c]["v"][1]) > VEL_TOL:
            return False
        if letter == "F" and abs(cq[c]["v"][0]) > VEL_TOL:
            return False
    return True


def _object_accel_world(z, u, qdd):
    c, s = math.cos(z[TH_M]), math.sin(z[TH_M])
    om, al = z[THD_M], u[2]
    rx = qdd[0] - 2 * om * z[YD_O] - al * z[Y_O] - om * om * z[X_O]
    ry = qdd[1] + 2 * om * z[XD_O] + al * z[X_O] - om * om * z[Y_O]
    return np.array([u[0] + c * rx - s * ry, u[1] + s * rx + c * ry, al + qdd[2]])


def _finish(pk, z, u, combination, xsol, face):
    geo = geometric(pk, z, combination, face)
    if xsol is None:
        nan3 = np.full(3, np.nan)
        return RefSolution(nan3, nan3, {"A": (math.nan,) * 2, "B": (math.nan,) * 2}, True, geo, {}, False)
    qdd = np.asarray(xsol[:3], dtype=float)
    fa, fb = forces_from_lambda(combination, pk[1], list(xsol[3:]))
    marg = margins(pk, z, u, combination, qdd, fa, fb, face)
    ok = geo and all(v >= -t for v, t in marg.values())
    return RefSolution(qdd, _object_accel_world(z, u, qdd), {"A": fa, "B": fb}, False, geo,
                       {k: v for k, (v, _) in marg.items()}, ok)


def _solve_well_posed(A, b):
    try:
        if np.linalg.cond(A) > 1e12:
            return None
        return np.linalg.solve(A, b)
    except np.linalg.LinAlgError:
        return None


def world_frame_contact_dynamics(params, z, u, combination, face=None) -> RefSolution:
    """World-frame Newton–Euler with the corner relative accelerations from world kinematics::

        m a_o   = m (0, -g) + Σ_i R(θ_m) (f_i, N_i)
        I_o φ̈  = Σ_i r_i × R(θ_m) (f_i, N_i)
        s̈_i    = R(θ_m)ᵀ [d̈_i - 2 θ̇_m J ḋ_i - θ̈_m J d_i - θ̇_m² d_i] = 0   (constrained axes)
    """
    pk = fields(params)
    z, u = np.asarray(z, float), np.asarray(u, float)
    m, mu, g, l_o, w_o, l_m, w_m, I = pk
    Rm = np.array([[math.cos(z[TH_M]), -math.sin(z[TH_M])], [math.sin(z[TH_M]), math.cos(z[TH_M])]])
    Jm = np.array([[0.0, -1.0], [1.0, 0.0]])
    phi = z[TH_M] + z[TH_O]
    Rphi = np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])
    p_m, v_m = z[X_M:Y_M + 1], z[XD_M:YD_M + 1]
    om, al = z[THD_M], u[2]
    a_m = u[:2]
    p_o = p_m + Rm @ z[X_O:Y_O + 1]
    v_o = v_m + Rm @ (z[XD_O:YD_O + 1] + om * (Jm @ z[X_O:Y_O + 1]))
    phid = om + z[THD_O]
    cA, cB = role_corners(l_o, w_o, z[TH_O], face)
    rho_M = [Rm.T @ (Rphi @ np.array(c)) for c in (cA, cB)]
    gens, rows = structure(combination, mu, tuple(rho_M[0]), tuple(rho_M[1]))
    n = 3 + len(gens)
    A = np.zeros((n, n))
    b = np.zeros(n)
    A[0, 0] = A[1, 1] = m
    A[2, 2] = I
    b[:2] = (0.0, -m * g)
    for j, (rho, gvec) in enumerate(gens):
        Fw = Rm @ np.asarray(gvec)
        rw = Rm @ np.asarray(rho)
        A[0:2, 3 + j] = -Fw
        A[2, 3 + j] = -(rw[0] * Fw[1] - rw[1] * Fw[0])
    for k, (rho, nvec) in enumerate(rows):
        rw = Rm @ np.asarray(rho)
        d = p_o + rw - p_m
        dd = v_o + phid * (Jm @ rw) - v_m
        nW = Rm @ np.asarray(nvec)
        const = -phid ** 2 * rw - a_m - 2 * om * (Jm @ dd) - al * (Jm @ d) - om ** 2 * d
        A[3 + k, 0:2] = nW
        A[3 + k, 2] = nW @ (Jm @ rw)
        b[3 + k] = -nW @ const
    xsol = _solve_well_posed(A, b)
    if xsol is None:
        return _finish(pk, z, u, combination, None, face)
    a_o, phidd = xsol[:2], xsol[2]
    q, qd = z[X_O:Y_O + 1], z[XD_O:YD_O + 1]
    qdd_xy = Rm.T @ (a_o - a_m) - 2 * om * (Jm @ qd) - al * (Jm @ q) + om ** 2 * q
    return _finish(pk, z, u, combination, [qdd_xy[0], qdd_xy[1], phidd - al, *xsol[3:]], face)


def palm_frame_contact_dynamics(params, z, u, combination, face=None) -> RefSolution:
    """The thesis's form in the palm frame M with the fictitious forces (corrected)::

        m q̈_o            = Σ_i (f_i, N_i) + m R_mᵀ (0, -g) - F_fic
        I_o (θ̈_o + θ̈_m) = Σ_i ρ_i × (f_i, N_i)
        s̈_i = q̈_o + θ̈_o J ρ_i - θ̇_o² ρ_i = 0         (constrained axes)
    """
    from nonprehensile.model import fictitious_forces

    pk = fields(params)
    z, u = np.asarray(z, float), np.asarray(u, float)
    m, mu, g, l_o, w_o, l_m, w_m, I = pk
    c, s = math.cos(z[TH_M]), math.sin(z[TH_M])
    F_fic = sum(fictitious_forces(params, z, u).values())
    grav = m * np.array([-s * g, -c * g])
    cA, cB = role_corners(l_o, w_o, z[TH_O], face)
    ct, st = math.cos(z[TH_O]), math.sin(z[TH_O])
    Ro = np.array([[ct, -st], [st, ct]])
    gens, rows = structure(combination, mu, tuple(Ro @ cA), tuple(Ro @ cB))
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
    return _finish(pk, z, u, combination, _solve_well_posed(A, b), face)
