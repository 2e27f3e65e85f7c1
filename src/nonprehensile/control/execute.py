"""Closed-loop execution of a hybrid plan in the forward simulator.

A sampled controller: every control period (default 1 ms) the controller reads the state
estimate and returns a palm acceleration, held (zero-order hold) while the forward
simulator (:func:`~nonprehensile.model.simulator.simulate`, the compiled integrator with its
guards and jump maps) runs the *world* over that period, starting each period in the
combination and face the previous one ended in.  The world may differ from the nominal
model the controller uses (μ, m: :func:`draw_world`); the camera (:mod:`.sensors`) is
noisy and late, the encoders exact.  Everything random draws from one seeded generator, so
the same arguments give the same run.

:func:`execute` returns an immutable :class:`ExecutionResult`; a command line is a thin
wrapper (``to_json_dict``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nonprehensile.model.geometry import face_index, object_pose_world
from nonprehensile.model.layout import INPUT_DIM, PALM, TH_O, X_O, Y_O
from nonprehensile.model.params import Params

from .actuator import Actuator, actuator_or_none
from .controllers import PlanController, plan_segments
from .plant import Plant, SimulatedPlant
from .plants import PLANTS, make_plant, plant_actuator, plant_name
from .runtime import DEFAULT_HOLD_S, MAX_HOLD_S, ControlRuntime, RunRecord, _sequence, run_loop
from .sensors import Camera, CameraStream, Sensor

__all__ = ["ExecutionResult", "execute", "execution_result", "draw_world", "closed_loop", "ClosedLoopRun",
           "run_faces", "MAX_HOLD_S", "DEFAULT_HOLD_S", "REST_SPEED_M_S", "REST_ANGULAR_SPEED_RAD_S",
           "palm_limit_violation", "task_palm_limits"]

#: a balance a robot can hold: at the run's end the palm slower than this (m/s, rad/s)
REST_SPEED_M_S = 0.05
REST_ANGULAR_SPEED_RAD_S = 0.2
#: ... its mean speed over the run's last 0.2 s (displacement / time)
REST_WINDOW_S = 0.2


def task_palm_limits(plan: Any) -> tuple[Any, str]:
    """The palm limits of the task a plan was made for (its settings snapshot, or for a plan
    file without one ``plan.task``: a built-in name or a task file), and a note:
    ``(PalmLimits, "")``; where the task cannot be read, the product's defaults
    (:data:`~nonprehensile.planning.palm.limits.DEFAULT_PALM_LIMITS`) and a note saying so."""
    from nonprehensile.planning.palm.limits import DEFAULT_PALM_LIMITS
    from nonprehensile.planning.plan import as_plan

    plan = as_plan(plan)
    if plan.settings is not None:  # the task's own, recorded with the plan
        return plan.settings.palm_limits, ""
    task = plan.task
    if not isinstance(task, str) or not task:
        return DEFAULT_PALM_LIMITS, "palm limits: the plan names no task; the default limits checked"
    try:
        if plan.multi_mode:
            from nonprehensile.planning.tasks.multi_mode import load_hybrid_task

            return load_hybrid_task(task).palm_limits, ""
        from nonprehensile.planning.tasks.single_mode import load_task

        return load_task(task).palm_limits, ""
    except (ValueError, OSError) as exc:
        return DEFAULT_PALM_LIMITS, f"palm limits: task {task!r} not read ({exc}); the default limits checked"


def palm_limit_violation(t: Any, z: Any, u: Any, limits: Any) -> dict[str, Any] | None:
    """The first sample of an executed palm path outside ``limits`` (a
    :class:`~nonprehensile.planning.palm.limits.PalmLimits`): the planners' test (speed, angular
    speed, acceleration and angular acceleration of the held input, tilt, the reach of its
    point about the arm's base) on every sample, or None.

    Returns ``{"kind", "t", "value", "limit", "why"}``; ``kind`` one of ``speed``,
    ``angular_speed``, ``accel``, ``angular_accel``, ``tilt``, ``reach``.

    Examples
    --------
    >>> from nonprehensile.planning.palm.limits import PalmLimits
    >>> z = np.zeros((3, 12)); z[2, 9] = 2.0                       # 2 m/s at t = 0.002 s
    >>> v = palm_limit_violation([0.0, 0.001, 0.002], z, np.zeros((3, 3)), PalmLimits(speed=1.5))
    >>> v["kind"], v["t"], v["value"]
    ('speed', 0.002, 2.0)
    """
    t, z, u = np.asarray(t, dtype=float), np.asarray(z, dtype=float), np.asarray(u, dtype=float)
    pal = z[:, PALM]
    x, y, th, vx, vy, w = (pal[:, i] for i in range(6))
    checks = [("speed", np.hypot(vx, vy), limits.speed, "m/s", "palm speed"),
              ("angular_speed", np.abs(w), limits.angular_speed, "rad/s", "palm angular speed"),
              ("accel", np.hypot(u[:, 0], u[:, 1]), limits.accel, "m/s²", "palm acceleration"),
              ("angular_accel", np.abs(u[:, 2]), limits.angular_accel, "rad/s²", "palm angular acceleration"),
              ("tilt", np.abs(th), limits.tilt, "rad", "palm tilt")]
    if limits.reach is not None:
        r = limits.reach
        c, s_ = np.cos(th), np.sin(th)
        px = x + c * r.point[0] - s_ * r.point[1]
        py = y + s_ * r.point[0] + c * r.point[1]
        checks.append(("reach", np.hypot(px - r.center[0], py - r.center[1]), r.radius, "m",
                       f"the palm's point ({r.point[0]:g}, {r.point[1]:g}) m from the arm's base "
                       f"({r.center[0]:g}, {r.center[1]:g})"))
    first: dict[str, Any] | None = None
    for kind, val, lim, unit, what in checks:
        bad = np.flatnonzero(val > lim)  # the planners' test: strictly beyond the limit fails
        if bad.size and (first is None or t[bad[0]] < first["t"]):
            k = int(bad[0])
            first = {"kind": kind, "t": float(t[k]), "value": float(val[k]), "limit": float(lim),
                     "why": f"{what} {val[k]:.4g} {unit} over its limit {lim:.4g} {unit} at t = {t[k]:.3f} s"}
    return first


def _finite_or_none(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


def _frozen(a: Any, dtype: Any = float) -> NDArray[Any]:
    out = np.array(a, dtype=dtype)
    out.setflags(write=False)
    return out


def run_faces(params: Params, z: Any, combinations: Any, face0: int | None = None) -> NDArray[np.int64]:
    """The faces of a run that does not record them (an execution file written before
    :attr:`ExecutionResult.faces`): each run of one combination keeps the face nearest the palm
    where it begins (the model keeps a contact's face until the contact changes: a roll past
    the midway keeps its pivot; the object's shape in ``params`` says which face is nearest);
    ``face0``, where given, is the first run's (the plan's first face).

    The one copy of this rule: the viewers of old files (:mod:`nonprehensile.viz`) call it.

    Examples
    --------
    >>> z = np.zeros((4, 12)); z[2:, TH_O] = 1.0
    >>> run_faces(Params(), z, ["FN", "FN", "FN", "NN"]).tolist(), run_faces(Params(), z, ["FN"] * 4, face0=2).tolist()
    ([0, 0, 0, 1], [2, 2, 2, 2])
    """
    z = np.asarray(z, dtype=float)
    faces: list[int] = []
    for k, comb in enumerate(combinations):
        if k == 0:
            faces.append(int(face_index(params, float(z[0, TH_O]))) if face0 is None else int(face0))
        else:
            faces.append(faces[-1] if combinations[k - 1] == comb else int(face_index(params, float(z[k, TH_O]))))
    return np.array(faces, dtype=np.int64)


@dataclass(frozen=True)
class ExecutionResult:
    """One closed-loop (or open-loop) execution of a plan.

    Attributes
    ----------
    t, z, u : arrays (N,), (N, 12), (N, 3)
        The simulated world at every control sample (the last is the end), and the input
        held from each sample on.
    combinations : tuple[str, ...]
        The world's combination at each sample.
    estimates : (N, 12)
        The controller's estimate at each sample.
    mode_sequence : tuple[str, ...]
        The distinct consecutive combinations the world went through.
    planned_sequence : tuple[str, ...]
        The plan's (with the last one held to the end).
    mode_sequence_held : bool
        The world followed the planned sequence and stayed in its last combination to the end.
    max_tracking_error_m : float
        Largest distance between the object's COM and the plan's, over the plan's duration up to
        where the balance tail takes over (``PlanController.tail_start``).
    final_error_m, final_angle_error_rad : float
        At the end, the object's palm-frame position and angle against the plan's final ones.
    transition_time_s : float
        When the world entered the plan's last combination (NaN if never).
    balance_time_s : float
        For a plan ending in FN: seconds in FN from the transition until the end or a fall.
    fell : bool
        The world left the plan's last combination after entering it.
    world : Params
        The simulated world's parameters; ``seed`` the run's seed; ``feedback`` closed loop.
    notes : tuple[str, ...]
        The simulator's notes (rules applied at ambiguous jumps) and the stop reason.
    faces : (N,) int
        The face the block rests on (which corners play A and B) from each sample on, as the
        simulator ran it; left out, :func:`run_faces` infers it from ``z`` and ``combinations``.
    limit_violation : dict or None
        The first sample where the executed palm path left the task's palm limits or the
        arm's reach (:func:`palm_limit_violation`: kind, t, value, limit, why); None: within.
    final_palm_speed, final_palm_angular_speed : float
        The palm's mean speed (m/s) and angular speed (rad/s) over the run's last
        :data:`REST_WINDOW_S` (0.2 s): its displacement over that time.
    at_rest : bool
        For a plan ending in FN: the palm at the end slower than :data:`REST_SPEED_M_S` and
        :data:`REST_ANGULAR_SPEED_RAD_S` (a balance a robot can hold); True otherwise.
    plant : str
        Which plant ran (:func:`~.plants.plant_name`: ``"simulator"``, ``"mujoco"``, or a
        plant object's class name).
    actuator : Actuator or None
        The palm's actuator the plant ran (:mod:`.actuator`: lag and latency); None: off.
    """

    t: NDArray[np.float64]
    z: NDArray[np.float64]
    u: NDArray[np.float64]
    combinations: tuple[str, ...]
    estimates: NDArray[np.float64]
    mode_sequence: tuple[str, ...]
    planned_sequence: tuple[str, ...]
    mode_sequence_held: bool
    max_tracking_error_m: float
    final_error_m: float
    final_angle_error_rad: float
    transition_time_s: float
    balance_time_s: float
    fell: bool
    world: Params
    seed: int
    feedback: bool
    notes: tuple[str, ...] = field(default=())
    faces: Any = None
    limit_violation: dict[str, Any] | None = None
    final_palm_speed: float = math.nan
    final_palm_angular_speed: float = math.nan
    at_rest: bool = True
    plant: str = "simulator"
    actuator: Actuator | None = None

    def __post_init__(self) -> None:
        for name in ("t", "z", "u", "estimates"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))
        for name in ("combinations", "mode_sequence", "planned_sequence", "notes"):
            object.__setattr__(self, name, tuple(getattr(self, name)))
        faces = run_faces(self.world, self.z, self.combinations) if self.faces is None else self.faces
        object.__setattr__(self, "faces", _frozen(faces, np.int64))
        if self.faces.shape != self.t.shape:
            raise ValueError(f"faces: expected one face per sample ({self.t.shape[0]}), got shape {self.faces.shape}")

    @property
    def within_limits(self) -> bool:
        """The executed palm path stayed within the palm limits and the arm's reach."""
        return self.limit_violation is None

    @property
    def succeeded(self) -> bool:
        """The planned sequence held to the end, within the palm limits and, after a plan
        ending in FN, with the palm at rest at the end."""
        return bool(self.mode_sequence_held and self.within_limits and self.at_rest)

    @property
    def final_error(self) -> float:
        """The final position error (m), as the command line reports it."""
        return self.final_error_m

    def summary(self) -> dict[str, Any]:
        """The scalar outcome (no arrays)."""
        return {
            "mode_sequence_held": self.mode_sequence_held,
            "mode_sequence": list(self.mode_sequence),
            "planned_sequence": list(self.planned_sequence),
            "max_tracking_error_m": self.max_tracking_error_m,
            "final_error": self.final_error_m,
            "final_angle_error_rad": self.final_angle_error_rad,
            "transition_time_s": None if math.isnan(self.transition_time_s) else self.transition_time_s,
            "balance_time_s": self.balance_time_s,
            "fell": self.fell,
            "within_limits": self.within_limits,
            "limit_violation": None if self.limit_violation is None else dict(self.limit_violation),
            "final_palm_speed": _finite_or_none(self.final_palm_speed),
            "final_palm_angular_speed": _finite_or_none(self.final_palm_angular_speed),
            "at_rest": self.at_rest,
            "succeeded": self.succeeded,
            "feedback": self.feedback,
            "plant": self.plant,
            "actuator": None if self.actuator is None else self.actuator.to_json_dict(),
            "seed": self.seed,
            "world": {"mu": self.world.mu, "m": self.world.m},
            "notes": list(self.notes),
        }

    def to_json_dict(self) -> dict[str, Any]:
        """The summary and the trajectory."""
        d = self.summary()
        d["trajectory"] = {"t": self.t.tolist(), "z": self.z.tolist(), "u": self.u.tolist(),
                           "combinations": list(self.combinations), "faces": self.faces.tolist()}
        return d


@dataclass(frozen=True)
class ClosedLoopRun:
    """A sampled closed loop from a state (no plan, no sensor): samples ``t`` (N,), ``z`` (N, 12),
    the input ``u`` (N, 3) held from each sample on, the world's ``combinations``."""

    t: NDArray[np.float64]
    z: NDArray[np.float64]
    u: NDArray[np.float64]
    combinations: tuple[str, ...]

    def __post_init__(self) -> None:
        for name in ("t", "z", "u"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))
        object.__setattr__(self, "combinations", tuple(self.combinations))


def closed_loop(world: Params, z0: Any, controller: Any, t_final: float, *, combination: str, face: int = 0,
                control_rate_hz: float = 1000.0) -> ClosedLoopRun:
    """Run ``controller(t, z)`` on the true state at ``control_rate_hz`` (zero-order hold).

    Examples
    --------
    >>> from nonprehensile.model.state import flat_rest_state
    >>> p = Params()
    >>> run = closed_loop(p, flat_rest_state(p), lambda t, z: np.zeros(3), 0.01, combination="FF")
    >>> run.t.size, set(run.combinations)
    (11, {'FF'})
    """
    if not isinstance(world, Params):
        raise ValueError(f"world: expected a Params, got {type(world).__name__}")
    if isinstance(t_final, bool) or not isinstance(t_final, (int, float)) or not 0 < t_final <= MAX_HOLD_S:
        raise ValueError(f"t_final: must be in (0, {MAX_HOLD_S:g}] s (got {t_final!r})")
    if isinstance(control_rate_hz, bool) or not isinstance(control_rate_hz, (int, float)) or not 0 < control_rate_hz <= 1e5:
        raise ValueError(f"control_rate_hz: must be in (0, 1e5] (got {control_rate_hz!r})")
    dt = 1.0 / float(control_rate_hz)
    plant = SimulatedPlant(world)
    plant.reset(z0, combination=combination, face=int(face))
    ts, zs, us, cs = [], [], [], []
    n = int(math.ceil(t_final / dt - 1e-9))
    for k in range(n + 1):
        t = k * dt
        s = plant.state()
        u = np.asarray(controller(t, np.array(s.z)), dtype=float).reshape(INPUT_DIM) if k < n else np.zeros(INPUT_DIM)
        ts.append(t); zs.append(s.z); us.append(u); cs.append(s.combination)
        if k == n or plant.step(u, dt).stopped:
            break
    return ClosedLoopRun(np.array(ts), np.array(zs), np.array(us), tuple(cs))


def draw_world(params: Params, rng: np.random.Generator, *, mu_error: float = 0.2,
               m_error: float = 0.1) -> Params:
    """A simulated world: μ and m scaled by uniform draws in ``1 ± mu_error`` / ``1 ± m_error``
    (the inertia with the mass: same shape).

    Examples
    --------
    >>> w = draw_world(Params(), np.random.default_rng(0))
    >>> 1.2 <= w.mu <= 1.8 and 0.0675 <= w.m <= 0.0825 and abs(w.I_o / w.m - Params().I_o / Params().m) < 1e-15
    True
    """
    if not isinstance(params, Params):
        raise ValueError(f"params: expected a Params, got {type(params).__name__}")
    for name, v in (("mu_error", mu_error), ("m_error", m_error)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0.0 <= v < 1.0:
            raise ValueError(f"{name}: must be in [0, 1) (got {v!r})")
    smu, sm = 1.0 + mu_error * rng.uniform(-1, 1), 1.0 + m_error * rng.uniform(-1, 1)
    return Params(**{**params.model_dump(), "mu": params.mu * smu, "m": params.m * sm, "I_o": params.I_o * sm})


def execute(plan: Any, *, world: Params | None = None, camera: Camera | None = Camera(),  # noqa: B008
            feedback: bool = True, controller: PlanController | None = None, control_rate_hz: float = 1000.0,
            hold_s: float = DEFAULT_HOLD_S, seed: int = 0, stop_on_fall: bool = True,
            palm_limits: Any = None, plant: Plant | str | None = None, sensor: Sensor | None = None,
            actuator: Actuator | None = None) -> ExecutionResult:
    """Execute a :class:`~nonprehensile.planning.plan.Plan` (or either planner's result; a
    single-mode plan is one segment) in the simulator — or
    against any :class:`~.plant.Plant` and :class:`~.sensors.Sensor`.

    The loop is :func:`~.runtime.run_loop` over ``plant`` (default a
    :class:`~.plant.SimulatedPlant` of ``world``), ``sensor`` (default a
    :class:`~.sensors.CameraStream` of ``camera``) and the plan's
    :class:`~.runtime.ControlRuntime`; the metrics are computed from the recorded run.

    Parameters
    ----------
    plan : Plan (or a planner's result)
    world : Params, optional
        The simulated world (default the plan's own parameters: no model error).  With a
        ``plant`` given, only what the result records as its world.
    camera : Camera or None
        The object's pose sensor (its noise also sets the estimator's); ``None``: the
        controller sees the true state (the plant's :meth:`~.plant.Plant.state`).
    feedback : bool
        Closed loop (:func:`~.controllers.plan_controller` with feedback) or the plan's
        inputs alone (then the palm coasts after the plan).
    controller : PlanController, optional
        Replaces the default one.
    control_rate_hz : float
        Sampling rate of the controller (zero-order hold), in (0, 1e5].
    hold_s : float
        How long the run goes on after the plan's end, in [0, 60] s (default 3 s:
        ``balance_time_s`` runs from the transition to a fall or the run's end).
    seed : int
        Seeds the camera's noise.
    stop_on_fall : bool
        End the run when the world leaves the plan's last combination after entering it.
    palm_limits : PalmLimits, optional
        What the executed palm path is checked against (default the plan's task's,
        :func:`task_palm_limits`); a run that leaves them has ``limit_violation`` set.
    plant : Plant or str, optional
        What the controller drives (another simulator, a robot); default the simulator.  A
        name (:data:`~.plants.PLANTS`: ``"simulator"``, ``"mujoco"``) builds that plant of
        ``world`` (:func:`~.plants.make_plant`; ``"mujoco"`` needs the ``validation`` extra:
        :class:`~nonprehensile.errors.PlantUnavailable` without it).  The result records its
        name (``plant``).
    sensor : Sensor, optional
        Where the frames come from (a real camera); default ``camera`` run against the plant's
        noise-free object pose.  Needs a ``camera`` (the estimator's model of its noise).
    actuator : Actuator, optional
        The palm's actuator (:mod:`.actuator`: a first-order lag and a latency on the commanded
        acceleration) of the plant built here (``plant`` None or a name); None or off (the
        default): the plant integrates the command itself.  A plant object brings its own
        (give none here).  The result records it (``actuator``).
    """
    segments = plan_segments(plan)
    nominal = plan.params
    if world is None:
        world = nominal
    if not isinstance(world, Params):
        raise ValueError(f"world: expected a Params, got {type(world).__name__}")
    if camera is not None and not isinstance(camera, Camera):
        raise ValueError(f"camera: expected a Camera or None, got {type(camera).__name__}")
    if isinstance(control_rate_hz, bool) or not isinstance(control_rate_hz, (int, float)) or not 0 < control_rate_hz <= 1e5:
        raise ValueError(f"control_rate_hz: must be in (0, 1e5] (got {control_rate_hz!r})")
    if isinstance(hold_s, bool) or not isinstance(hold_s, (int, float)) or not 0 <= hold_s <= MAX_HOLD_S:
        raise ValueError(f"hold_s: must be in [0, {MAX_HOLD_S:g}] s (got {hold_s!r})")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed: must be a non-negative integer (got {seed!r})")
    if controller is not None and not isinstance(controller, PlanController):
        raise ValueError(f"controller: expected a PlanController, got {type(controller).__name__}")
    actuator = actuator_or_none(actuator)
    if actuator is not None and plant is not None and not isinstance(plant, str):
        raise ValueError("actuator: a plant object brings its own actuator (build it with one); "
                         "give an actuator with plant=None or a plant's name")
    if isinstance(plant, str):
        plant = make_plant(plant, world, actuator=actuator)
    if plant is not None and not isinstance(plant, Plant):
        raise ValueError(f"plant: expected a Plant (reset, step, palm, object_pose, state) or one of "
                         f"{', '.join(PLANTS)}, got {type(plant).__name__}")
    if sensor is not None and not isinstance(sensor, Sensor):
        raise ValueError(f"sensor: expected a Sensor (poll) or None, got {type(sensor).__name__}")
    if sensor is not None and camera is None:
        raise ValueError("sensor: needs a camera (the estimator's model of its noise); "
                         "camera=None reads the true state")
    from nonprehensile.planning.palm.limits import PalmLimits

    limit_note = ""
    if palm_limits is None:
        palm_limits, limit_note = task_palm_limits(plan)
    elif not isinstance(palm_limits, PalmLimits):
        raise ValueError(f"palm_limits: expected a PalmLimits, got {type(palm_limits).__name__}")
    runtime = ControlRuntime.for_plan(plan, camera=camera, feedback=feedback, controller=controller, params=nominal,
                                      control_rate_hz=control_rate_hz, hold_s=hold_s)
    if plant is None:
        plant = SimulatedPlant(world, actuator=actuator)
    if sensor is None and camera is not None:
        sensor = CameraStream(camera, seed=np.random.default_rng(seed), dt=runtime.dt)
    record = run_loop(plant, runtime, sensor, stop_on_fall=stop_on_fall)
    return execution_result(record, plan, runtime, palm_limits=palm_limits, world=world, seed=int(seed),
                            feedback=bool(feedback), notes=(limit_note,) if limit_note else (),
                            segments=segments, plant=plant_name(plant), actuator=plant_actuator(plant))


def execution_result(record: RunRecord, plan: Any, runtime: ControlRuntime, *, palm_limits: Any, world: Params,
                     seed: int = 0, feedback: bool = True, notes: tuple[str, ...] = (),
                     segments: Any = None, plant: str = "simulator",
                     actuator: Actuator | None = None) -> ExecutionResult:
    """The :class:`ExecutionResult` of a recorded run (:func:`~.runtime.run_loop`) of ``plan``:
    every metric computed from the record.  ``notes`` (e.g. how the palm limits were chosen)
    go after the run's own and the fall's."""
    segments = plan_segments(plan) if segments is None else segments
    controller = runtime.controller
    planned, t_end = runtime.planned_sequence, runtime.t_end
    last = planned[-1]
    t_arr, z_arr, u_arr, cs = record.t, record.z, record.u, record.combinations
    all_notes = list(record.notes)
    # entering the plan's last combination (at t > 0 unless it is the only one) and leaving it
    # after: scanned over the control periods (a plant's stop row is not one), as the loop did
    t_enter, t_fall = math.nan, math.nan
    for k in range(record.periods):
        t, comb = float(t_arr[k]), cs[k]
        if comb == last and math.isnan(t_enter) and (len(planned) == 1 or t > 0):
            t_enter = t
        if not math.isnan(t_enter) and comb != last:
            t_fall = t
    if not math.isnan(t_fall):
        all_notes.append(f"t={t_fall:.3f}: left {last} (now {cs[-1]})")
    # tracking error over the plan's duration, against the planned COM in W
    ref_t = np.concatenate([s.path.times if i == 0 else s.path.times[1:] for i, s in enumerate(segments)])
    ref_p = np.concatenate([s.path.object_world[:, :2] if i == 0 else s.path.object_world[1:, :2]
                            for i, s in enumerate(segments)])
    # ... up to where the controller follows it (a balance that takes over at the roll's
    # start, plan_controller(balance_from="transition"), does not follow the planned roll)
    inside = t_arr <= getattr(controller, "tail_start", controller.end) + 1e-12
    pos = np.array([object_pose_world(zk)[:2] for zk in z_arr[inside]])
    ref = np.column_stack([np.interp(t_arr[inside], ref_t, ref_p[:, j]) for j in range(2)])
    max_err = float(np.max(np.linalg.norm(pos - ref, axis=1))) if pos.size else math.nan
    goal = segments[-1].path.object_palm[-1]
    zf = z_arr[-1]
    final_err = float(math.hypot(zf[X_O] - goal[0], zf[Y_O] - goal[1]))
    final_ang = float(abs(math.remainder(zf[TH_O] - goal[2], 2 * math.pi)))
    seq = _sequence(cs)
    fell = not math.isnan(t_fall)
    held = seq == planned and not fell and abs(t_arr[-1] - t_end) < 1e-9
    t_stop = t_fall if fell else float(t_arr[-1])
    balance = (t_stop - t_enter) if (last == "FN" and not math.isnan(t_enter)) else 0.0
    # the executed palm path against the task's limits, every sample (the input held from it on)
    violation = palm_limit_violation(t_arr, z_arr, u_arr, palm_limits)
    all_notes.extend(notes)
    if violation is not None:
        all_notes.append(f"t={violation['t']:.3f}: left the palm limits ({violation['why']})")
    # the palm's mean speed over the run's last REST_WINDOW_S: the camera's noise makes the
    # balance's palm jitter (~0.1-0.2 rad/s sample to sample) about a palm that is still
    k0 = int(np.searchsorted(t_arr, t_arr[-1] - REST_WINDOW_S - 1e-12))
    span = float(t_arr[-1] - t_arr[k0])
    if span > 0:
        d = z_arr[-1, PALM] - z_arr[k0, PALM]
        v_end, w_end = float(math.hypot(d[0], d[1]) / span), float(abs(d[2]) / span)
    else:
        v_end, w_end = float(math.hypot(zf[PALM][3], zf[PALM][4])), float(abs(zf[PALM][5]))
    rest = True
    if last == "FN":
        rest = v_end < REST_SPEED_M_S and w_end < REST_ANGULAR_SPEED_RAD_S
        if not rest:
            all_notes.append(f"t={t_arr[-1]:.3f}: the palm not at rest at the end ({v_end:.3g} m/s, {w_end:.3g} rad/s; "
                             f"at rest: < {REST_SPEED_M_S:g} m/s and < {REST_ANGULAR_SPEED_RAD_S:g} rad/s)")
    return ExecutionResult(t_arr, z_arr, u_arr, tuple(cs), record.estimates, seq, planned, bool(held), max_err,
                           final_err, final_ang, t_enter, float(balance), fell, world, int(seed), bool(feedback),
                           tuple(all_notes), record.faces, violation, v_end, w_end, bool(rest), str(plant),
                           actuator_or_none(actuator))
