"""Animation of a plan or a closed-loop execution, drawn from result data only.

A :class:`Motion` is what an animation shows, taken from a result: the samples' times, the
model states ``z`` (N, 12), the palm acceleration held from each sample on, the combination
and face held there, and the segment each sample belongs to.  It is made from a plan
(:class:`~nonprehensile.planning.plan.Plan`, single- or multi-mode), a closed-loop
:class:`~nonprehensile.control.execute.ExecutionResult`, a forward simulation
(:class:`~nonprehensile.model.simulator.ModelTrajectory`, with its parameters) (:func:`motion_of`),
or from the files the command line writes (:func:`load_motion`: ``plan --out``, ``execute
--out``, ``simulate --out``).  The object is drawn as its own outline: the corners of the shape
of the result's parameters (``params.shape.vertices``, any convex polygon) placed in W.

A frame is a pure function of the motion and the frame's time (:func:`frame_at`): the state
is interpolated linearly between the two samples of one segment around ``t`` (a jump is never
interpolated across: at a jump's time the later segment shows), the step's input and
combination are those of the sample before ``t``, and the contact forces are the model's own
contact solve (:func:`nonprehensile.model.dynamics.contact_dynamics`, whose FF normals are the
grasp's, :func:`~nonprehensile.model.dynamics.grasp_normal_forces`) at the step's two ends
under its input, the points :func:`~nonprehensile.planning.margins.plan_margins` checks,
interpolated the same way.  Each corner in contact
gets the two edges of its friction cone (``atan μ`` either side of the palm's normal, from
:func:`~nonprehensile.model.geometry.friction_cone`) and the force on the block there, both drawn
from the corner, one length scale for the whole animation (the largest force of the motion, or
the block's in-plane weight if larger, is drawn as long as the cone edges).

:class:`Animator` draws the frames (palm, block, cones, forces, the combination, the mode, the
time, a mode timeline with a cursor) and :func:`save_animation` writes a GIF (Pillow) or an MP4
(ffmpeg from ``imageio-ffmpeg``) atomically, resampled at ``fps`` frames per second of motion
time (:func:`frame_times`, at most ``max_frames`` frames).

Examples
--------
>>> from nonprehensile.planning.registry import plan
>>> motion = motion_of(plan("grasp-8.2", seed=0, keep_tree=False))
>>> motion.kind, motion.combinations[0], round(motion.duration, 2)
('plan', 'FF', 1.32)
>>> len(frame_times(motion, fps=30))           # 0, 1/30, ..., 1.3 s, and the end
41
>>> fr = frame_at(motion, 0.5)
>>> fr.combination, [c.corner for c in fr.contacts], all(c.inside_cone for c in fr.contacts)
('FF', ['A', 'B'], True)
"""

from __future__ import annotations

import math
import os
import tempfile
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nonprehensile.viz.data import (corner_forces, execution_plan, execution_samples, first_face, freeze_fields,
                                    read_trajectory)
from nonprehensile.viz.data import frozen as _frozen
from nonprehensile.viz.data import is_execution, is_simulation, read_simulation, segment_starts, world_params

__all__ = [
    "Motion",
    "NothingToAnimate",
    "Contact",
    "Frame",
    "Animator",
    "motion_of",
    "motion_from_execution_json",
    "motion_from_simulation_json",
    "load_motion",
    "frame_times",
    "frame_rate",
    "auto_timing",
    "animation_timing",
    "Timing",
    "MAX_FRAME_S",
    "GIF_MIN_DELAY_S",
    "frame_at",
    "peak_force",
    "save_animation",
    "ANIMATION_FORMATS",
    "DEFAULT_FPS",
    "MAX_FRAMES",
]

#: frames per second of motion time, by default
DEFAULT_FPS = 30.0
#: the most frames an animation holds (longer motions are sampled more sparsely)
MAX_FRAMES = 600
#: the file suffixes :func:`save_animation` writes
ANIMATION_FORMATS = ("gif", "mp4")


class NothingToAnimate(ValueError):
    """A plan without a step (one not solved may have none): ``result`` is the plan."""

    def __init__(self, message: str, result: Any) -> None:
        super().__init__(message)
        self.result = result


@dataclass(frozen=True)
class Motion:
    """What an animation shows, from a result (module docstring).

    Attributes
    ----------
    kind : str
        ``"plan"``, ``"hybrid plan"``, ``"execution"`` or ``"simulation"``.
    title : str
        A one-line name of the result (task, planner, seed).
    params : nonprehensile.model.Params
        The parameters the forces are computed in (an execution's: its world's); the object
        is drawn as the outline of their shape.
    t : (N,) array
        Sample times, non-decreasing (equal at a jump).
    z : (N, 12) array
        The model state at each sample.
    u : (N, 3) array
        The palm acceleration held from each sample to the next one of its segment.
    combinations : tuple of str
        The combination held from each sample on.
    faces : (N,) int array
        The face the block rests on (which corners play A and B) from each sample on.
    segment : (N,) int array
        The segment of each sample; states are interpolated only within one segment.
    jumps : tuple of (float, bool)
        The jumps' times and whether each was an impact.
    goal_box : ((x_lo, y_lo), (x_hi, y_hi)) or None
        The goal region of the block's centre in W, where the result states one there (a
        grasp plan: its goal and tolerance).
    """

    kind: str
    title: str
    params: Any
    t: NDArray[np.float64]
    z: NDArray[np.float64]
    u: NDArray[np.float64]
    combinations: tuple[str, ...]
    faces: NDArray[np.int64]
    segment: NDArray[np.int64]
    jumps: tuple[tuple[float, bool], ...] = ()
    goal_box: tuple[tuple[float, float], tuple[float, float]] | None = None
    _starts: Any = field(init=False, default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        freeze_fields(self, floats=("t", "z", "u"), ints=("faces", "segment"), tuples=("combinations",))
        object.__setattr__(self, "jumps", tuple((float(a), bool(b)) for a, b in self.jumps))
        n = self.t.shape[0]
        if n < 1:
            raise ValueError("motion: no samples")
        if self.z.shape != (n, 12) or self.u.shape != (n, 3) or len(self.combinations) != n \
                or self.faces.shape != (n,) or self.segment.shape != (n,):
            raise ValueError("motion: t, z, u, combinations, faces and segment must have one row per sample")
        if not (np.all(np.isfinite(self.t)) and np.all(np.isfinite(self.z)) and np.all(np.isfinite(self.u))):
            raise ValueError("motion: t, z and u must be finite")
        if np.any(np.diff(self.t) < 0) or np.any(np.diff(self.segment) < 0):
            raise ValueError("motion: t and segment must be non-decreasing")
        # the first sample of each segment, for the lookup of a time
        object.__setattr__(self, "_starts", _frozen(segment_starts(self.segment), np.int64))

    @property
    def start(self) -> float:
        return float(self.t[0])

    @property
    def end(self) -> float:
        return float(self.t[-1])

    @property
    def duration(self) -> float:
        return self.end - self.start

    def runs(self) -> list[tuple[float, float, str]]:
        """The combinations in order as ``(t_from, t_to, combination)``, consecutive equal
        ones merged (the mode timeline)."""
        out: list[tuple[float, float, str]] = []
        for k, c in enumerate(self.combinations):
            t_to = float(self.t[k + 1]) if k + 1 < len(self.combinations) else self.end
            if out and out[-1][2] == c:
                out[-1] = (out[-1][0], t_to, c)
            else:
                out.append((float(self.t[k]), t_to, c))
        return [r for r in out if r[1] > r[0]] or out[-1:]

    def sample_interval(self, t: float) -> tuple[int, float]:
        """``(k, a)``: time ``t`` lies between samples ``k`` and ``k + 1`` of one segment, a
        fraction ``a`` in [0, 1] of the way (``a = 0`` and ``k`` the last sample at or past the
        end). At a jump's time the later segment's first sample is taken."""
        t = float(t)
        if not math.isfinite(t):
            raise ValueError(f"t: must be finite (got {t!r})")
        if t >= self.end:
            return self.t.shape[0] - 1, 0.0
        if t <= self.start:
            return 0, 0.0
        # the last segment starting at or before t, then the step within it
        s = int(np.searchsorted(self.t[self._starts], t, side="right")) - 1
        lo = int(self._starts[s])
        hi = int(self._starts[s + 1]) - 1 if s + 1 < len(self._starts) else self.t.shape[0] - 1
        k = min(int(np.searchsorted(self.t[lo:hi + 1], t, side="right")) - 1 + lo, hi)
        if k >= hi:
            return hi, 0.0
        span = float(self.t[k + 1] - self.t[k])
        return k, (0.0 if span <= 0.0 else min(max((t - float(self.t[k])) / span, 0.0), 1.0))

    def state_at(self, t: float) -> NDArray[np.float64]:
        """The state at ``t``: linear between the samples around it in its segment."""
        k, a = self.sample_interval(t)
        if a == 0.0:
            return np.array(self.z[k])
        return (1.0 - a) * self.z[k] + a * self.z[k + 1]


@dataclass(frozen=True)
class Contact:
    """One corner in contact in a frame: its role (``"A"``/``"B"``), its letter in the
    combination (F fixed, L/R sliding), its position in W, the force on the block there in
    M axes ``(f, N)`` and in W, the unit edges of its friction cone in W (rows: the cone's left
    and right edge), and whether the force lies in the cone (tolerance 1e-9 N)."""

    corner: str
    letter: str
    position: NDArray[np.float64]
    force_palm: tuple[float, float]
    force_world: NDArray[np.float64]
    cone_world: NDArray[np.float64]
    inside_cone: bool


@dataclass(frozen=True)
class Frame:
    """What one frame shows at time ``t`` (:func:`frame_at`): the state, input, combination,
    mode, face and segment there, the palm's and the block's outlines in W (their corners,
    counterclockwise), the corners in contact, and whether the model finds the combination
    consistent there."""

    t: float
    z: NDArray[np.float64]
    u: NDArray[np.float64]
    combination: str
    mode: str
    face: int
    segment: int
    palm: NDArray[np.float64]
    block: NDArray[np.float64]
    contacts: tuple[Contact, ...]
    consistent: bool


def _palm_outline(params: Any, z: NDArray[np.float64]) -> NDArray[np.float64]:
    from nonprehensile.model.geometry import palm_to_world

    lm, wm = float(params.l_m), float(params.w_m)
    return palm_to_world(z, np.array([[-lm, -wm], [lm, -wm], [lm, wm], [-lm, wm]]))


def frame_at(motion: Motion, t: float) -> Frame:
    """The frame at time ``t`` (clipped to the motion's span): a pure function of the motion.

    Examples
    --------
    >>> from nonprehensile.planning.hybrid.planner import plan_hybrid
    >>> m = motion_of(plan_hybrid("grasp-roll-8.3", seed=0))
    >>> f = frame_at(m, 0.9)
    >>> f.combination, f.mode, [c.corner for c in f.contacts]      # rolling about corner A
    ('FN', 'roll', ['A'])
    >>> bool(f.contacts[0].force_palm[1] > 0)                        # the palm pushes the block
    True
    """
    from nonprehensile.model.constants import MODE_OF
    from nonprehensile.model.geometry import (
        corner_positions_palm, corner_positions_world, friction_cone, palm_to_world, rotation,
    )
    from nonprehensile.model.layout import TH_M

    p = motion.params
    t = min(max(float(t), motion.start), motion.end)
    k, a = motion.sample_interval(t)
    z = motion.state_at(t)
    u = np.array(motion.u[k])
    comb, face = motion.combinations[k], int(motion.faces[k])
    # the model's contact solve at the step's two ends under its input (the points
    # plan_margins checks), interpolated: a convex combination of two forces in a cone stays
    # in it, where a solve at the interpolated state need not be consistent
    ends = [corner_forces(p, motion.z[k], u, comb, face)]
    if a > 0.0:
        ends.append(corner_forces(p, motion.z[k + 1], u, comb, face))
    forces = ends[0][1] if a == 0.0 else (1.0 - a) * ends[0][1] + a * ends[1][1]
    corners = palm_to_world(z, corner_positions_palm(p, z, face))
    rot = rotation(float(z[TH_M]))
    cone = friction_cone(float(p.mu)) @ rot.T  # the cone's edges turned from M into W
    contacts = []
    if not any(sol.singular for sol, _ in ends):
        for i, corner in enumerate("AB"):
            letter = comb[i]
            if letter == "N":
                continue
            f, n = float(forces[i, 0]), float(forces[i, 1])
            inside = n >= -1e-9 and abs(f) <= float(p.mu) * n + 1e-9
            contacts.append(Contact(corner, letter, _frozen(corners[i]), (f, n), _frozen(rot @ forces[i]),
                                    _frozen(cone), bool(inside)))
    consistent = all(sol.consistent for sol, _ in ends)
    return Frame(t=t, z=_frozen(z), u=_frozen(u), combination=comb, mode=MODE_OF[comb], face=face,
                 segment=int(motion.segment[k]), palm=_frozen(_palm_outline(p, z)),
                 block=_frozen(corner_positions_world(p, z)), contacts=tuple(contacts),
                 consistent=bool(consistent))


def peak_force(motion: Motion) -> float:
    """The largest contact force (N) of the motion: the model's solve at both ends of every
    step, as :func:`frame_at` interpolates between them (0 without contact)."""
    p, peak, n = motion.params, 0.0, len(motion.t)
    for k, comb in enumerate(motion.combinations):
        if comb == "NN":
            continue
        ends = [k] + ([k + 1] if k + 1 < n and motion.segment[k + 1] == motion.segment[k] else [])
        for j in ends:
            _, forces = corner_forces(p, motion.z[j], motion.u[k], comb, int(motion.faces[k]))
            norms = np.hypot(forces[:, 0], forces[:, 1])
            if np.any(np.isfinite(norms)):
                peak = max(peak, float(np.nanmax(norms)))
    return peak


def frame_times(motion: Motion, fps: float = DEFAULT_FPS, max_frames: int = MAX_FRAMES) -> NDArray[np.float64]:
    """The frames' times: every ``1 / fps`` seconds of motion time from its start, and its end;
    when that is more than ``max_frames``, ``max_frames`` times evenly from start to end.

    Examples
    --------
    >>> m = Motion("plan", "", None, [0.0, 0.1], np.zeros((2, 12)), np.zeros((2, 3)), ("FF", "FF"), [0, 0], [0, 0])
    >>> frame_times(m, fps=20).tolist()
    [0.0, 0.05, 0.1]
    >>> frame_times(m, fps=1000, max_frames=3).tolist()
    [0.0, 0.05, 0.1]
    """
    if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not math.isfinite(fps) or fps <= 0:
        raise ValueError(f"fps: must be a positive number (got {fps!r})")
    if isinstance(max_frames, bool) or not isinstance(max_frames, (int, np.integer)) or max_frames < 2:
        raise ValueError(f"max_frames: must be an integer >= 2 (got {max_frames!r})")
    t0, t1 = motion.start, motion.end
    if t1 <= t0:
        return _frozen([t0])
    n = int(math.floor((t1 - t0) * fps * (1 + 1e-12))) + 1
    times = t0 + np.arange(n) / float(fps)
    if t1 - times[-1] > 1e-9 / fps:
        times = np.r_[times, t1]  # the end state is always shown
    if times.shape[0] > max_frames:
        times = np.linspace(t0, t1, int(max_frames))
    return _frozen(times)


#: an animation made with :func:`auto_timing` lasts at least this long (s) and plays this many frames a second
MIN_PLAY_S, PLAY_FPS = 2.0, 30.0


def auto_timing(duration: float) -> tuple[float, float]:
    """``(fps, speed)`` for a motion of ``duration`` seconds: played at :data:`PLAY_FPS`
    frames a second, in real time when it lasts :data:`MIN_PLAY_S` or more, slowed down to
    last that long otherwise (a 0.4 s toss plays in 2 s).

    Examples
    --------
    >>> auto_timing(3.12), auto_timing(0.5)
    ((30.0, 1.0), (120.0, 0.25))
    """
    if not math.isfinite(duration) or duration < 0:
        raise ValueError(f"duration: must be a finite number >= 0 (got {duration!r})")
    speed = 1.0 if duration >= MIN_PLAY_S else max(duration / MIN_PLAY_S, 1e-3)
    return PLAY_FPS / speed, speed


def frame_rate(motion: Motion, fps: float = DEFAULT_FPS, max_frames: int = MAX_FRAMES) -> float:
    """Frames per second of motion time of :func:`frame_times`: ``fps``, or fewer where
    ``max_frames`` caps them (then the frames are evenly spread over the motion)."""
    n = len(frame_times(motion, fps, max_frames))
    uncapped = len(frame_times(motion, fps, max_frames=int(motion.duration * fps) + 3))
    return (n - 1) / motion.duration if n < uncapped else float(fps)


#: the longest a frame is shown (s): a GIF delay is a 16-bit count of centiseconds (655.35 s),
#: and ffmpeg writes no MP4 much slower than that; the same bound for both formats
MAX_FRAME_S = 655.35
#: the shortest GIF frame delay (s): delays are whole centiseconds and browsers show one under
#: 20 ms as 100 ms, so a GIF plays at most 50 frames a second (more are dropped, keeping the speed)
GIF_MIN_DELAY_S = 0.02


@dataclass(frozen=True)
class Timing:
    """How an animation is sampled and played (:func:`animation_timing`): the frames' motion
    times, ``rate`` frames per second of motion time, asked to play ``speed`` times real time
    (``play_fps`` frames a second); ``dropped`` when the format made fewer frames than ``fps``
    asked (a GIF plays at most 50 a second); ``durations_ms`` each GIF frame's delay (whole
    centiseconds, each frame starting at its motion time over ``speed`` rounded to the
    centisecond, so that rounding does not accumulate; at least 20 ms; the last frame, the end
    held before the loop, one frame period); ``played_speed`` the speed the file really plays
    at, from its first frame to its last (``speed``, but where a GIF's 20 ms floor slows a short
    animation down; a GIF drops the step before the end where the end would follow it in under
    20 ms)."""

    times: NDArray[np.float64]
    rate: float
    speed: float
    dropped: bool
    durations_ms: tuple[int, ...] = ()

    @property
    def play_fps(self) -> float:
        return self.rate * self.speed

    @property
    def played_speed(self) -> float:
        span = float(self.times[-1] - self.times[0])
        if span <= 0 or not self.durations_ms:  # an MP4 plays at its constant rate
            return self.speed
        return span / (sum(self.durations_ms[:-1]) / 1000.0)


def _gif_durations(times: NDArray[np.float64], speed: float, period_s: float) -> tuple[int, ...]:
    floor_cs = int(round(GIF_MIN_DELAY_S * 100))
    cs = np.rint((np.asarray(times) - times[0]) / speed * 100.0).astype(np.int64)  # each frame's start, cs
    steps = np.maximum(np.diff(cs), floor_cs)
    hold = max(floor_cs, int(round(period_s * 100)))
    return tuple(int(d) * 10 for d in np.r_[steps, hold])


def animation_timing(motion: Motion, *, fps: float = DEFAULT_FPS, speed: float = 1.0,
                     max_frames: int = MAX_FRAMES, fmt: str = "gif") -> Timing:
    """The frames of ``motion`` at ``fps`` frames per second of motion time (at most
    ``max_frames``) played ``speed`` times real time in the format ``fmt`` (``gif``/``mp4``).

    A GIF shows at most 50 frames a second (delays are whole centiseconds, browsers show one
    under 20 ms as 100 ms): faster, frames are dropped so that the playback speed holds
    (``dropped``). A frame shown longer than :data:`MAX_FRAME_S` is refused (``ValueError``
    naming ``fps``).

    Examples
    --------
    >>> m = Motion("plan", "", None, [0.0, 1.0], np.zeros((2, 12)), np.zeros((2, 3)), ("FF", "FF"), [0, 0], [0, 0])
    >>> t = animation_timing(m, fps=1000, speed=100)
    >>> len(t.times), t.rate, t.dropped, t.durations_ms, t.played_speed  # 1 s in 20 ms, not 10
    (2, 0.5, True, (20, 20), 50.0)
    >>> t = animation_timing(m, fps=30)
    >>> t.durations_ms[:4], sum(t.durations_ms[:-1]), t.played_speed
    ((30, 40, 30, 30), 1000, 1.0)
    """
    if fmt not in ANIMATION_FORMATS:
        raise ValueError(f"fmt: must be one of {', '.join(ANIMATION_FORMATS)} (got {fmt!r})")
    if isinstance(speed, bool) or not isinstance(speed, (int, float)) or not math.isfinite(speed) or speed <= 0:
        raise ValueError(f"speed: must be a positive number (got {speed!r})")
    speed = float(speed)
    asked = frame_rate(motion, fps, max_frames)
    use = float(fps)
    if fmt == "gif" and asked * speed > 1.0 / GIF_MIN_DELAY_S * (1 + 1e-12):
        use = 1.0 / (GIF_MIN_DELAY_S * speed)
    times = frame_times(motion, use, max_frames)
    rate = frame_rate(motion, use, max_frames)
    if 1.0 / (rate * speed) > MAX_FRAME_S:
        raise ValueError(f"fps: {fps:g} frames a second of the motion played at {speed:g} x real time shows "
                         f"each frame for {1.0 / (rate * speed):.4g} s, longer than a frame can last "
                         f"({MAX_FRAME_S} s, a GIF's longest delay): fps x speed must be at least "
                         f"{1.0 / MAX_FRAME_S:.3g}")
    durations: tuple[int, ...] = ()
    if fmt == "gif":
        if len(times) > 2 and (times[-1] - times[-2]) / speed < GIF_MIN_DELAY_S:
            times = np.r_[times[:-2], times[-1]]  # the end too soon after the last step to be shown apart
        durations = _gif_durations(times, speed, 1.0 / (rate * speed))
    return Timing(_frozen(times), rate, speed, rate < asked * (1 - 1e-12), durations)


# ------------------------------------------------------------------------ from results

def _plan_motion(plan: Any) -> Motion:
    from nonprehensile.planning.plan import as_plan

    plan = as_plan(plan)
    pieces = [(s.path, int(s.face)) for s in plan.segments]
    kind = "hybrid plan" if plan.multi_mode else "plan"
    jumps = tuple((float(j.t), bool(j.impact)) for j in plan.jumps)
    t, z, u, c, f, s = [], [], [], [], [], []
    for i, (path, face) in enumerate(pieces):
        k_steps = path.n_steps
        if k_steps < 1:
            continue
        acc = np.asarray(path.palm_accel)
        for k in range(k_steps + 1):
            step = min(k, k_steps - 1)  # the end node shows the last step's input
            t.append(float(path.times[k])); z.append(np.asarray(path.z[k])); u.append(acc[step])
            c.append(str(path.combinations[step])); f.append(face); s.append(i)
    if not t:
        raise NothingToAnimate("path: the plan has no steps (nothing to animate)", plan)
    status = getattr(plan.status, "value", plan.status)
    title = f"{plan.task or 'plan'}: {plan.planner}, seed {plan.seed}, {status}"
    box = None
    goal = plan.diagnostics.goal
    if not plan.multi_mode and plan.segments[0].mode == "grasp" and goal is not None:
        # a grasp plans the block's pose in W (others: in M)
        from nonprehensile.planning.search.layout import PS_X, PS_Y

        g, tol = np.asarray(goal), np.asarray(plan.diagnostics.tolerance)
        box = ((float(g[PS_X] - tol[PS_X]), float(g[PS_Y] - tol[PS_Y])),
               (float(g[PS_X] + tol[PS_X]), float(g[PS_Y] + tol[PS_Y])))
    return Motion(kind, title, plan.params, t, np.array(z), np.array(u), c, f, s, jumps, box)


def _execution_motion(samples: Any, world: Any, title: str) -> Motion:
    return Motion("execution", title, world, samples.t, samples.z, samples.u, samples.combinations, samples.faces,
                  np.zeros(len(samples.combinations), int))


def _simulation_motion(samples: Any, params: Any, jumps: Any, title: str) -> Motion:
    return Motion("simulation", title, params, samples.t, samples.z, samples.u, samples.combinations, samples.faces,
                  np.zeros(len(samples.combinations), int), jumps)


def motion_of(result: Any, *, plan: Any = None, title: str | None = None, params: Any = None) -> Motion:
    """The :class:`Motion` of a plan (single- or multi-mode), of an execution or of a forward
    simulation.

    Parameters
    ----------
    result : Plan (or a planner's result), ExecutionResult or ModelTrajectory
    plan : Plan (or a planner's result), optional
        For an execution, the plan it executed (its task, in the title); the faces are the
        execution's own.
    title : str, optional
        Replaces the result's own one-line title.
    params : Params
        For a simulation (a :class:`~nonprehensile.model.simulator.ModelTrajectory`, which does
        not hold them), the parameters it ran with: required.

    Examples
    --------
    >>> from nonprehensile.model import Params
    >>> from nonprehensile.model.scenarios import load_scenario
    >>> from nonprehensile.model.simulator import simulate
    >>> sc = load_scenario("hexagon-roll")
    >>> traj = simulate(sc.model_params, sc.initial_state(), sc.palm_input, sc.duration)
    >>> m = motion_of(traj, params=sc.model_params, title="hexagon-roll")
    >>> m.kind, m.params.shape.n_faces, sorted(set(m.faces.tolist()))
    ('simulation', 6, [0, 1, 2])
    >>> frame_at(m, 0.2).block.shape                    # the hexagon's six corners in W
    (6, 2)
    """
    from nonprehensile.model.simulator import ModelTrajectory
    from nonprehensile.planning.plan import is_plan_source

    if is_plan_source(result):
        m = _plan_motion(result)
        return m if title is None else replace(m, title=str(title))
    if isinstance(result, ModelTrajectory):
        if params is None:
            raise ValueError("params: a simulation's motion needs the parameters it ran with")
        samples = execution_samples(result.t, result.z, result.u, result.combinations, result.faces, params=params)
        jumps = tuple((float(e.t), bool(e.impact)) for e in result.events if e.t <= samples.t[-1])
        return _simulation_motion(samples, params, jumps, "simulation" if title is None else str(title))
    from nonprehensile.control.execute import ExecutionResult

    if not isinstance(result, ExecutionResult):
        raise ValueError(f"result: expected a Plan (or a planner's result), an ExecutionResult or a "
                         f"ModelTrajectory (got {type(result).__name__})")
    loop = "closed loop" if result.feedback else "open loop"
    held = "held" if result.mode_sequence_held else "not held"
    task = getattr(plan, "task", None) or "plan"
    name = title or f"{task}: execution ({loop}, seed {result.seed}): {' -> '.join(result.mode_sequence)}, {held}"
    samples = execution_samples(result.t, result.z, result.u, result.combinations, result.faces, params=result.world)
    return _execution_motion(samples, result.world, name)


def motion_from_execution_json(data: Any, plan: Any, where: str = "") -> Motion:
    """The motion of an execution file (``execute --out DIR``'s ``execution.json``), with the
    plan it executed (its parameters, less the world's drawn μ and m, and its first face).

    An execution that ended on a non-finite state (a simulation stopped) is shown up to its
    last finite sample. Errors are one-line ``ValueError`` s naming the field, after ``where``.
    """
    # an older file has no faces
    samples = read_trajectory(data, where, face0=first_face(plan), params=getattr(plan, "params", None))
    params = world_params(plan.params, data.get("world"), where)
    seq = data.get("mode_sequence")
    held = data.get("mode_sequence_held")
    loop = {True: "closed loop", False: "open loop"}.get(data.get("feedback"), "")
    draw = data.get("draw") if isinstance(data.get("draw"), dict) else {}
    how = ", ".join(x for x in (loop, f"seed {draw['seed']} run {draw['run']}" if {"seed", "run"} <= set(draw) else "")
                    if x)
    title = f"{getattr(plan, 'task', None) or 'plan'}: execution" + (f" ({how})" if how else "")
    if isinstance(seq, list):
        title += ": " + " -> ".join(map(str, seq))
    if isinstance(held, bool):
        title += ", held" if held else ", not held"
    return _execution_motion(samples, params, title)


def motion_from_simulation_json(data: Any, where: str = "") -> Motion:
    """The motion of a simulation file (``simulate --out``): its scenario's parameters (the
    object's shape among them), samples and events, all from the file
    (:func:`~nonprehensile.viz.data.read_simulation`).  Errors are one-line ``ValueError`` s
    naming the field, after ``where``."""
    params, samples, jumps = read_simulation(data, where)
    scenario = data.get("scenario") if isinstance(data.get("scenario"), str) else "scenario"
    combs = samples.combinations
    seq = [combs[0]] + [combs[k] for k in range(1, len(combs)) if combs[k] != combs[k - 1]]
    shown = " -> ".join(seq) if len(seq) <= 6 else " -> ".join(seq[:3] + ["..."] + seq[-2:])
    return _simulation_motion(samples, params, jumps, f"{scenario}: simulation, {shown}")


def load_motion(path: str | os.PathLike[str], *, plan_path: str | os.PathLike[str] | None = None) -> tuple[Motion, Any]:
    """Read a plan file (either kind, any version), an execution file or a simulation file;
    ``(motion, result)`` where ``result`` is the :class:`~nonprehensile.planning.plan.Plan` (a
    plan file), the execution's JSON object (with its plan under ``"_plan"``) or the simulation's
    JSON object.

    For an execution file the plan it executed is ``plan_path`` or, without it, the file its
    ``plan`` field names, relative to the execution file's own folder (never the current one),
    refused when it is not the plan the execution records (its task, seed and SHA-256:
    :func:`~nonprehensile.viz.data.execution_plan`). Errors are one-line ``ValueError`` s naming
    the file and the field.
    """
    from nonprehensile.files import read_json
    from nonprehensile.planning.plan_file import load_plan

    path = Path(path)
    data = read_json(path)
    if is_simulation(data):
        if plan_path is not None:
            raise ValueError(f"{path}: --plan is only for an execution file (this is a simulation)")
        return motion_from_simulation_json(data, f"{path}: "), data
    if is_execution(data):
        plan, plan_path = execution_plan(data, path, plan_path)
        motion = motion_from_execution_json(data, plan, f"{path}: ")
        return motion, {**data, "_plan": plan, "_plan_path": str(plan_path)}
    if plan_path is not None:
        raise ValueError(f"{path}: --plan is only for an execution file (this is a plan)")
    plan = load_plan(path)  # any version
    try:
        return _plan_motion(plan), plan
    except NothingToAnimate as exc:
        raise NothingToAnimate(f"{path}: {exc}", plan) from None


# ------------------------------------------------------------------------------ drawing

def _mode_colors() -> dict[str, str]:
    from nonprehensile.viz.hybrid_plan import MODE_COLORS

    return dict(MODE_COLORS)


class Animator:
    """Draws the frames of a motion on one matplotlib figure (:meth:`draw` for a time).

    The view is fixed for the whole motion (every sample's palm and block, with room for
    the cones), with equal axes in metres (W, y up the incline); under it a mode timeline
    with a cursor at the frame's time. The artists are attributes (``palm``, ``block``:
    polygons; ``forces`` (arrows), ``cones`` (two lines each), by corner; ``arrow_ends``: each
    drawn arrow's tail and tip in W) so that a test can read a frame back.

    Examples
    --------
    >>> from nonprehensile.planning.registry import plan
    >>> anim = Animator(motion_of(plan("grasp-8.2", seed=0, keep_tree=False)))
    >>> fr = anim.draw(0.5)
    >>> np.allclose(anim.block.get_xy()[:4], fr.block)
    True
    >>> anim.close()
    """

    #: the layout, in inches: the frame's width, the band above the view (title, status,
    #: legend), below it (its axis labels), the timeline and under it (its labels, the note)
    _WIDTH, _TOP, _BELOW, _TIMELINE, _BOTTOM, _LEFT, _RIGHT = 6.4, 1.05, 0.55, 0.32, 0.5, 0.75, 0.15

    def __init__(self, motion: Motion, *, dpi: float = 100) -> None:
        import matplotlib

        matplotlib.use("Agg", force=False)
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from matplotlib.lines import Line2D
        from matplotlib.patches import FancyArrowPatch, Polygon

        from nonprehensile.model.constants import MODE_OF
        from nonprehensile.model.geometry import corner_positions_world

        self.motion = motion
        p = motion.params
        colors = _mode_colors()

        # one force scale for the whole motion: the largest force (or the weight) = cone length
        self.cone_length = 1.6 * float(np.max(np.abs(p.shape.vertices)))  # the largest half-extent
        f_max = max(float(p.m * p.g), peak_force(motion))
        blocks = [corner_positions_world(p, zk) for zk in motion.z]
        self.force_ref_N = f_max
        self.metres_per_newton = self.cone_length / f_max

        # the fixed view: every sample's palm and block, and the cones' reach, widened to the
        # view's aspect so that the axes are equal (metres) and the limits hold
        pts = np.vstack([np.vstack([_palm_outline(p, zk) for zk in motion.z]), np.vstack(blocks),
                         np.zeros((0, 2)) if motion.goal_box is None else np.array(motion.goal_box)])
        lo, hi = pts.min(axis=0) - self.cone_length, pts.max(axis=0) + self.cone_length
        w_in = self._WIDTH - self._LEFT - self._RIGHT
        h_in = float(np.clip(w_in * (hi[1] - lo[1]) / (hi[0] - lo[0]), 2.4, 6.0))
        want = h_in / w_in  # height over width of the view, in metres too
        span = hi - lo
        if span[1] < want * span[0]:
            grow = 0.5 * (want * span[0] - span[1])
            lo[1], hi[1] = lo[1] - grow, hi[1] + grow
        else:
            grow = 0.5 * (span[1] / want - span[0])
            lo[0], hi[0] = lo[0] - grow, hi[0] + grow
        height = self._TOP + h_in + self._BELOW + self._TIMELINE + self._BOTTOM
        self.fig = Figure(figsize=(self._WIDTH, height), dpi=dpi)
        FigureCanvasAgg(self.fig)  # its canvas: the Agg renderer (pixels, blitting), no pyplot
        fx, fy = 1.0 / self._WIDTH, 1.0 / height
        ax = self.ax = self.fig.add_axes((self._LEFT * fx, (self._BOTTOM + self._TIMELINE + self._BELOW) * fy,
                                          w_in * fx, h_in * fy))
        tl = self.timeline = self.fig.add_axes((self._LEFT * fx, self._BOTTOM * fy, w_in * fx, self._TIMELINE * fy))
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("x (m), W", fontsize=8, labelpad=2)
        ax.set_ylabel("y (m), W: up the incline", fontsize=8, labelpad=2)
        ax.grid(alpha=0.25)
        ax.tick_params(labelsize=7)

        self.palm = Polygon(np.zeros((4, 2)), closed=True, fc="0.55", ec="0.2", lw=1.0, zorder=2)
        self.block = Polygon(np.zeros((4, 2)), closed=True, fc="tab:blue", ec="k", lw=1.0, alpha=0.45, zorder=3)
        ax.add_patch(self.palm)
        ax.add_patch(self.block)
        handles = []
        if motion.goal_box is not None:
            from matplotlib.patches import Rectangle

            (x0, y0), (x1, y1) = motion.goal_box
            self.goal = Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ec="tab:purple", ls="--", lw=1.0, zorder=1)
            ax.add_patch(self.goal)
            handles.append(Line2D([], [], color="tab:purple", ls="--", lw=1.0, label="goal box of the centre"))
        (self.path_line,) = ax.plot([], [], "-", color="0.4", lw=0.8, zorder=1, label="block's COM so far")
        self.cones: dict[str, list[Any]] = {}
        self.forces: dict[str, Any] = {}
        for corner in "AB":
            self.cones[corner] = [ax.plot([], [], "-", color="tab:green", lw=1.2, zorder=4)[0] for _ in range(2)]
            arrow = FancyArrowPatch((0, 0), (0, 0), arrowstyle="-|>", mutation_scale=8, color="tab:red",
                                    lw=1.6, zorder=5, shrinkA=0, shrinkB=0)
            ax.add_patch(arrow)
            self.forces[corner] = arrow
        # the top band: the title, the time / combination / forces (left), the legend (right)
        top = 1.0 - 0.12 * fy
        self.title = self.fig.text(0.5, top, motion.title, fontsize=9, ha="center", va="top")
        self.status = self.fig.text(self._LEFT * fx, top - 0.3 * fy, "", fontsize=8, family="monospace", va="top")
        handles = [Line2D([], [], color="tab:green", lw=1.2, label=f"friction cone (mu = {p.mu:.3g})"),
                   Line2D([], [], color="tab:red", lw=1.6, marker=">", markersize=4,
                          label=f"contact force ({self.force_ref_N:.2g} N = cone edge)"),
                   Line2D([], [], color="0.4", lw=0.8, label="block's centre of mass, so far"), *handles]
        self.legend = self.fig.legend(handles=handles, loc="upper right", bbox_to_anchor=(1.0 - 0.05 * fx, top - 0.22 * fy),
                                      fontsize=7, frameon=False, borderaxespad=0.0, handlelength=1.6)
        self.note = self.fig.text(1.0 - 0.05 * fx, 0.04 * fy, f"air table tilted {p.incline_deg:.3g} deg: in-plane "
                                  f"gravity g = {p.g:.3g} m/s^2 along -y", fontsize=7, ha="right", va="bottom",
                                  color="0.3")

        # the mode timeline: one bar per run of a combination, jumps marked, a cursor
        for t0, t1, comb in motion.runs():
            tl.axvspan(t0, t1, color=colors[MODE_OF[comb]], alpha=0.55, lw=0)
            if t1 - t0 > 0.06 * max(motion.duration, 1e-9):  # at the run's start: clear of a centred cursor
                tl.text(t0 + 0.01 * motion.duration, 0.5, comb, ha="left", va="center", fontsize=7)
        for tj, impact in motion.jumps:
            tl.axvline(tj, color="k", lw=0.8, ls="-" if impact else ":")
        tl.set_xlim(motion.start, max(motion.end, motion.start + 1e-9))
        tl.set_ylim(0, 1)
        tl.set_yticks([])
        tl.tick_params(labelsize=7)
        tl.set_xlabel("t (s); mode timeline", fontsize=7, labelpad=1)
        self.cursor = tl.axvline(motion.start, color="k", lw=1.5)
        self._com = None
        self.arrow_ends: dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]] = {}

    def draw(self, t: float) -> Frame:
        """Put the frame at time ``t`` on the figure; returns what it shows."""
        from nonprehensile.model.geometry import object_pose_world

        fr = frame_at(self.motion, t)
        self.palm.set_xy(fr.palm)
        self.block.set_xy(fr.block)
        self.block.set_facecolor(_mode_colors()[fr.mode])
        if self._com is None:  # the COM of every sample, once
            self._com = np.array([object_pose_world(zk)[:2] for zk in self.motion.z])
        shown = self.motion.t <= fr.t + 1e-12
        com = np.vstack([self._com[shown], object_pose_world(fr.z)[:2]])
        self.path_line.set_data(com[:, 0], com[:, 1])
        touching = {c.corner: c for c in fr.contacts}
        self.arrow_ends = {}
        for corner in "AB":
            c = touching.get(corner)
            lines, arrow = self.cones[corner], self.forces[corner]
            if c is None:
                for ln in lines:
                    ln.set_data([], [])
                arrow.set_visible(False)
                continue
            for ln, edge in zip(lines, c.cone_world):
                end = c.position + self.cone_length * edge
                ln.set_data([c.position[0], end[0]], [c.position[1], end[1]])
            tip = c.position + self.metres_per_newton * c.force_world
            arrow.set_positions(tuple(c.position), tuple(tip))
            arrow.set_visible(True)
            self.arrow_ends[corner] = (np.array(c.position), tip)
        forces = "\n".join(f"{c.corner}: f {c.force_palm[0]:+.3f} N, N {c.force_palm[1]:.3f} N" for c in fr.contacts)
        self.status.set_text(f"t = {fr.t:6.3f} s   {fr.combination} ({fr.mode})"
                             + (f"   segment {fr.segment + 1}" if len(self.motion._starts) > 1 else "")
                             + (f"\n{forces}" if forces else "\nno contact")
                             + ("" if fr.consistent else "  (model: not consistent here)"))
        self.cursor.set_xdata([fr.t, fr.t])
        return fr

    def _dynamic(self) -> list[Any]:
        """The artists a frame changes (everything else is the fixed background)."""
        return [self.palm, self.block, self.path_line, *self.cones["A"], *self.cones["B"], self.forces["A"],
                self.forces["B"], self.status, self.cursor]

    def rgba(self, t: float) -> NDArray[np.uint8]:
        """The frame at ``t`` as an RGBA image (H, W, 4): the fixed background is rendered once
        and the frame's artists drawn over a copy of it (as matplotlib's blitting does), about
        ten times faster than drawing the whole figure; the pixels are those of a full draw up
        to anti-aliasing."""
        canvas = self.fig.canvas
        size = tuple(int(round(v)) for v in self.fig.bbox.size)
        if getattr(self, "_background", None) is None or self._background[0] != size:
            dynamic = self._dynamic()
            for a in dynamic:
                a.set_animated(True)  # left out of the background
            try:
                canvas.draw()
                self._background = (size, canvas.copy_from_bbox(self.fig.bbox))
            finally:
                for a in dynamic:
                    a.set_animated(False)  # a full draw (savefig, the writers) shows them
        self.draw(t)
        canvas.restore_region(self._background[1])
        for a in self._dynamic():
            if a.get_visible():
                self.fig.draw_artist(a)
        return np.array(canvas.buffer_rgba(), dtype=np.uint8)

    def png(self, t: float) -> bytes:
        """The frame at ``t`` as PNG bytes (:meth:`rgba`)."""
        import io

        from PIL import Image

        buf = io.BytesIO()
        Image.fromarray(self.rgba(t), "RGBA").convert("RGB").save(buf, format="PNG")
        return buf.getvalue()

    def close(self) -> None:
        """Free the figure (it is not registered with pyplot: nothing else to do)."""
        self.fig.clear()


def save_animation(motion: Motion, path: str | os.PathLike[str], *, fps: float = DEFAULT_FPS,
                   speed: float = 1.0, max_frames: int = MAX_FRAMES, dpi: float = 80,
                   option: str = "--out") -> int:
    """Write the animation of ``motion`` to ``path`` (``.gif`` or ``.mp4``), atomically: a
    temporary file in the target's folder, renamed over it when complete. Returns the number
    of frames.

    ``fps`` frames per second of motion time (:func:`frame_times`), played ``speed`` times
    real time (0.25: four times slower), as :func:`animation_timing` says (a GIF plays at most
    50 frames a second: fewer frames then; a frame lasting over 655.35 s is refused).
    """
    from matplotlib.animation import FFMpegWriter, PillowWriter
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from nonprehensile.output import OutputError, OutputWriteError, check_output, new_file_mode

    target = check_output(path, option, allow_stdout=False)
    suffix = Path(target.given).suffix.lower().lstrip(".")
    if suffix not in ANIMATION_FORMATS:
        raise OutputError(f"{option}: unsupported animation format '.{suffix}' (supported: .gif, .mp4)")
    timing = animation_timing(motion, fps=fps, speed=speed, max_frames=max_frames, fmt=suffix)
    times, play_fps = timing.times, timing.play_fps
    anim = Animator(motion, dpi=dpi)
    if suffix == "gif":

        class _GifWriter(PillowWriter):
            def finish(self) -> None:
                # matplotlib's finish, each frame with its own delay (whole centiseconds) in
                # place of its one int(1000 / fps)
                first = self._frames[0]
                save = first.save
                first.save = lambda fp, **kw: save(fp, **{**kw, "duration": list(timing.durations_ms)})
                try:
                    PillowWriter.finish(self)
                finally:
                    del first.save

        writer: Any = _GifWriter(fps=play_fps)
    else:
        import imageio_ffmpeg
        import matplotlib

        matplotlib.rcParams["animation.ffmpeg_path"] = imageio_ffmpeg.get_ffmpeg_exe()
        # players expect yuv420p, which needs even sizes: pad by a pixel where needed
        writer = FFMpegWriter(fps=play_fps, codec="libx264",
                              extra_args=["-pix_fmt", "yuv420p", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"])
    dest = target.path
    assert dest is not None
    fd, tmp = tempfile.mkstemp(dir=dest.parent, prefix=f".{dest.name}.", suffix=f".{suffix}")
    os.close(fd)
    try:
        # The writer grabs each frame from a figure holding only the frame's pixels, drawn by
        # Animator.rgba over its cached background: a full redraw of the frame's figure for
        # every frame (what FuncAnimation.save does) costs six times as much.
        first = anim.rgba(float(times[0]))
        h, w = first.shape[:2]
        screen = Figure(figsize=(w / dpi, h / dpi), dpi=dpi)
        FigureCanvasAgg(screen)
        image = screen.figimage(first, xo=0, yo=0, origin="upper")
        with writer.saving(screen, tmp, dpi):
            for k, t in enumerate(times):
                if k:
                    image.set_data(anim.rgba(float(t)))
                writer.grab_frame()
        try:
            mode = os.stat(dest).st_mode & 0o7777
        except OSError:
            mode = new_file_mode()
        os.chmod(tmp, mode)
        os.replace(tmp, dest)
    except OSError as exc:
        raise OutputWriteError(exc.errno, f"{option}: cannot write {target.given} ({exc.strerror or exc})") from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
        anim.close()
    return int(len(times))
