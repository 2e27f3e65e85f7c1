"""Reference plastic frictional impact (tests only), on Python lists.

Candidates in COMBINATIONS order; for each, ``ṡ⁺ = 0`` on its constraint rows with the
Delassus matrix built from :func:`reference.contact.structure`, then the impact
conditions.  Returns the admissible patterns with their post-impact velocities and
impulses, for comparison with :func:`nonprehensile.model.impact`.
"""

from __future__ import annotations

from nonprehensile.model.constants import COMBINATIONS, CORNERS, IMPACT_GAP_TOL, REL_TOL
from nonprehensile.model.layout import THD_O, XD_O, YD_O

from .contact import corner_quantities, fields, forces_from_lambda, solve_small, structure

__all__ = ["reference_impact"]


def reference_impact(params, z, corners=None, face=None):
    """``{combination: ((xd, yd, thd), (P_A, P_B))}`` for every admissible impulse pattern,
    in COMBINATIONS order."""
    pk = fields(params)
    m, mu, I = pk[0], pk[1], pk[7]
    z = [float(v) for v in z]
    cq = corner_quantities(pk, z, face)
    if corners is None:
        corners = tuple(c for c in CORNERS if cq[c]["gap"] <= IMPACT_GAP_TOL)
    rA, rB = tuple(cq["A"]["rho"]), tuple(cq["B"]["rho"])
    vel = {rA: tuple(cq["A"]["v"]), rB: tuple(cq["B"]["v"])}
    tol = REL_TOL * (1.0 + abs(z[XD_O]) + abs(z[YD_O]) + abs(z[THD_O]) * (pk[3] + pk[4])) + 1e-12
    ptol = tol * m
    e_before = 0.5 * m * (z[XD_O] ** 2 + z[YD_O] ** 2) + 0.5 * I * z[THD_O] ** 2
    out = {}
    for comb in COMBINATIONS:
        if any(comb[i] != "N" and c not in corners for i, c in enumerate(CORNERS)):
            continue
        xd, yd, thd = z[XD_O], z[YD_O], z[THD_O]
        gens, rows = structure(comb, mu, rA, rB)
        A, b = [], []
        for ri, (nx, ny) in rows:
            jx, jy = -ri[1], ri[0]
            A.append([nx * (gx / m + (rj[0] * gy - rj[1] * gx) / I * jx)
                      + ny * (gy / m + (rj[0] * gy - rj[1] * gx) / I * jy) for rj, (gx, gy) in gens])
            b.append(-(nx * vel[ri][0] + ny * vel[ri][1]))
        lam = solve_small(A, b) if rows else []
        if lam is None:
            continue
        for (rj, (gx, gy)), lj in zip(gens, lam):
            xd += gx * lj / m
            yd += gy * lj / m
            thd += (rj[0] * gy - rj[1] * gx) * lj / I
        pa, pb = forces_from_lambda(comb, mu, lam)
        ok = True
        for i, (letter, P) in enumerate(zip(comb, (pa, pb))):
            r = (rA, rB)[i]
            vt, vn = xd - thd * r[1], yd + thd * r[0]
            if letter == "N":
                ok &= not (CORNERS[i] in corners and vn < -tol)
            elif letter == "F":
                ok &= comb == "FF" or not (P[1] < -ptol or mu * P[1] - abs(P[0]) < -ptol)
            else:
                ok &= not (P[1] < -ptol)
                ok &= not ((letter == "L" and vt > tol) or (letter == "R" and vt < -tol))
        if comb == "FF":
            ok &= not (pa[1] < -ptol or pb[1] < -ptol or mu * (pa[1] + pb[1]) - abs(pa[0] + pb[0]) < -ptol)
        ok &= not (0.5 * m * (xd * xd + yd * yd) + 0.5 * I * thd * thd > e_before * (1.0 + 1e-12) + 1e-15)
        if ok:
            out[comb] = ((xd, yd, thd), (pa, pb))
    return out
