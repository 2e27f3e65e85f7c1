"""Jump sets of each combination as signed guard functions of (z, u).

Convention: a guard's function is *positive while the combination is valid* and the jump
happens when it crosses zero *downwards* (``direction = -1``).  Each guard also names the
combinations the jump can lead to (``targets``, re-checked with
:func:`~nonprehensile.model.modes.active_combinations` after the jump) and whether the
jump is an impact (the jump map is then :func:`~nonprehensile.model.impacts.impact`).

Kinds (thesis tables 5.1–5.5):

``separation``  a normal force reaching zero (a corner, or the total, lifts off)
``slip``        a fixed corner's friction reaching the cone edge ``|f| = mu N``
``stick``       a sliding corner's slip velocity reaching zero
``impact``      a free corner's gap reaching zero
``flip``        a one-point roll reaching ``|theta_o - k pi/2| = pi/2`` (the next face lands)
``palm-end``    a contact corner reaching the end of the palm, ``|s_x| = l_m`` (terminal)

Names say what the jump does to which corner (``X`` is ``A``, ``B`` or ``AB`` for both):

========================  ==========================================================
``separation_X``          X leaves the palm (its normal force reaches zero)
``slip_onset_X_left``     fixed X starts sliding left (-x on the palm): F -> L
``slip_onset_X_right``    fixed X starts sliding right: F -> R
``stick_X``               sliding X sticks: L/R -> F
``impact_X``              free X reaches the palm (plastic impact)
``roll_over_X``           the block, rolling about X, lands on its next face
``palm_end_X``            X reaches the end of the palm (the run ends)
========================  ==========================================================
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from .dynamics import COMBINATIONS, CORNERS, _as_list, _check_combination, _common, _params_tuple, _solve_fast
from .geometry import face_index

__all__ = ["Guard", "guards", "GUARD_KINDS", "replace_letter"]

GUARD_KINDS = ("separation", "slip", "stick", "impact", "flip", "palm-end")
_TWO = ("FF", "LL", "RR")


@dataclass(frozen=True)
class Guard:
    """One jump condition of a combination.

    Attributes
    ----------
    name : str
        E.g. ``"separation_A"``.
    kind : str
        One of :data:`GUARD_KINDS`.
    function : Callable[[z, u], float]
        Positive while the combination is valid.
    direction : int
        -1: fires on a downward zero crossing.
    source : str
        The combination it belongs to.
    targets : tuple[str, ...]
        Combinations the jump can lead to (empty: terminal).
    impact : bool
        Whether the jump map is an impact.
    corner : str
        ``"A"``, ``"B"`` or ``"AB"``.
    """

    name: str
    kind: str
    function: Callable
    direction: int
    source: str
    targets: tuple[str, ...]
    impact: bool
    corner: str

    def __call__(self, z, u) -> float:
        return self.function(z, u)


def replace_letter(combination: str, corner: int, letter: str) -> str:
    """``combination`` with corner ``corner`` (0 = A, 1 = B) set to ``letter``.

    Examples
    --------
    >>> replace_letter("FF", 0, "N")
    'NF'
    """
    s = list(combination)
    s[corner] = letter
    return "".join(s)


def _solved(pk, z, u, combination, face):
    cm = _common(pk, _as_list(z), _as_list(u), face)
    sol = _solve_fast(cm, combination)
    return cm, sol


def guards(params, combination: str, face: int | None = None) -> tuple[Guard, ...]:
    """The guards of one combination.

    Parameters
    ----------
    params : Params
    combination : str
    face : int, optional
        Face index for the corner roles (default: from ``theta_o`` at each call).

    Returns
    -------
    tuple[Guard, ...]

    Examples
    --------
    >>> from nonprehensile.model.params import Params
    >>> from nonprehensile.model.state import flat_rest_state
    >>> p = Params(); z = flat_rest_state(p)
    >>> gs = {g.name: g for g in guards(p, "FF")}
    >>> round(gs["separation_B"](z, (4.344, 0, 0)), 4)      # N_B nearly zero at the threshold
    0.0
    >>> gs["separation_B"].targets
    ('FN',)
    """
    _check_combination(combination)
    pk = _params_tuple(params)
    mu, l_m = pk[1], pk[5]
    out: list[Guard] = []
    contacts = [i for i, c in enumerate(combination) if c != "N"]
    nan = math.nan

    def normal(i):
        def fn(z, u):
            _, sol = _solved(pk, z, u, combination, face)
            return nan if sol is None else (sol[3], sol[4])[i][1]
        return fn

    def total_normal(z, u):
        _, sol = _solved(pk, z, u, combination, face)
        return nan if sol is None else sol[3][1] + sol[4][1]

    def cone(i, sign):
        # mu N - sign f, for corner i (or the totals when i is None)
        def fn(z, u):
            _, sol = _solved(pk, z, u, combination, face)
            if sol is None:
                return nan
            if i is None:
                f, N = sol[3][0] + sol[4][0], sol[3][1] + sol[4][1]
            else:
                f, N = (sol[3], sol[4])[i]
            return mu * N - sign * f
        return fn

    def slip_velocity(i, sign):
        def fn(z, u):
            cm = _common(pk, _as_list(z), (0.0, 0.0, 0.0), face)
            return sign * cm[13 + 2 * i]
        return fn

    def gap(i):
        def fn(z, u):
            cm = _common(pk, _as_list(z), (0.0, 0.0, 0.0), face)
            return cm[11 + i]
        return fn

    def palm_end(i):
        def fn(z, u):
            zl = _as_list(z)
            cm = _common(pk, zl, (0.0, 0.0, 0.0), face)
            return l_m - abs(zl[0] + cm[6 + 2 * i])
        return fn

    def flip(sign):
        # sign +1: pivot A, rolling counterclockwise; -1: pivot B, clockwise
        def fn(z, u):
            th = _as_list(z)[2]
            k = face_index(th) if face is None else face
            return 0.5 * math.pi - sign * (th - k * 0.5 * math.pi)
        return fn

    def add(name, kind, fn, targets, impact, corner):
        targets = tuple(t for t in targets if t in COMBINATIONS)
        out.append(Guard(name, kind, fn, -1, combination, targets, impact, corner))

    if combination in _TWO:
        for i in contacts:
            c = CORNERS[i]
            add(f"separation_{c}", "separation", normal(i), (replace_letter(combination, i, "N"),), False, c)
        add("separation_AB", "separation", total_normal, ("NN",), False, "AB")
        if combination == "FF":
            add("slip_onset_AB_left", "slip", cone(None, +1.0), ("LL",), False, "AB")
            add("slip_onset_AB_right", "slip", cone(None, -1.0), ("RR",), False, "AB")
        else:
            sign = -1.0 if combination == "LL" else 1.0
            add("stick_AB", "stick", slip_velocity(0, sign), ("FF",), False, "AB")
    elif combination != "NN":
        i = contacts[0]
        c = CORNERS[i]
        letter = combination[i]
        other = 1 - i
        add(f"separation_{c}", "separation", normal(i), ("NN",), False, c)
        if letter == "F":
            add(f"slip_onset_{c}_left", "slip", cone(i, +1.0), (replace_letter(combination, i, "L"),), False, c)
            add(f"slip_onset_{c}_right", "slip", cone(i, -1.0), (replace_letter(combination, i, "R"),), False, c)
        else:
            sign = -1.0 if letter == "L" else 1.0
            add(f"stick_{c}", "stick", slip_velocity(i, sign), (replace_letter(combination, i, "F"),), False, c)
        add(f"impact_{CORNERS[other]}", "impact", gap(other), _TWO, True, CORNERS[other])
        add(f"roll_over_{c}", "flip", flip(+1.0 if i == 0 else -1.0), _TWO, True, c)
    else:
        add("impact_A", "impact", gap(0), ("FN", "LN", "RN"), True, "A")
        add("impact_B", "impact", gap(1), ("NF", "NL", "NR"), True, "B")

        def both(z, u):
            cm = _common(pk, _as_list(z), (0.0, 0.0, 0.0), face)
            return max(cm[11], cm[12])
        # landing flat: both gaps reach zero together (thesis table 5.5, two-point rows)
        add("impact_AB", "impact", both, _TWO, True, "AB")
    for i in contacts:
        add(f"palm_end_{CORNERS[i]}", "palm-end", palm_end(i), (), False, CORNERS[i])
    return tuple(out)
