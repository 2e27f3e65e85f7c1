"""A palm step's smallest contact margin, compiled (the robustness cost's ``s``).

``s`` is the least of: every corner in contact's normal force over the block's weight (capped
at 1), and for every contact that must not slip one minus its friction ratio ``|f| / (μ N)``
(the grasp FF on the totals, FF being statically indeterminate in the split of ``f``), clipped
to [0, 1] (``planning/cost.py``).  :func:`contact_flags` says which corners a
combination rests on and which must not slip, as
:func:`nonprehensile.model.dynamics.contact_terms` does for the plan's margins.
"""

from __future__ import annotations

import numpy as np

from nonprehensile.model._kernels import cached_njit
from nonprehensile.model.layout import F_A, F_B, N_A, N_B

__all__ = ["contact_flags", "contact_margin", "margin_params", "step_margin", "MP_SIZE"]

# ``margin_params`` layout: μ, the block's weight m g, then the four flags of contact_flags
MP_MU, MP_WEIGHT, MP_IN_A, MP_IN_B, MP_STICK_A, MP_STICK_B = range(6)
MP_SIZE = 6


def contact_flags(comb: str) -> tuple[bool, bool, bool, bool]:
    """(A in contact, B in contact, A must not slip, B must not slip) of a combination.

    >>> contact_flags("FN"), contact_flags("LL")
    ((True, False, True, False), (True, True, False, False))
    """
    a, b = comb[0], comb[1]
    return a in "FLR", b in "FLR", a == "F", b == "F"


def margin_params(comb: str, mu: float, weight: float) -> np.ndarray:
    """The packed arguments of :func:`step_margin` for a combination."""
    return np.array([mu, weight, *(float(f) for f in contact_flags(comb))])


@cached_njit
def contact_margin(in_a, in_b, stick_a, stick_b, forces, mu, weight):
    """The smallest contact margin ``s`` of corner forces ``forces`` (F_A, N_A, F_B, N_B in M)."""
    s = 1.0
    if in_a:
        s = min(s, forces[N_A] / weight)
    if in_b:
        s = min(s, forces[N_B] / weight)
    if stick_a and stick_b:  # FF: the cone on the totals
        n = forces[N_A] + forces[N_B]
        s = min(s, 1.0 - abs(forces[F_A] + forces[F_B]) / (mu * n) if n > 0.0 else 0.0)
    else:
        if stick_a:
            s = min(s, 1.0 - abs(forces[F_A]) / (mu * forces[N_A]) if forces[N_A] > 0.0 else 0.0)
        if stick_b:
            s = min(s, 1.0 - abs(forces[F_B]) / (mu * forces[N_B]) if forces[N_B] > 0.0 else 0.0)
    return min(max(s, 0.0), 1.0)


@cached_njit
def step_margin(mparams, node, u, record):
    """The margin of a tree edge whose record is the corner forces at its start."""
    return contact_margin(mparams[MP_IN_A] != 0.0, mparams[MP_IN_B] != 0.0, mparams[MP_STICK_A] != 0.0,
                          mparams[MP_STICK_B] != 0.0, record, mparams[MP_MU], mparams[MP_WEIGHT])
