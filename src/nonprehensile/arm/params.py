"""Parameters of the planar 3R arm whose third link is the palm.

The thesis gives two 20 cm links and the palm as the third link; the rest is our choice
(``docs/arm.md``): joint 3 sits at the palm's left end (the palm frame M, at the palm's
centre, is 0.10 m along link 3 from joint 3, so the third link's centre of mass is M as in
the thesis's figure 3.3); the base is at (-0.25, -0.17) m in W with joint 1's zero pointing
up the incline (+y), which puts every built-in plan's palm path inside the 0.4 m reach with
~8 cm to spare; joint limits, speeds and accelerations are those of a fast direct-drive
arm (the wrist, carrying only the palm, is the fastest); the preferred elbow branch is
``q2 < 0``, which keeps joints 1 and 3 near zero over the built-in plans.  Angles in radians, lengths in metres (SI throughout).

Examples
--------
>>> arm = ArmParams()
>>> arm.l1, arm.l2, arm.wrist_in_palm
(0.2, 0.2, (-0.1, 0.0))
>>> try:
...     ArmParams(l1=-0.2)
... except ValueError as exc:
...     print(exc)
l1: must be > 0 (got -0.2)
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, ValidationError, model_validator

from nonprehensile.files import bounded, format_validation_error, read_yaml, refuse_nulls

__all__ = ["ArmParams", "default_arm_file", "load_arm"]

_Length = bounded(0.0, 10.0, low_open=True)
_Coord = bounded(-10.0, 10.0)
_Angle = bounded(-2.0 * math.pi, 2.0 * math.pi)
_Rate = bounded(0.0, 1e6, low_open=True)
_Triple = tuple[_Angle, _Angle, _Angle]
_Rates = tuple[_Rate, _Rate, _Rate]


class ArmParams(BaseModel):
    """Frozen, validated parameters of the 3R arm (defaults: ``data/arm/3r.yaml``).

    Parameters
    ----------
    l1, l2 : float
        Link lengths joint 1 -> joint 2 and joint 2 -> joint 3 [m], default 0.20 each.
    wrist_in_palm : (float, float)
        Joint 3's position in the palm frame M [m], default (-0.10, 0): the palm's left end.
        The palm is rigid on link 3, so ``theta_m = base_angle + q1 + q2 + q3``.
    base_xy : (float, float)
        Joint 1's position in W [m], default (-0.25, -0.17).
    base_angle : float
        Direction of link 1 at ``q1 = 0`` in W [rad], default pi/2 (up the incline).
    q_min, q_max : (float, float, float)
        Joint limits [rad], each in [-2 pi, 2 pi], ``q_min < q_max``.
    qd_max, qdd_max : (float, float, float)
        Joint speed [rad/s] and acceleration [rad/s^2] limits (> 0).
    min_abs_det : float
        Smallest accepted ``|det J| = l1 l2 |sin q2|`` [m^2] (closer is a singularity).
    elbow : {1, -1}
        The preferred inverse-kinematics branch: the sign of ``q2``.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    l1: _Length = 0.20
    l2: _Length = 0.20
    wrist_in_palm: tuple[_Coord, _Coord] = (-0.10, 0.0)
    base_xy: tuple[_Coord, _Coord] = (-0.25, -0.17)
    base_angle: _Angle = math.pi / 2
    q_min: _Triple = (-math.radians(170),) * 3
    q_max: _Triple = (math.radians(170),) * 3
    qd_max: _Rates = (10.0, 15.0, 25.0)
    qdd_max: _Rates = (300.0, 400.0, 600.0)
    min_abs_det: bounded(0.0, 100.0) = 0.002
    elbow: Literal[1, -1] = -1

    @model_validator(mode="before")
    @classmethod
    def _no_nulls(cls, data: Any) -> Any:
        return refuse_nulls(data)

    @model_validator(mode="after")
    def _ordered(self) -> ArmParams:
        for j, (lo, hi) in enumerate(zip(self.q_min, self.q_max)):
            if not lo < hi:
                raise ValueError(f"q_min.{j}: must be below q_max.{j} (got {lo:g} >= {hi:g})")
        if self.min_abs_det >= self.l1 * self.l2:
            raise ValueError(f"min_abs_det: must be below l1 l2 = {self.l1 * self.l2:g} (got {self.min_abs_det:g})")
        return self

    def __init__(self, **data: Any) -> None:
        # one line naming the field, as every user file of the project
        try:
            super().__init__(**data)
        except ValidationError as exc:
            raise ValueError(format_validation_error(exc)) from None

    @property
    def reach(self) -> tuple[float, float]:
        """Smallest and largest distance from joint 1 to joint 3 [m]."""
        return abs(self.l1 - self.l2), self.l1 + self.l2

    def to_dict(self) -> dict[str, Any]:
        """Every field as plain Python values (round-trips through ``ArmParams(**d)``)."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.model_dump().items()}

    @classmethod
    def from_mapping(cls, data: Any, source: str = "arm") -> ArmParams:
        """Build from a mapping; a one-line ``ValueError`` starting with ``source``."""
        if not isinstance(data, Mapping):
            raise ValueError(f"{source}: expected a mapping of arm parameters (got {type(data).__name__})")
        try:
            return cls(**{str(k): v for k, v in data.items()})
        except ValueError as exc:
            raise ValueError(f"{source}: {exc}") from None


def default_arm_file() -> Path:
    """The package's default arm file, ``data/arm/3r.yaml``."""
    return Path(str(resources.files("nonprehensile") / "data" / "arm" / "3r.yaml"))


def load_arm(path: str | Path | None = None) -> ArmParams:
    """Read an arm file (YAML mapping, or one ``arm:`` key holding it); ``None``: the default.

    Errors are one line starting with the file's path and naming the field.

    Examples
    --------
    >>> load_arm() == ArmParams()
    True
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "arm.yaml"
    >>> _ = f.write_text("qd_max: [1, 2, -3]\\n")
    >>> try:
    ...     load_arm(f)
    ... except ValueError as exc:
    ...     print(str(exc).split(": ", 1)[1])
    qd_max.2: must be > 0 (got -3)
    """
    path = default_arm_file() if path is None else Path(path)
    data = read_yaml(path)
    if data is None:
        data = {}
    if isinstance(data, Mapping) and set(data) == {"arm"}:
        data = data["arm"]
    return ArmParams.from_mapping(data, str(path))
