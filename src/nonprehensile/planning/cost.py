"""A plan's cost: a declared objective and the terms every plan reports.

A task names the objective it is scored by (``cost: {objective: effort}`` in a task file;
default ``duration``); every plan reports all four terms, whichever is its objective, so plans
made for one objective can be compared on the others.  Over the plan's steps ``k`` (palm
acceleration ``u_k`` held for ``Δt_k``; steps of zero length, a jump at a step boundary, hold
no input and are left out):

``duration``
    ``T``, the plan's last node time (s).
``effort``
    ``Σ_k Δt_k u_kᵀ W u_k = ∫ uᵀ W u dt`` (m²/s³), ``W = diag(w_x, w_y, w_θ)``; by default
    ``(1, 1, l_m²)``, so an angular acceleration counts as the linear acceleration it gives the
    palm's end.
``jerk``
    ``Σ_k (u_{k+1} − u_k)ᵀ W (u_{k+1} − u_k) / τ_k`` with ``τ_k = (Δt_k + Δt_{k+1}) / 2``: the
    ``∫ jᵀ W j dt`` of the input made piecewise linear between step midpoints (m²/s⁵); a
    piecewise-constant input's own jerk is a train of impulses.  ``jerk_rms = sqrt(jerk / T)``
    (m/s³) is reported beside it.  Consecutive steps of different segments count: the palm's
    input jumps there too.
``robustness``
    ``Σ_k Δt_k (1 − s_k)²`` (s), where ``s_k ∈ [0, 1]`` is the step's smallest contact margin:
    for every corner in contact its normal force over the block's weight ``N / (m g)`` (capped
    at 1), and for every corner that must not slip one minus its friction ratio ``|f| / (μ N)``
    (the grasp FF: the totals' ratio ``|f_A + f_B| / (μ (N_A + N_B))``, as
    :mod:`~nonprehensile.planning.margins` states it); a step without contact has ``s = 1``.
    It is 0 for a plan whose contacts carry the block's weight with no friction in use, and
    ``T`` for one that runs on the edge of its contact state throughout.  The forces are the
    plan's own (each step's ``contact_forces``, the model's contact solve at its start).

Each term is additive over steps, so a planner can sum it along a tree (cost-to-come).

Examples
--------
>>> CostSpec().objective, CostSpec(objective="effort").weights(0.2)
('duration', (1.0, 1.0, 0.04000000000000001))
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator

from nonprehensile.planning.palm._margin_kernel import contact_flags, contact_margin
from nonprehensile.planning.search._cost_kernel import T_EFFORT, T_JERK, T_ROBUSTNESS, TERMS, step_terms

__all__ = ["OBJECTIVES", "CostSpec", "PlanCost", "plan_cost"]

#: the objectives a task can declare
OBJECTIVES = ("duration", "effort", "jerk", "robustness")

class CostSpec(BaseModel):
    """A task's cost: its ``objective`` and the input weights ``(w_x, w_y, w_θ)`` of effort and
    jerk (None: ``(1, 1, l_m²)``, from the plan's palm)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    objective: Literal["duration", "effort", "jerk", "robustness"] = "duration"
    input_weights: tuple[float, float, float] | None = Field(default=None, description="w_x, w_y, w_theta")

    @field_validator("input_weights")
    @classmethod
    def _weights(cls, w: tuple[float, float, float] | None) -> tuple[float, float, float] | None:
        if w is not None and (not all(math.isfinite(x) and x >= 0.0 for x in w) or not any(w)):
            raise ValueError(f"three finite weights >= 0, not all zero (got {list(w)})")
        return w

    def weights(self, l_m: float) -> tuple[float, float, float]:
        """The input weights for a palm of semi-length ``l_m``."""
        if self.input_weights is not None:
            return tuple(float(x) for x in self.input_weights)  # type: ignore[return-value]
        return (1.0, 1.0, float(l_m) ** 2)


@dataclass(frozen=True)
class PlanCost:
    """A plan's cost: the ``objective``, its ``value`` and every term."""

    objective: str
    duration_s: float
    effort: float
    jerk: float
    jerk_rms: float
    robustness: float

    @property
    def value(self) -> float:
        return float(getattr(self, "duration_s" if self.objective == "duration" else self.objective))

    def summary(self) -> str:
        """One line: the value under the objective, then every term."""
        return (f"{self.value:.4g}; duration {self.duration_s:.3g} s, effort {self.effort:.4g} m^2/s^3, "
                f"jerk rms {self.jerk_rms:.4g} m/s^3, robustness {self.robustness:.3g} s")

    def to_json_dict(self) -> dict[str, Any]:
        return {"objective": self.objective, "value": self.value, "duration_s": self.duration_s,
                "effort": self.effort, "jerk": self.jerk, "jerk_rms": self.jerk_rms, "robustness": self.robustness}


def plan_cost(plan: Any, spec: CostSpec | None = None) -> PlanCost:
    """The cost of ``plan`` (a :class:`~nonprehensile.planning.plan.Plan`) under ``spec``
    (default: the plan's task's, ``plan.settings.cost``, else :class:`CostSpec`'s defaults).

    Examples
    --------
    >>> from nonprehensile.planning.plan import as_plan
    >>> from nonprehensile.planning.registry import plan
    >>> p = as_plan(plan("grasp-8.2", seed=0))
    >>> c = plan_cost(p, CostSpec(objective="effort"))
    >>> c.objective, c.value == c.effort, c.duration_s == p.duration
    ('effort', True, True)
    """
    if spec is None:
        settings = getattr(plan, "settings", None)
        spec = getattr(settings, "cost", None) or CostSpec()
    if not isinstance(spec, CostSpec):
        raise ValueError(f"spec: expected a CostSpec (got {type(spec).__name__})")
    params = plan.params
    w = np.array(spec.weights(params.l_m))
    dts, us, combs, forces = [], [], [], []
    for seg in plan.segments:
        path = seg.path
        dts.append(np.diff(np.asarray(path.times, dtype=float)))
        us.append(np.asarray(path.palm_accel, dtype=float))
        combs.extend(path.combinations)
        forces.append(np.asarray(path.contact_forces, dtype=float))
    if not dts:
        return PlanCost(spec.objective, 0.0, 0.0, 0.0, 0.0, 0.0)
    dt, u, f = np.concatenate(dts), np.vstack(us), np.vstack(forces)
    keep = dt > 0.0  # a zero-length step holds no input
    dt, u, f = dt[keep], u[keep], f[keep]
    combs = [c for c, k in zip(combs, keep, strict=True) if k]
    duration = float(plan.duration)
    weight = params.m * params.g
    # every step's terms by the one compiled formula (the SST planner's too), then summed
    terms = np.zeros((len(dt), TERMS))
    for k in range(len(dt)):
        a, b, sa, sb = contact_flags(combs[k])
        s = contact_margin(a, b, sa, sb, f[k], params.mu, weight)
        tau = 0.5 * (dt[k - 1] + dt[k]) if k else 0.0
        step_terms(dt[k], u[k], u[k - 1] if k else u[k], tau, w, s, terms[k])
    effort = float(np.sum(terms[:, T_EFFORT]))
    jerk = float(np.sum(terms[1:, T_JERK])) if len(dt) > 1 else 0.0
    jerk_rms = math.sqrt(jerk / duration) if duration > 0.0 else 0.0
    robustness = float(np.sum(terms[:, T_ROBUSTNESS]))
    return PlanCost(spec.objective, duration, effort, jerk, jerk_rms, robustness)
