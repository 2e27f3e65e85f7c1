"""Onset thresholds measured in MuJoCo by bisection, compared with closed-form values and with
bisection on our analytic model's ``active_combinations``.

The scenarios start with the block lying flat on a face (face 0 unless ``face`` is given) and
at rest on a palm at rest (block centred on the palm, x_o = 0), the palm then given a constant
acceleration at t = 0.  The block is its shape (:mod:`nonprehensile.model.shape`, the COM at
B's origin), mass m, inertia I_o.  In the frame of the face resting on the palm (the block
turned to the face's rest angle) the face's corners are A = (a_x, -h) and B = (b_x, -h),
a_x < 0 < b_x, with h the face's rest height: the centroid lies d_A = -a_x to the right of A
and d_B = b_x to the left of B.  These closed forms are the tests' independent reference:
written here, not the model's solve.

a. tip-over:  palm at orientation θ_m (default 0, horizontal) accelerating a along its own
   x-axis, u = (a cos θ_m, a sin θ_m, 0).  In M the block feels m (-g sin θ_m - a, -g cos θ_m)
   at its COM; with a > 0 it is pushed back (-x) relative to the palm, friction at the
   corners points +x, and the net moment about the trailing corner A,
   m [h (a + g sin θ_m) - d_A g cos θ_m], is counterclockwise once positive: corner B lifts,
   the combination goes FF -> FN ("roll counterclockwise about A") at
       a*_A = g (d_A cos θ_m / h - sin θ_m)
   (the horizontal palm's g·d_A/h; the rectangle's g·l_o/w_o).  Mirrored, a < 0 tips it
   clockwise about B (FF -> NF) at a*_B = -g (d_B cos θ_m / h + sin θ_m).  The friction the
   grasp needs there is f/N = d_A/h (d_B/h), so the tip is the first onset only when
   μ > d_A/h: the default block's μ w_o/l_o > 1.
a'. slide on a tilted palm at rest: u = 0, the palm held at θ_m.  The grasp needs
   f/N = tan θ_m, so it slides (to the left, LL, for θ_m > 0) at tan θ_m* = μ, provided
   that is before it tips about A at tan θ_m = d_A/h (μ < d_A/h; N_B ≥ 0 at the onset).
b. tilted-palm slide: palm at orientation θ_m (default -0.3 rad), from rest; it accelerates a
   along its own x-axis while rotating with constant angular acceleration α (default 150 rad/s²),
   i.e. u(t) = (R(θ_m(t)) (a, 0), α), θ_m(t) = θ_m0 + α t²/2.  At t = 0+ (palm and block at rest,
   FF), Newton–Euler in M with s = (0, s_y), s_y = w_m + h, the COM relative to the palm centre
   gives
       f = m (a + g sin θ_m - α s_y),  N = m g cos θ_m,
   and, from N_A + N_B = N and the moment about the COM, I_o α = a_x N_A + b_x N_B + h f,
       N_A = (b_x N + h f - I_o α) / (b_x - a_x),  N_B = (-a_x N - h f + I_o α) / (b_x - a_x)
   (the rectangle's (l_o N ± w_o f ∓ I_o α) / (2 l_o)), so two-point sliding to the left
   (LL, f = +μN) starts at
       a* = μ g cos θ_m - g sin θ_m + α (w_m + h)
   provided N_A, N_B ≥ 0 there (checked; with α = 0 the block would tip first, N_B < 0).
c. toss: horizontal palm, u = (0, a, 0), a < 0.  The block separates (NN) when a < -g; the
   threshold is a* = -g.  Toss-and-land: the palm accelerates at -1.5 g, then decelerates at
   +1.5 g to rest; the block lands (plastic impact) and ends FF.

MuJoCo criteria (documented in docs/validation.md):
* tip: corner B's (A's) gap above the palm exceeds ``lift`` (1e-5 m) within ``horizon`` (0.1 s);
* slide: a corner in contact slips faster than ``slip`` (5e-5 m/s) within ``horizon`` (4 ms;
  30 ms for the palm at rest, whose slide starts from a standstill with the excess
  acceleration g (sin θ_m - μ cos θ_m) only);
* toss: both corners' gaps exceed ``gap`` (1e-6 m) within ``horizon`` (0.05 s).
The bias of each criterion (the excess acceleration needed to reach the criterion within the
horizon) is below 0.2 % of the threshold; see docs/validation.md.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from nonprehensile.model.layout import QD_O, TH_O, Y_O
from nonprehensile.model.shape import ConvexPolygon

from .mujoco_model import (
    _ALONG,
    _NORMAL,
    ClassifyThresholds,
    MujocoResult,
    MujocoSettings,
    PalmBlockSim,
    _rot,
    along_palm_profile,
    as_params,
    flat_rest_z,
    piecewise_constant_profile,
)

__all__ = [
    "ThresholdMeasurement",
    "bisect",
    "face_geometry",
    "analytic_tip_threshold",
    "analytic_slide_tilt",
    "analytic_tilted_slide",
    "analytic_toss_threshold",
    "mujoco_tip_threshold",
    "mujoco_slide_tilt",
    "mujoco_tilted_slide_threshold",
    "mujoco_toss_threshold",
    "mujoco_toss_and_land",
    "landing_summary",
    "toss_and_land_profile",
    "model_params",
    "model_tip_threshold",
    "model_slide_tilt",
    "model_tilted_slide_threshold",
    "model_toss_threshold",
    "model_combination_at",
    "project_to_contacts",
    "measure_tip_over",
    "measure_slide_tilt",
    "measure_tilted_slide",
    "measure_toss",
    "measure_all",
]


# --------------------------------------------------------------------------------------
@dataclass
class ThresholdMeasurement:
    name: str
    mujoco: float
    analytic: float
    model: float | None = None
    combination_below: str = ""  # MuJoCo combination just below the threshold
    combination_above: str = ""  # MuJoCo combination just above the threshold
    model_combination_below: str | None = None
    model_combination_above: str | None = None
    details: dict[str, Any] = field(default_factory=dict)

    @property
    def rel_diff(self) -> float:
        """|MuJoCo − analytic| / |analytic|."""
        return abs(self.mujoco - self.analytic) / abs(self.analytic)

    @property
    def model_rel_diff(self) -> float | None:
        """|ours − analytic| / |analytic| (None without the model)."""
        if self.model is None:
            return None
        return abs(self.model - self.analytic) / abs(self.analytic)

    @property
    def mujoco_vs_model_rel_diff(self) -> float | None:
        if self.model is None:
            return None
        return abs(self.mujoco - self.model) / abs(self.model)

    def as_row(self) -> dict[str, Any]:
        return {
            "quantity": self.name,
            "analytic": self.analytic,
            "ours": self.model,
            "mujoco": self.mujoco,
            "rel_diff_mujoco_analytic": self.rel_diff,
            "rel_diff_mujoco_ours": self.mujoco_vs_model_rel_diff,
            "mujoco_below/above": f"{self.combination_below}/{self.combination_above}",
            "ours_below/above": f"{self.model_combination_below}/{self.model_combination_above}",
        }


def bisect(pred: Callable[[float], bool], lo: float, hi: float, *, tol: float = 1e-4,
           max_iter: int = 60) -> float:
    """Boundary of ``pred`` between lo (pred False) and hi (pred True) to |hi - lo| <= tol.
    lo may be greater than hi (a decreasing threshold)."""
    if pred(lo):
        raise ValueError(f"bisect: predicate already true at the lower bracket {lo}")
    if not pred(hi):
        raise ValueError(f"bisect: predicate false at the upper bracket {hi}")
    for _ in range(max_iter):
        if abs(hi - lo) <= tol:
            break
        mid = 0.5 * (lo + hi)
        if pred(mid):
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


# --------------------------------------------------------------------------------------
# closed-form values
# --------------------------------------------------------------------------------------
def face_geometry(shape: ConvexPolygon, face: int = 0) -> tuple[float, float, float]:
    """``(a_x, b_x, h)``: face ``face``'s corners A = (a_x, -h) and B = (b_x, -h) in the frame
    of the block resting on that face (B turned to the face's rest angle), ``h`` its rest
    height.

    The coordinates along the face are the corners' components along its direction
    ``t = (-n_y, n_x)`` (``n`` the outward normal): face 0 lies along +x, so its ``a_x``,
    ``b_x`` are vertex 0's and vertex 1's ``x``.

    Examples
    --------
    >>> from nonprehensile.model.shape import Rectangle
    >>> face_geometry(Rectangle(0.02, 0.01, 0.1), 1)
    (-0.01, 0.01, 0.02)
    """
    (ax, ay), (bx, by) = shape.face_corners(face)
    nx, ny = shape.normals()[shape.side(face)]
    tx, ty = -ny, nx
    return float(ax * tx + ay * ty), float(bx * tx + by * ty), float(shape.rest_height(face))


def _corner(corner: str) -> str:
    if corner not in ("A", "B"):
        raise ValueError(f"corner: expected 'A' or 'B' (got {corner!r})")
    return corner


def analytic_tip_threshold(params: Any = None, *, face: int = 0, corner: str = "A",
                           theta_m: float = 0.0) -> float:
    """Tip-over onset of a block flat on face ``face``: the palm's acceleration along its own
    x-axis at which it starts to roll about ``corner`` (module doc, a.).

    Parameters
    ----------
    params : SystemParams, nonprehensile.model.Params, mapping, ConvexPolygon or None
        See :func:`~nonprehensile.validation.mujoco_model.as_params`; the block is its shape.
    face : int
        The face resting on the palm.
    corner : {"A", "B"}
        The corner it rolls about: A (counterclockwise, a > 0 on a level palm) or B
        (clockwise, a < 0).
    theta_m : float
        The palm's orientation [rad] (it does not rotate).

    Returns
    -------
    float
        The threshold [m/s^2]: ``g (d_A cos θ_m / h - sin θ_m)`` about A,
        ``-g (d_B cos θ_m / h + sin θ_m)`` about B, ``d_A = -a_x``, ``d_B = b_x``
        (:func:`face_geometry`); on a level palm about A ``g (-a_x) / h`` (the rectangle's
        ``g l_o / w_o``).
    """
    p = as_params(params)
    ax, bx, h = face_geometry(p.shape, face)
    c, s = np.cos(theta_m), np.sin(theta_m)
    if _corner(corner) == "A":
        return float(p.g * (-ax * c) / h - p.g * s)
    return float(-(p.g * (bx * c) / h + p.g * s))


def analytic_slide_tilt(params: Any = None, *, face: int = 0) -> dict[str, float]:
    """The tilt of a palm at rest at which a block flat on face ``face`` starts to slide
    (module doc, a'.): ``θ_m* = atan μ`` (to the left, LL).

    Returns
    -------
    dict
        ``theta_m`` [rad], the contact forces ``N``, ``f`` and the corner normal forces
        ``N_A``, ``N_B`` at onset, and ``valid``: both ≥ 0 (it slides before it tips about A,
        ``μ <= -a_x / h``).
    """
    p = as_params(params)
    shape = p.shape
    ax, bx, h = face_geometry(shape, face)
    theta = float(np.arctan(p.mu))
    N = shape.mass * p.g * np.cos(theta)
    f = shape.mass * p.g * np.sin(theta)  # = μ N, the friction holding it against gravity
    NA = (bx * N + h * f) / (bx - ax)
    NB = (-ax * N - h * f) / (bx - ax)
    return {"theta_m": theta, "N": float(N), "f": float(f), "N_A": float(NA), "N_B": float(NB),
            "valid": bool(NA >= 0 and NB >= 0)}


def analytic_tilted_slide(params: Any = None, theta_m: float = -0.3, alpha: float = 150.0,
                          *, face: int = 0) -> dict[str, float]:
    """Slide onset a* (along-palm acceleration) on a tilted, rotating palm; see module doc.

    Parameters
    ----------
    params : SystemParams, nonprehensile.model.Params, mapping, ConvexPolygon or None
        See :func:`~nonprehensile.validation.mujoco_model.as_params`; the block is its shape.
    theta_m, alpha : float
        The palm's initial orientation [rad] and constant angular acceleration [rad/s^2].
    face : int
        The face resting on the palm (its corners A, B and rest height, :func:`face_geometry`).

    Returns
    -------
    dict
        ``a_star``, the contact forces ``N``, ``f``, the corner normal forces ``N_A``, ``N_B``
        at onset and ``valid`` (both ≥ 0).
    """
    p = as_params(params)
    shape = p.shape
    ax, bx, h = face_geometry(shape, face)
    s_y = p.w_m + h
    N = shape.mass * p.g * np.cos(theta_m)
    a_star = p.mu * p.g * np.cos(theta_m) - p.g * np.sin(theta_m) + alpha * s_y
    f = shape.mass * (a_star + p.g * np.sin(theta_m) - alpha * s_y)  # = μ N
    # N_A + N_B = N and I_o α = a_x N_A + b_x N_B + h f (moments about the COM)
    NA = (bx * N + h * f - shape.inertia * alpha) / (bx - ax)
    NB = (-ax * N - h * f + shape.inertia * alpha) / (bx - ax)
    return {"a_star": float(a_star), "N": float(N), "f": float(f), "N_A": float(NA),
            "N_B": float(NB), "valid": bool(NA >= 0 and NB >= 0)}


def analytic_toss_threshold(params: Any = None) -> float:
    return -as_params(params).g


# --------------------------------------------------------------------------------------
# MuJoCo bisections
# --------------------------------------------------------------------------------------
def _sim(params, settings, thresholds) -> PalmBlockSim:
    return PalmBlockSim(params, settings, thresholds)


def _along(theta_m: float, a: float) -> list[float]:
    """The input of a palm at orientation ``theta_m`` accelerating ``a`` along its own x-axis
    without turning (``[a, 0, 0]`` on a level palm)."""
    ux, uy = _rot(theta_m) @ np.array([a, 0.0])
    return [float(ux), float(uy), 0.0]


def _tip_bracket(p, corner: str, theta_m: float) -> tuple[float, float]:
    # from the acceleration that cancels gravity along the palm (the block surely rests there;
    # 0 on a level palm) to where the grasp would need twice the friction μ
    lo = -p.g * np.sin(theta_m) + 0.0
    reach = 2.0 * p.mu * p.g * np.cos(theta_m)
    return float(lo), float(lo + reach if corner == "A" else lo - reach)


def _tip_run(sim: PalmBlockSim, a: float, horizon: float, lift: float, *, face: int = 0,
             theta_m: float = 0.0) -> tuple[bool, MujocoResult]:
    z0 = flat_rest_z(sim.params, theta_m=theta_m, face=face)
    lifted = {"v": False}

    def stop(t, z, corners):
        if max(corners["A"]["gap"], corners["B"]["gap"]) > lift:
            lifted["v"] = True
            return True
        return False

    r = sim.run(z0, _along(theta_m, a), horizon, sample_dt=5e-4, settle=0.005, stop=stop, face=face)
    return lifted["v"], r


def mujoco_tip_threshold(params: Any = None, settings: MujocoSettings | None = None, *,
                         face: int = 0, corner: str = "A", theta_m: float = 0.0,
                         horizon: float = 0.1, lift: float = 1e-5, bracket: Sequence[float] | None = None,
                         tol: float = 2e-4, thresholds: ClassifyThresholds | None = None,
                         ) -> ThresholdMeasurement:
    """The tip-over onset in MuJoCo: the block flat on ``face`` of a palm at ``theta_m``
    accelerating along its own x-axis, bisected on "a corner of the face lifts by ``lift``
    within ``horizon``" (module doc, a.).  ``bracket`` (default from the acceleration that
    cancels gravity along the palm to twice the friction μ, the sign of ``corner``: + for A,
    - for B) must hold the onset; ``tol`` is its final width [m/s^2]."""
    _corner(corner)
    sim = _sim(params, settings, thresholds)
    p = sim.params
    lo, hi = bracket if bracket is not None else _tip_bracket(p, corner, theta_m)
    a_star = bisect(lambda a: _tip_run(sim, a, horizon, lift, face=face, theta_m=theta_m)[0], lo, hi,
                    tol=tol)
    rest = lo if bracket is not None else _tip_bracket(p, corner, theta_m)[0]
    _, r_lo = _tip_run(sim, rest + (a_star - rest) * 0.98, horizon, lift, face=face, theta_m=theta_m)
    _, r_hi = _tip_run(sim, rest + (a_star - rest) * 1.02, horizon, lift, face=face, theta_m=theta_m)
    lifted_corner = "B" if r_hi.corners["B"].gap[-1] > r_hi.corners["A"].gap[-1] else "A"
    theta_rest = p.shape.rest_angle(face)
    return ThresholdMeasurement(
        name=f"tip-over onset ẍ_m [m/s²] (face {face}, about {corner}, θ_m={theta_m})"
        if (face, corner, theta_m) != (0, "A", 0.0) else "tip-over onset ẍ_m [m/s²]",
        mujoco=a_star, analytic=analytic_tip_threshold(p, face=face, corner=corner, theta_m=theta_m),
        combination_below=r_lo.final_combination, combination_above=r_hi.final_combination,
        details={"lifted_corner": lifted_corner,
                 "theta_o_sign_above": float(np.sign(r_hi.q_o[-1, 2] - theta_rest)),
                 "faces_above": sorted(set(r_hi.faces.tolist())),
                 "horizon": horizon, "lift": lift, "face": face, "corner": corner, "theta_m": theta_m,
                 "tracking_error": r_hi.tracking_error},
    )


def _slide_run(sim, a, theta_m, alpha, horizon, slip, face=0):
    z0 = flat_rest_z(sim.params, theta_m=theta_m, face=face)
    slid = {"v": False}
    n_min = sim.thresholds.normal_force_rel * sim.params.m * sim.params.g

    def stop(t, z, corners):
        for c in corners.values():
            if c["normal_mean"] > n_min and abs(c["slip"]) > slip:
                slid["v"] = True
                return True
        return False

    r = sim.run(z0, along_palm_profile(theta_m, a, alpha), horizon, sample_dt=2e-4,
                settle=0.005, stop=stop, face=face)
    return slid["v"], r


def mujoco_slide_tilt(params: Any = None, settings: MujocoSettings | None = None, *,
                      face: int = 0, horizon: float = 0.03, slip: float = 5e-5,
                      bracket: Sequence[float] | None = None, tol: float = 1e-4,
                      thresholds: ClassifyThresholds | None = None) -> ThresholdMeasurement:
    """The tilt of a palm at rest at which the block flat on ``face`` starts to slide, in
    MuJoCo (module doc, a'.): bisected on "a corner in contact slips faster than ``slip``
    within ``horizon``" (after the usual 5 ms settling at the tilt).  ``bracket`` (default
    ``(0, min(2 atan μ, 1.4))`` rad) must hold the onset; ``tol`` its final width [rad]."""
    sim = _sim(params, settings, thresholds)
    p = sim.params
    lo, hi = bracket if bracket is not None else (0.0, min(2.0 * float(np.arctan(p.mu)), 1.4))
    theta = bisect(lambda th: _slide_run(sim, 0.0, th, 0.0, horizon, slip, face)[0], lo, hi, tol=tol)
    # the dominant combination over 30 ms (2 ms force windows, as the tilted slide's) a little
    # below the onset (tan θ_m 3 % under) and above it: tan θ_m + 0.03, whose excess
    # acceleration along the palm, about 0.03 g cos θ_m, reaches the classification's 1 mm/s
    # slip within ~10 ms (3 % above a small tilt would take longer than the run)
    tan = float(np.tan(theta))
    runs = [sim.run(flat_rest_z(p, theta_m=float(tilt), face=face), [0.0, 0.0, 0.0], 0.03,
                    sample_dt=2e-3, settle=0.005, face=face)
            for tilt in (np.arctan(0.97 * tan), np.arctan(tan + 0.03))]
    (below, share_lo), (above, share_hi) = (r.dominant_combination() for r in runs)
    ana = analytic_slide_tilt(p, face=face)
    r_hi = runs[1]
    return ThresholdMeasurement(
        name=f"slide onset tilt θ_m [rad] (face {face}, palm at rest)",
        mujoco=theta, analytic=ana["theta_m"],
        combination_below=below, combination_above=above,
        details={"analytic": ana, "horizon": horizon, "slip": slip, "face": face,
                 "share_below": share_lo, "share_above": share_hi,
                 "tan_mujoco": float(np.tan(theta)),
                 "mujoco_N_A_above": float(r_hi.corners["A"].normal_force_mean[1]),
                 "mujoco_N_B_above": float(r_hi.corners["B"].normal_force_mean[1])},
    )


def mujoco_tilted_slide_threshold(params: Any = None, settings: MujocoSettings | None = None, *,
                                  theta_m: float = -0.3, alpha: float = 150.0,
                                  horizon: float = 0.004, slip: float = 5e-5,
                                  bracket: Sequence[float] = (8.0, 16.0), tol: float = 5e-4,
                                  thresholds: ClassifyThresholds | None = None, face: int = 0,
                                  ) -> ThresholdMeasurement:
    sim = _sim(params, settings, thresholds)
    p = sim.params
    ana = analytic_tilted_slide(p, theta_m, alpha, face=face)
    a_star = bisect(lambda a: _slide_run(sim, a, theta_m, alpha, horizon, slip, face)[0],
                    bracket[0], bracket[1], tol=tol)
    # classification a little below / above the onset over 10 ms, with 2 ms force windows
    # (the dominant combination: MuJoCo's sliding contacts micro-bounce, see docs/validation.md)
    z0 = flat_rest_z(p, theta_m=theta_m, face=face)
    r_lo = sim.run(z0, along_palm_profile(theta_m, 0.97 * a_star, alpha), 0.01, sample_dt=2e-3,
                   settle=0.005, face=face)
    r_hi = sim.run(z0, along_palm_profile(theta_m, 1.03 * a_star, alpha), 0.01, sample_dt=2e-3,
                   settle=0.005, face=face)
    below, share_lo = r_lo.dominant_combination()
    above, share_hi = r_hi.dominant_combination()
    return ThresholdMeasurement(
        name=f"slide onset along-palm accel [m/s²] (θ_m={theta_m}, θ̈_m={alpha})",
        mujoco=a_star, analytic=ana["a_star"],
        combination_below=below, combination_above=above,
        details={"analytic": ana, "horizon": horizon, "slip": slip,
                 "share_below": share_lo, "share_above": share_hi,
                 "combinations_above": list(r_hi.combination),
                 "mujoco_N_A_above": float(r_hi.corners["A"].normal_force_mean[1]),
                 "mujoco_N_B_above": float(r_hi.corners["B"].normal_force_mean[1]),
                 "tracking_error": r_hi.tracking_error},
    )


def _toss_run(sim, a, horizon, gap):
    z0 = flat_rest_z(sim.params)
    sep = {"v": False}

    def stop(t, z, corners):
        if min(corners["A"]["gap"], corners["B"]["gap"]) > gap:
            sep["v"] = True
            return True
        return False

    r = sim.run(z0, [0.0, a, 0.0], horizon, sample_dt=5e-4, settle=0.005, stop=stop)
    return sep["v"], r


def mujoco_toss_threshold(params: Any = None, settings: MujocoSettings | None = None, *,
                          horizon: float = 0.05, gap: float = 1e-6, bracket: Sequence[float] | None = None,
                          tol: float = 2e-4, thresholds: ClassifyThresholds | None = None,
                          ) -> ThresholdMeasurement:
    sim = _sim(params, settings, thresholds)
    p = sim.params
    lo, hi = bracket if bracket is not None else (0.0, -2.0 * p.g)
    a_star = bisect(lambda a: _toss_run(sim, a, horizon, gap)[0], lo, hi, tol=tol)
    _, r_lo = _toss_run(sim, a_star * 0.98, horizon, gap)
    _, r_hi = _toss_run(sim, a_star * 1.02, horizon, gap)
    return ThresholdMeasurement(
        name="separation onset ÿ_m [m/s²]", mujoco=a_star, analytic=analytic_toss_threshold(p),
        combination_below=r_lo.final_combination, combination_above=r_hi.final_combination,
        details={"horizon": horizon, "gap": gap, "tracking_error": r_hi.tracking_error},
    )


def toss_and_land_profile(params: Any = None, factor: float = 1.5, t_down: float = 0.04):
    """Palm: ÿ_m = -factor·g for t_down, then +factor·g for t_down (back to rest), then 0."""
    p = as_params(params)
    a = factor * p.g
    return piecewise_constant_profile([0.0, t_down, 2 * t_down],
                                      [[0.0, -a, 0.0], [0.0, a, 0.0], [0.0, 0.0, 0.0]])


def mujoco_toss_and_land(params: Any = None, settings: MujocoSettings | None = None, *,
                         factor: float = 1.5, t_down: float = 0.04, t_final: float = 0.25,
                         thresholds: ClassifyThresholds | None = None) -> MujocoResult:
    sim = _sim(params, settings, thresholds)
    return sim.run(flat_rest_z(sim.params), toss_and_land_profile(sim.params, factor, t_down),
                   t_final, sample_dt=5e-4, settle=0.005)


def landing_summary(result: MujocoResult) -> dict[str, Any]:
    """Separation / landing times and the final combination of a toss-and-land run."""
    combos = result.combination
    t_sep = next((result.t[i] for i, c in enumerate(combos) if c == "NN"), None)
    t_land = None
    if t_sep is not None:
        i0 = int(np.argmin(np.abs(result.t - t_sep)))
        t_land = next((result.t[i] for i in range(i0, len(combos)) if combos[i] != "NN"), None)
    return {"t_separation": t_sep, "t_landing": t_land, "final_combination": combos[-1],
            "final_relative_speed": float(np.linalg.norm(result.qd_o[-1])),
            "combinations": sorted(set(combos))}


# --------------------------------------------------------------------------------------
# our model (nonprehensile.model), imported lazily
# --------------------------------------------------------------------------------------
def _model():
    import nonprehensile.model as model  # noqa: PLC0415 - optional at import time

    for name in ("Params", "active_combinations"):
        if not hasattr(model, name):
            raise ImportError(f"nonprehensile.model has no {name} yet")
    return model


def model_params(params: Any = None):
    """Our model's Params from any duck-typed params object: its palm, friction and gravity,
    and its shape (``Params.with_shape``; an ``InputError`` for a shape ``Params`` cannot hold
    yet, see docs/architecture.md, "To add a new shape")."""
    model = _model()
    if isinstance(params, model.Params):
        return params
    p = as_params(params)
    return model.Params(m=p.shape.mass, mu=p.mu, g=p.g, l_m=p.l_m, w_m=p.w_m).with_shape(p.shape)


def _combos(P, z, u, face=None) -> list[str]:
    return list(_model().active_combinations(P, np.asarray(z, float), np.asarray(u, float), face))


def _ff_margin(P, z, u, name: str, face) -> float:
    """The grasp's (FF's) margin ``name`` (``N_A``, ``N_B``, ``cone``) at (z, u), from the
    model's compiled contact solve (its value, without the consistency tolerance)."""
    sol = _model().contact_dynamics(P, np.asarray(z, float), np.asarray(u, float), "FF", face)
    return float(sol.margins[name])


def _model_edges(P, z_of, u_of, lo, hi, tol, onset: str, margin: str, face) -> dict[str, Any]:
    """The three edges of the grasp's end between ``lo`` (FF alone) and ``hi``, as functions
    ``z_of(x)``, ``u_of(x)`` of the bisected variable: ``threshold`` where FF stops being
    consistent, ``onset`` where the combination ``onset`` becomes consistent, ``root`` where the
    FF margin ``margin`` crosses 0.  The model's consistency tests hold within
    ``REL_TOL``·scale (:mod:`nonprehensile.model.constants`), so the first two straddle the
    third by about 1e-9 of the accelerations in play: the root is the model's exact onset."""
    return {
        "threshold": bisect(lambda x: "FF" not in _combos(P, z_of(x), u_of(x), face), lo, hi, tol=tol),
        "onset": bisect(lambda x: onset in _combos(P, z_of(x), u_of(x), face), lo, hi, tol=tol),
        "root": bisect(lambda x: _ff_margin(P, z_of(x), u_of(x), margin, face) < 0.0, lo, hi, tol=tol),
        "combination": onset,
    }


def model_tip_threshold(params: Any = None, *, face: int = 0, corner: str = "A",
                        theta_m: float = 0.0, bracket: Sequence[float] | None = None,
                        tol: float = 1e-6) -> dict[str, Any]:
    """The tip-over onset in our model (the palm as in :func:`mujoco_tip_threshold`), by
    bisection on ``active_combinations`` at the rest state (:func:`_model_edges`: ``threshold``
    FF's end, ``onset`` the roll's (FN about A, NF about B) start, ``root`` the lifting
    corner's FF normal force's zero); ``below``, ``above`` the combinations 2 % either side."""
    _corner(corner)
    P = model_params(params)
    p = as_params(params)
    z0 = flat_rest_z(p, theta_m=theta_m, face=face)
    lo, hi = bracket if bracket is not None else _tip_bracket(p, corner, theta_m)
    out = _model_edges(P, lambda a: z0, lambda a: _along(theta_m, a), lo, hi, tol,
                       "FN" if corner == "A" else "NF", "N_B" if corner == "A" else "N_A", face)
    a = out["threshold"]
    out["below"] = _combos(P, z0, _along(theta_m, lo + (a - lo) * 0.98), face)
    out["above"] = _combos(P, z0, _along(theta_m, lo + (a - lo) * 1.02), face)
    return out


def model_slide_tilt(params: Any = None, *, face: int = 0, bracket: Sequence[float] | None = None,
                     tol: float = 1e-6) -> dict[str, Any]:
    """The slide onset tilt of a palm at rest in our model (as :func:`mujoco_slide_tilt`), by
    bisection on ``active_combinations`` at the rest state on the tilted palm
    (:func:`_model_edges`: ``onset`` LL's start, ``root`` the FF cone margin's zero)."""
    P = model_params(params)
    p = as_params(params)
    lo, hi = bracket if bracket is not None else (0.0, min(2.0 * float(np.arctan(p.mu)), 1.4))
    zero = [0.0, 0.0, 0.0]

    def z_of(th):
        return flat_rest_z(p, theta_m=th, face=face)

    out = _model_edges(P, z_of, lambda th: zero, lo, hi, tol, "LL", "cone", face)
    th = out["threshold"]
    out["below"] = _combos(P, z_of(0.98 * th), zero, face)
    out["above"] = _combos(P, z_of(1.02 * th), zero, face)
    return out


def model_tilted_slide_threshold(params: Any = None, theta_m: float = -0.3, alpha: float = 150.0,
                                 *, bracket: Sequence[float] = (8.0, 16.0), tol: float = 1e-6,
                                 face: int = 0) -> dict[str, Any]:
    P = model_params(params)
    p = as_params(params)
    z0 = flat_rest_z(p, theta_m=theta_m, face=face)

    def u(a):
        return along_palm_profile(theta_m, a, alpha)(0.0)

    a = bisect(lambda a: "FF" not in _combos(P, z0, u(a), face), bracket[0], bracket[1], tol=tol)
    return {"threshold": a, "below": _combos(P, z0, u(0.98 * a), face),
            "above": _combos(P, z0, u(1.02 * a), face)}


def model_toss_threshold(params: Any = None, *, tol: float = 1e-6) -> dict[str, Any]:
    P = model_params(params)
    p = as_params(params)
    z0 = flat_rest_z(p)
    a = bisect(lambda a: "FF" not in _combos(P, z0, [0, a, 0]), 0.0, -2 * p.g, tol=tol)
    return {"threshold": a, "below": _combos(P, z0, [0, 0.98 * a, 0]),
            "above": _combos(P, z0, [0, 1.02 * a, 0])}


def project_to_contacts(z: Sequence[float], combination: str, params: Any = None) -> np.ndarray:
    """Project a MuJoCo state onto our model's contact manifold for ``combination``.

    MuJoCo's corners are small spheres in soft contact (nm penetration, µm/s micro-velocities,
    rolling on the sphere when tilting).  Our model needs the contacting sharp corners exactly
    on the palm: for every corner in contact (F, L, R) the gap and the normal relative velocity
    are set to zero, and for fixed corners the tangential relative velocity too, by the
    least-squares (minimum-norm) correction of (y_o, θ_o) and (ẋ_o, ẏ_o, θ̇_o).  The palm state
    is not touched.  Corners: face 0's A and B (``shape.face_corners(0)``) in the block frame.
    """
    from nonprehensile.model.geometry import corner_gaps, corner_offsets_palm, corner_velocities_palm

    P = model_params(params)
    z = np.array(z, dtype=float)
    # the model's own corner kinematics (the compiled kernels), on face 0: A and B are face
    # 0's corners in the block frame whatever the tilt
    rho, gaps, vel = corner_offsets_palm(P, z, 0), corner_gaps(P, z, 0), corner_velocities_palm(P, z, 0)
    pos_rows, pos_rhs, vel_rows, vel_rhs = [], [], [], []
    for i, lab in enumerate(combination):
        if lab == "N":
            continue
        # J rho = (-rho_y, rho_x): the corner's velocity per unit θ̇_o
        jx, jy = -rho[i, _NORMAL], rho[i, _ALONG]
        pos_rows.append([1.0, jy])  # d gap / d(y_o, θ_o)
        pos_rhs.append(-gaps[i])
        vel_rows.append([0.0, 1.0, jy])  # d normal velocity / d(ẋ_o, ẏ_o, θ̇_o)
        vel_rhs.append(-vel[i, _NORMAL])
        if lab == "F":
            vel_rows.append([1.0, 0.0, jx])  # d slip velocity / d(ẋ_o, ẏ_o, θ̇_o)
            vel_rhs.append(-vel[i, _ALONG])
    if pos_rows:
        dy, dth = np.linalg.lstsq(np.array(pos_rows), np.array(pos_rhs), rcond=None)[0]
        z[Y_O] += dy
        z[TH_O] += dth
        z[QD_O] += np.linalg.lstsq(np.array(vel_rows), np.array(vel_rhs), rcond=None)[0]
    return z


def model_combination_at(result: MujocoResult, index: int, params: Any = None) -> list[str]:
    """Our model's active combinations at MuJoCo's state (sample ``index``), after
    :func:`project_to_contacts` with MuJoCo's own classification of that sample."""
    P = model_params(params)
    z = project_to_contacts(result.z[index], result.combination[index], params)
    return _combos(P, z, result.u[index])


# --------------------------------------------------------------------------------------
# combined measurements
# --------------------------------------------------------------------------------------
def _attach_model(meas: ThresholdMeasurement, fn, *args, with_model: bool, **kw) -> None:
    if not with_model:
        return
    try:
        res = fn(*args, **kw)
    except ImportError as exc:  # our model is not there (yet)
        meas.details["model_error"] = str(exc)
        return
    meas.model = res["threshold"]
    meas.model_combination_below = "/".join(res["below"])
    meas.model_combination_above = "/".join(res["above"])
    for key in ("onset", "root"):
        if key in res:
            meas.details[f"model_{key}"] = res[key]


def measure_tip_over(params: Any = None, settings: MujocoSettings | None = None, *,
                     face: int = 0, corner: str = "A", theta_m: float = 0.0,
                     with_model: bool = True, **kw) -> ThresholdMeasurement:
    m = mujoco_tip_threshold(params, settings, face=face, corner=corner, theta_m=theta_m, **kw)
    _attach_model(m, model_tip_threshold, params, with_model=with_model, face=face, corner=corner,
                  theta_m=theta_m)
    return m


def measure_slide_tilt(params: Any = None, settings: MujocoSettings | None = None, *,
                       face: int = 0, with_model: bool = True, **kw) -> ThresholdMeasurement:
    m = mujoco_slide_tilt(params, settings, face=face, **kw)
    _attach_model(m, model_slide_tilt, params, with_model=with_model, face=face)
    return m


def measure_tilted_slide(params: Any = None, settings: MujocoSettings | None = None, *,
                         theta_m: float = -0.3, alpha: float = 150.0, face: int = 0,
                         with_model: bool = True, **kw) -> ThresholdMeasurement:
    m = mujoco_tilted_slide_threshold(params, settings, theta_m=theta_m, alpha=alpha, face=face, **kw)
    _attach_model(m, model_tilted_slide_threshold, params, theta_m, alpha, with_model=with_model,
                  face=face)
    return m


def measure_toss(params: Any = None, settings: MujocoSettings | None = None, *,
                 with_model: bool = True, **kw) -> ThresholdMeasurement:
    m = mujoco_toss_threshold(params, settings, **kw)
    _attach_model(m, model_toss_threshold, params, with_model=with_model)
    return m


def measure_all(params: Any = None, settings: MujocoSettings | None = None, *,
                with_model: bool = True) -> list[ThresholdMeasurement]:
    return [measure_tip_over(params, settings, with_model=with_model),
            measure_tilted_slide(params, settings, with_model=with_model),
            measure_toss(params, settings, with_model=with_model)]
