"""MuJoCo as a :class:`~nonprehensile.control.plant.Plant`: the control loop against an
independent physics (issue 22 item 1; ``docs/control.md``, "Another plant: MuJoCo").

:class:`MujocoPlant` runs :class:`~.mujoco_model.PalmBlockSim`'s model step by step: the palm
is prescribed kinematically (the commanded acceleration held for the period, integrated with
the semi-implicit Euler MuJoCo uses), the block is MuJoCo's own (soft contacts at its corner
spheres, its time step, ``MujocoSettings.timestep``, 1e-4 s: ten substeps a 1 ms period), with
the plant's contact, :data:`PLANT_SETTINGS` (an impedance that rises over the first 10 µm of
penetration, so that a pivot's contact does not drop out under the control loop).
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

__all__ = ["MujocoPlant", "DEFAULT_SETTLE_S", "PLANT_SETTINGS"]

#: seconds the block settles onto a palm held still at each reset (its contact forces built up)
DEFAULT_SETTLE_S = 0.005

#: The plant's contact (issue 22; ``docs/control.md``, "Why the pivots slipped on MuJoCo"): the
#: validation model's settings but for the contact's impedance and ``impratio``.
#:
#: * ``solimp`` (0.1, 0.99, 1e-5, 0.5, 2): the impedance rises from 0.1 at first touch to 0.99
#:   at 10 µm of penetration, so that a loaded corner sits 3–4 µm deep.  The validation model's
#:   (0.99, 0.999, 1e-4) is hard from the first nanometre: a corner sits 3–10 nm deep, and on a
#:   pivot under the control loop each contact step's impulse (the friction row, acting off the
#:   block's centre of mass, turns the block and so moves the corner along the normal) throws
#:   it a few nm out of the palm; MuJoCo then has no contact for that step (no normal force, no
#:   friction), the pivot slides freely, and the soft friction only decays the slip at its own
#:   rate.  Roll-balance closed loop: corner A out of contact in 11 % of the MuJoCo steps, its
#:   slip 1–2.5 mm/s at 57 % of the friction cone, read LN in 34 of the first 350 periods (the
#:   corner moved 50 µm in all); with this impedance: in contact in every step, slip at most
#:   0.2 mm/s, FN in every period.
#: * ``impratio`` 1000 (100 in the validation model): the friction rows' impedance a thousandth
#:   of the normal's, so that the softer contact's friction is as stiff as before (the tilted
#:   slide onset within 1.4 % of the closed form; at impratio 100 it reads 7.5 % low).
#:
#: Only the plant uses it: the validation model's onset bisections (``validation/thresholds``)
#: measure lifts of 1 µm and slips of 50 µm in 4 ms, where the hard contact's nm penetration is
#: the right one.
PLANT_SETTINGS = MujocoSettings(solimp=(0.1, 0.99, 1e-5, 0.5, 2.0), impratio=1000.0)

_BAD = ("mjWARN_BADQPOS", "mjWARN_BADQVEL", "mjWARN_BADQACC")


class MujocoPlant:
    """MuJoCo's palm and block as a :class:`~nonprehensile.control.plant.Plant` (mutable: the
    loop's own).

    Parameters
    ----------
    world : Params (or anything :func:`~.mujoco_model.as_params` takes)
        The world's parameters (μ, m, the shape, the palm): MuJoCo's model is built from them.
    settings : MujocoSettings, optional
        The MuJoCo model's settings (frame, time step, contact softness); default
        :data:`PLANT_SETTINGS`.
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
        self.sim = PalmBlockSim(world, PLANT_SETTINGS if settings is None else settings, thresholds)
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

    def _warned(self) -> bool:
        """MuJoCo flagged a bad state (it resets itself then): checked every MuJoCo step."""
        d = self.sim.data
        return any(d.warning[w].number for w in self._bad)

    def _finite(self) -> bool:
        d = self.sim.data
        if self._warned():
            return False
        return bool(np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all())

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
            if self._warned():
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
