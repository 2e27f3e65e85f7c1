"""The cost terms of one step, compiled: read by a plan's cost and by the SST loop.

:func:`step_terms` is the one formula of the four terms ``planning/cost.py`` declares
(duration, effort, jerk, robustness); its ``plan_cost``
sums it over a plan's steps and the SST loop (:mod:`._sst_loop`) over a tree's edges, so a
plan's reported cost is the cost the planner minimised.  :func:`no_margin` is the contact
margin of a propagator that has none (every step's ``s = 1``: no robustness cost).
"""

from __future__ import annotations

from nonprehensile.model._kernels import cached_njit

__all__ = ["T_DURATION", "T_EFFORT", "T_JERK", "T_ROBUSTNESS", "TERMS", "step_terms", "no_margin"]

#: the terms, in the order of ``OBJECTIVES`` in ``planning/cost.py`` (named by path, not by
#: dotted module: the kernels' source digest follows dotted names, and cost.py is not compiled)
T_DURATION, T_EFFORT, T_JERK, T_ROBUSTNESS = range(4)
TERMS = 4


@cached_njit
def step_terms(dt, u, u_prev, tau, w, s, out):
    """``out[:4]``: a step's (duration, effort, jerk, robustness) terms.

    The step holds input ``u`` for ``dt``; ``u_prev`` is the step before's input and ``tau``
    the time between the two steps' midpoints (``tau <= 0``: no step before, no jerk term);
    ``w`` the input weights; ``s`` the step's smallest contact margin in [0, 1].
    """
    e = 0.0
    for i in range(u.shape[0]):
        e += u[i] * w[i] * u[i]
    j = 0.0
    if tau > 0.0:
        for i in range(u.shape[0]):
            d = u[i] - u_prev[i]
            j += d * w[i] * d
        j /= tau
    out[T_DURATION] = dt
    out[T_EFFORT] = dt * e
    out[T_JERK] = j
    out[T_ROBUSTNESS] = dt * (1.0 - s) ** 2


@cached_njit
def no_margin(mparams, node, u, record):
    """The contact margin of a step of a system without contacts: 1 (nothing to lose)."""
    return 1.0
