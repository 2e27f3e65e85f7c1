"""Lookups by time along a plan's node times, shared by the controllers (:mod:`.controllers`)
and the time-varying LQR (:mod:`.tvlqr`): both hold a planned input over the step that holds
at a controller's tick."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

#: slack (s) of a lookup by time: a controller's tick k * dt that falls a few ulps short of a
#: plan's node time (the node times are sums of steps and jump times) is at that node
TIME_SLACK_S = 1e-9


def _step_index(times: NDArray[np.float64], t: float) -> int:
    """The step of ``times`` that holds at ``t``: the last node at or before ``t`` (within
    :data:`TIME_SLACK_S`), clamped to the steps."""
    k = int(np.searchsorted(times, t + TIME_SLACK_S, side="right")) - 1
    return min(max(k, 0), times.size - 2)


def _within(times: NDArray[np.float64], t: float) -> bool:
    """Whether ``t`` is in ``[times[0], times[-1])``, to :data:`TIME_SLACK_S`."""
    return bool(times[0] - TIME_SLACK_S <= t < times[-1] - TIME_SLACK_S)
