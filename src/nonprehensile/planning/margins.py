"""A plan's contact margins: how far its contact forces stay from the edges of the contact state.

A plan holds its combination only while the normal force of every corner in contact stays
positive and every fixed (sticking) corner's force stays inside its friction cone.  A plan
that runs along those edges is fragile: a few per cent of error in μ, g or the palm's
acceleration breaks it.  :func:`plan_margins` measures, over the whole plan, how far it keeps
from them:

* ``min_normal_N``: the smallest normal force of a corner in contact (fixed or sliding), N;
  ``min_normal_fraction`` the same over the block's weight ``m g`` (in-plane gravity);
* ``max_friction_ratio``: the largest ``|f| / (μ N)`` over the contacts that do not slip —
  the fixed corner of a roll (FN: A, NF: B), and for the grasp FF the total tangential force
  over the total normal, ``|f_A + f_B| / (μ (N_A + N_B))``, because the model states the FF
  cone on the totals (FF is statically indeterminate in the split of ``f``; an admissible
  split exists iff the totals are in the total cone);
* ``mu_needed``: the smallest μ for which every such contact stays in its cone,
  ``max |f| / N`` (so ``mu_needed = max_friction_ratio * μ``); a plan is consistent in a
  world whose μ is at least ``mu_needed`` as far as sticking goes (sliding contacts change
  their dynamics with μ, not their consistency).

A contact the plan does not have gives ``None``: a pure slide (LL, RR) or a slide-roll has no
fixed corner (``max_friction_ratio`` and ``mu_needed`` None), a free flight (NN) no contact at
all (every field None).

Where it is evaluated: step ``k`` of a segment holds the palm acceleration ``u_k`` and the
combination ``c_k`` over ``[t_k, t_{k+1}]``, so the forces are computed with the model's
contact solve (:func:`nonprehensile.model.dynamics.contact_dynamics`, the one physics source;
for FF its normals are the grasp's, :func:`~nonprehensile.model.dynamics.grasp_normal_forces`)
at both ends of every step, ``(z_k, u_k, c_k)`` and ``(z_{k+1}, u_k, c_k)``, with the
segment's face (a single-mode plan keeps the face of its start, as its propagator does).
Steps of zero length (a jump at a step boundary) hold no input and are skipped.  Between the
nodes the forces are not sampled: the planner checks its substeps, this report checks the
nodes it keeps.  Points where the model's consistency test fails (none in a plan the planner
returns, up to its tolerance) are counted in ``n_inconsistent`` and still enter the extremes.

The result is a frozen :class:`PlanMargins` (overall extremes, where each occurs, and one
:class:`SegmentMargins` per segment) with :meth:`PlanMargins.to_json_dict` for plan files and
the command line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["MarginAt", "SegmentMargins", "PlanMargins", "plan_margins"]



def _json_float(x: float | None) -> float | None:
    # strict JSON has no inf/nan: a non-finite extreme (only at an inconsistent point) is null
    return None if x is None or not math.isfinite(x) else float(x)


@dataclass(frozen=True)
class MarginAt:
    """Where an extreme occurs: the plan's time (s), the segment (0 for a single-mode plan),
    the step in that segment, which end of it (``"start"``: node ``step``, ``"end"``: node
    ``step + 1``, both under the step's input), the corner (``"A"``, ``"B"``, or ``"AB"`` for
    the grasp's total cone) and the combination held."""

    t: float
    segment: int
    step: int
    end: str
    corner: str
    combination: str

    @property
    def node(self) -> int:
        """Index of the node in the segment's path."""
        return self.step + (self.end == "end")

    def to_json_dict(self) -> dict[str, Any]:
        return {"t": self.t, "segment": self.segment, "step": self.step, "end": self.end, "node": self.node,
                "corner": self.corner, "combination": self.combination}


@dataclass(frozen=True)
class SegmentMargins:
    """The margins of one segment (fields as in :class:`PlanMargins`; None where the segment
    has no such contact)."""

    segment: int
    combinations: tuple[str, ...]
    min_normal_N: float | None
    max_friction_ratio: float | None
    mu_needed: float | None
    n_points: int
    n_inconsistent: int

    def to_json_dict(self) -> dict[str, Any]:
        return {"segment": self.segment, "combinations": list(self.combinations),
                "min_normal_N": _json_float(self.min_normal_N),
                "max_friction_ratio": _json_float(self.max_friction_ratio),
                "mu_needed": _json_float(self.mu_needed), "n_points": self.n_points,
                "n_inconsistent": self.n_inconsistent}


@dataclass(frozen=True)
class PlanMargins:
    """A plan's contact margins (module docstring).

    Attributes
    ----------
    mu : float
        The friction coefficient of the params the forces were computed in.
    weight_N : float
        ``m g``, the block's in-plane weight (N).
    min_normal_N, min_normal_fraction : float or None
        Smallest normal force of a corner in contact (N), and over ``weight_N``.
    min_normal_at : MarginAt or None
    max_friction_ratio : float or None
        Largest ``|f| / (μ N)`` over the contacts that do not slip (FF: the totals).
    mu_needed : float or None
        Smallest μ keeping those contacts in their cones: ``max |f| / N``.
    max_friction_at : MarginAt or None
        Where both of the above occur (μ is one number, so their extremes coincide).
    n_points : int
        Points evaluated (two per step of positive length).
    n_inconsistent : int
        Points where the model's consistency test fails (0 for a plan the planner returns).
    segments : tuple of SegmentMargins
    """

    mu: float
    weight_N: float
    min_normal_N: float | None
    min_normal_fraction: float | None
    min_normal_at: MarginAt | None
    max_friction_ratio: float | None
    mu_needed: float | None
    max_friction_at: MarginAt | None
    n_points: int
    n_inconsistent: int
    segments: tuple[SegmentMargins, ...] = ()

    def to_json_dict(self) -> dict[str, Any]:
        """The margins as plain JSON values (non-finite numbers as null)."""
        return {
            "mu": self.mu, "weight_N": self.weight_N,
            "min_normal_N": _json_float(self.min_normal_N),
            "min_normal_fraction": _json_float(self.min_normal_fraction),
            "min_normal_at": None if self.min_normal_at is None else self.min_normal_at.to_json_dict(),
            "max_friction_ratio": _json_float(self.max_friction_ratio),
            "mu_needed": _json_float(self.mu_needed),
            "max_friction_at": None if self.max_friction_at is None else self.max_friction_at.to_json_dict(),
            "n_points": self.n_points, "n_inconsistent": self.n_inconsistent,
            "segments": [s.to_json_dict() for s in self.segments],
        }


class _Extremes:
    """Running extremes over the points of one segment."""

    def __init__(self) -> None:
        self.min_n: tuple[float, MarginAt] | None = None
        self.max_r: tuple[float, MarginAt] | None = None  # |f| / N, with its place
        self.n_points = 0
        self.n_inconsistent = 0

    def normal(self, n: float, at: MarginAt) -> None:
        if self.min_n is None or n < self.min_n[0]:
            self.min_n = (n, at)

    def friction(self, f: float, n: float, at: MarginAt) -> None:
        # |f| / N; a fixed contact without a positive normal (an inconsistent point) needs any μ
        r = abs(f) / n if n > 0.0 else (0.0 if f == 0.0 else math.inf)
        if self.max_r is None or r > self.max_r[0]:
            self.max_r = (r, at)


def _ratio(mu_needed: float | None, mu: float) -> float | None:
    if mu_needed is None:
        return None
    if mu > 0.0:
        return mu_needed / mu
    return 0.0 if mu_needed == 0.0 else math.inf


def _segments_of(plan: Any) -> list[tuple[Any, int]]:
    """(path, face) of each segment of ``plan``, checked."""
    from nonprehensile.planning.plan import as_plan

    return [(s.path, int(s.face)) for s in as_plan(plan).segments]


def plan_margins(plan: Any, params: Any = None) -> PlanMargins:
    """The contact margins of ``plan`` (module docstring).

    Parameters
    ----------
    plan : Plan (or either planner's result)
    params : nonprehensile.model.Params, optional
        The parameters to compute the forces in; default the plan's own (``plan.params``).

    Returns
    -------
    PlanMargins

    Raises
    ------
    ValueError
        One line naming ``plan`` or ``params`` when either is not what it must be.

    Examples
    --------
    >>> from nonprehensile.planning.registry import plan
    >>> m = plan_margins(plan("grasp-8.2", seed=0, keep_tree=False))
    >>> m.mu, m.n_inconsistent, m.min_normal_fraction > 0
    (1.5, 0, True)
    >>> bool(m.mu_needed <= m.mu), m.max_friction_at.corner     # the grasp's total cone
    (True, 'AB')
    >>> abs(m.mu_needed - m.max_friction_ratio * m.mu) < 1e-12
    True
    >>> try:
    ...     plan_margins({"path": []})
    ... except ValueError as exc:
    ...     print(exc)
    plan: expected a Plan (got dict); read plan files with planning.plan_file.load_plan
    """
    from nonprehensile.model import Params
    from nonprehensile.model.dynamics import contact_dynamics, contact_terms

    segments = _segments_of(plan)
    if params is None:
        params = plan.params
    if not isinstance(params, Params):
        raise ValueError(f"params: expected a nonprehensile.model.Params (got {type(params).__name__})")
    mu, weight = float(params.mu), float(params.m * params.g)

    per_segment: list[tuple[_Extremes, tuple[str, ...]]] = []
    for si, (path, face) in enumerate(segments):
        ex = _Extremes()
        times, z, accel = np.asarray(path.times), np.asarray(path.z), np.asarray(path.palm_accel)
        for k, comb in enumerate(path.combinations):
            if not times[k + 1] > times[k]:
                continue  # a zero-length step holds no input
            u = accel[k]
            for end, node in (("start", k), ("end", k + 1)):
                sol = contact_dynamics(params, z[node], u, comb, face)
                ex.n_points += 1
                if not sol.consistent:
                    ex.n_inconsistent += 1
                if sol.singular:
                    continue  # no forces to measure
                t = float(times[node])
                normals, sticking = contact_terms(comb, sol.forces)
                for corner, n in normals:
                    ex.normal(n, MarginAt(t, si, k, end, corner, comb))
                for corner, f, n in sticking:
                    ex.friction(f, n, MarginAt(t, si, k, end, corner, comb))
        distinct = tuple(dict.fromkeys(path.combinations))
        per_segment.append((ex, distinct))

    seg_rows = tuple(SegmentMargins(
        segment=i, combinations=c,
        min_normal_N=None if ex.min_n is None else ex.min_n[0],
        max_friction_ratio=_ratio(None if ex.max_r is None else ex.max_r[0], mu),
        mu_needed=None if ex.max_r is None else ex.max_r[0],
        n_points=ex.n_points, n_inconsistent=ex.n_inconsistent) for i, (ex, c) in enumerate(per_segment))
    # overall: the first segment's extreme wins a tie (the earliest place)
    mins = [ex.min_n for ex, _ in per_segment if ex.min_n is not None]
    maxs = [ex.max_r for ex, _ in per_segment if ex.max_r is not None]
    min_n = min(mins, key=lambda v: v[0]) if mins else None
    max_r = max(maxs, key=lambda v: v[0]) if maxs else None
    return PlanMargins(
        mu=mu, weight_N=weight,
        min_normal_N=None if min_n is None else min_n[0],
        min_normal_fraction=None if min_n is None else min_n[0] / weight,
        min_normal_at=None if min_n is None else min_n[1],
        max_friction_ratio=_ratio(None if max_r is None else max_r[0], mu),
        mu_needed=None if max_r is None else max_r[0],
        max_friction_at=None if max_r is None else max_r[1],
        n_points=sum(ex.n_points for ex, _ in per_segment),
        n_inconsistent=sum(ex.n_inconsistent for ex, _ in per_segment),
        segments=seg_rows,
    )
