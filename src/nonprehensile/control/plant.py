"""The plant: what the controller acts on, as seen from the control loop.

A :class:`Plant` is reset to a state, stepped with an input held for one control period, and
read: the palm's state (the encoders), the object's world pose (what a camera would see) and,
for the record, what the plant knows of itself (:class:`PlantState`: the whole state, the
contact combination and the face, as far as it knows them).  The control loop
(:func:`~.runtime.run_loop`, which :func:`~.execute.execute` runs) needs nothing else, so
another simulator (MuJoCo, a finer integrator) or a real robot plugs in by implementing these
five members; :class:`SimulatedPlant` — the forward simulator
(:func:`~nonprehensile.model.simulator.simulate`, its guards and jump maps) — is the default.

Examples
--------
>>> import numpy as np
>>> from nonprehensile.model.params import Params
>>> from nonprehensile.model.state import flat_rest_state
>>> p = Params()
>>> plant = SimulatedPlant(p)
>>> plant.reset(flat_rest_state(p), combination="FF")
>>> step = plant.step(np.zeros(3), 0.001)
>>> isinstance(plant, Plant), step.stopped, plant.state().combination, plant.palm().shape
(True, False, 'FF', (6,))
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nonprehensile.hybrid import PiecewiseConstantInput
from nonprehensile.model.dynamics import COMBINATIONS, contact_dynamics
from nonprehensile.model.geometry import object_pose_world
from nonprehensile.model.layout import PALM
from nonprehensile.model.params import Params
from nonprehensile.model.simulator import simulate
from nonprehensile.model.state import as_input, as_state

from .actuator import Actuator, actuator_or_none, substeps

__all__ = ["Plant", "PlantState", "PlantStep", "SimulatedPlant", "check_dt"]


def check_dt(dt: object) -> float:
    """``dt`` (a control period, s) as a float in (0, 1]; a one-line ValueError naming it.

    Examples
    --------
    >>> check_dt(0.001)
    0.001
    """
    if isinstance(dt, bool) or not isinstance(dt, (int, float, np.floating)) or not math.isfinite(dt) \
            or not 0.0 < dt <= 1.0:
        raise ValueError(f"dt: must be a control period in (0, 1] s (got {dt!r})")
    return float(dt)


@dataclass(frozen=True)
class PlantState:
    """What a plant knows of itself at one instant, for the run's record.

    Attributes
    ----------
    z : (12,) array
        The state (object relative to the palm, then the palm).  A simulator knows all of it;
        a real robot its encoders' palm and what it has seen of the object (NaN where unknown).
    combination : str
        The contact combination (``""`` where the plant cannot tell).
    face : int
        The face the block rests on (which corners play A and B; -1 where unknown).

    Examples
    --------
    >>> s = PlantState(np.zeros(12), "FF", 0)
    >>> s.z.flags.writeable, s.combination
    (False, 'FF')
    """

    z: NDArray[np.float64]
    combination: str
    face: int = 0

    def __post_init__(self) -> None:
        z = np.array(self.z, dtype=float)  # a copy: the record must not follow the plant
        if z.shape != (12,):
            raise ValueError(f"z: expected 12 values (x_o ... thd_m), got shape {z.shape}")
        z.setflags(write=False)
        object.__setattr__(self, "z", z)
        if not isinstance(self.combination, str):
            raise ValueError(f"combination: expected a string, got {type(self.combination).__name__}")
        if isinstance(self.face, bool) or not isinstance(self.face, (int, np.integer)):
            raise ValueError(f"face: expected an integer, got {self.face!r}")
        object.__setattr__(self, "face", int(self.face))


@dataclass(frozen=True)
class PlantStep:
    """What one :meth:`Plant.step` did.

    Attributes
    ----------
    elapsed : float
        Seconds the plant ran: the period, or less where it stopped early.
    stopped : bool
        The plant cannot go on (a simulator's stop before the period's end or a non-finite
        state; a robot's fault): the run ends after recording its state.
    reason : str
        Why it stopped, for the run's notes ("" when it did not).
    notes : tuple[str, ...]
        What the plant wants kept in the run's notes (a simulator's rules at ambiguous jumps).

    Examples
    --------
    >>> PlantStep(0.001).stopped
    False
    """

    elapsed: float
    stopped: bool = False
    reason: str = ""
    notes: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        object.__setattr__(self, "elapsed", float(self.elapsed))
        object.__setattr__(self, "stopped", bool(self.stopped))
        object.__setattr__(self, "notes", tuple(str(n) for n in self.notes))


@runtime_checkable
class Plant(Protocol):
    """What the control loop drives: a simulator or a robot.

    Implement these five members (no base class needed: a structural protocol).

    * ``reset(z0, *, combination, face)``: go to a start state (a simulator sets it; a robot
      checks that it is there, and raises ``ValueError`` naming ``z0`` when it is not);
    * ``step(u, dt) -> PlantStep``: hold the palm acceleration ``u`` (3,) for ``dt`` seconds;
    * ``palm() -> (6,)``: the palm's pose and velocity ``(x_m, y_m, θ_m, ẋ_m, ẏ_m, θ̇_m)`` now (the
      encoders: the controller reads it every period);
    * ``object_pose() -> (3,)``: the object's world pose ``(x, y, φ)`` now, noise-free: what a
      camera would see (a :class:`~.sensors.CameraStream` adds its noise and latency; a plant
      with a real camera may return NaN and let its own :class:`~.sensors.Sensor` deliver frames);
    * ``state() -> PlantState``: what the plant knows for the record.

    Bad input raises one ``ValueError`` naming the argument.

    Examples
    --------
    >>> isinstance(SimulatedPlant(Params()), Plant), isinstance(object(), Plant)
    (True, False)
    """

    def reset(self, z0: ArrayLike, *, combination: str, face: int = 0) -> None: ...

    def step(self, u: ArrayLike, dt: float) -> PlantStep: ...

    def palm(self) -> NDArray[np.float64]: ...

    def object_pose(self) -> NDArray[np.float64]: ...

    def state(self) -> PlantState: ...


def _held(accelerations: NDArray[np.float64], dt: float) -> PiecewiseConstantInput:
    # the actuator's substeps' accelerations as an input over the period, runs of equal
    # values merged (a latency alone, a multiple of the period: one piece)
    n = accelerations.shape[0]
    keep = [0] + [j for j in range(1, n) if not np.array_equal(accelerations[j], accelerations[j - 1])]
    return PiecewiseConstantInput([dt * j / n for j in keep], accelerations[keep])


class SimulatedPlant:
    """The forward simulator as a :class:`Plant` (mutable: the loop's own).

    Each step runs :func:`~nonprehensile.model.simulator.simulate` over the period with the
    input held, starting in the combination and face the previous step ended in — or selecting
    afresh when the new input makes that combination inconsistent at once (a contact force
    past its limit, as at an input-taken jump).

    Parameters
    ----------
    world : Params
        The simulated world's parameters (it may differ from the controller's model:
        :func:`~.execute.draw_world`).
    actuator : Actuator, optional
        The palm's actuator (:mod:`.actuator`: lag and latency on the commanded acceleration);
        on, each period's input is the actuator's mean acceleration over each
        :data:`~.actuator.SUBSTEP_S` substep (the simulator restarts at each change).  None
        or off: the command itself, held for the period.

    Examples
    --------
    >>> from nonprehensile.model.state import flat_rest_state
    >>> p = Params()
    >>> plant = SimulatedPlant(p)
    >>> plant.reset(flat_rest_state(p), combination="FF", face=0)
    >>> [plant.step([0.0, 0.0, 0.0], 0.001).elapsed for _ in range(3)] == [0.001] * 3
    True
    >>> plant.step([0.0, 0.0], 0.001)
    Traceback (most recent call last):
    ...
    ValueError: u: expected 3 values (xdd_m, ydd_m, thdd_m), got shape (2,)
    """

    #: what an execution records as its plant (:func:`~.plants.plant_name`)
    name = "simulator"

    def __init__(self, world: Params, *, actuator: Actuator | None = None) -> None:
        if not isinstance(world, Params):
            raise ValueError(f"world: expected a Params, got {type(world).__name__}")
        self.world = world
        #: the palm's actuator (None: off)
        self.actuator = actuator_or_none(actuator)
        self._filter = None if self.actuator is None else self.actuator.filter()
        self._z: NDArray[np.float64] | None = None
        self._combination = ""
        self._face = 0

    def reset(self, z0: ArrayLike, *, combination: str, face: int = 0) -> None:
        """Start at ``z0`` in ``combination`` (one of the model's) on ``face``."""
        z = np.array(as_state(z0, "z0"), dtype=float)
        if combination not in COMBINATIONS:
            raise ValueError(f"combination: expected one of {', '.join(COMBINATIONS)}, got {combination!r}")
        if isinstance(face, bool) or not isinstance(face, (int, np.integer)) or face < 0:
            raise ValueError(f"face: expected a non-negative integer, got {face!r}")
        self._z, self._combination, self._face = z, str(combination), int(face)
        if self._filter is not None:
            self._filter.reset()

    def _current(self) -> NDArray[np.float64]:
        if self._z is None:
            raise RuntimeError("SimulatedPlant: reset() it to a start state first")
        return self._z

    def step(self, u: ArrayLike, dt: float) -> PlantStep:
        """Hold ``u`` for ``dt`` seconds; stopped when the simulator ends the period early or
        the state is no longer finite."""
        z = self._current()
        u = as_input(u, "u")
        dt = check_dt(dt)
        world, comb, face = self.world, self._combination, self._face
        if self._filter is None:
            inputs = PiecewiseConstantInput([0.0], [u])
        else:
            inputs = _held(self._filter.step(u, dt, substeps(dt)), dt)
            u = inputs.values[0]
        start = comb if contact_dynamics(world, z, u, comb, face).consistent else None
        tr = simulate(world, z, inputs, dt, combination=start, face=face)
        self._z = np.array(tr.final_state, dtype=float)
        self._combination, self._face = tr.final_combination, int(tr.faces[-1])
        elapsed = float(tr.t[-1])
        stopped = not bool(np.all(np.isfinite(self._z))) or elapsed < dt * (1 - 1e-9)
        reason = f"the simulation stopped ({tr.termination}: {tr.message})" if stopped else ""
        return PlantStep(elapsed, stopped, reason, tuple(tr.notes))

    def palm(self) -> NDArray[np.float64]:
        """The palm's state (exact encoders), a copy."""
        return self._current()[PALM].copy()

    def object_pose(self) -> NDArray[np.float64]:
        """The object's world pose ``(x, y, φ)``, noise-free."""
        return object_pose_world(self._current())

    def state(self) -> PlantState:
        """The whole simulated state, its combination and face."""
        return PlantState(self._current(), self._combination, self._face)
