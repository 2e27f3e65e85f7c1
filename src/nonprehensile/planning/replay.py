"""Open-loop replay of a plan in the forward simulator (``nonprehensile.model.simulator``).

The plan's palm accelerations, held over each Δt, are fed to the simulator from the plan's
start state; the simulated object trajectory (in W) and combinations are compared with the
planned ones at the plan's node times.  That is what makes a plan executable.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from nonprehensile.planning.propagators import object_world_state
from nonprehensile.planning.result import PlanResult

__all__ = ["ReplayReport", "replay"]


@dataclass(frozen=True)
class ReplayReport:
    """Replay outcome: deviations at the node times and whether the modes were reproduced."""

    max_object_deviation_m: float
    max_angle_deviation_rad: float
    max_velocity_deviation: float
    combinations_match: bool
    planned_combinations: tuple[str, ...]
    simulated_combinations: tuple[str, ...]
    n_events: int
    termination: str
    duration_s: float

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "max_object_deviation_m": self.max_object_deviation_m,
            "max_angle_deviation_rad": self.max_angle_deviation_rad,
            "max_velocity_deviation": self.max_velocity_deviation,
            "combinations_match": self.combinations_match,
            "planned_combinations": list(self.planned_combinations),
            "simulated_combinations": list(self.simulated_combinations),
            "n_events": self.n_events, "termination": self.termination,
            "duration_s": self.duration_s,
        }


def _distinct(seq) -> tuple[str, ...]:
    out: list[str] = []
    for c in seq:
        if c not in out:
            out.append(str(c))
    return tuple(out)


def replay(plan: PlanResult, params: Any = None) -> ReplayReport:
    """Re-simulate ``plan`` open loop; see :class:`ReplayReport`.

    Parameters
    ----------
    plan : PlanResult
    params : nonprehensile.model.Params, optional
        Default: ``Params(**plan.params)``.
    """
    from nonprehensile.hybrid import PiecewiseConstantInput
    from nonprehensile.model import Params
    from nonprehensile.model.simulator import simulate

    params = params if params is not None else Params(**plan.params)
    path = plan.path
    k = path.n_steps
    if k == 0:
        return ReplayReport(0.0, 0.0, 0.0, True, (), (), 0, "empty plan", 0.0)
    u = PiecewiseConstantInput(path.times[:-1], path.palm_accel)
    t_final = float(path.times[-1])
    traj = simulate(params, plan.start_z, u, t_final, combination=path.combinations[0])
    sim = object_world_state(traj.state_at(path.times))
    dev = np.linalg.norm(sim[:, :2] - path.object_world[:, :2], axis=1)
    ang = np.abs(sim[:, 2] - path.object_world[:, 2])
    vel = np.abs(sim[:, 3:] - path.object_world[:, 3:]).max(axis=1)
    mids = path.times[:-1] + 0.5 * plan.dt
    sim_mid = traj.combination_at(mids)
    ends = float(traj.t[-1]) >= t_final - 1e-9
    match = ends and list(sim_mid) == list(path.combinations) and set(traj.combinations) <= set(path.combinations)
    return ReplayReport(max_object_deviation_m=float(dev.max()), max_angle_deviation_rad=float(ang.max()),
                        max_velocity_deviation=float(vel.max()), combinations_match=bool(match),
                        planned_combinations=_distinct(path.combinations),
                        simulated_combinations=_distinct(traj.combinations), n_events=len(traj.events),
                        termination=str(getattr(traj.termination, "value", traj.termination)),
                        duration_s=float(traj.t[-1]))
