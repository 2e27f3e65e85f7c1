"""The per-tick control runtime and the loop that runs it against a plant and a sensor.

:class:`ControlRuntime` is what would run on a robot's controller: each control period it
takes the frames that arrived (:class:`~.sensors.Frame`, each stamped with its capture time)
and the palm's state from the encoders, updates the estimate
(:class:`~.sensors.ContactEstimator`, switched to the combination the plan expects) and returns
the palm acceleration to hold until the next period (:class:`~.controllers.PlanController`).
It knows nothing of the world: no simulator, no true state (except without a camera, where
the controller reads the plant's state as given).

:func:`run_loop` is the loop of :func:`~.execute.execute` over any
:class:`~.plant.Plant` and :class:`~.sensors.Sensor`: reset the plant to the plan's start,
then every period poll the sensor, tick the runtime, record, step the plant.  It returns the
recorded run (:class:`RunRecord`); :func:`~.execute.execute` computes its metrics from it.

Examples
--------
>>> from nonprehensile.control.plant import SimulatedPlant
>>> from nonprehensile.control.sensors import Camera, CameraStream
>>> from nonprehensile.planning.registry import plan
>>> p = plan("grasp-8.2", seed=0)
>>> rt = ControlRuntime.for_plan(p, camera=Camera(), hold_s=0.0)
>>> rec = run_loop(SimulatedPlant(p.params), rt, CameraStream(Camera(), seed=0, dt=rt.dt))
>>> rec.t.size == rt.n_steps + 1, rec.combinations[-1]
(True, 'FF')
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nonprehensile.model.layout import INPUT_DIM
from nonprehensile.model.params import Params
from nonprehensile.model.state import as_state

from .controllers import PlanController, plan_controller, plan_segments
from .plant import Plant, PlantState
from .sensors import ESTIMATED_COMBINATIONS, Camera, ContactEstimator, Frame, Sensor

__all__ = ["ControlRuntime", "RunRecord", "run_loop", "planned_sequence", "MAX_HOLD_S", "DEFAULT_HOLD_S",
           "DEFAULT_PALM_HISTORY"]

#: cap on the time the controller runs after the plan's end
MAX_HOLD_S = 60.0
#: how long a run goes on after the plan's end by default: long enough to see a balance fall
#: (the falls seen came 0.1–0.7 s after the transition) and to see the palm come to rest
DEFAULT_HOLD_S = 3.0
#: encoder readings the runtime keeps to place frames that come without the palm's state
#: (4 s at 1 kHz: far beyond a camera's latency)
DEFAULT_PALM_HISTORY = 4096


def _sequence(combos: Any) -> tuple[str, ...]:
    out: list[str] = []
    for c in combos:
        if not out or out[-1] != c:
            out.append(c)
    return tuple(out)


def planned_sequence(controller: PlanController) -> tuple[str, ...]:
    """The combinations a plan controller goes through, its tail's last (consecutive ones once)."""
    return _sequence(controller.combinations + (controller.tail_combination,))


def _check_rate(control_rate_hz: object) -> float:
    if isinstance(control_rate_hz, bool) or not isinstance(control_rate_hz, (int, float)) \
            or not 0 < control_rate_hz <= 1e5:
        raise ValueError(f"control_rate_hz: must be in (0, 1e5] (got {control_rate_hz!r})")
    return float(control_rate_hz)


def _check_hold(hold_s: object) -> float:
    if isinstance(hold_s, bool) or not isinstance(hold_s, (int, float)) or not 0 <= hold_s <= MAX_HOLD_S:
        raise ValueError(f"hold_s: must be in [0, {MAX_HOLD_S:g}] s (got {hold_s!r})")
    return float(hold_s)


def _palm_vector(palm: object) -> NDArray[np.float64]:
    if isinstance(palm, (str, bytes)):
        raise ValueError("palm: expected 6 numbers (x_m ... thd_m), got a string")
    try:
        arr = np.asarray(palm, dtype=float)
    except (TypeError, ValueError):
        raise ValueError("palm: expected 6 numbers (x_m ... thd_m)") from None
    if arr.shape != (6,):
        raise ValueError(f"palm: expected 6 values (x_m ... thd_m), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("palm: must be finite")
    return arr


class ControlRuntime:
    """Frames and the palm's state in, the palm acceleration out: one call per control period.

    Mutable (the estimator's memory, the tick count): one runtime per run.  Period ``k`` is
    at ``t = k * dt``; the run has ``n_steps + 1`` periods, the last (at ``t_end``, the plan's
    end plus ``hold_s``) returning zero input.

    Parameters
    ----------
    controller : PlanController
    start : PlantState
        The plan's start (state, combination, face): where :func:`run_loop` resets the plant.
    estimator : ContactEstimator, optional
        Fed by the frames and the encoders; without one the controller reads the ``state``
        given to :meth:`tick` (a simulator's true state).
    control_rate_hz : float
        In (0, 1e5].
    hold_s : float
        How long the run goes on after the plan's end, in [0, 60] s.
    palm_history : int
        Encoder readings kept to place frames that come without the palm's state (≥ 1).

    Examples
    --------
    >>> from nonprehensile.planning.registry import plan
    >>> p = plan("grasp-8.2", seed=0)
    >>> rt = ControlRuntime.for_plan(p, camera=None, hold_s=0.0)
    >>> u = rt.tick(rt.start.z[6:], state=rt.start.z)
    >>> u.shape, rt.k, rt.t == rt.dt
    ((3,), 1, True)
    >>> rt.tick([0.0] * 5, state=rt.start.z)
    Traceback (most recent call last):
    ...
    ValueError: palm: expected 6 values (x_m ... thd_m), got shape (5,)
    """

    def __init__(self, controller: PlanController, *, start: PlantState, estimator: ContactEstimator | None = None,
                 control_rate_hz: float = 1000.0, hold_s: float = DEFAULT_HOLD_S,
                 palm_history: int = DEFAULT_PALM_HISTORY) -> None:
        if not isinstance(controller, PlanController):
            raise ValueError(f"controller: expected a PlanController, got {type(controller).__name__}")
        if not isinstance(start, PlantState):
            raise ValueError(f"start: expected a PlantState, got {type(start).__name__}")
        if estimator is not None and not isinstance(estimator, ContactEstimator):
            raise ValueError(f"estimator: expected a ContactEstimator or None, got {type(estimator).__name__}")
        if isinstance(palm_history, bool) or not isinstance(palm_history, (int, np.integer)) or palm_history < 1:
            raise ValueError(f"palm_history: must be an integer >= 1 (got {palm_history!r})")
        self.controller = controller
        self.start = start
        self.estimator = estimator
        self.dt = 1.0 / _check_rate(control_rate_hz)
        self.t_end = controller.end + _check_hold(hold_s)
        self.n_steps = int(math.ceil(self.t_end / self.dt - 1e-9))
        self.planned_sequence = planned_sequence(controller)
        self.k = 0
        self.estimate: NDArray[np.float64] = np.array(start.z, dtype=float)
        self._palms: deque[tuple[int, NDArray[np.float64]]] = deque(maxlen=int(palm_history))

    @classmethod
    def for_plan(cls, plan: Any, *, camera: Camera | None = Camera(), feedback: bool = True,  # noqa: B008
                 controller: PlanController | None = None, params: Params | None = None,
                 control_rate_hz: float = 1000.0, hold_s: float = DEFAULT_HOLD_S,
                 palm_history: int = DEFAULT_PALM_HISTORY) -> ControlRuntime:
        """The default runtime of a plan (any plan :func:`~.execute.execute` takes): its
        :func:`~.controllers.plan_controller` (or ``controller``) on the nominal model
        ``params`` (default the plan's), and with a ``camera`` a
        :class:`~.sensors.ContactEstimator` with that camera's noise (None: no estimator)."""
        segments = plan_segments(plan)
        nominal = plan.params if params is None else params
        if not isinstance(nominal, Params):
            raise ValueError(f"params: expected a Params, got {type(nominal).__name__}")
        if camera is not None and not isinstance(camera, Camera):
            raise ValueError(f"camera: expected a Camera or None, got {type(camera).__name__}")
        if controller is None:
            controller = plan_controller(plan, nominal, feedback=feedback)
        seg0 = segments[0]
        z0 = np.array(seg0.path.z[0], dtype=np.float64)  # type: ignore[attr-defined]
        est = ContactEstimator(nominal, z0, camera) if camera is not None else None
        return cls(controller, start=PlantState(z0, seg0.combination, int(seg0.face)), estimator=est,
                   control_rate_hz=control_rate_hz, hold_s=hold_s, palm_history=palm_history)

    @property
    def t(self) -> float:
        """The time of the next period."""
        return self.k * self.dt

    @property
    def finished(self) -> bool:
        """The last period (at ``t_end``) has been ticked."""
        return self.k > self.n_steps

    def _palm_at(self, t: float) -> NDArray[np.float64]:
        # a frame without the palm's state: the encoders' reading of the period nearest its time
        j = int(round(t / self.dt))
        if self._palms:
            i = j - self._palms[0][0]
            if 0 <= i < len(self._palms):
                return self._palms[i][1]
        raise ValueError(f"frames: a frame taken at t = {t:.6g} s is outside the runtime's encoder history "
                         f"(periods {self._palms[0][0] if self._palms else '-'} to {self.k}); give the frame its "
                         f"palm or a longer palm_history")

    def tick(self, palm: ArrayLike, frames: Sequence[Frame] = (), *, state: ArrayLike | None = None
             ) -> NDArray[np.float64]:
        """One control period: the input (3,) to hold from :attr:`t` on.

        ``palm`` the encoders' palm state (6,); ``frames`` those arrived since the last tick
        (oldest first); ``state`` the whole state (12,), read only by a runtime without an
        estimator.  The new estimate is :attr:`estimate`.
        """
        if self.finished:
            raise RuntimeError("ControlRuntime: the run is over (t_end ticked)")
        palm = _palm_vector(palm)
        est, k = self.estimator, self.k
        t = k * self.dt
        if est is None:
            if state is None:
                raise ValueError("state: a runtime without an estimator reads the plant's state (12,); give it")
            if len(frames):
                raise ValueError("frames: a runtime without an estimator takes no frames (camera=None)")
            zhat = np.array(as_state(state, "state"), dtype=float)
        else:
            for f in frames:
                if not isinstance(f, Frame):
                    raise ValueError(f"frames: expected Frame items, got {type(f).__name__}")
            est.set_palm(palm)
            c_now, f_now = self.controller.combination_at(t)
            if c_now in ESTIMATED_COMBINATIONS:
                est.switch(c_now, f_now)
            self._palms.append((k, palm.copy()))
            for f in frames:
                est.correct(f.t, f.pose, f.palm if f.palm is not None else self._palm_at(f.t))
            zhat = est.estimate
        if k < self.n_steps:
            u = np.asarray(self.controller(t, zhat), dtype=float).reshape(INPUT_DIM)
            if est is not None:
                est.predict(t, u, self.dt)
        else:
            u = np.zeros(INPUT_DIM)  # the run's end: nothing held after it
        self.estimate = zhat
        self.k = k + 1
        return u


def _frozen(a: Any, dtype: Any = float) -> NDArray[Any]:
    out = np.array(a, dtype=dtype)
    out.setflags(write=False)
    return out


@dataclass(frozen=True)
class RunRecord:
    """A run as :func:`run_loop` recorded it, one row per control period.

    Attributes
    ----------
    t, z, u : arrays (N,), (N, 12), (N, 3)
        The period's time, the plant's state (:meth:`~.plant.Plant.state`) and the input held
        from it on.
    combinations : tuple[str, ...]
        The plant's combination at each sample; ``faces`` (N,) int its face.
    estimates : (N, 12)
        The runtime's estimate at each sample.
    notes : tuple[str, ...]
        The plant's notes, each prefixed with the period's time.
    stopped : bool
        The plant stopped (:attr:`~.plant.PlantStep.stopped`): the last row is where it stopped,
        not a control period.

    Examples
    --------
    >>> r = RunRecord([0.0], np.zeros((1, 12)), np.zeros((1, 3)), ("FF",), np.zeros((1, 12)), [0])
    >>> r.z.flags.writeable, r.periods
    (False, 1)
    """

    t: NDArray[np.float64]
    z: NDArray[np.float64]
    u: NDArray[np.float64]
    combinations: tuple[str, ...]
    estimates: NDArray[np.float64]
    faces: NDArray[np.int64]
    notes: tuple[str, ...] = field(default=())
    stopped: bool = False

    def __post_init__(self) -> None:
        for name in ("t", "z", "u", "estimates"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))
        object.__setattr__(self, "faces", _frozen(self.faces, np.int64))
        object.__setattr__(self, "combinations", tuple(self.combinations))
        object.__setattr__(self, "notes", tuple(self.notes))
        n = self.t.shape[0]
        if not (self.z.shape[0] == self.u.shape[0] == self.estimates.shape[0] == self.faces.shape[0]
                == len(self.combinations) == n):
            raise ValueError("RunRecord: t, z, u, combinations, estimates and faces need one row per sample")

    @property
    def periods(self) -> int:
        """The rows that are control periods (all but a plant's stop)."""
        return self.t.shape[0] - int(self.stopped)


def run_loop(plant: Plant, runtime: ControlRuntime, sensor: Sensor | None = None, *,
             stop_on_fall: bool = True) -> RunRecord:
    """Run ``runtime`` against ``plant`` (and ``sensor``) from the plan's start to its end.

    Each period: read the plant's state for the record, poll the sensor, tick the runtime with
    the frames and the encoders (and the plant's state when the runtime has no estimator),
    record, then step the plant with the input held for the period.  Ends after the runtime's
    last period, when the plant stops, or (``stop_on_fall``) when the plant leaves the plan's
    last combination after entering it.

    Examples
    --------
    >>> run_loop(object(), None)
    Traceback (most recent call last):
    ...
    ValueError: plant: expected a Plant (reset, step, palm, object_pose, state), got object
    """
    if not isinstance(plant, Plant):
        raise ValueError(f"plant: expected a Plant (reset, step, palm, object_pose, state), got {type(plant).__name__}")
    if not isinstance(runtime, ControlRuntime):
        raise ValueError(f"runtime: expected a ControlRuntime, got {type(runtime).__name__}")
    if sensor is not None and not isinstance(sensor, Sensor):
        raise ValueError(f"sensor: expected a Sensor (poll) or None, got {type(sensor).__name__}")
    if sensor is not None and runtime.estimator is None:
        raise ValueError("sensor: the runtime has no estimator to take its frames (camera=None)")
    start = runtime.start
    plant.reset(start.z, combination=start.combination, face=start.face)
    dt, planned = runtime.dt, runtime.planned_sequence
    last = planned[-1]
    true_state = runtime.estimator is None
    ts: list[float] = []
    states: list[PlantState] = []
    us: list[NDArray[np.float64]] = []
    es: list[NDArray[np.float64]] = []
    notes: list[str] = []
    entered, stopped = False, False
    while True:
        t = runtime.t
        s = plant.state()
        # the plan's last combination entered (at t > 0 unless the plan has one combination),
        # then left: a fall
        if s.combination == last and not entered and (len(planned) == 1 or t > 0):
            entered = True
        fell = entered and s.combination != last
        frames = sensor.poll(t, plant) if sensor is not None else ()
        u = runtime.tick(plant.palm(), frames, state=s.z if true_state else None)
        ts.append(t); states.append(s); us.append(u); es.append(runtime.estimate)  # noqa: E702
        if runtime.finished or (stop_on_fall and fell):
            break
        step = plant.step(u, dt)
        notes.extend(f"t={t:.3f}: {n}" for n in step.notes)
        if step.stopped:
            notes.append(f"t={t:.3f}: {step.reason}")
            ts.append(t + step.elapsed); states.append(plant.state()); us.append(u)  # noqa: E702
            es.append(runtime.estimate)
            stopped = True
            break
    return RunRecord(np.array(ts), np.array([s.z for s in states]), np.array(us), tuple(s.combination for s in states),
                     np.array(es), np.array([s.face for s in states], dtype=np.int64), tuple(notes), stopped)
