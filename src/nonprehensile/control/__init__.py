"""Feedback control and closed-loop execution of plans (see ``docs/control.md``).

:mod:`.linearize` (the roll about corner A linearised at the balance from the model's
derivative), :mod:`.lqr` (continuous LQR, SciPy), :mod:`.tvlqr` (time-varying LQR along a
planned roll or slide segment), :mod:`.controllers` (balance LQR, grasp
feedforward + PD, the per-segment plan controller), :mod:`.sensors` (camera and estimator),
:mod:`.execute` (the sampled closed loop in the forward simulator).
"""

from __future__ import annotations

from .linearize import Linearization, balance_angle, embed, linearize_roll, reduce
from .lqr import LQRGains, lqr
from .tvlqr import TVLQR, SegmentCoordinates, project_consistent, riccati_backward

__all__ = ["Linearization", "balance_angle", "embed", "linearize_roll", "reduce", "LQRGains", "lqr",
           "TVLQR", "SegmentCoordinates", "project_consistent", "riccati_backward"]
