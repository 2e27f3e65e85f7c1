"""Which combinations are consistent at (z, u): active set and classification.

A combination is *active* when it is geometrically possible at ``z`` (its contact corners
touch, fixed ones do not slip) and its own solution satisfies its inequalities (model-notes
section 3, :mod:`nonprehensile.model.dynamics`).  At a generic (z, u) exactly one is.  Where
none is (Painlevé-type inconsistency, e.g. a sliding corner with large friction) or several
are (indeterminacy, e.g. slide-roll and flight together, or exact boundary cases such as
``ÿ_m = -g``), :func:`classify` says so; nothing here silently picks one.
"""

from __future__ import annotations

from dataclasses import dataclass

from .dynamics import COMBINATIONS, MODE_OF, _as_list, _common, _geometric, _is_consistent_fast, _params_tuple

__all__ = ["active_combinations", "possible_combinations", "classify", "Classification"]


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
    cm = _common(_params_tuple(params), _as_list(z), (0.0, 0.0, 0.0), face)
    return [c for c in COMBINATIONS if _geometric(cm, c)]


def active_combinations(params, z, u, face=None) -> list[str]:
    """All consistent combinations at (z, u), in :data:`COMBINATIONS` order.

    Examples
    --------
    Horizontal palm at rest, object flat (model-notes section 3 figures):

    >>> from nonprehensile.model.params import Params
    >>> from nonprehensile.model.state import flat_rest_state
    >>> p = Params(); z = flat_rest_state(p)
    >>> active_combinations(p, z, (4.3, 0, 0)), active_combinations(p, z, (4.4, 0, 0))
    (['FF'], ['FN'])
    >>> active_combinations(p, z, (0, -3.9, 0))
    ['NN']
    """
    cm = _common(_params_tuple(params), _as_list(z), _as_list(u), face)
    return [c for c in COMBINATIONS if _is_consistent_fast(cm, c)]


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
    cm = _common(_params_tuple(params), _as_list(z), _as_list(u), face)
    possible = tuple(c for c in COMBINATIONS if _geometric(cm, c))
    act = tuple(c for c in possible if _is_consistent_fast(cm, c))
    status = "unique" if len(act) == 1 else ("none" if not act else "several")
    return Classification(status, act, possible)
