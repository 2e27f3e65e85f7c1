"""The one search for an input between a safe one and a wanted one.

Feedback adds a correction to a planned input; where the corrected input would break the
contact combination, controllers scale the correction back along the segment from the base
input (which passes) to the wanted one, to the point nearest the wanted one that still
passes.  Both the controllers' :func:`~.controllers.keep_consistent` and the TVLQR's floor
check use this bisection.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

__all__ = ["nearest_passing"]


def nearest_passing(ok: Callable[[NDArray[np.float64]], bool], u_base: NDArray[np.float64],
                    u_wanted: NDArray[np.float64], iterations: int) -> NDArray[np.float64]:
    """``u_wanted`` where ``ok`` passes it, else ``u_base + s (u_wanted - u_base)`` for the
    largest ``s`` in [0, 1) that bisection (``iterations`` halvings) finds passing.

    ``u_base`` is taken to pass (it is not tested); ``s = 0`` when no tested point passes.

    Examples
    --------
    >>> import numpy as np
    >>> u = nearest_passing(lambda u: u[0] <= 0.3, np.zeros(1), np.ones(1), 10)
    >>> bool(0.299 < u[0] <= 0.3)
    True
    """
    if ok(u_wanted):
        return u_wanted
    lo, hi = 0.0, 1.0
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        if ok(u_base + mid * (u_wanted - u_base)):
            lo = mid
        else:
            hi = mid
    return u_base + lo * (u_wanted - u_base)
