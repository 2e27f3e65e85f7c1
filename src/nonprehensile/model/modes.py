"""Which combinations are consistent at (z, u): active set and classification.

A combination is *active* when it is geometrically possible at ``z`` (its contact corners
touch, fixed ones do not slip) and its own solution satisfies its inequalities
(:mod:`nonprehensile.model.dynamics`; docs/model.md).  At a generic (z, u) exactly one is.  Where
none is (Painlevé-type inconsistency, e.g. a sliding corner with large friction) or several
are (indeterminacy, e.g. slide-roll and flight together, or exact boundary cases such as
``ÿ_m = -g``), :func:`classify` says so; nothing here silently picks one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .dynamics import (
    COMBINATIONS, GAP_TOL, MODE_OF, VEL_TOL, _check_combination, _common, _face, _kernels, _pk,
    _vec, combination_id,
)
from .layout import CM_GAP_A, CM_VAX, CM_VAY
from .state import THD_O, XD_O, as_input, as_state

__all__ = ["active_combinations", "possible_combinations", "classify", "Classification",
           "project_state", "constraint_residuals"]

_ZERO3 = np.zeros(3)


def _mask(params, z, u, face):
    """Per combination 0 impossible, 1 possible but inconsistent, 2 consistent (compiled)."""
    z = _vec(z)
    return _kernels().classify_mask(_pk(params), z, _vec(u), _face(params, z, face)).tolist()


_NO_INPUT = object()  # a function without an input argument (None is a caller's bad input)


def _checked(params, z, u=_NO_INPUT, face=None):
    """Validate the public arguments once (one-line ValueErrors naming the argument)."""
    from .params import Params

    if not isinstance(params, Params):
        raise ValueError(f"params: expected a Params, got {type(params).__name__}")
    z = as_state(z, "z")
    u = None if u is _NO_INPUT else as_input(u, "u")
    if face is not None and (isinstance(face, bool) or not isinstance(face, (int, np.integer))):
        raise ValueError(f"face: expected an integer face index, got {face!r}")
    return z, u


def possible_combinations(params, z, face=None) -> list[str]:
    """Combinations geometrically possible at ``z`` (in :data:`COMBINATIONS` order).

    Examples
    --------
    >>> from nonprehensile.model.params import Params
    >>> from nonprehensile.model.state import flat_rest_state
    >>> p = Params()
    >>> len(possible_combinations(p, flat_rest_state(p)))
    10
    """
    z, _ = _checked(params, z, face=face)
    return [c for c, k in zip(COMBINATIONS, _mask(params, z, _ZERO3, face)) if k > 0]


def active_combinations(params, z, u, face=None) -> list[str]:
    """All consistent combinations at (z, u), in :data:`COMBINATIONS` order.

    Examples
    --------
    Horizontal palm at rest, object flat: it tips about A above g l_o / w_o = 4.344 m/s²:

    >>> from nonprehensile.model.params import Params
    >>> from nonprehensile.model.state import flat_rest_state
    >>> p = Params(); z = flat_rest_state(p)
    >>> active_combinations(p, z, (4.3, 0, 0)), active_combinations(p, z, (4.4, 0, 0))
    (['FF'], ['FN'])
    >>> active_combinations(p, z, (0, -3.9, 0))
    ['NN']
    """
    z, u = _checked(params, z, u, face)
    return [c for c, k in zip(COMBINATIONS, _mask(params, z, u, face)) if k == 2]


@dataclass(frozen=True)
class Classification:
    """Outcome of :func:`classify`.

    Attributes
    ----------
    status : str
        ``"unique"``, ``"none"`` (no consistent combination: Painlevé-type) or
        ``"several"`` (more than one consistent combination).
    combinations : tuple[str, ...]
        The consistent combinations.
    possible : tuple[str, ...]
        The geometrically possible ones.
    """

    status: str
    combinations: tuple[str, ...]
    possible: tuple[str, ...]

    @property
    def unique(self) -> bool:
        return self.status == "unique"

    @property
    def combination(self) -> str:
        """The combination when unique; raises ``ValueError`` otherwise."""
        if self.status != "unique":
            raise ValueError(f"combination: not unique ({self.status}: {list(self.combinations)})")
        return self.combinations[0]

    @property
    def modes(self) -> tuple[str, ...]:
        return tuple(MODE_OF[c] for c in self.combinations)


def classify(params, z, u, face=None) -> Classification:
    """Classify (z, u) as having a unique, no, or several consistent combinations.

    Examples
    --------
    >>> from nonprehensile.model.params import Params
    >>> from nonprehensile.model.state import flat_rest_state
    >>> p = Params(); z = flat_rest_state(p)
    >>> classify(p, z, (0, 0, 0)).status, classify(p, z, (0, -p.g, 0)).status
    ('unique', 'several')
    """
    z, u = _checked(params, z, u, face)
    mask = _mask(params, z, u, face)
    possible = tuple(c for c, k in zip(COMBINATIONS, mask) if k > 0)
    act = tuple(c for c, k in zip(COMBINATIONS, mask) if k == 2)
    status = "unique" if len(act) == 1 else ("none" if not act else "several")
    return Classification(status, act, possible)


# ----------------------------------------------------------------- states that match labels

def _project(pk, z, combination, face=None):
    """:func:`project_state` without the checks (the compiled ``_kernels.project``; the
    simulator's jump maps call it inside ``_kernels.jump_map``)."""
    z = _vec(z)
    return _kernels().project(_pk(pk), z, combination_id(combination), _face(pk, z, face))


def _check_comb(combination) -> None:
    if not isinstance(combination, str):
        raise ValueError(f"combination: expected one of {', '.join(COMBINATIONS)}, got {combination!r}")
    _check_combination(combination)


def constraint_residuals(params, z, combination: str, face=None) -> dict[str, float]:
    """What ``combination`` requires of ``z`` and how far ``z`` is from it.

    Gaps of its contact corners (``gap_A``...), their normal velocities (``vn_A``...), the
    slip velocities of its fixed corners (``vt_A``...) and, for FF, the object's velocity
    relative to the palm (``qd``, its largest component).  All are zero on the combination.

    Examples
    --------
    >>> from nonprehensile.model.params import Params
    >>> from nonprehensile.model.state import flat_rest_state
    >>> p = Params(); z = flat_rest_state(p)
    >>> r = constraint_residuals(p, z, "FF")
    >>> sorted(r), max(abs(v) for v in r.values()) < 1e-15
    (['gap_A', 'gap_B', 'qd', 'vn_A', 'vn_B', 'vt_A', 'vt_B'], True)
    """
    _check_comb(combination)
    z, _ = _checked(params, z, face=face)
    cm = _common(params, z, _ZERO3, face).tolist()
    out: dict[str, float] = {}
    for i, (c, letter) in enumerate(zip("AB", combination)):
        if letter == "N":
            continue
        out[f"gap_{c}"] = float(cm[CM_GAP_A + i])
        out[f"vn_{c}"] = float(cm[CM_VAY + 2 * i])
        if letter == "F":
            out[f"vt_{c}"] = float(cm[CM_VAX + 2 * i])
    if combination == "FF":
        out["qd"] = float(np.max(np.abs(z[XD_O:THD_O + 1])))
    return out


def project_state(params, z, combination: str, face=None):
    """``z`` projected onto the constraints of ``combination``, which it must meet within
    the contact tolerances (``|gap| <= GAP_TOL``, corner speeds ``<= VEL_TOL``).

    A combination accepted within a tolerance is made exact, so that the state matches its
    label: contact corners on the palm surface (two contacts: the face flat,
    ``theta_o`` at the face's rest angle; one contact: the block moved along the palm normal), fixed
    corners at zero relative velocity, sliding corners at zero normal velocity, and FF at
    rest relative to the palm.  The velocity is the closest one in the kinetic-energy
    metric (an impulse at the contacts), so the kinetic energy relative to the palm never
    rises; the palm state is unchanged.

    Raises ``ValueError`` when ``z`` is not within the tolerances of ``combination``.

    Examples
    --------
    >>> from nonprehensile.model.params import Params
    >>> from nonprehensile.model.state import flat_rest_state
    >>> from nonprehensile.model.layout import YD_O
    >>> p = Params(); z = flat_rest_state(p); z[YD_O] = 5e-7      # separating at 0.5 µm/s
    >>> float(project_state(p, z, "FF")[YD_O])
    0.0
    """
    _check_comb(combination)
    z, _ = _checked(params, z, face=face)
    if not _kernels().geometric(_common(params, z, _ZERO3, face), combination_id(combination)):
        worst = max(((k, v) for k, v in constraint_residuals(params, z, combination, face).items()
                     if k != "qd"), key=lambda kv: abs(kv[1]) / (GAP_TOL if kv[0][0] == "g" else VEL_TOL))
        raise ValueError(f"z: not in combination {combination} within the contact tolerances "
                         f"({worst[0]} = {worst[1]:.3g})")
    return _project(params, z, combination, face)
