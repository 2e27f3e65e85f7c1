"""Plastic impacts with Coulomb friction (the jump maps; see docs/model.md).

The palm is kinematically driven, so an impulse changes only the object's velocity.  In
palm coordinates a corner impulse ``P_i = (P_t, P_n)`` (M axes) changes the object's
relative velocity by ``Δq̇ = Σ P_i / m``, ``Δθ̇_o = Σ ρ_i × P_i / I_o``.  For a candidate
contact combination on the touching corners we solve the small linear problem

* fixed (F, "stick"):      ``ṡ_i⁺ = 0``, impulse inside the cone ``|P_t| <= mu P_n``
* sliding (L / R, "slip"): ``ṡ_i,n⁺ = 0``, ``P_t = ±mu P_n`` on the cone edge opposing
  the post-impact slip (L: ``ṡ_i,t⁺ <= 0``, R: ``>= 0``)
* free (N):                no impulse, ``ṡ_i,n⁺ >= 0``

with ``P_n >= 0``; for two fixed corners (FF) only the total tangential impulse is
determined, as in the dynamics.  Candidates are tried in :data:`COMBINATIONS` order
(most contact, sticking first) and the first admissible one is used; all admissible ones
are reported.  Energy: with ``ṡ⁺ = ṡ⁻ + W P`` (W the Delassus matrix, positive
semi-definite), ``ΔT = Pᵀṡ⁺ - ½ PᵀWP``; the normal part of ``Pᵀṡ⁺`` vanishes and the
tangential part is ``<= 0`` for stick and slip alike, so the kinetic energy relative to
the palm never increases.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .dynamics import (
    COMBINATIONS, CORNERS, REL_TOL, _as_list, _common, _forces_from_lambda, _params_tuple,
    _solve_small, _structure,
)
from .modes import possible_combinations
from .state import THD_O, XD_O, YD_O

__all__ = ["ImpactResult", "impact", "relative_kinetic_energy", "touching_corners", "IMPACT_GAP_TOL"]

#: A corner within this gap [m] counts as touching for an impact.
IMPACT_GAP_TOL = 1e-6


def relative_kinetic_energy(params, z) -> float:
    """Kinetic energy of the object relative to the palm frame,
    ``½ m (ẋ_o² + ẏ_o²) + ½ I_o θ̇_o²``.

    Examples
    --------
    >>> from nonprehensile.model.params import Params
    >>> from nonprehensile.model.state import make_state
    >>> relative_kinetic_energy(Params(m=2.0), make_state(qd_o=(1.0, 0.0, 0.0)))
    1.0
    """
    z = _as_list(z)
    return 0.5 * params.m * (z[XD_O] ** 2 + z[YD_O] ** 2) + 0.5 * params.I_o * z[THD_O] ** 2


def touching_corners(params, z, gap_tol: float = IMPACT_GAP_TOL, face=None) -> tuple[str, ...]:
    """Role corners with ``gap <= gap_tol``."""
    cm = _common(_params_tuple(params), _as_list(z), (0.0, 0.0, 0.0), face)
    return tuple(c for i, c in enumerate(CORNERS) if cm[11 + i] <= gap_tol)


@dataclass(frozen=True)
class ImpactResult:
    """Outcome of :func:`impact`.

    Attributes
    ----------
    z_plus : ndarray (12,)
        Post-impact state (positions and palm state unchanged).
    combination : str
        Contact pattern of the chosen impulse (F stick, L/R slip, N no impulse).
    impulses : dict[str, tuple[float, float]]
        ``"A"``/``"B"`` -> ``(P_t, P_n)`` in M axes [N s].
    admissible : tuple[str, ...]
        Every impulse pattern that satisfies the impact conditions.
    candidates : tuple[str, ...]
        Combinations geometrically possible after the impact (to be checked against u
        with :func:`~nonprehensile.model.modes.active_combinations`).
    energy_before, energy_after : float
        :func:`relative_kinetic_energy` before and after.
    """

    z_plus: np.ndarray
    combination: str
    impulses: dict
    admissible: tuple[str, ...]
    candidates: tuple[str, ...]
    energy_before: float
    energy_after: float


def _impulse_solve(cm, combination):
    m, mu, I = cm[0], cm[1], cm[2]
    rA, rB = (cm[6], cm[7]), (cm[8], cm[9])
    v = {rA: (cm[13], cm[14]), rB: (cm[15], cm[16])}
    xd, yd, thd = cm[19], cm[20], cm[10]
    if combination == "NN":
        return (xd, yd, thd), [], ((0.0, 0.0), (0.0, 0.0))
    gens, rows = _structure(combination, mu, rA, rB)
    A, b = [], []
    for ri, (nx, ny) in rows:
        jx, jy = -ri[1], ri[0]
        row = []
        for rj, (gx, gy) in gens:
            tau = (rj[0] * gy - rj[1] * gx) / I
            row.append(nx * (gx / m + tau * jx) + ny * (gy / m + tau * jy))
        A.append(row)
        vi = v[ri]
        b.append(-(nx * vi[0] + ny * vi[1]))
    lam = _solve_small(A, b)
    if lam is None:
        return None
    for (rj, (gx, gy)), lj in zip(gens, lam):
        xd += gx * lj / m
        yd += gy * lj / m
        thd += (rj[0] * gy - rj[1] * gx) * lj / I
    return (xd, yd, thd), lam, _forces_from_lambda(combination, mu, lam)


def impact(params, z, corners=None, face=None) -> ImpactResult:
    """Plastic frictional impact at the touching corners.

    Parameters
    ----------
    params : Params
    z : array_like (12,)
        Pre-impact state.
    corners : iterable of {"A", "B"}, optional
        Corners that touch; default :func:`touching_corners`.
    face : int, optional

    Returns
    -------
    ImpactResult

    Examples
    --------
    A flat block landing straight down at 0.5 m/s stops dead (FF, no energy left):

    >>> from nonprehensile.model.params import Params
    >>> from nonprehensile.model.state import flat_rest_state
    >>> p = Params(); z = flat_rest_state(p, qd_o=(0.0, -0.5, 0.0))
    >>> r = impact(p, z)
    >>> r.combination, round(r.energy_after, 12)
    ('FF', 0.0)
    """
    pk = _params_tuple(params)
    zl = _as_list(z)
    cm0 = _common(pk, zl, (0.0, 0.0, 0.0), face)
    cm = cm0 + (zl[XD_O], zl[YD_O])
    if corners is None:
        corners = tuple(c for i, c in enumerate(CORNERS) if cm0[11 + i] <= IMPACT_GAP_TOL)
    corners = tuple(corners)
    tol = REL_TOL * (1.0 + abs(zl[XD_O]) + abs(zl[YD_O]) + abs(zl[THD_O]) * (pk[3] + pk[4])) + 1e-12
    mu = pk[1]
    e_before = relative_kinetic_energy(params, zl)
    admissible = []
    results = {}
    for comb in COMBINATIONS:
        if any(comb[i] != "N" and c not in corners for i, c in enumerate(CORNERS)):
            continue
        sol = _impulse_solve(cm, comb)
        if sol is None:
            continue
        (xd, yd, thd), lam, (pa, pb) = sol
        ok = True
        for i, (letter, P) in enumerate(zip(comb, (pa, pb))):
            r = (cm[6 + 2 * i], cm[7 + 2 * i])
            vt = xd - thd * r[1]
            vn = yd + thd * r[0]
            ptol = tol * pk[0]
            if letter == "N":
                if CORNERS[i] in corners and vn < -tol:
                    ok = False
            elif letter == "F":
                if comb != "FF" and (P[1] < -ptol or mu * P[1] - abs(P[0]) < -ptol):
                    ok = False
            else:
                if P[1] < -ptol:
                    ok = False
                if (letter == "L" and vt > tol) or (letter == "R" and vt < -tol):
                    ok = False
        if comb == "FF":
            f, N = pa[0] + pb[0], pa[1] + pb[1]
            ptol = tol * pk[0]
            if pa[1] < -ptol or pb[1] < -ptol or mu * N - abs(f) < -ptol:
                ok = False
        # A normal impulse that is negative within the tolerance (a corner already leaving
        # at round-off speed) must not feed energy in through friction: plastic impacts
        # never raise the relative kinetic energy.
        if 0.5 * pk[0] * (xd * xd + yd * yd) + 0.5 * pk[7] * thd * thd > e_before * (1.0 + 1e-12) + 1e-15:
            ok = False
        if ok:
            admissible.append(comb)
            results[comb] = ((xd, yd, thd), (pa, pb))
    if not admissible:  # cannot happen for m, I > 0; be loud rather than guess
        raise RuntimeError("impact: no admissible impulse (please report this state)")
    chosen = admissible[0]
    (xd, yd, thd), (pa, pb) = results[chosen]
    zp = np.array(zl, dtype=float)
    zp[XD_O], zp[YD_O], zp[THD_O] = xd, yd, thd
    return ImpactResult(
        z_plus=zp,
        combination=chosen,
        impulses={"A": (float(pa[0]), float(pa[1])), "B": (float(pb[0]), float(pb[1]))},
        admissible=tuple(admissible),
        candidates=tuple(possible_combinations(params, zp, face)),
        energy_before=relative_kinetic_energy(params, zl),
        energy_after=relative_kinetic_energy(params, zp),
    )
