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

from .constants import COMBINATIONS, CORNERS, IMPACT_GAP_TOL, REST_SPEED
from .dynamics import _as_list, _common, _face, _kernels, _pk, _vec
from .layout import CM_GAP_A, CM_GAP_B, CM_VAX, CM_VAY, CM_VBX, CM_VBY, F_A, F_B, FORCES_SIZE, N_A, N_B, THD_O, XD_O, YD_O
from .modes import possible_combinations

__all__ = ["ImpactResult", "impact", "put_down", "relative_kinetic_energy", "touching_corners", "IMPACT_GAP_TOL",
           "REST_SPEED"]

_ZERO3 = np.zeros(3)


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
    return 0.5 * params.m * (z[XD_O] ** 2 + z[YD_O] ** 2) + 0.5 * params.shape.inertia * z[THD_O] ** 2


def put_down(params, z, face=None) -> np.ndarray:
    """The resting rule after an impact: ``z`` with the block's velocity relative to the palm
    set to zero where both corners touch (within ``IMPACT_GAP_TOL``) and each moves slower than
    :data:`~nonprehensile.model.constants.REST_SPEED` relative to the palm; else ``z``.  (A
    plastic impact at one corner makes a block that lands flat pivot on that corner: it would
    rock from corner to corner ever more slowly, without end.)

    Examples
    --------
    >>> from nonprehensile.model import Params, flat_rest_state
    >>> p = Params(); z = flat_rest_state(p, qd_o=(0.0, 0.0, 1e-4))
    >>> float(put_down(p, z)[5]), float(put_down(p, flat_rest_state(p, qd_o=(0.0, 0.0, 0.1)))[5])
    (0.0, 0.1)
    """
    z = np.array(z, dtype=float)
    cm = _common(params, z, _ZERO3, face).tolist()
    if cm[CM_GAP_A] > IMPACT_GAP_TOL or cm[CM_GAP_B] > IMPACT_GAP_TOL:
        return z
    if max(abs(cm[q]) for q in (CM_VAX, CM_VAY, CM_VBX, CM_VBY)) > REST_SPEED:
        return z
    z[XD_O] = z[YD_O] = z[THD_O] = 0.0
    return z


def touching_corners(params, z, gap_tol: float = IMPACT_GAP_TOL, face=None) -> tuple[str, ...]:
    """Role corners with ``gap <= gap_tol``."""
    cm = _common(params, z, _ZERO3, face).tolist()
    return tuple(c for i, c in enumerate(CORNERS) if cm[CM_GAP_A + i] <= gap_tol)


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
    zl = _as_list(z)
    za = _vec(zl)
    k = _face(params, za, face)
    if corners is None:
        corners = touching_corners(params, za, IMPACT_GAP_TOL, k)
    corners = tuple(corners)
    touch = np.array([c in corners for c in CORNERS])
    vel = np.empty((len(COMBINATIONS), 3))
    imp = np.empty((len(COMBINATIONS), FORCES_SIZE))
    ok = _kernels().impact_all(_pk(params), za, k, touch, vel, imp)
    admissible = tuple(c for c, a in zip(COMBINATIONS, ok.tolist()) if a)
    if not admissible:  # cannot happen for m, I > 0; be loud rather than guess
        raise RuntimeError("impact: no admissible impulse (please report this state)")
    chosen = COMBINATIONS.index(admissible[0])
    zp = np.array(zl, dtype=float)
    zp[XD_O], zp[YD_O], zp[THD_O] = vel[chosen].tolist()
    P = imp[chosen].tolist()
    return ImpactResult(
        z_plus=zp,
        combination=admissible[0],
        impulses={"A": (P[F_A], P[N_A]), "B": (P[F_B], P[N_B])},
        admissible=admissible,
        candidates=tuple(possible_combinations(params, zp, face)),
        energy_before=relative_kinetic_energy(params, zl),
        energy_after=relative_kinetic_energy(params, zp),
    )
