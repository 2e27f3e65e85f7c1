"""Jump sets of each combination as signed guard functions of (z, u).

One table (:func:`guard_table`: name, witness, direction, targets per combination) makes
both the Python guards (:func:`guards`) and the compiled guard rows the simulator hands
the kernels (:func:`guard_spec`); the witness values themselves are computed once, in
:func:`nonprehensile.model._kernels.guard_values_into`.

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
``flip``        a one-point roll turning through the exterior angle to the next face (it lands)
``turn``        in flight, the object turning through the exterior angle: the next face is now
                the one below (no contact, no impulse; the face, and with it the corners playing
                A and B, changes)
``palm-end``    a contact corner reaching the end of the palm, ``|s_x| = l_m`` (terminal)

Names say what the jump does to which corner (``X`` is ``A``, ``B`` or ``AB`` for both):

========================  ==========================================================
``separation_X``          X leaves the palm (its normal force reaches zero)
``slip_onset_X_left``     fixed X starts sliding left (-x on the palm): F -> L
``slip_onset_X_right``    fixed X starts sliding right: F -> R
``stick_X``               sliding X sticks: L/R -> F
``impact_X``              free X reaches the palm (plastic impact)
``roll_over_X``           the block, rolling about X, lands on its next face
``turn_over_X``           in flight, the block turns past its lowest corner X onto the
                          next face's range (A: counterclockwise, face + 1; B: clockwise,
                          face - 1); still NN
``palm_end_X``            X reaches the end of the palm (the run ends)
========================  ==========================================================
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .constants import COMBINATIONS, CORNERS
from .dynamics import _check_combination, _face, _kernels, _pk, _vec
from .layout import (
    G_BOTH, G_CONE, G_FLIP, G_GAP, G_NORMAL, G_PALM_END, G_SLIPV, G_TOTAL_NORMAL, GUARD_ROW_SIZE,
)

__all__ = ["Guard", "GuardRow", "guards", "guard_table", "guard_spec", "GUARD_KINDS", "replace_letter"]

GUARD_KINDS = ("separation", "slip", "stick", "impact", "flip", "palm-end", "turn")
_TWO = ("FF", "LL", "RR")
_ZERO3 = np.zeros(3)


@dataclass(frozen=True)
class GuardRow:
    """One row of the guard table.

    Attributes
    ----------
    name, kind : str
        As in :class:`Guard`.
    witness : tuple[int, int, int]
        The compiled witness ``(G_* kind, corner 0/1 or -1, sign)`` (layout ``GR_*``).
    direction : int
        -1: fires on a downward zero crossing.
    targets : tuple[str, ...]
    impact : bool
    corner : str
    """

    name: str
    kind: str
    witness: tuple[int, int, int]
    direction: int
    targets: tuple[str, ...]
    impact: bool
    corner: str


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
    witness : tuple[int, int, int]
        Its compiled row ``(G_* kind, corner, sign)``, from the same table.
    """

    name: str
    kind: str
    function: Callable
    direction: int
    source: str
    targets: tuple[str, ...]
    impact: bool
    corner: str
    witness: tuple[int, int, int] = (0, 0, 0)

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


@functools.lru_cache(maxsize=None)
def guard_table(combination: str) -> tuple[GuardRow, ...]:
    """The guard table of one combination (thesis tables 5.1–5.5), in the guards' order.

    Examples
    --------
    >>> [(r.name, r.targets) for r in guard_table("FN")][:2]
    [('separation_A', ('NN',)), ('slip_onset_A_left', ('LN',))]
    """
    _check_combination(combination)
    out: list[GuardRow] = []
    contacts = [i for i, c in enumerate(combination) if c != "N"]

    def add(name, kind, witness, targets, impact, corner):
        targets = tuple(t for t in targets if t in COMBINATIONS)
        out.append(GuardRow(name, kind, witness, -1, targets, impact, corner))

    if combination in _TWO:
        for i in contacts:
            c = CORNERS[i]
            add(f"separation_{c}", "separation", (G_NORMAL, i, 0), (replace_letter(combination, i, "N"),), False, c)
        add("separation_AB", "separation", (G_TOTAL_NORMAL, -1, 0), ("NN",), False, "AB")
        if combination == "FF":
            # the cone edge of the target's letter (L: mu N - f, R: mu N + f)
            add("slip_onset_AB_left", "slip", (G_CONE, -1, 1), ("LL",), False, "AB")
            add("slip_onset_AB_right", "slip", (G_CONE, -1, -1), ("RR",), False, "AB")
        else:
            sign = -1 if combination == "LL" else 1
            add("stick_AB", "stick", (G_SLIPV, 0, sign), ("FF",), False, "AB")
    elif combination != "NN":
        i = contacts[0]
        c = CORNERS[i]
        letter = combination[i]
        other = 1 - i
        add(f"separation_{c}", "separation", (G_NORMAL, i, 0), ("NN",), False, c)
        if letter == "F":
            add(f"slip_onset_{c}_left", "slip", (G_CONE, i, 1), (replace_letter(combination, i, "L"),), False, c)
            add(f"slip_onset_{c}_right", "slip", (G_CONE, i, -1), (replace_letter(combination, i, "R"),), False, c)
        else:
            sign = -1 if letter == "L" else 1
            add(f"stick_{c}", "stick", (G_SLIPV, i, sign), (replace_letter(combination, i, "F"),), False, c)
        add(f"impact_{CORNERS[other]}", "impact", (G_GAP, other, 0), _TWO, True, CORNERS[other])
        # sign +1: pivot A, rolling counterclockwise; -1: pivot B, clockwise
        add(f"roll_over_{c}", "flip", (G_FLIP, i, 1 if i == 0 else -1), _TWO, True, c)
    else:
        add("impact_A", "impact", (G_GAP, 0, 0), ("FN", "LN", "RN"), True, "A")
        add("impact_B", "impact", (G_GAP, 1, 0), ("NF", "NL", "NR"), True, "B")
        # landing flat: both gaps reach zero together (thesis table 5.5, two-point rows)
        add("impact_AB", "impact", (G_BOTH, -1, 0), _TWO, True, "AB")
        # The face's corners A and B are the lowest of the polygon while theta_o lies between
        # the neighbouring faces' rest angles (the downward direction within the normal cone
        # of A or of B); turning beyond, in the air, the next face takes over (and its A, B),
        # so that the gaps watched above are always those of the corner that lands first.
        # The witness is the roll-over's (G_FLIP, the exterior angle ahead), appended last so
        # that the guards above keep their indices.
        add("turn_over_A", "turn", (G_FLIP, 0, 1), ("NN",), False, "A")
        add("turn_over_B", "turn", (G_FLIP, 1, -1), ("NN",), False, "B")
    for i in contacts:
        add(f"palm_end_{CORNERS[i]}", "palm-end", (G_PALM_END, i, 0), (), False, CORNERS[i])
    return tuple(out)


def guard_spec(combination: str) -> np.ndarray:
    """The compiled guard rows ``(kind, corner, sign)`` of a combination (read-only int array).

    Examples
    --------
    >>> guard_spec("NN").tolist()
    [[4, 0, 0], [4, 1, 0], [7, -1, 0], [6, 0, 1], [6, 1, -1]]
    """
    rows = [r.witness for r in guard_table(combination)]
    spec = np.array(rows, dtype=np.int64).reshape(-1, GUARD_ROW_SIZE)
    spec.flags.writeable = False
    return spec


def _witness(params, pk, cid, face, row):
    K = _kernels()

    def fn(z, u):
        z = _vec(z)
        u = _ZERO3 if u is None else _vec(u)
        return float(K.guard_values(pk, z, u, cid, _face(params, z, face), row)[0])
    return fn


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
    table = guard_table(combination)
    pk = _pk(params)
    cid = COMBINATIONS.index(combination)
    spec = guard_spec(combination)
    return tuple(Guard(r.name, r.kind, _witness(params, pk, cid, face, spec[k:k + 1]), r.direction, combination,
                       r.targets, r.impact, r.corner, r.witness)
                 for k, r in enumerate(table))
