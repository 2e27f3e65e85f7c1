"""A plan's joint trajectory on the 3R arm, the checks that the arm can follow it, and its
export (CSV and JSON).

A plan's palm path gives the palm pose and velocity at its nodes and a constant palm
acceleration over each step.  At every node the arm's joint angles come from the
closed-form inverse kinematics on ONE elbow branch (chosen at the start and kept; the
angles are unwrapped along the samples), the joint velocities from ``J^-1`` of the palm
velocity, and two joint accelerations from ``J^-1 (u - dJ/dt qd)``: ``qdd`` with the
step that starts at the node (the exported column; the last node keeps the last step's
input) and ``qdd_before`` with the step that ends there.  A hybrid plan's segments are
joined at their jumps (the palm's state is continuous there; the shared node is kept once,
with the next segment's input).

The checks (:func:`check`) find every sample where the palm pose is out of reach, a joint
is out of its limits, a joint speed or acceleration (either side of a node) is over its
limit, or ``|det J|`` is below ``min_abs_det``, and say where (sample, time, joint) and
why, in an immutable :class:`ArmReport`.

Examples
--------
>>> import numpy as np
>>> from nonprehensile.arm import ArmParams
>>> from nonprehensile.planning.palm.result import PlanPath
>>> t = np.linspace(0.0, 0.1, 11)
>>> palm = np.zeros((11, 6)); palm[:, 0] = -0.1 + 0.5 * t**2; palm[:, 3] = t   # ẍ_m = 1
>>> u = np.tile([1.0, 0.0, 0.0], (10, 1))
>>> path = PlanPath(t, np.zeros((11, 6)), np.zeros((11, 6)), palm, u, np.zeros((10, 4)), ("FF",) * 10)
>>> report = follow(path, ArmParams())
>>> report.ok, report.trajectory.q.shape, report.trajectory.columns[:4]
(True, (11, 3), ('t', 'q1', 'q2', 'q3'))
>>> report = follow(path, ArmParams(qd_max=(0.1, 0.1, 0.1)))
>>> report.ok, report.violations[0].kind
(False, 'joint_speed')
>>> import tempfile, os, json
>>> f = os.path.join(tempfile.mkdtemp(), "joints.csv")
>>> write_csv(report.trajectory, f)
>>> open(f).readline().strip()
't,q1,q2,q3,qd1,qd2,qd3,qdd1,qdd2,qdd3'

"""

from __future__ import annotations

import io
import math
from collections import Counter
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nonprehensile.arm.kinematics import (
    _frozen,
    inverse_kinematics,
    jacobian_det,
    joint_accelerations,
    joint_velocities,
)
from nonprehensile.arm.params import ArmParams

__all__ = ["JointTrajectory", "Violation", "ArmReport", "VIOLATION_KINDS", "palm_samples", "ExecutedPalmPath",
           "joint_trajectory", "check", "follow", "COLUMNS", "write_csv", "write_json"]

#: The exported columns, in order.
COLUMNS = ("t", "q1", "q2", "q3", "qd1", "qd2", "qd3", "qdd1", "qdd2", "qdd3")
#: The checks, in the order a report lists them.
VIOLATION_KINDS = ("reach", "joint_limit", "singularity", "joint_speed", "joint_accel")
#: Violations a report's JSON lists in full (the counts cover them all).
_JSON_VIOLATIONS = 50


@dataclass(frozen=True)
class JointTrajectory:
    """Joint angles, velocities and accelerations at a plan's nodes, on one branch.

    ``t`` (N,), ``palm`` (N, 6) the palm pose and velocity in W, ``palm_accel`` (N, 3) the
    input of the step starting at each node (the last node: the last step's),
    ``palm_accel_before`` (N, 3) the input of the step ending there (NaN at the first node),
    ``segment`` (N,) the plan segment of each node, ``q``, ``qd``, ``qdd``, ``qdd_before``
    (N, 3) (NaN where out of reach), ``branch`` the sign of ``q2``.  Read-only arrays.
    """

    t: NDArray[np.float64]
    palm: NDArray[np.float64]
    palm_accel: NDArray[np.float64]
    palm_accel_before: NDArray[np.float64]
    segment: NDArray[np.int64]
    q: NDArray[np.float64]
    qd: NDArray[np.float64]
    qdd: NDArray[np.float64]
    qdd_before: NDArray[np.float64]
    reachable: NDArray[np.bool_]
    branch: int

    columns = COLUMNS

    @property
    def n(self) -> int:
        return int(self.t.shape[0])

    def table(self) -> NDArray[np.float64]:
        """The exported table (N, 10), columns :data:`COLUMNS`."""
        return np.column_stack([self.t, self.q, self.qd, self.qdd])

    def to_csv_text(self) -> str:
        """CSV with a header row; floats in full precision (``repr``), NaN as ``nan``."""
        buf = io.StringIO()
        buf.write(",".join(self.columns) + "\n")
        for row in self.table():
            buf.write(",".join(repr(float(v)) for v in row) + "\n")
        return buf.getvalue()

    def to_json_dict(self) -> dict[str, Any]:
        """``{"columns": [...], "rows": [[...], ...], "branch", "segment"}`` (NaN -> null)."""
        return {"columns": list(self.columns), "branch": self.branch, "segment": self.segment.tolist(),
                "rows": self.table().tolist()}


@dataclass(frozen=True)
class Violation:
    """One sample where the arm cannot follow: ``kind`` (:data:`VIOLATION_KINDS`), the
    sample ``index`` and its time ``t``, the ``joint`` (1, 2, 3; None for reach and
    singularity), the ``value`` and the ``limit`` it broke, and ``why`` in words."""

    kind: str
    index: int
    t: float
    joint: int | None
    value: float
    limit: float
    why: str

    def to_json_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "index": self.index, "t": self.t, "joint": self.joint,
                "value": self.value, "limit": self.limit, "why": self.why}


@dataclass(frozen=True)
class ArmReport:
    """Whether the arm can follow a plan, and if not where and why.

    ``ok`` no violation; ``violations`` all of them in time order (a tuple of
    :class:`Violation`); ``trajectory`` the :class:`JointTrajectory` checked; ``peak_qd``,
    ``peak_qdd`` (3,) the largest |joint speed| and |joint acceleration| over the reachable
    samples; ``min_abs_det`` the smallest ``|det J|``; ``note`` what the branch choice did.
    """

    ok: bool
    violations: tuple[Violation, ...]
    trajectory: JointTrajectory
    peak_qd: NDArray[np.float64]
    peak_qdd: NDArray[np.float64]
    min_abs_det: float
    note: str = ""

    @property
    def counts(self) -> dict[str, int]:
        """Violations per kind (kinds without any left out)."""
        c = Counter(v.kind for v in self.violations)
        return {k: c[k] for k in VIOLATION_KINDS if c[k]}

    @property
    def first(self) -> Violation | None:
        """The earliest violation (None when ``ok``)."""
        return self.violations[0] if self.violations else None

    @property
    def message(self) -> str:
        """One line: that the arm can follow, or the first violation and the counts."""
        tr = self.trajectory
        if self.ok:
            return (f"the arm can follow the plan (elbow {tr.branch:+d}, {tr.n} samples, "
                    f"peak joint speeds {', '.join(f'{v:.3g}' for v in self.peak_qd)} rad/s)")
        v = self.violations[0]
        counts = ", ".join(f"{k} {n}" for k, n in self.counts.items())
        return (f"the arm cannot follow the plan (elbow {tr.branch:+d}): at t = {v.t:.4f} s (sample {v.index}) "
                f"{v.why}; violations: {counts}" + (f"; {self.note}" if self.note else ""))

    def to_json_dict(self, *, trajectory: bool = True) -> dict[str, Any]:
        d: dict[str, Any] = {
            "ok": self.ok, "message": self.message, "note": self.note, "branch": self.trajectory.branch,
            "samples": self.trajectory.n, "counts": self.counts,
            "violations": [v.to_json_dict() for v in self.violations[:_JSON_VIOLATIONS]],
            "violations_listed": min(len(self.violations), _JSON_VIOLATIONS),
            "violations_total": len(self.violations),
            "peak_qd": self.peak_qd.tolist(), "peak_qdd": self.peak_qdd.tolist(), "min_abs_det": self.min_abs_det,
        }
        if trajectory:
            d["trajectory"] = self.trajectory.to_json_dict()
        return d


# ------------------------------------------------------------------------------- samples
class ExecutedPalmPath:
    """An executed palm path (an execution file's ``trajectory``: ``execute --out``), in the
    names a plan's path has: ``times`` (N,), ``palm`` (N, 6) the palm's pose and velocity in W
    (``z[:, 6:12]``), ``palm_accel`` (N − 1, 3) the input held from each sample to the next.

    Examples
    --------
    >>> p = ExecutedPalmPath.from_trajectory({"t": [0.0, 0.001], "z": [[0.0] * 12] * 2, "u": [[0.0] * 3] * 2})
    >>> p.times.shape, p.palm.shape, p.palm_accel.shape
    ((2,), (2, 6), (1, 3))
    """

    def __init__(self, times: Any, palm: Any, palm_accel: Any) -> None:
        self.times = _frozen(np.asarray(times, dtype=float).reshape(-1))
        n = self.times.shape[0]
        self.palm = _frozen(np.asarray(palm, dtype=float).reshape(n, 6))
        self.palm_accel = _frozen(np.asarray(palm_accel, dtype=float).reshape(max(n - 1, 0), 3))

    @classmethod
    def from_trajectory(cls, trajectory: Any, source: str = "trajectory") -> ExecutedPalmPath:
        """From an execution file's ``trajectory`` object; one-line ``ValueError`` naming the field."""
        if not isinstance(trajectory, dict):
            raise ValueError(f"{source}: expected an object with t, z, u")
        try:
            t = np.asarray(trajectory["t"], dtype=float).reshape(-1)
        except (KeyError, TypeError, ValueError):
            raise ValueError(f"{source}.t: expected a list of numbers") from None
        n = t.shape[0]
        if n < 2 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise ValueError(f"{source}.t: expected at least two increasing finite times")
        for name, width in (("z", 12), ("u", 3)):
            try:
                a = np.asarray(trajectory[name], dtype=float)
            except (KeyError, TypeError, ValueError):
                raise ValueError(f"{source}.{name}: expected {n} rows of {width} numbers") from None
            if a.shape != (n, width) or not np.all(np.isfinite(a)):
                raise ValueError(f"{source}.{name}: expected {n} rows of {width} finite numbers (got shape {a.shape})")
        z = np.asarray(trajectory["z"], dtype=float)
        u = np.asarray(trajectory["u"], dtype=float)
        return cls(t, z[:, 6:12], u[:-1])


def _paths(plan: Any) -> list[Any]:
    from nonprehensile.planning.palm.result import PlanPath  # the planning package only when asked

    if isinstance(plan, ExecutedPalmPath):
        return [plan]
    if isinstance(plan, PlanPath):
        return [plan]
    if isinstance(plan, (list, tuple)) and all(isinstance(p, PlanPath) for p in plan):
        return list(plan)
    from nonprehensile.planning.plan import as_plan

    try:
        return [s.path for s in as_plan(plan).segments]
    except ValueError:
        raise ValueError(f"plan: expected a Plan or a PlanPath (got {type(plan).__name__})") from None


def palm_samples(plan: Any) -> tuple[NDArray[np.float64], ...]:
    """The palm at a plan's nodes: ``(t, palm (N, 6), accel after (N, 3), accel before
    (N, 3), segment (N,))``, segments joined at their jumps (the shared node once)."""
    paths = _paths(plan)
    t, palm, after, before, seg = [], [], [], [], []
    for i, p in enumerate(paths):
        times, states, u = np.asarray(p.times), np.asarray(p.palm), np.asarray(p.palm_accel)
        k = u.shape[0]
        if times.shape[0] == 0:
            continue
        nxt = np.vstack([u, u[-1:]]) if k else np.zeros((times.shape[0], 3))
        prv = np.vstack([np.full((1, 3), np.nan), u]) if k else np.full((times.shape[0], 3), np.nan)
        if t and times[0] == t[-1][-1]:
            # the jump's node: this segment's input from here on, the last one's before it
            prv[0] = before[-1][-1]
            for lst in (t, palm, after, before, seg):
                lst[-1] = lst[-1][:-1]
        t.append(times)
        palm.append(states)
        after.append(nxt)
        before.append(prv)
        seg.append(np.full(times.shape[0], i, dtype=np.int64))
    if not t:
        raise ValueError("plan: no palm path to follow (the plan has no nodes)")
    return (np.concatenate(t), np.vstack(palm), np.vstack(after), np.vstack(before), np.concatenate(seg))


def joint_trajectory(plan: Any, arm: ArmParams | None = None, branch: int | None = None) -> JointTrajectory:
    """The joint trajectory of a plan (``PlanResult``, ``HybridPlanResult`` or ``PlanPath``)
    on one elbow branch (default ``arm.elbow``); NaN rows where the palm is out of reach."""
    arm = ArmParams() if arm is None else arm
    t, palm, after, before, seg = palm_samples(plan)
    ik = inverse_kinematics(arm, palm[:, :3], branch, continuous=True)
    reach = np.asarray(ik.reachable)
    q = np.array(ik.q)
    qd = np.full_like(q, np.nan)
    qdd = np.full_like(q, np.nan)
    qdd_b = np.full_like(q, np.nan)
    if reach.any():
        r = reach
        qd[r] = joint_velocities(arm, q[r], palm[r, 3:])
        ok = r & np.isfinite(qd).all(axis=1)
        if ok.any():
            qdd[ok] = joint_accelerations(arm, q[ok], qd[ok], after[ok])
            okb = ok & np.isfinite(before).all(axis=1)
            if okb.any():
                qdd_b[okb] = joint_accelerations(arm, q[okb], qd[okb], before[okb])
    reach = reach.copy()
    reach.setflags(write=False)
    seg.setflags(write=False)
    return JointTrajectory(_frozen(t), _frozen(palm), _frozen(after), _frozen(before), seg,
                           _frozen(q), _frozen(qd), _frozen(qdd), _frozen(qdd_b), reach, ik.branch)


# -------------------------------------------------------------------------------- checks
def check(arm: ArmParams, traj: JointTrajectory, note: str = "") -> ArmReport:
    """Every sample of ``traj`` where ``arm`` cannot follow it (:class:`ArmReport`)."""
    if not isinstance(traj, JointTrajectory):
        raise ValueError(f"traj: expected a JointTrajectory (got {type(traj).__name__})")
    out: list[Violation] = []
    t, q = traj.t, traj.q
    lo, hi = arm.reach
    reach = traj.reachable
    for i in np.flatnonzero(~reach):
        x, y, th = traj.palm[i, :3]
        wx, wy = arm.wrist_in_palm
        jx = x + math.cos(th) * wx - math.sin(th) * wy - arm.base_xy[0]
        jy = y + math.sin(th) * wx + math.cos(th) * wy - arm.base_xy[1]
        d = math.hypot(jx, jy)
        limit = hi if d > hi else lo
        out.append(Violation("reach", int(i), float(t[i]), None, d, limit,
                             f"palm pose ({x:.4g} m, {y:.4g} m, {th:.4g} rad) out of reach: joint 3 "
                             f"{d:.4g} m from joint 1 (reach {lo:.4g} to {hi:.4g} m)"))
    r = np.flatnonzero(reach)
    qmin, qmax = np.array(arm.q_min), np.array(arm.q_max)
    qr = q[r]
    for i, j in zip(*np.nonzero((qr < qmin) | (qr > qmax))):   # only the violating entries
        v = qr[i, j]
        lim = qmin[j] if v < qmin[j] else qmax[j]
        out.append(Violation("joint_limit", int(r[i]), float(t[r[i]]), int(j) + 1, float(v), float(lim),
                             f"joint {j + 1} at {v:.4g} rad, beyond its limit {lim:.4g} rad"))
    dets = np.abs(np.asarray(jacobian_det(arm, qr))).reshape(-1) if r.size else np.zeros(0)
    for i in np.flatnonzero(dets < arm.min_abs_det):
        out.append(Violation("singularity", int(r[i]), float(t[r[i]]), None, float(dets[i]), arm.min_abs_det,
                             f"near a singularity: |det J| = {dets[i]:.3g} m² < {arm.min_abs_det:.3g} m² "
                             f"(elbow q2 = {qr[i, 1]:.4g} rad)"))
    for kind, arrays, limits, unit, word in (
            ("joint_speed", (traj.qd,), arm.qd_max, "rad/s", "speed"),
            ("joint_accel", (traj.qdd, traj.qdd_before), arm.qdd_max, "rad/s²", "acceleration")):
        # the larger in size of the values either side of a node (NaN: none there)
        vals = np.stack([np.where(np.isfinite(a[r]), a[r], 0.0) for a in arrays])
        pick = np.take_along_axis(vals, np.abs(vals).argmax(axis=0)[None], axis=0)[0]
        for i, j in zip(*np.nonzero(np.abs(pick) > np.array(limits))):
            v = pick[i, j]
            out.append(Violation(kind, int(r[i]), float(t[r[i]]), int(j) + 1, float(v), float(limits[j]),
                                 f"joint {j + 1} {word} {abs(v):.4g} {unit} over its limit "
                                 f"{limits[j]:.4g} {unit}"))
    order = {k: n for n, k in enumerate(VIOLATION_KINDS)}
    out.sort(key=lambda v: (v.index, order[v.kind], v.joint or 0))

    def peak(*arrays: NDArray[np.float64]) -> NDArray[np.float64]:
        stacked = np.vstack([np.abs(a[r]) for a in arrays]) if r.size else np.zeros((0, 3))
        stacked = np.where(np.isfinite(stacked), stacked, 0.0)
        return _frozen(stacked.max(axis=0) if stacked.size else np.zeros(3))

    return ArmReport(not out, tuple(out), traj, peak(traj.qd), peak(traj.qdd, traj.qdd_before),
                     float(dets.min()) if dets.size else math.nan, note)


def follow(plan: Any, arm: ArmParams | None = None, branch: int | None = None) -> ArmReport:
    """Can ``arm`` follow ``plan``?  The joint trajectory on one branch, checked.

    ``branch`` None: the arm's preferred branch (``arm.elbow``); when it cannot follow and
    the other branch can, the other one (the report's ``note`` says so).  A given branch is
    kept; the note then says whether the other one would do.
    """
    arm = ArmParams() if arm is None else arm
    if not isinstance(arm, ArmParams):
        raise ValueError(f"arm: expected ArmParams (got {type(arm).__name__})")
    first = arm.elbow if branch is None else branch
    report = check(arm, joint_trajectory(plan, arm, first))
    if report.ok:
        return report
    other = check(arm, joint_trajectory(plan, arm, -first))
    if branch is None and other.ok:
        return check(arm, other.trajectory, f"elbow {first:+d} cannot ({report.first.why}); elbow {-first:+d} can")
    note = (f"the other branch (elbow {-first:+d}) can follow it" if other.ok else
            f"nor can the other branch (elbow {-first:+d}): {other.first.why} at t = {other.first.t:.4f} s")
    return check(arm, report.trajectory, note)



# -------------------------------------------------------------------------------- export
def write_csv(traj: JointTrajectory, path: Any, option: str = "--csv") -> None:
    """Write :meth:`JointTrajectory.to_csv_text` atomically (``-``: standard output)."""
    from nonprehensile.output import write_text

    write_text(path, traj.to_csv_text(), option)


def write_json(report: ArmReport, path: Any, option: str = "--out", **extra: Any) -> None:
    """Write the report with its trajectory (:meth:`ArmReport.to_json_dict`) atomically;
    ``extra`` keys (the arm's parameters, the plan's name) go first."""
    from nonprehensile.output import write_json as _write

    _write(path, {**extra, **report.to_json_dict()}, option)
