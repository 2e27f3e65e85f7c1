"""The bouncing ball of the thesis's chapter 2, the first proof of the hybrid core.

Two forms:

* :func:`ground_ball_system` – a point mass over fixed ground, restitution λ ∈ (0, 1): one
  mode (flight) and one self-loop jump (impact, ẋ⁺ = −λ ẋ⁻). Closed forms in
  :func:`ground_ball_closed_form`.
* :func:`palm_ball_system` – the ball on a palm moving vertically under an acceleration
  input u, with the thesis's two modes: dynamic grasp (C_g = {u ≥ −g}, jump set
  D_g = {u < −g}) and free flight (jump set: the gap reaching zero while closing). The
  state is (h, ḣ, y_p, ẏ_p): gap and gap rate relative to the palm, palm height and
  velocity in the world. The impact reverses the *relative* velocity with factor λ, so the
  palm's own motion is transferred to the ball.

The ambiguity of section 2.1 (u = −g with h = ḣ = 0: contact and flight predict the same
motion, and only higher derivatives of u can tell) is decided by the simulator's look-ahead
along u(t); when u stays at −g the look-ahead cannot decide either, an :class:`Ambiguity` is
recorded and the rule applied is *flow priority*: the ball stays in dynamic grasp, with zero
contact force. Both choices give the same motion as long as u = −g.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from nonprehensile.hybrid import (
    Guard,
    HybridSolution,
    HybridSystem,
    Mode,
    Priority,
    simulate,
)

__all__ = [
    "GroundBallClosedForm",
    "ground_ball_closed_form",
    "ground_ball_system",
    "palm_ball_system",
    "simulate_ground_ball",
    "simulate_palm_ball",
    "impact_times",
    "apex_heights",
    "GRASP",
    "FLIGHT",
    "MAX_BOUNCES",
]

# The ball's state layout (its own, not the palm-object model's): height and vertical
# velocity; the palm ball adds the palm's height and velocity.  Its input is the palm's
# vertical acceleration.
BALL_H, BALL_V = 0, 1
BALL_PALM_H, BALL_PALM_V = 2, 3
BALL_U = 0

GRASP = "dynamic grasp"
FLIGHT = "free flight"


#: Most impacts a closed form lists or a ground-ball run simulates: far past the last one
#: that a float time can tell from the Zeno time for any λ the examples use.
MAX_BOUNCES = 1_000_000


def _number(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name}: expected a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name}: must be finite (got {v})")
    return v


def _count(name: str, value: object, low: int, high: int = MAX_BOUNCES) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name}: expected an integer, got {value!r}")
    if not low <= value <= high:
        raise ValueError(f"{name}: must be in [{low}, {high:,}] (got {value})")
    return int(value)


def _check(restitution: float, gravity: float) -> None:
    restitution, gravity = _number("restitution", restitution), _number("gravity", gravity)
    if not 0.0 < restitution < 1.0:
        raise ValueError(f"restitution: must be in (0, 1) (got {restitution})")
    if not gravity > 0.0:
        raise ValueError(f"gravity: must be > 0 (got {gravity})")


def ground_ball_system(restitution: float = 0.8, gravity: float = 9.81) -> HybridSystem:
    """The ball over fixed ground: state (x, ẋ), one mode, one impact jump.

    Examples
    --------
    >>> sys = ground_ball_system(0.8)
    >>> [g.name for g in sys["flight"].guards]
    ['impact']
    """
    _check(restitution, gravity)
    lam, g = float(restitution), float(gravity)

    def flow(t: float, x: NDArray[np.float64], u: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.array([x[BALL_V], -g])

    def impact(t: float, x: NDArray[np.float64], u: NDArray[np.float64]):
        return "flight", np.array([0.0, -lam * x[BALL_V]])

    flight = Mode(
        "flight",
        flow,
        guards=(Guard("impact", lambda t, x, u: float(x[BALL_H]), impact, direction=-1),),
        flow_set=(lambda t, x, u: float(x[BALL_H]),),
    )
    return HybridSystem.from_modes(flight, name="bouncing ball (fixed ground)", state_names=("x", "xdot"))


@dataclass(frozen=True)
class GroundBallClosedForm:
    """Closed-form impact times, apex heights and the Zeno time of a ball dropped from rest."""

    impact_times: tuple[float, ...]
    apex_heights: tuple[float, ...]
    zeno_time: float


def ground_ball_closed_form(height: float, restitution: float, gravity: float, bounces: int) -> GroundBallClosedForm:
    """Impacts of a ball dropped from rest at ``height``.

    With v₀ = √(2 g h) the first impact is at t₁ = v₀/g; after impact k the rebound speed is
    λᵏ v₀, the flight lasts 2 λᵏ v₀/g and the apex is λ²ᵏ h. The impacts accumulate at
    t∞ = (v₀/g)(1+λ)/(1−λ).

    At most ``bounces`` impacts are listed, and fewer when the flights become shorter than
    the resolution of a float time: the impacts after that share one time (the Zeno time
    to round-off), so the list stops there (a few hundred impacts for λ = 0.95), whatever
    ``bounces`` asks (at most :data:`MAX_BOUNCES`).

    Examples
    --------
    >>> cf = ground_ball_closed_form(0.5, 0.8, 9.81, 3)
    >>> [round(t, 7) for t in cf.impact_times]
    [0.3192754, 0.8301161, 1.2387887]
    >>> round(cf.zeno_time, 6)
    2.873479
    >>> len(ground_ball_closed_form(0.5, 0.8, 9.81, 10**6).impact_times)   # then t stops moving
    160
    """
    _check(restitution, gravity)
    height = _number("height", height)
    if not height > 0.0:
        raise ValueError(f"height: must be > 0 (got {height})")
    bounces = _count("bounces", bounces, 0)
    v0 = math.sqrt(2.0 * gravity * height)
    times, apexes = [], []
    t = v0 / gravity
    for k in range(bounces):
        times.append(t)
        apexes.append(height * restitution ** (2 * (k + 1)))
        t_next = t + 2.0 * v0 * restitution ** (k + 1) / gravity
        if t_next == t:  # the next flight is below the time resolution: the sequence is done
            break
        t = t_next
    zeno = v0 / gravity * (1.0 + restitution) / (1.0 - restitution)
    return GroundBallClosedForm(tuple(times), tuple(apexes), zeno)


def simulate_ground_ball(height: float = 0.5, restitution: float = 0.8, gravity: float = 9.81,
                         bounces: int = 10, t_final: float | None = None,
                         sample_dt: float | None = None) -> HybridSolution:
    """Drop the ball from rest at ``height`` and simulate up to ``bounces`` impacts (the run
    ends earlier at the Zeno point, where the core detects accumulating jumps)."""
    height = _number("height", height)
    if not height > 0.0:
        raise ValueError(f"height: must be > 0 (got {height})")
    bounces = _count("bounces", bounces, 1)
    system = ground_ball_system(restitution, gravity)
    cf = ground_ball_closed_form(height, restitution, gravity, 1)
    horizon = _horizon(t_final) if t_final is not None else cf.zeno_time * 1.5 + 1.0
    if sample_dt is not None and not _number("sample_dt", sample_dt) > 0.0:
        raise ValueError(f"sample_dt: must be > 0 (got {sample_dt})")
    return simulate(system, "flight", [height, 0.0], horizon, max_jumps=bounces, sample_dt=sample_dt)


def _horizon(t_final: object) -> float:
    t = _number("t_final", t_final)
    if not 0.0 < t <= 1e5:
        raise ValueError(f"t_final: must be in (0, 1e5] s (got {t})")
    return t


def palm_ball_system(restitution: float = 0.8, gravity: float = 9.81,
                     settle_speed: float = 1e-9) -> HybridSystem:
    """The ball on a palm driven by its vertical acceleration u (chapter 2's two modes).

    State (h, ḣ, y_p, ẏ_p). In dynamic grasp h = ḣ = 0 and the ball moves with the palm;
    the contact force per unit mass is u + g ≥ 0, the flow set. In free flight
    ḧ = −g − u. Jumps: grasp → flight when u + g crosses zero downwards (identity map);
    flight → flight at h = 0 closing (impact: ḣ⁺ = −λ ḣ⁻), or flight → grasp when the
    rebound is below ``settle_speed`` and the palm pushes (u > −g): the thesis's
    D_f = {x = 0, ẋ = 0, u > −g}.

    Examples
    --------
    >>> sys = palm_ball_system()
    >>> sorted(sys.modes)
    ['dynamic grasp', 'free flight']
    """
    _check(restitution, gravity)
    if _number("settle_speed", settle_speed) < 0.0:
        raise ValueError(f"settle_speed: must be >= 0 (got {settle_speed})")
    lam, g = float(restitution), float(gravity)

    def grasp_flow(t, x, u):
        return np.array([0.0, 0.0, x[BALL_PALM_V], u[BALL_U]])

    def flight_flow(t, x, u):
        return np.array([x[BALL_V], -g - u[BALL_U], x[BALL_PALM_V], u[BALL_U]])

    def release(t, x, u):
        return FLIGHT, np.array(x, dtype=float)

    def impact(t, x, u):
        rebound = -lam * x[BALL_V]
        if abs(rebound) <= settle_speed and u[BALL_U] + g > 0.0:
            # A landing with (almost) no rebound on a palm that pushes: dynamic grasp again
            # (the thesis's D_f = {x = 0, ẋ = 0, u > −g}).
            return GRASP, np.array([0.0, 0.0, x[BALL_PALM_H], x[BALL_PALM_V]])
        return FLIGHT, np.array([0.0, rebound, x[BALL_PALM_H], x[BALL_PALM_V]])

    contact_force = lambda t, x, u: float(u[BALL_U] + g)  # per unit mass, ≥ 0 in grasp
    grasp = Mode(
        GRASP,
        grasp_flow,
        guards=(Guard("release (u < -g)", contact_force, release, direction=-1),),
        flow_set=(contact_force,),
    )
    flight = Mode(
        FLIGHT,
        flight_flow,
        guards=(Guard("impact (h = 0, closing)", lambda t, x, u: float(x[BALL_H]), impact, direction=-1),),
        flow_set=(lambda t, x, u: float(x[BALL_H]),),
    )
    return HybridSystem.from_modes(grasp, flight, priority=Priority.FLOW,
                                   name="bouncing ball on a palm", state_names=("h", "hdot", "y_p", "ydot_p"))


def simulate_palm_ball(u: object, t_final: float, *, height: float = 0.0, restitution: float = 0.8,
                       gravity: float = 9.81, max_jumps: int = 200, settle_speed: float = 1e-9,
                       sample_dt: float | None = None) -> HybridSolution:
    """Simulate the palm–ball system from rest, in grasp when ``height`` is 0."""
    height = _number("height", height)
    if not height >= 0.0:
        raise ValueError(f"height: must be >= 0 (got {height})")
    t_final = _horizon(t_final)
    max_jumps = _count("max_jumps", max_jumps, 0)
    if sample_dt is not None and not _number("sample_dt", sample_dt) > 0.0:
        raise ValueError(f"sample_dt: must be > 0 (got {sample_dt})")
    system = palm_ball_system(restitution, gravity, settle_speed)
    mode0 = GRASP if height == 0.0 else FLIGHT
    return simulate(system, mode0, [height, 0.0, 0.0, 0.0], t_final, u,
                    max_jumps=max_jumps, sample_dt=sample_dt)


def impact_times(solution: HybridSolution) -> list[float]:
    """Times of the impact jumps of a ball solution."""
    return [jp.t for jp in solution.jumps if jp.guard.startswith("impact")]


def apex_heights(solution: HybridSolution, gravity: float) -> list[float]:
    """Apex heights after each impact over fixed ground: h = (ḣ⁺)² / 2g.

    Taken from the post-impact velocities of the jump data rather than from the sampled
    arcs, so they are as precise as the located impacts.

    Examples
    --------
    >>> sol = simulate_ground_ball(0.5, 0.8, 9.81, bounces=2)
    >>> [round(h, 9) for h in apex_heights(sol, 9.81)]
    [0.32, 0.2048]
    """
    post = {int(j): k for k, j in reversed(list(enumerate(solution.j)))}
    return [float(solution.x[post[jp.j + 1], 1]) ** 2 / (2.0 * gravity)
            for jp in solution.jumps if jp.guard.startswith("impact")]
