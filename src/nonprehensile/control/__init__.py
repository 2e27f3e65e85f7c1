"""Feedback control and closed-loop execution of plans (see ``docs/control.md``).

:mod:`.linearize` (the roll about corner A linearised at the balance from the model's
derivative), :mod:`.lqr` (continuous LQR, SciPy), :mod:`.tvlqr` (time-varying LQR along a
planned roll or slide segment), :mod:`.controllers` (balance LQR, grasp
feedforward + PD, the per-segment plan controller), :mod:`.sensors` (camera and estimator),
:mod:`.plant` (the :class:`~.plant.Plant` protocol and the simulator as its default),
:mod:`.actuator` (the palm's optional lag and latency, :class:`~.actuator.Actuator`),
:mod:`.runtime` (the per-tick :class:`~.runtime.ControlRuntime` and :func:`~.runtime.run_loop`),
:mod:`.execute` (the sampled closed loop in the forward simulator, over those).
"""

from __future__ import annotations

from .actuator import Actuator
from .linearize import Linearization, balance_angle, embed, linearize_roll, reduce
from .lqr import LQRGains, lqr
from .plant import Plant, PlantState, PlantStep, SimulatedPlant
from .runtime import ControlRuntime, RunRecord, run_loop
from .sensors import CameraStream, Frame, Sensor
from .tvlqr import TVLQR, SegmentCoordinates, project_consistent, riccati_backward

__all__ = ["Actuator", "Linearization", "balance_angle", "embed", "linearize_roll", "reduce", "LQRGains", "lqr",
           "TVLQR", "SegmentCoordinates", "project_consistent", "riccati_backward",
           "Plant", "PlantState", "PlantStep", "SimulatedPlant", "ControlRuntime", "RunRecord", "run_loop",
           "CameraStream", "Frame", "Sensor"]
