"""Sensors and the state estimator of closed-loop execution.

* :class:`Sensor` — the protocol of a pose sensor in the control loop: each control period
  ``poll(t, plant)`` returns the :class:`Frame` s that *arrived* by ``t``, each with the time it
  was *taken*.  Latency is the sensor's business (a real camera's frames simply arrive late);
  the runtime (:class:`~.runtime.ControlRuntime`) folds each frame in at its capture time.
* :class:`Camera` — the object's world pose (x, y, φ) sampled at ``rate_hz`` with Gaussian
  noise (``sigma_position_m``, ``sigma_angle_rad``), delivered ``latency_frames`` frames after
  it was taken (its settings; :class:`CameraStream` is the default :class:`Sensor` that runs
  them against a plant's noise-free :meth:`~.plant.Plant.object_pose`).  The palm's state
  comes from the encoders, exact.
* :class:`ContactEstimator` — the object's state relative to the palm, from the camera and
  the encoders, using the contact combination the plan expects: in the grasp FF the block is
  fixed on the palm (only its place along the palm, x_o, is filtered: y_o, θ_o and the
  relative velocity are the contact's); in the roll FN corner A is pinned at an estimated
  place on the palm and (θ_o, θ̇_o) follow a steady-state Kalman filter whose prediction
  is the model's FN dynamics under the applied input.  A delayed frame's innovation is
  taken against the estimate at the time the frame was taken.  In a slide (LL, RR) the
  block's place and speed along the palm (and μ) come from
  :class:`~.estimators.SlideEKF` (the model's slide dynamics under the applied input; late
  frames replayed from their time).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from nonprehensile.model.dynamics import state_derivative
from nonprehensile.model.geometry import object_pose_world, rotation, world_to_palm
from nonprehensile.model.layout import PALM, STATE_DIM, TH_M, TH_O, THD_O, X_O, XD_O, YD_O
from nonprehensile.model.params import Params

from .estimators import SlideEKF
from .linearize import R_TH, R_THD, ROLL_FACE, _pivot_offset, embed, reduce
from .plant import Plant

__all__ = ["Camera", "CameraStream", "ContactEstimator", "ESTIMATED_COMBINATIONS", "Frame", "Sensor"]

#: the combinations the estimator has a model of (grasp, roll on corner A, flat slides)
ESTIMATED_COMBINATIONS = ("FF", "FN", "LL", "RR")
_SLIDES = ("LL", "RR")


def _positive(name: str, v: object, allow_zero: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        raise ValueError(f"{name}: must be a {'non-negative' if allow_zero else 'positive'} finite number (got {v!r})")
    return float(v)


@dataclass(frozen=True)
class Camera:
    """Object pose camera: 250 Hz, 1 mm / 1 degree Gaussian noise, one frame of latency.

    Examples
    --------
    >>> cam = Camera()
    >>> cam.period_s, round(math.degrees(cam.sigma_angle_rad), 6)
    (0.004, 1.0)
    """

    rate_hz: float = 250.0
    sigma_position_m: float = 1e-3
    sigma_angle_rad: float = math.radians(1.0)
    latency_frames: int = 1

    def __post_init__(self) -> None:
        _positive("rate_hz", self.rate_hz)
        _positive("sigma_position_m", self.sigma_position_m, allow_zero=True)
        _positive("sigma_angle_rad", self.sigma_angle_rad, allow_zero=True)
        if isinstance(self.latency_frames, bool) or not isinstance(self.latency_frames, int) or self.latency_frames < 0:
            raise ValueError(f"latency_frames: must be an integer >= 0 (got {self.latency_frames!r})")

    @property
    def period_s(self) -> float:
        return 1.0 / self.rate_hz

    def measure(self, z: NDArray[np.float64], rng: np.random.Generator) -> NDArray[np.float64]:
        """One noisy frame (x, y, φ) of the object's world pose at the true state ``z``."""
        return self.measure_pose(object_pose_world(z), rng)

    def measure_pose(self, pose: NDArray[np.float64], rng: np.random.Generator) -> NDArray[np.float64]:
        """One noisy frame (x, y, φ) of the object's noise-free world pose ``pose`` (what a
        :class:`~.plant.Plant` shows a camera)."""
        noise = rng.normal(size=3) * np.array([self.sigma_position_m, self.sigma_position_m, self.sigma_angle_rad])
        return pose + noise


@dataclass(frozen=True)
class Frame:
    """One camera frame: the object's world pose ``pose`` (x, y, φ) taken at time ``t`` (s).

    ``palm``: the palm's state (6,) when it was taken, where the sensor knows it; left out, the
    runtime takes its own encoder reading of the control period nearest ``t``.

    Examples
    --------
    >>> f = Frame(0.004, [0.0, 0.05, 0.0])
    >>> f.pose.shape, f.palm is None
    ((3,), True)
    >>> Frame(0.0, [0.0, 0.05])
    Traceback (most recent call last):
    ...
    ValueError: pose: expected 3 values (x, y, phi), got shape (2,)
    """

    t: float
    pose: NDArray[np.float64]
    palm: NDArray[np.float64] | None = None

    def __post_init__(self) -> None:
        if isinstance(self.t, bool) or not isinstance(self.t, (int, float, np.floating)) or not math.isfinite(self.t):
            raise ValueError(f"t: expected a finite capture time (s), got {self.t!r}")
        object.__setattr__(self, "t", float(self.t))
        pose = np.asarray(self.pose, dtype=float)
        if pose.shape != (3,):
            raise ValueError(f"pose: expected 3 values (x, y, phi), got shape {pose.shape}")
        if not np.all(np.isfinite(pose)):
            raise ValueError("pose: must be finite")
        object.__setattr__(self, "pose", pose)
        if self.palm is not None:
            palm = np.asarray(self.palm, dtype=float)
            if palm.shape != (6,):
                raise ValueError(f"palm: expected 6 values (x_m ... thd_m), got shape {palm.shape}")
            if not np.all(np.isfinite(palm)):
                raise ValueError("palm: must be finite")
            object.__setattr__(self, "palm", palm)


@runtime_checkable
class Sensor(Protocol):
    """A pose sensor in the control loop (a structural protocol: no base class needed).

    ``poll(t, plant)`` is called once per control period, at the period's time ``t``, and
    returns the frames that arrived since the last call, oldest first, each stamped with the
    time it was *taken* (so a late frame is folded in against the estimate of its time).  A
    simulated sensor reads ``plant.object_pose()``; a real camera ignores ``plant`` and returns
    what its driver has delivered.

    Examples
    --------
    >>> isinstance(CameraStream(Camera(), seed=0, dt=0.001), Sensor)
    True
    """

    def poll(self, t: float, plant: Plant) -> Sequence[Frame]: ...


class CameraStream:
    """A :class:`Camera` run against a plant: the default :class:`Sensor` (mutable).

    A frame is taken every ``round(camera.period_s / dt)`` polls (at least every poll) from the
    plant's noise-free ``object_pose()`` plus the camera's noise, and delivered
    ``latency_frames`` frames later; the palm's state at the capture goes with it (the
    encoders, exact).  The noise draws from one generator seeded by ``seed``.

    Parameters
    ----------
    camera : Camera
    seed : int or numpy.random.Generator
    dt : float
        The control period the stream is polled at (s).

    Examples
    --------
    >>> from nonprehensile.control.plant import SimulatedPlant
    >>> from nonprehensile.model.params import Params
    >>> from nonprehensile.model.state import flat_rest_state
    >>> plant = SimulatedPlant(Params()); plant.reset(flat_rest_state(Params()), combination="FF")
    >>> stream = CameraStream(Camera(latency_frames=1), seed=0, dt=0.001)
    >>> [[f.t for f in stream.poll(k * 0.001, plant)] for k in range(6)]
    [[], [], [], [], [0.0], []]
    """

    def __init__(self, camera: Camera, *, seed: int | np.random.Generator, dt: float) -> None:
        if not isinstance(camera, Camera):
            raise ValueError(f"camera: expected a Camera, got {type(camera).__name__}")
        if isinstance(seed, np.random.Generator):
            self.rng = seed
        elif isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed: must be a non-negative integer or a numpy Generator (got {seed!r})")
        else:
            self.rng = np.random.default_rng(seed)
        self.camera = camera
        self.dt = _positive("dt", dt)
        self.every = max(1, int(round(camera.period_s / self.dt)))
        self._k = 0
        # (due poll, frame): frames wait here for their latency
        self._pending: list[tuple[int, Frame]] = []

    def poll(self, t: float, plant: Plant) -> list[Frame]:
        """The frames delivered at this poll (``t`` the period's time)."""
        k = self._k
        self._k += 1
        if k % self.every == 0:
            pose = self.camera.measure_pose(plant.object_pose(), self.rng)
            self._pending.append((k + self.every * self.camera.latency_frames, Frame(t, pose, plant.palm())))
        out: list[Frame] = []
        while self._pending and self._pending[0][0] <= k:
            out.append(self._pending.pop(0)[1])
        return out


class ContactEstimator:
    """Estimate of z from camera frames and exact encoders (mutable: the executor's own).

    Parameters
    ----------
    params : Params
        The nominal model (the controller's).
    z0 : (12,)
        Start estimate (the plan's start state).
    camera : Camera
        Its noise sets the filter's measurement noise.
    sigma_accel : float
        The filter's process noise on θ̈_o (rad/s²): how far the model's prediction may be off.
    sigma_slide_accel : float
        The same on ẍ_o in a slide (m/s²), for the steady-state filter (``slide_ekf=False``).
    slide_ekf : bool
        A slide's (x_o, ẋ_o) from :class:`~.estimators.SlideEKF` (the model's slide dynamics
        under the applied input, with μ estimated, late frames replayed); otherwise from a
        steady-state filter with ``sigma_slide_accel`` of process noise.
    slide_options : dict, optional
        Keyword arguments of :class:`~.estimators.SlideEKF` (its priors and noises).
    """

    def __init__(self, params: Params, z0: NDArray[np.float64], camera: Camera, sigma_accel: float = 8.0,
                 sigma_slide_accel: float = 2.0, *, slide_ekf: bool = True,
                 slide_options: dict | None = None) -> None:
        self.params = params
        self.camera = camera
        self.slide_ekf = bool(slide_ekf)
        self.slide_options = dict(slide_options or {})
        self.slide: SlideEKF | None = None
        self.z = np.array(z0, dtype=float)
        self.combination = "FF"
        self.x_pivot = math.nan
        T = camera.period_s
        F = np.array([[1.0, T], [0.0, 1.0]])
        H = np.array([[1.0, 0.0]])
        G = np.array([[T * T / 2], [T]])
        Qn = sigma_accel ** 2 * (G @ G.T)
        Rn = np.array([[max(camera.sigma_angle_rad, 1e-6) ** 2]])
        P = scipy.linalg.solve_discrete_are(F.T, H.T, Qn, Rn)
        self.gain = (P @ H.T / (H @ P @ H.T + Rn)[0, 0]).reshape(2)
        # a slide: (x_o, ẋ_o) from the block's place along the palm, process noise on ẍ_o
        # (μ off by 20 % changes the friction's acceleration by 0.2 μ g ≈ 1 m/s²)
        Qs = sigma_slide_accel ** 2 * (G @ G.T)
        Rs = np.array([[max(camera.sigma_position_m, 1e-7) ** 2]])
        Ps = scipy.linalg.solve_discrete_are(F.T, H.T, Qs, Rs)
        self.slide_gain = (Ps @ H.T / (H @ Ps @ H.T + Rs)[0, 0]).reshape(2)
        self.face = 0
        # x_o in a grasp: a slow average (the true value only moves if the block slips)
        self.alpha_x = min(1.0, (camera.sigma_position_m > 0) and 0.05 or 1.0)
        self.history: list[tuple[float, NDArray[np.float64]]] = []
        # the input, period and combination of each history entry: a slide replays them after a late frame
        self._applied: list[tuple[NDArray[np.float64], float, str]] = []

    def set_palm(self, palm: NDArray[np.float64]) -> None:
        """Encoders: the palm's pose and velocity, exact."""
        self.z[PALM] = palm

    def switch(self, combination: str, face: int = 0) -> None:
        """The plan's combination changes (a jump); FF -> FN pins corner A where it is; a slide
        keeps the block's height and angle and drops their rates."""
        if combination == self.combination:
            return
        if combination == "FN":
            r = rotation(self.z[TH_O]) @ _pivot_offset(self.params)
            self.x_pivot = float(self.z[X_O] + r[0])
            self.z = embed(self.params, reduce(self.z), self.x_pivot)
        elif combination in _SLIDES:
            self.z[YD_O] = self.z[THD_O] = 0.0
            if self.slide_ekf:
                self.slide = SlideEKF(self.params, combination, int(face), self.z,
                                      sigma_position_m=self.camera.sigma_position_m, **self.slide_options)
        elif combination != "FF":
            raise ValueError(f"combination: the estimator knows {', '.join(ESTIMATED_COMBINATIONS)} only "
                             f"(got {combination!r})")
        self.combination = combination
        self.face = int(face)

    def predict(self, t: float, u: NDArray[np.float64], dt: float) -> None:
        """Advance the estimate over one control period under the applied input (the palm's
        part is overwritten by the encoders next period)."""
        self.history.append((t, self.z.copy()))
        self._applied.append((np.array(u, dtype=float), float(dt), self.combination))
        if len(self.history) > 64:
            del self.history[0]
            del self._applied[0]
        if self.combination == "FN":
            zd = state_derivative(self.params, self.z, u, "FN", ROLL_FACE)
            x = reduce(self.z)
            x[R_TH] += dt * x[R_THD] + 0.5 * dt * dt * zd[THD_O]
            x[R_THD] += dt * zd[THD_O]
            self.z = embed(self.params, x, self.x_pivot)
        elif self.combination in _SLIDES and self.slide is not None:
            zs = self.slide.predict(t, self.z, u, dt)
            self.z[X_O], self.z[XD_O] = zs[X_O], zs[XD_O]
        elif self.combination in _SLIDES:
            self._slide_step(self.z, u, dt)

    def _slide_step(self, z: NDArray[np.float64], u: NDArray[np.float64], dt: float) -> None:
        """(x_o, ẋ_o) of ``z`` advanced over ``dt`` by the model's slide dynamics (in place)."""
        zd = state_derivative(self.params, z, u, self.combination, self.face)
        z[X_O] += dt * z[XD_O] + 0.5 * dt * dt * zd[XD_O]
        z[XD_O] += dt * zd[XD_O]

    def _slide_correct(self, t_taken: float, x_seen: float) -> None:
        """A slide's frame: corrected at the time it was taken, then the inputs applied since are
        replayed to now (a frame one camera period late would otherwise correct the present with an
        innovation of the past: with a precise camera the filter's high gain then rings)."""
        j = None
        for i in range(len(self.history) - 1, -1, -1):
            if self.history[i][0] <= t_taken + 1e-12:
                j = i
                break
        if j is None or self.history[j][0] < t_taken - 1e-12 or any(
                c != self.combination for _, _, c in self._applied[j:]):
            # a frame of this very period (no record yet: the present estimate is the one at
            # t_taken), or one from before the slide or the records: correct the present
            fresh = j is not None and self.history[j][0] < t_taken - 1e-12
            innov = x_seen - (self.z if fresh else self._at(t_taken))[X_O]
            self.z[X_O] += self.slide_gain[0] * innov
            self.z[XD_O] += self.slide_gain[1] * innov
            return
        x = self.history[j][1].copy()
        innov = x_seen - x[X_O]
        x[X_O] += self.slide_gain[0] * innov
        x[XD_O] += self.slide_gain[1] * innov
        for i in range(j, len(self.history)):
            zi = self.history[i][1]
            zi[X_O], zi[XD_O] = x[X_O], x[XD_O]  # the corrected past, for frames still to come
            x = zi.copy()
            u, dt, _ = self._applied[i]
            self._slide_step(x, u, dt)
        self.z[X_O], self.z[XD_O] = x[X_O], x[XD_O]

    def _at(self, t: float) -> NDArray[np.float64]:
        for tk, zk in reversed(self.history):
            if tk <= t + 1e-12:
                return zk
        return self.history[0][1] if self.history else self.z

    def correct(self, t_taken: float, frame: NDArray[np.float64], palm_taken: NDArray[np.float64]) -> None:
        """Fold in a frame taken at ``t_taken`` (the palm's exact state then: ``palm_taken``)."""
        zc = np.zeros(STATE_DIM)
        zc[PALM] = palm_taken
        q = world_to_palm(zc, [frame[:2]])[0]
        th = frame[2] - palm_taken[TH_M - PALM.start]
        past = self._at(t_taken)
        if self.combination == "FF":
            self.z[X_O] += self.alpha_x * (q[0] - past[X_O])
            return
        if self.combination in _SLIDES and self.slide is not None:
            self.slide.correct(t_taken, float(q[0]))
            self.z[X_O], self.z[XD_O] = self.slide.z[X_O], self.slide.z[XD_O]
            return
        if self.combination in _SLIDES:
            self._slide_correct(t_taken, float(q[0]))
            return
        innov = math.remainder(th - past[TH_O], 2 * math.pi)
        x = reduce(self.z)
        x[R_TH] += self.gain[0] * innov
        x[R_THD] += self.gain[1] * innov
        self.z = embed(self.params, x, self.x_pivot)

    @property
    def estimate(self) -> NDArray[np.float64]:
        return self.z.copy()

    @property
    def friction_estimate(self) -> float:
        """μ as the slide's filter has it (the nominal outside a slide)."""
        return self.slide.mu if (self.slide is not None and self.combination in _SLIDES) else float(self.params.mu)
