"""MuJoCo as a :class:`~nonprehensile.control.plant.Plant`: the control loop against an
independent physics (issue 22 item 1; ``docs/control.md``, "Another plant: MuJoCo").

:class:`MujocoPlant` runs :class:`~.mujoco_model.PalmBlockSim`'s model step by step: the palm
is prescribed kinematically (the commanded acceleration held for the period, integrated with
the semi-implicit Euler MuJoCo uses), the block is MuJoCo's own (soft contacts at its corner
spheres, its time step, ``MujocoSettings.timestep``, 1e-4 s: ten substeps a 1 ms period).
What the loop reads comes from MuJoCo: the palm's state, the block's world pose (the camera's
view), the state ``z`` rebuilt from the bodies (:func:`~.mujoco_model.z_from_world`), the
contact combination from MuJoCo's contact forces and slip speeds
(:meth:`~.mujoco_model.PalmBlockSim.classify`, the forces averaged over the period) and the
face nearest the palm.  Nothing of the analytic model's dynamics is used.

MuJoCo is the optional extra ``validation``: this module imports it (through
:mod:`.mujoco_model`); :func:`nonprehensile.control.plants.make_plant` imports this module only
when ``plant="mujoco"`` is asked for.

Examples
--------
>>> import numpy as np
>>> from nonprehensile.model.params import Params
>>> from nonprehensile.model.state import flat_rest_state
>>> p = Params()
>>> plant = MujocoPlant(p)
>>> plant.reset(flat_rest_state(p), combination="FF")
>>> step = plant.step(np.zeros(3), 0.001)
>>> step.stopped, plant.state().combination, plant.palm().shape
(False, 'FF', (6,))
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nonprehensile import checks
from nonprehensile.control.actuator import Actuator, actuator_or_none
from nonprehensile.control.plant import PlantState, PlantStep, check_dt
from nonprehensile.model.layout import BW_POSE
from nonprehensile.model.state import as_input, as_state

from .mujoco_model import (
    COMBINATIONS,
    ClassifyThresholds,
    MujocoSettings,
    PalmBlockSim,
    PeriodMean,
    mujoco,
    z_from_world,
)

__all__ = ["MujocoPlant", "DEFAULT_SETTLE_S"]

#: seconds the block settles onto a palm held still at each reset (its contact forces built up)
DEFAULT_SETTLE_S = 0.005

_BAD = ("mjWARN_BADQPOS", "mjWARN_BADQVEL", "mjWARN_BADQACC")


class MujocoPlant:
    """MuJoCo's palm and block as a :class:`~nonprehensile.control.plant.Plant` (mutable: the
    loop's own).

    Parameters
    ----------
    world : Params (or anything :func:`~.mujoco_model.as_params` takes)
        The world's parameters (μ, m, the shape, the palm): MuJoCo's model is built from them.
    settings : MujocoSettings, optional
        The MuJoCo model's settings (frame, time step, contact softness).
    thresholds : ClassifyThresholds, optional
        The contact classifier's thresholds.
    settle : float
        Seconds the block settles onto the palm (held still) at each reset, so that the first
        period acts on a loaded contact; then ``z0`` is restored but for the settled
        penetration.
    actuator : Actuator, optional
        The palm's actuator (:mod:`~nonprehensile.control.actuator`: lag and latency on the
        commanded acceleration); on, each MuJoCo step holds the actuator's mean acceleration
        over that step.  None or off: the command itself, held for the period.

    Examples
    --------
    >>> from nonprehensile.model.params import Params
    >>> MujocoPlant(Params()).step([0.0, 0.0, 0.0], 0.001)
    Traceback (most recent call last):
    ...
    RuntimeError: MujocoPlant: reset() it to a start state first
    """

    #: what an execution records as its plant
    name = "mujoco"

    def __init__(self, world: Any, *, settings: MujocoSettings | None = None,
                 thresholds: ClassifyThresholds | None = None, settle: float = DEFAULT_SETTLE_S,
                 actuator: Actuator | None = None) -> None:
        settle = checks.number("settle", settle, low=0.0, high=1.0, strict=False)  # s
        self.world = world
        #: the palm's actuator (None: off)
        self.actuator = actuator_or_none(actuator)
        self._filter = None if self.actuator is None else self.actuator.filter()
        self.sim = PalmBlockSim(world, settings, thresholds)
        self.settle = float(settle)
        self._palm: NDArray[np.float64] | None = None
        self._combination = ""
        self._face = 0
        self._bad = [getattr(mujoco.mjtWarning, w) for w in _BAD]

    @property
    def timestep(self) -> float:
        """MuJoCo's time step (s)."""
        return float(self.sim.model.opt.timestep)

    def reset(self, z0: ArrayLike, *, combination: str, face: int = 0) -> None:
        """Put the block and the palm at ``z0`` (settled: :attr:`settle`).  ``combination``
        is checked only: MuJoCo's contacts say which combination it is in; ``face`` is the face
        it starts on (whose corners play A and B), kept while its contact lasts
        (:meth:`~.mujoco_model.PalmBlockSim.track_face`)."""
        z = np.array(as_state(z0, "z0"), dtype=float)
        checks.choice("combination", combination, COMBINATIONS)
        if isinstance(face, bool) or not isinstance(face, (int, np.integer)) or face < 0:
            raise ValueError(f"face: expected a non-negative integer, got {face!r}")
        self._palm = self.sim.start(z, self.settle, settle_moving=True, face=int(face))
        if self._filter is not None:
            self._filter.reset()
        mujoco.mj_forward(self.sim.model, self.sim.data)
        self._combination = self.sim.classify()
        self._face = self._face_now()

    def _current(self) -> NDArray[np.float64]:
        if self._palm is None:
            raise RuntimeError("MujocoPlant: reset() it to a start state first")
        return self._palm

    def _face_now(self) -> int:
        return int(self.sim.face)

    def _finite(self) -> bool:
        d = self.sim.data
        if any(d.warning[w].number for w in self._bad):  # MuJoCo resets itself on a bad state
            return False
        return bool(np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel)))

    def step(self, u: ArrayLike, dt: float) -> PlantStep:
        """Hold the palm acceleration ``u`` for ``dt`` seconds (through the actuator, where
        there is one): ``round(dt / timestep)`` MuJoCo steps (at least one); stopped when
        MuJoCo's state is no longer finite."""
        palm = self._current()
        u = np.asarray(as_input(u, "u"), dtype=float)
        dt = check_dt(dt)
        sim = self.sim
        n = max(1, int(round(dt / self.timestep)))
        # the acceleration each MuJoCo step holds: the command, or the actuator's mean over it
        held = [u] * n if self._filter is None else list(self._filter.step(u, dt, n))
        period = PeriodMean(sim.corner_forces())
        for a in held:
            palm, _, _ = sim.substep(palm, a)
            period.add(sim)
            if not self._finite():
                break
        self._palm = palm
        elapsed = period.n * self.timestep
        if not self._finite():
            return PlantStep(elapsed, True, "MuJoCo's state is no longer finite (it diverged)")
        mujoco.mj_forward(sim.model, sim.data)
        self._combination = sim.classify(*period.take())
        self._face = self._face_now()
        return PlantStep(elapsed)

    def palm(self) -> NDArray[np.float64]:
        """The palm's state in W (the prescribed one), a copy."""
        self._current()
        return np.asarray(self.sim.palm_world(), dtype=float).copy()

    def object_pose(self) -> NDArray[np.float64]:
        """The block's world pose ``(x, y, φ)`` from MuJoCo's body, noise-free."""
        self._current()
        return np.asarray(self.sim.object_world()[BW_POSE], dtype=float).copy()

    def state(self) -> PlantState:
        """The state rebuilt from MuJoCo's bodies, the classified combination and the face."""
        self._current()
        z = z_from_world(self.sim.object_world(), self.sim.palm_world())
        return PlantState(z, self._combination, self._face)
