"""A model-based estimator of a slide: the block's place and speed along the palm and μ.

In a slide (LL, RR) both bottom corners are on the palm, so the block's height and angle on
the palm are the contact's; what is left to estimate is its place along the palm ``x_o``,
its speed ``ẋ_o`` and — the one parameter a slide's dynamics depends on that the world may
get wrong (the mass cancels: gravity, the inertial forces and the friction all scale with
it) — the friction coefficient ``μ``.  :class:`SlideEKF` is an extended Kalman filter on
``s = (x_o, ẋ_o, μ)``:

* **prediction**: the model's own slide dynamics
  (:func:`~nonprehensile.model.dynamics.state_derivative` of the combination at the
  estimated μ, the one physics source) under the input the controller applied, integrated
  with one classical Runge–Kutta step per control period (the palm's part of the state is the
  encoders', exact); the covariance through the model's linearisation (central differences
  in ``x_o`` and ``ẋ_o``, a forward difference in μ) and a white process noise on ``ẍ_o``
  (what the model does not capture) and a slow random walk on μ;
* **correction**: each camera frame's block position, taken to the palm frame with the
  palm's exact pose at the frame's time, measures ``x_o`` with the camera's σ;
* **late frames**: a frame taken ``latency`` periods ago corrects the estimate stored for
  the time it was taken, and the stored inputs are replayed from there to the present (so
  a late frame never corrects the present with the past's innovation).

The velocity is then the model's prediction under the known input, corrected by position
frames, not differentiated camera noise.

Examples
--------
A flat block sliding on a palm at rest is decelerated by friction; a noise-free camera that
shows it decelerating more slowly than the nominal μ predicts pulls μ down.

>>> import numpy as np
>>> from nonprehensile.model.params import Params
>>> from nonprehensile.model.state import flat_rest_state
>>> from nonprehensile.model.layout import XD_O
>>> p = Params(); z = flat_rest_state(p); z[XD_O] = -0.2
>>> ekf = SlideEKF(p, "LL", 0, z, sigma_position_m=1e-3)
>>> ekf.mu == p.mu, ekf.covariance.shape
(True, (3, 3))
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nonprehensile.model.dynamics import state_derivative
from nonprehensile.model.layout import STATE_DIM, XD_O, X_O
from nonprehensile.model.params import Params

__all__ = ["SlideEKF", "SLIDE_ESTIMATED", "DEFAULT_MU_SIGMA_REL", "DEFAULT_SLIDE_ACCEL_NOISE"]

#: the combinations :class:`SlideEKF` has a model of
SLIDE_ESTIMATED = ("LL", "RR")
#: prior 1σ of μ relative to the nominal: a friction coefficient known to about 10 %
DEFAULT_MU_SIGMA_REL = 0.1
#: white acceleration noise on ẍ_o (m/s² over a 4 ms camera period): what the model misses
#: between frames (its integration, an unmodelled shape error), small beside the camera's 1 mm
DEFAULT_SLIDE_ACCEL_NOISE = 0.1


def _finite(name: str, v: object, positive: bool = True) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0 or (positive and v == 0):
        raise ValueError(f"{name}: must be a {'positive' if positive else 'non-negative'} finite number (got {v!r})")
    return float(v)


class SlideEKF:
    """Extended Kalman filter on ``(x_o, ẋ_o, μ)`` during one slide (mutable: the executor's own).

    Parameters
    ----------
    params : Params
        The nominal model (its μ is the prior mean).
    combination : {"LL", "RR"}
    face : int
        The face the block lies on (0..3).
    z0 : (12,)
        The state at the slide's start (its x_o, ẋ_o the prior mean; its height and angle on the
        palm are kept).
    sigma_position_m : float
        The camera's position noise (1σ, m): the measurement noise of x_o.
    sigma_x0, sigma_v0 : float
        Prior 1σ of x_o (m) and ẋ_o (m/s) at the start.
    sigma_mu_rel : float
        Prior 1σ of μ relative to the nominal.
    sigma_accel : float
        White process noise on ẍ_o, in m/s² over ``accel_period_s`` (density σ² · period).
    mu_walk_rel : float
        Random walk of μ, relative, per √s (μ of a surface may drift; tiny by default).
    accel_period_s : float
        The period ``sigma_accel`` refers to (the camera's, 4 ms).
    history : int
        How many control periods are kept for late frames.
    """

    def __init__(self, params: Params, combination: str, face: int, z0: ArrayLike, *, sigma_position_m: float,
                 sigma_x0: float = 5e-4, sigma_v0: float = 5e-3, sigma_mu_rel: float = DEFAULT_MU_SIGMA_REL,
                 sigma_accel: float = DEFAULT_SLIDE_ACCEL_NOISE, mu_walk_rel: float = 0.01,
                 accel_period_s: float = 0.004, history: int = 64) -> None:
        if not isinstance(params, Params):
            raise ValueError(f"params: expected a Params, got {type(params).__name__}")
        if combination not in SLIDE_ESTIMATED:
            raise ValueError(f"combination: a slide's filter knows {', '.join(SLIDE_ESTIMATED)} only (got {combination!r})")
        if face not in (0, 1, 2, 3):
            raise ValueError(f"face: must be 0..3 (got {face!r})")
        z = np.array(z0, dtype=float)
        if z.shape != (STATE_DIM,) or not np.all(np.isfinite(z)):
            raise ValueError(f"z0: expected {STATE_DIM} finite numbers, got shape {z.shape}")
        self.r = max(_finite("sigma_position_m", sigma_position_m, positive=False), 1e-7) ** 2
        sx, sv = _finite("sigma_x0", sigma_x0), _finite("sigma_v0", sigma_v0)
        smu = _finite("sigma_mu_rel", sigma_mu_rel) * params.mu
        self.q_accel = _finite("sigma_accel", sigma_accel) ** 2 * _finite("accel_period_s", accel_period_s)
        self.q_mu = (_finite("mu_walk_rel", mu_walk_rel, positive=False) * params.mu) ** 2
        if isinstance(history, bool) or not isinstance(history, int) or history < 1:
            raise ValueError(f"history: must be an integer >= 1 (got {history!r})")
        self.params = params
        self.combination = combination
        self.face = int(face)
        self.z = z
        self.mu = float(params.mu)
        self.P = np.diag([sx * sx, sv * sv, smu * smu])
        self._history = int(history)
        # (t, z, P, u, dt) at the start of each control period, before its prediction
        self._past: list[tuple[float, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], float]] = []
        self._models: dict[float, tuple[Params, Params]] = {}
        self.t = math.nan

    # ------------------------------------------------------------------ the model
    def _params(self, mu: float) -> tuple[Params, Params]:
        """The model at μ and at μ + δ (for the μ sensitivity), cached per μ."""
        got = self._models.get(mu)
        if got is None:
            d = self.params.model_dump()
            got = (Params(**{**d, "mu": mu}), Params(**{**d, "mu": mu + 1e-4 * self.params.mu}))
            if len(self._models) > 8:
                self._models.clear()
            self._models[mu] = got
        return got

    def _rate(self, p: Params, z: NDArray[np.float64], u: NDArray[np.float64]) -> NDArray[np.float64]:
        zd = state_derivative(p, z, u, self.combination, self.face)
        if not np.all(np.isfinite(zd)):
            # a singular contact system: coast (the estimate's last speed, the palm's motion)
            zd = np.nan_to_num(zd, nan=0.0)
        return zd

    def _step(self, z: NDArray[np.float64], P: NDArray[np.float64], mu: float, u: NDArray[np.float64],
              dt: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(x_o, ẋ_o) of z and P advanced over dt (z's other slots untouched)."""
        p, p_mu = self._params(mu)
        # the mean: one Runge-Kutta step of the full state (the palm's double integrator exactly)
        k1 = self._rate(p, z, u)
        k2 = self._rate(p, z + 0.5 * dt * k1, u)
        k3 = self._rate(p, z + 0.5 * dt * k2, u)
        k4 = self._rate(p, z + dt * k3, u)
        zn = z + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        # the covariance: the model's sensitivities of ẍ_o to x_o, ẋ_o (central) and μ (forward)
        a = np.empty(3)
        for i, (slot, h) in enumerate(((X_O, 1e-5), (XD_O, 1e-4))):
            zp, zm = z.copy(), z.copy()
            zp[slot] += h
            zm[slot] -= h
            a[i] = (self._rate(p, zp, u)[XD_O] - self._rate(p, zm, u)[XD_O]) / (2 * h)
        a[2] = (self._rate(p_mu, z, u)[XD_O] - k1[XD_O]) / (p_mu.mu - p.mu)
        # x' = x + dt v + dt²/2 ẍ, v' = v + dt ẍ, μ' = μ with ẍ linear in (x, v, μ)
        F = np.eye(3)
        F[0, 1] = dt
        F[0, :] += 0.5 * dt * dt * a
        F[1, :] += dt * a
        q = self.q_accel
        Qd = np.array([[q * dt ** 3 / 3, q * dt * dt / 2, 0.0], [q * dt * dt / 2, q * dt, 0.0], [0.0, 0.0, self.q_mu * dt]])
        Pn = F @ P @ F.T + Qd
        out = z.copy()
        out[X_O], out[XD_O] = zn[X_O], zn[XD_O]
        return out, 0.5 * (Pn + Pn.T)

    # ------------------------------------------------------------------ the filter
    def predict(self, t: float, z_now: ArrayLike, u: ArrayLike, dt: float) -> NDArray[np.float64]:
        """Advance from ``t`` over ``dt`` under the applied ``u``; ``z_now`` is the state at ``t``
        with the palm's part from the encoders.  Returns the predicted state (the palm's part
        as at ``t``: the encoders overwrite it)."""
        z = np.array(z_now, dtype=float)
        z[X_O], z[XD_O] = self.z[X_O], self.z[XD_O]
        uu = np.array(u, dtype=float)
        self._past.append((float(t), z.copy(), self.P.copy(), uu, float(dt)))
        if len(self._past) > self._history:
            del self._past[0]
        zn, self.P = self._step(z, self.P, self.mu, uu, float(dt))
        self.z[X_O], self.z[XD_O] = zn[X_O], zn[XD_O]
        self.t = float(t) + float(dt)
        return self.z.copy()

    def _update(self, z: NDArray[np.float64], P: NDArray[np.float64], mu: float,
                x_seen: float) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
        Hx = P[:, 0]
        S = P[0, 0] + self.r
        K = Hx / S
        innov = x_seen - z[X_O]
        s = np.array([z[X_O], z[XD_O], mu]) + K * innov
        # Joseph form: the covariance stays symmetric and positive with a small measurement noise
        IKH = np.eye(3)
        IKH[:, 0] -= K
        Pn = IKH @ P @ IKH.T + self.r * np.outer(K, K)
        out = z.copy()
        out[X_O], out[XD_O] = s[0], s[1]
        # μ stays physical (a negative coefficient has no cone)
        return out, 0.5 * (Pn + Pn.T), float(max(s[2], 1e-3))

    def correct(self, t_taken: float, x_seen: float) -> None:
        """Fold in a frame taken at ``t_taken`` that saw the block at ``x_seen`` along the palm."""
        j = None
        for i in range(len(self._past) - 1, -1, -1):
            if abs(self._past[i][0] - t_taken) <= 1e-9:
                j = i
                break
        if j is None:
            # a frame of the present (no latency) or older than the records: correct the present
            self.z, self.P, self.mu = self._update(self.z, self.P, self.mu, float(x_seen))
            return
        t0, z, P, _, _ = self._past[j]
        z, P, mu = self._update(z, P, self.mu, float(x_seen))
        self.mu = mu
        for i in range(j, len(self._past)):
            ti, zi, _, ui, dti = self._past[i]
            zi = zi.copy()
            zi[X_O], zi[XD_O] = z[X_O], z[XD_O]
            self._past[i] = (ti, zi, P.copy(), ui, dti)  # the corrected past, for frames still to come
            z, P = self._step(zi, P, mu, ui, dti)
        self.z[X_O], self.z[XD_O] = z[X_O], z[XD_O]
        self.P = P

    @property
    def state(self) -> NDArray[np.float64]:
        """``(x_o, ẋ_o, μ)`` now."""
        return np.array([self.z[X_O], self.z[XD_O], self.mu])

    @property
    def covariance(self) -> NDArray[np.float64]:
        """Its covariance (3, 3)."""
        return self.P.copy()
