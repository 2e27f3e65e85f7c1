"""Plan results: status, counters and the planned path (schema in ``docs/planning.md``)."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["PlanStatus", "PlanPath", "PlanTree", "PlanResult", "SCHEMA_VERSION"]

SCHEMA_VERSION = 1


class PlanStatus(enum.Enum):
    """Outcome of a planning query; truthy only when the goal region was reached."""

    SOLVED = "solved"
    APPROXIMATE = "approximate"  # sample cap reached; path to the closest node
    FAILED = "failed"  # no extension was ever possible

    def __bool__(self) -> bool:
        return self is PlanStatus.SOLVED


@dataclass(frozen=True)
class PlanPath:
    """The planned trajectory: K steps, K + 1 nodes.

    ``times`` (K+1,), ``object_world`` (K+1, 6) object pose/velocity in W,
    ``object_palm`` (K+1, 6) object pose/velocity relative to M (z[:6]), ``palm`` (K+1, 6)
    palm pose/velocity in W (z[6:]), ``palm_accel`` (K, 3) the inputs (ẍ_m, ÿ_m, θ̈_m) held
    over each step, ``contact_forces`` (K, 4) (f_A, N_A, f_B, N_B) in M at each step's start,
    ``combinations`` (K,) the combination held over each step.
    """

    times: NDArray[np.float64]
    object_world: NDArray[np.float64]
    object_palm: NDArray[np.float64]
    palm: NDArray[np.float64]
    palm_accel: NDArray[np.float64]
    contact_forces: NDArray[np.float64]
    combinations: tuple[str, ...]

    @property
    def n_steps(self) -> int:
        return int(self.palm_accel.shape[0])

    @property
    def z(self) -> NDArray[np.float64]:
        """Full model states (K+1, 12)."""
        return np.hstack([self.object_palm, self.palm])

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "times": self.times.tolist(),
            "object_world": self.object_world.tolist(),
            "object_palm": self.object_palm.tolist(),
            "palm": self.palm.tolist(),
            "palm_accel": self.palm_accel.tolist(),
            "contact_forces": self.contact_forces.tolist(),
            "combinations": list(self.combinations),
        }

    @classmethod
    def from_json_dict(cls, d: dict[str, Any]) -> PlanPath:
        def arr(key: str, cols: int) -> NDArray[np.float64]:
            return np.asarray(d[key], dtype=float).reshape(-1, cols)

        return cls(times=np.asarray(d["times"], dtype=float), object_world=arr("object_world", 6),
                   object_palm=arr("object_palm", 6), palm=arr("palm", 6),
                   palm_accel=arr("palm_accel", 3), contact_forces=arr("contact_forces", 4),
                   combinations=tuple(str(c) for c in d["combinations"]))


@dataclass(frozen=True)
class PlanTree:
    """The search tree: planning states (n, 6) and parent indices (n,), root parent -1."""

    states: NDArray[np.float64]
    parent: NDArray[np.int64]

    def to_json_dict(self) -> dict[str, Any]:
        return {"states": self.states.tolist(), "parent": self.parent.tolist()}

    @classmethod
    def from_json_dict(cls, d: dict[str, Any]) -> PlanTree:
        return cls(np.asarray(d["states"], dtype=float).reshape(-1, 6),
                   np.asarray(d["parent"], dtype=np.int64))


@dataclass(frozen=True)
class PlanResult:
    """Result of :meth:`nonprehensile.planning.rrt.RRTPlanner.solve`.

    ``bool(result.status)`` is True when solved.  ``samples`` is the tree size, ``iterations``
    the random samples drawn (RG-rejected ones included), ``goal_distance`` the metric
    distance from the path's last node to the goal state (0 < it when unsolved).
    """

    status: PlanStatus
    planner: str
    mode: str
    seed: int | None
    samples: int
    iterations: int
    time_s: float
    goal_distance: float
    dt: float
    goal: NDArray[np.float64]
    tolerance: NDArray[np.float64]
    start_z: NDArray[np.float64]
    path: PlanPath
    task: str | None = None
    params: dict[str, float] = field(default_factory=dict)
    stats: dict[str, int] = field(default_factory=dict)
    tree: PlanTree | None = field(default=None, compare=False, repr=False)

    @property
    def solved(self) -> bool:
        return bool(self.status)

    @property
    def distinct_combinations(self) -> list[str]:
        out: list[str] = []
        for c in self.path.combinations:
            if c not in out:
                out.append(c)
        return out

    def summary(self) -> dict[str, Any]:
        """Short JSON-able summary (what ``nonprehensile plan --json`` prints)."""
        return {
            "solved": self.solved, "status": self.status.value, "planner": self.planner,
            "task": self.task, "mode": self.mode, "seed": self.seed, "samples": self.samples,
            "iterations": self.iterations, "time_s": self.time_s,
            "goal_distance": self.goal_distance, "combinations": self.distinct_combinations,
            "path_length": self.path.n_steps, "duration_s": self.path.n_steps * self.dt,
        }

    def to_json_dict(self, include_tree: bool = False) -> dict[str, Any]:
        d = {
            "schema_version": SCHEMA_VERSION,
            "status": self.status.value, "planner": self.planner, "mode": self.mode,
            "task": self.task, "seed": self.seed, "samples": self.samples,
            "iterations": self.iterations, "time_s": self.time_s,
            "goal_distance": self.goal_distance, "dt": self.dt,
            "goal": self.goal.tolist(), "tolerance": self.tolerance.tolist(),
            "start_z": self.start_z.tolist(), "params": dict(self.params),
            "stats": dict(self.stats), "path": self.path.to_json_dict(),
        }
        if include_tree and self.tree is not None:
            d["tree"] = self.tree.to_json_dict()
        return d

    @classmethod
    def from_json_dict(cls, d: dict[str, Any]) -> PlanResult:
        try:
            if int(d.get("schema_version", 0)) != SCHEMA_VERSION:
                raise ValueError(f"schema_version: expected {SCHEMA_VERSION}, got {d.get('schema_version')!r}")
            tree = PlanTree.from_json_dict(d["tree"]) if d.get("tree") else None
            return cls(status=PlanStatus(d["status"]), planner=str(d["planner"]), mode=str(d["mode"]),
                       seed=d.get("seed"), samples=int(d["samples"]), iterations=int(d["iterations"]),
                       time_s=float(d["time_s"]), goal_distance=float(d["goal_distance"]),
                       dt=float(d["dt"]), goal=np.asarray(d["goal"], dtype=float),
                       tolerance=np.asarray(d["tolerance"], dtype=float),
                       start_z=np.asarray(d["start_z"], dtype=float),
                       path=PlanPath.from_json_dict(d["path"]), task=d.get("task"),
                       params={k: float(v) for k, v in d.get("params", {}).items()},
                       stats={k: int(v) for k, v in d.get("stats", {}).items()}, tree=tree)
        except KeyError as exc:
            raise ValueError(f"plan file: missing field {exc.args[0]!r}") from None
        except (TypeError, ValueError) as exc:
            if str(exc).startswith(("schema_version", "plan file")):
                raise
            raise ValueError(f"plan file: malformed ({str(exc).splitlines()[0]})") from None
