"""The plants by name: ``"simulator"`` (the forward simulator, the default) and ``"mujoco"``
(MuJoCo's palm and block, :class:`~nonprehensile.validation.mujoco_plant.MujocoPlant`).

MuJoCo is an optional extra (``validation``): its plant is imported only when asked for, and
where MuJoCo is missing :func:`make_plant` (and :func:`check_plant`) raise
:class:`~nonprehensile.errors.PlantUnavailable`, one line naming the extra.

Examples
--------
>>> from nonprehensile.model.params import Params
>>> make_plant("simulator", Params()).name
'simulator'
>>> make_plant("bullet", Params())
Traceback (most recent call last):
...
nonprehensile.errors.InputError: plant: expected one of simulator, mujoco, got 'bullet'
"""

from __future__ import annotations

from typing import Any

from nonprehensile import checks
from nonprehensile.errors import PlantUnavailable

from .actuator import Actuator
from .plant import Plant, SimulatedPlant

__all__ = ["PLANTS", "DEFAULT_PLANT", "MUJOCO_EXTRA", "check_plant", "make_plant", "plant_name", "plant_actuator"]

#: the plants :func:`make_plant` builds, by name
PLANTS = ("simulator", "mujoco")
DEFAULT_PLANT = "simulator"
#: the extra that installs MuJoCo
MUJOCO_EXTRA = "validation"


def check_plant(name: object) -> str:
    """``name`` if it is a plant that can run here; a one-line ``ValueError`` for an unknown
    name, :class:`~nonprehensile.errors.PlantUnavailable` when what it needs is missing."""
    name = checks.choice("plant", name, PLANTS)
    if name == "mujoco":
        try:
            import mujoco  # noqa: F401
        except ImportError as exc:
            raise PlantUnavailable(f"the mujoco plant needs MuJoCo (mujoco >= 3.1): "
                                   f"pip install 'nonprehensile[{MUJOCO_EXTRA}]' ({exc})") from None
    return name


def make_plant(name: str, world: Any, *, actuator: Actuator | None = None) -> Plant:
    """A fresh plant ``name`` (one of :data:`PLANTS`) of the world ``world`` (a Params), its
    palm driven through ``actuator`` (:mod:`.actuator`; None or off: the command itself)."""
    name = check_plant(name)
    if name == "mujoco":
        from nonprehensile.validation.mujoco_plant import MujocoPlant

        return MujocoPlant(world, actuator=actuator)
    return SimulatedPlant(world, actuator=actuator)


def plant_name(plant: Any) -> str:
    """What a run records as its plant: its ``name`` (``"simulator"``, ``"mujoco"``), else its
    class's name."""
    name = getattr(plant, "name", None)
    return name if isinstance(name, str) and name else type(plant).__name__


def plant_actuator(plant: Any) -> Actuator | None:
    """What a run records as its palm's actuator: the plant's ``actuator`` where it is an
    :class:`~.actuator.Actuator` that is on, else None (off, or a plant that has none)."""
    actuator = getattr(plant, "actuator", None)
    return actuator if isinstance(actuator, Actuator) and not actuator.off else None
