"""Monte-Carlo robustness study of a plan's execution (issue 10 item 3).

:func:`robustness` executes one plan ``runs`` times with :func:`.execute.execute`, each run in
a world drawn by :func:`.execute.draw_world` (μ and m scaled by uniform draws in
``1 ± mu_error`` / ``1 ± mass_error``) and with its own camera noise, and reports the
success rate with its 95 % Wilson score interval (:func:`scipy.stats.binomtest`) and the
worst runs.

Seeding: run ``k`` of a study with ``seed`` draws everything from
``numpy.random.SeedSequence([seed, k])`` — its first child seeds the world's draw, its second
the camera's noise — so a run depends on ``(seed, k)`` alone: the same seed gives the same
study bit for bit, and the runs may be split across processes (``workers > 1``) with the
same result.

A run **succeeds** when the world went through the planned mode sequence and stayed in its
last combination to the end (``mode_sequence_held``) and, for a plan that ends balanced on a
corner (last combination FN), it stayed balanced ``balance_time_s >= min_balance_s`` after
the transition; with ``max_final_error_m`` given, also when it ended that close to the plan's
end (the slide criterion).  ``balance_time_s`` runs from the transition to the end of the run,
so ``hold_s`` (the time after the plan's end) must leave room for ``min_balance_s``.
"""

from __future__ import annotations

import itertools
import math
import multiprocessing
import signal
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .actuator import Actuator, actuator_or_none
from .execute import DEFAULT_HOLD_S, MAX_HOLD_S, REST_ANGULAR_SPEED_RAD_S, REST_SPEED_M_S, draw_world, execute
from .plants import check_plant
from .sensors import Camera

__all__ = ["RunOutcome", "RobustnessResult", "robustness", "run_seeds", "run_world", "run_succeeded",
           "robustness_study", "robustness_run", "robustness_from_rows", "summary_from_rows", "summary_text",
           "plot_from_rows", "plot_robustness", "STUDY_NAME", "MAX_RUNS", "MAX_WORKERS", "WORST"]

#: cap on the number of runs of one study (~1.5 s each)
MAX_RUNS = 100_000
#: cap on the worker processes
MAX_WORKERS = 64
#: how many runs each worst-case list keeps
WORST = 3
_MAX_SEED = 2**63 - 1
#: the study's default name in a results store
STUDY_NAME = "robustness"


def run_seeds(seed: int, k: int) -> tuple[np.random.SeedSequence, int]:
    """Run ``k``'s two seeds: the world draw's :class:`~numpy.random.SeedSequence` and the
    camera's integer seed (for :func:`.execute.execute`), both children of
    ``SeedSequence([seed, k])``.

    Examples
    --------
    >>> a, ca = run_seeds(0, 1)
    >>> b, cb = run_seeds(0, 1)
    >>> bool(ca == cb and 0 <= ca < 2**63 and a.generate_state(1)[0] == b.generate_state(1)[0])
    True
    """
    world_ss, camera_ss = np.random.SeedSequence([int(seed), int(k)]).spawn(2)
    camera_seed = int(camera_ss.generate_state(1, np.uint64)[0]) >> 1  # execute takes 0 <= seed < 2**63
    return world_ss, camera_seed


def run_world(params: Any, seed: int, k: int, *, mu_error: float = 0.2, mass_error: float = 0.1) -> tuple[Any, int]:
    """Run ``k``'s world (:func:`.execute.draw_world` from its seed) and camera seed: what
    ``execute(plan, world=world, seed=camera_seed, ...)`` needs to repeat that run alone.

    Examples
    --------
    >>> from nonprehensile.model import Params
    >>> w, cam = run_world(Params(), 0, 3)
    >>> (w, cam) == run_world(Params(), 0, 3) and 0.8 <= w.mu / Params().mu <= 1.2
    True
    """
    world_ss, camera_seed = run_seeds(seed, k)
    return draw_world(params, np.random.default_rng(world_ss), mu_error=mu_error, m_error=mass_error), camera_seed


@dataclass(frozen=True)
class RunOutcome:
    """One run of a study: its index, draw and outcome.

    ``run`` the index k; ``mu``, ``m`` the world's friction coefficient and mass (its inertia
    scales with the mass) and ``mu_scale``, ``m_scale`` their ratios to the plan's;
    ``camera_seed`` the camera's noise seed; then the outcome, as
    :meth:`.execute.ExecutionResult.summary` gives it; ``success`` by the study's rule.
    """

    run: int
    mu: float
    m: float
    mu_scale: float
    m_scale: float
    camera_seed: int
    mode_sequence: tuple[str, ...]
    mode_sequence_held: bool
    transition_time_s: float
    balance_time_s: float
    max_tracking_error_m: float
    final_error: float
    final_angle_error_rad: float
    fell: bool
    success: bool
    #: the executed palm path within the task's palm limits and reach (the first sample out:
    #: ``limit_violation``), and after a plan ending in FN the palm at rest at the end
    within_limits: bool = True
    at_rest: bool = True
    limit_violation: dict[str, Any] | None = None

    def draw(self) -> dict[str, Any]:
        return {"mu": self.mu, "m": self.m, "mu_scale": self.mu_scale, "m_scale": self.m_scale,
                "camera_seed": self.camera_seed}

    def outcome(self) -> dict[str, Any]:
        return {"success": self.success, "mode_sequence_held": self.mode_sequence_held,
                "mode_sequence": list(self.mode_sequence),
                "transition_time_s": None if math.isnan(self.transition_time_s) else self.transition_time_s,
                "balance_time_s": self.balance_time_s, "max_tracking_error_m": _json_float(self.max_tracking_error_m),
                "final_error": _json_float(self.final_error),
                "final_angle_error_rad": _json_float(self.final_angle_error_rad), "fell": self.fell,
                "within_limits": self.within_limits, "at_rest": self.at_rest,
                "limit_violation": None if self.limit_violation is None else dict(self.limit_violation)}

    def to_json_dict(self) -> dict[str, Any]:
        return {"run": self.run, "draw": self.draw(), **self.outcome()}


def _json_float(v: float) -> float | None:
    return None if not math.isfinite(v) else v


@dataclass(frozen=True)
class RobustnessResult:
    """A robustness study (immutable).

    Attributes
    ----------
    outcomes : tuple[RunOutcome, ...]
        The finished runs, by index.
    runs_requested, runs_done : int
    interrupted : bool
        Stopped early (Ctrl-C): ``outcomes`` holds the runs that finished.
    planned_sequence : tuple[str, ...]
        The plan's combinations (the last one held to the end).
    ends_balanced : bool
        The plan ends in FN: success also needs ``balance_time_s >= min_balance_s``.
    successes : int
    success_rate : float
        ``successes / runs_done`` (NaN when no run finished).
    ci95 : tuple[float, float] or None
        The 95 % Wilson score interval of the success rate (None when no run finished).
    seed, mu_error, mass_error, size_error, feedback, camera, hold_s, min_balance_s, max_final_error_m
        The study's set-up.
    time_s : float
        Wall-clock time (not compared).
    plant : str
        The plant the runs drove (``"simulator"``, ``"mujoco"``).
    actuator : Actuator or None
        The palm's actuator of every run (:mod:`.actuator`); None: off.
    """

    outcomes: tuple[RunOutcome, ...]
    runs_requested: int
    interrupted: bool
    planned_sequence: tuple[str, ...]
    ends_balanced: bool
    seed: int
    mu_error: float
    mass_error: float
    size_error: float
    feedback: bool
    camera: Camera | None
    hold_s: float
    min_balance_s: float
    max_final_error_m: float | None
    workers: int = field(default=1, compare=False)
    time_s: float = field(default=math.nan, compare=False)
    plant: str = "simulator"
    actuator: Actuator | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "outcomes", tuple(sorted(self.outcomes, key=lambda o: o.run)))
        object.__setattr__(self, "planned_sequence", tuple(self.planned_sequence))

    @property
    def runs_done(self) -> int:
        return len(self.outcomes)

    @property
    def successes(self) -> int:
        return sum(o.success for o in self.outcomes)

    @property
    def success_rate(self) -> float:
        return self.successes / self.runs_done if self.runs_done else math.nan

    @property
    def ci95(self) -> tuple[float, float] | None:
        if not self.runs_done:
            return None
        from scipy.stats import binomtest

        ci = binomtest(self.successes, self.runs_done).proportion_ci(confidence_level=0.95, method="wilson")
        return (float(ci.low), float(ci.high))

    @property
    def balanced(self) -> int | None:
        """For a plan ending balanced: runs that stayed on the corner ``min_balance_s`` after
        the transition and never fell, whatever detour they took before it (e.g. a slip at the
        pivot, FF -> LN -> FN: not a success); None otherwise."""
        if not self.ends_balanced:
            return None
        return sum(o.balance_time_s >= self.min_balance_s and not o.fell for o in self.outcomes)

    @property
    def failures(self) -> tuple[RunOutcome, ...]:
        return tuple(o for o in self.outcomes if not o.success)

    def worst(self, n: int = WORST) -> dict[str, tuple[RunOutcome, ...]]:
        """The ``n`` worst runs by each measure: ``lowest_balance`` (a plan ending balanced
        only), ``largest_tracking_error``, ``largest_final_error``; ties by run index, NaN
        counts as the worst."""

        def big(v: float) -> float:
            return math.inf if math.isnan(v) else v

        out: dict[str, tuple[RunOutcome, ...]] = {}
        if self.ends_balanced:
            out["lowest_balance"] = tuple(sorted(self.outcomes, key=lambda o: (o.balance_time_s, o.run))[:n])
        out["largest_tracking_error"] = tuple(
            sorted(self.outcomes, key=lambda o: (-big(o.max_tracking_error_m), o.run))[:n])
        out["largest_final_error"] = tuple(sorted(self.outcomes, key=lambda o: (-big(o.final_error), o.run))[:n])
        return out

    def summary(self) -> dict[str, Any]:
        """Everything but the per-run list."""
        ci = self.ci95
        cam = self.camera
        return {
            "runs": self.runs_done, "runs_requested": self.runs_requested, "interrupted": self.interrupted,
            "successes": self.successes, "success_rate": _json_float(self.success_rate), "balanced": self.balanced,
            "ci95": None if ci is None else list(ci),
            "success_rule": self.success_rule(),
            "planned_sequence": list(self.planned_sequence), "ends_balanced": self.ends_balanced,
            "seed": self.seed, "mu_error": self.mu_error, "mass_error": self.mass_error,
            "size_error": self.size_error, "feedback": self.feedback,
            "camera": None if cam is None else {"rate_hz": cam.rate_hz, "sigma_position_m": cam.sigma_position_m,
                                                "sigma_angle_rad": cam.sigma_angle_rad,
                                                "latency_frames": cam.latency_frames},
            "hold_s": self.hold_s, "min_balance_s": self.min_balance_s, "max_final_error_m": self.max_final_error_m,
            "plant": self.plant, "actuator": None if self.actuator is None else self.actuator.to_json_dict(),
            "failures": [o.run for o in self.failures],
            "worst": {k: [o.to_json_dict() for o in v] for k, v in self.worst().items()},
            "workers": self.workers, "time_s": self.time_s,
        }

    def success_rule(self) -> str:
        rule = "the planned mode sequence held to the end and the executed palm path within the palm limits and reach"
        if self.ends_balanced:
            rule += (f" and balance_time_s >= {self.min_balance_s:g} s and the palm at rest at the end"
                     f" (< {REST_SPEED_M_S:g} m/s, < {REST_ANGULAR_SPEED_RAD_S:g} rad/s)")
        if self.max_final_error_m is not None:
            rule += f" and final_error <= {self.max_final_error_m:g} m"
        return rule

    def to_json_dict(self) -> dict[str, Any]:
        """The summary and every run (draw and outcome)."""
        return {**self.summary(), "outcomes": [o.to_json_dict() for o in self.outcomes]}


# ------------------------------------------------------------------------------ the runs
def _one_run(plan: Any, k: int, cfg: dict[str, Any]) -> RunOutcome:
    params = plan.params
    world, camera_seed = run_world(params, cfg["seed"], k, mu_error=cfg["mu_error"], mass_error=cfg["mass_error"])
    r = execute(plan, world=world, camera=cfg["camera"], feedback=cfg["feedback"], seed=camera_seed,
                hold_s=cfg["hold_s"], plant=cfg.get("plant", "simulator"), actuator=cfg.get("actuator"))
    ok = run_succeeded(r, min_balance_s=cfg["min_balance_s"], max_final_error_m=cfg["max_final_error_m"])
    return RunOutcome(k, float(world.mu), float(world.m), float(world.mu / params.mu), float(world.m / params.m),
                      camera_seed, tuple(r.mode_sequence), bool(r.mode_sequence_held), float(r.transition_time_s),
                      float(r.balance_time_s), float(r.max_tracking_error_m), float(r.final_error_m),
                      float(r.final_angle_error_rad), bool(r.fell), ok, bool(r.within_limits), bool(r.at_rest),
                      None if r.limit_violation is None else dict(r.limit_violation))


def run_succeeded(r: Any, *, min_balance_s: float = 2.0, max_final_error_m: float | None = None) -> bool:
    """The study's success rule on one :class:`.execute.ExecutionResult`: the planned mode
    sequence held to the end, the executed palm path within the task's palm limits and the
    arm's reach (``within_limits``), after a plan ending in FN the palm at rest at the end
    (``at_rest``), and for a plan ending in FN ``balance_time_s >= min_balance_s``,
    and with ``max_final_error_m`` given ``final_error_m <= max_final_error_m``."""
    ok = bool(r.mode_sequence_held) and bool(getattr(r, "within_limits", True)) and bool(getattr(r, "at_rest", True))
    if r.planned_sequence[-1] == "FN":
        ok = ok and r.balance_time_s >= min_balance_s
    if max_final_error_m is not None:
        ok = ok and r.final_error_m <= max_final_error_m
    return ok


# A worker process's plan and set-up, given once by the pool's initializer.
_WORKER: dict[str, Any] = {}


def _init_worker(plan: Any, cfg: dict[str, Any]) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    _WORKER["plan"], _WORKER["cfg"] = _restore(plan), cfg


def _worker_run(k: int) -> RunOutcome:
    return _one_run(_WORKER["plan"], k, _WORKER["cfg"])


def _portable(plan: Any, method: str) -> Any:
    # fork hands the parent's plan object over as it is; spawn pickles it: a Plan pickles
    # (its Params leaves its compiled cache behind)
    from nonprehensile.planning.plan import as_plan

    return plan if method == "fork" else as_plan(plan)


def _restore(plan: Any) -> Any:
    return plan


def _check_number(name: str, v: Any, low: float, high: float, *, low_open: bool = False,
                  high_open: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or not math.isfinite(v):
        raise ValueError(f"{name}: must be a finite number (got {v!r})")
    if (v <= low if low_open else v < low) or (v >= high if high_open else v > high):
        raise ValueError(f"{name}: must be in {'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'} "
                         f"(got {v!r})")
    return float(v)


def _check_int(name: str, v: Any, low: int, high: int) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not low <= v <= high:
        raise ValueError(f"{name}: must be an integer in [{low:,}, {high:,}] (got {v!r})")
    return int(v)


def robustness(plan: Any, *, runs: int, seed: int = 0, mu_error: float = 0.2, mass_error: float = 0.1,
               size_error: float = 0.0, camera: Camera | None = Camera(), feedback: bool = True,
               hold_s: float = DEFAULT_HOLD_S, min_balance_s: float = 2.0, max_final_error_m: float | None = None,
               progress: Callable[[int, int], None] | None = None, workers: int = 1,
               plant: str = "simulator", actuator: Actuator | None = None) -> RobustnessResult:
    """Execute ``plan`` ``runs`` times under parameter draws and camera noise.

    Parameters
    ----------
    plan : Plan
        Any plan :func:`.execute.execute` accepts (a :class:`~nonprehensile.planning.plan.Plan`,
        or a planner's result)
    runs : int
        Number of runs, in [1, MAX_RUNS].
    seed : int
        The study's seed: run k draws from ``SeedSequence([seed, k])`` (:func:`run_seeds`).
    mu_error, mass_error : float
        Half-widths of the uniform relative draws of μ and m, in [0, 1).
    size_error : float
        The block's size error: only 0 (``draw_world`` draws μ and m only).
    camera : Camera or None
        The pose sensor (default 250 Hz, 1 mm / 1°, one frame late); None: the true state.
    feedback : bool
        Closed loop, or the plan's inputs alone (the open-loop comparison).
    hold_s : float
        Run time after the plan's end, in [0, 60] s.
    min_balance_s : float
        For a plan ending balanced: seconds on the corner after the transition a success needs.
    max_final_error_m : float, optional
        Also require the final position error to be at most this.
    progress : callable(done, total), optional
        Called after every finished run.
    workers : int
        Processes running the runs (``concurrent.futures.ProcessPoolExecutor``); the result
        does not depend on it.
    plant : str
        The plant every run drives, by name (:data:`~.plants.PLANTS`: ``"simulator"``, the
        default, or ``"mujoco"``, which needs the ``validation`` extra).
    actuator : Actuator, optional
        The palm's actuator of every run's plant (:mod:`.actuator`: lag and latency on the
        commanded acceleration); None or off (the default): the command itself.

    Returns
    -------
    RobustnessResult
        With ``interrupted=True`` and the finished runs when stopped by Ctrl-C.

    Examples
    --------
    >>> robustness(None, runs=0)
    Traceback (most recent call last):
    ...
    ValueError: runs: must be an integer in [1, 100,000] (got 0)
    """
    runs = _check_int("runs", runs, 1, MAX_RUNS)
    workers = _check_int("workers", workers, 1, MAX_WORKERS)
    size_error = _check_number("size_error", size_error, 0.0, 1.0, high_open=True)
    if size_error != 0.0:
        raise ValueError("size_error: not supported: control.execute.draw_world draws mu and m only (use 0)")
    cfg = _checked_cfg(seed=seed, mu_error=mu_error, mass_error=mass_error, camera=camera, feedback=feedback,
                       hold_s=hold_s, min_balance_s=min_balance_s, max_final_error_m=max_final_error_m,
                       plant=plant, actuator=actuator)
    seed, mu_error, mass_error, hold_s, min_balance_s, max_final_error_m = (
        cfg[k] for k in ("seed", "mu_error", "mass_error", "hold_s", "min_balance_s", "max_final_error_m"))
    if progress is not None and not callable(progress):
        raise ValueError("progress: expected a callable(done, total) or None")
    if getattr(plan, "params", None) is None:
        raise ValueError("plan: expected a Plan (or a planner's result) with params")
    t0 = time.perf_counter()
    done: list[RunOutcome] = []
    interrupted = False
    workers = min(workers, runs)
    if workers == 1:
        try:
            for k in range(runs):
                done.append(_one_run(plan, k, cfg))
                if progress is not None:
                    progress(len(done), runs)
        except KeyboardInterrupt:
            interrupted = True
    else:
        interrupted = _run_pool(plan, runs, cfg, workers, done, progress)
    if done:
        planned = _planned(plan, done)
    else:
        planned = ()
    return RobustnessResult(tuple(done), runs, interrupted, planned, bool(planned) and planned[-1] == "FN", seed,
                            mu_error, mass_error, size_error, feedback, camera, hold_s, min_balance_s,
                            max_final_error_m, workers, time.perf_counter() - t0, cfg["plant"], cfg["actuator"])


def _planned(plan: Any, done: list[RunOutcome]) -> tuple[str, ...]:
    # the executor's own planned sequence (the last combination held to the end); a run whose
    # sequence held went through exactly it, else ask the controller the executor builds
    for o in done:
        if o.mode_sequence_held:
            return o.mode_sequence
    from .controllers import plan_controller

    ctrl = plan_controller(plan, plan.params)
    seq: list[str] = []
    for c in (*ctrl.combinations, ctrl.tail_combination):
        if not seq or seq[-1] != c:
            seq.append(c)
    return tuple(seq)


def _run_pool(plan: Any, runs: int, cfg: dict[str, Any], workers: int, done: list[RunOutcome],
              progress: Callable[[int, int], None] | None) -> bool:
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    ctx = multiprocessing.get_context(method)
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_init_worker,
                               initargs=(_portable(plan, method), cfg))
    try:
        # one run a worker (and one queued) in flight: after Ctrl-C only those are left to end
        queue = iter(range(runs))
        pending = {pool.submit(_worker_run, k) for k in itertools.islice(queue, workers + 1)}
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for f in sorted(finished, key=lambda f: f.result().run if f.exception() is None else -1):
                done.append(f.result())  # a worker's error is re-raised here
                if progress is not None:
                    progress(len(done), runs)
                k = next(queue, None)
                if k is not None:
                    pending.add(pool.submit(_worker_run, k))
    except KeyboardInterrupt:
        # the queued runs are cancelled; the ones under way (one a worker) end on their own
        # and are dropped (terminating the workers breaks the pool's bookkeeping)
        pool.shutdown(wait=False, cancel_futures=True)
        return True
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)
    if len(done) != runs:  # every run submitted once: anything else is a bug here
        raise RuntimeError(f"robustness: {len(done)} of {runs} runs came back from the workers")
    return False


# ------------------------------------------------------------------------------ the study runner
def _checked_cfg(*, seed: Any, mu_error: Any, mass_error: Any, camera: Any, feedback: Any, hold_s: Any,
                 min_balance_s: Any, max_final_error_m: Any, plant: Any = "simulator",
                 actuator: Any = None) -> dict[str, Any]:
    seed = _check_int("seed", seed, 0, _MAX_SEED)
    mu_error = _check_number("mu_error", mu_error, 0.0, 1.0, high_open=True)
    mass_error = _check_number("mass_error", mass_error, 0.0, 1.0, high_open=True)
    hold_s = _check_number("hold_s", hold_s, 0.0, MAX_HOLD_S)
    min_balance_s = _check_number("min_balance_s", min_balance_s, 0.0, MAX_HOLD_S)
    if max_final_error_m is not None:
        max_final_error_m = _check_number("max_final_error_m", max_final_error_m, 0.0, math.inf, low_open=True)
    if camera is not None and not isinstance(camera, Camera):
        raise ValueError(f"camera: expected a Camera or None, got {type(camera).__name__}")
    if not isinstance(feedback, bool):
        raise ValueError(f"feedback: expected a bool (got {feedback!r})")
    plant = check_plant(plant)  # PlantUnavailable (one line naming the extra) before any run
    actuator = actuator_or_none(actuator)
    return {"seed": seed, "mu_error": mu_error, "mass_error": mass_error, "camera": camera, "feedback": feedback,
            "hold_s": hold_s, "min_balance_s": min_balance_s, "max_final_error_m": max_final_error_m,
            "plant": plant, "actuator": actuator}


def _camera_dict(cam: Camera | None) -> dict[str, Any] | None:
    return None if cam is None else {"rate_hz": cam.rate_hz, "sigma_position_m": cam.sigma_position_m,
                                     "sigma_angle_rad": cam.sigma_angle_rad, "latency_frames": cam.latency_frames}


def robustness_study(plan: Any, *, runs: int, seed: int = 0, mu_error: float = 0.2, mass_error: float = 0.1,
                     camera: Camera | None = Camera(), feedback: bool = True, hold_s: float = DEFAULT_HOLD_S,
                     min_balance_s: float = 2.0, max_final_error_m: float | None = None,
                     name: str = STUDY_NAME, plant: str = "simulator", actuator: Actuator | None = None) -> Any:
    """The study of :func:`robustness` as a :class:`~nonprehensile.studies.Study`: runs
    ``0 ... runs - 1``, each a :class:`~nonprehensile.studies.RunSpec` whose seed is the run
    index k.

    The store checks the plan (a digest of its JSON), the seed and every setting; the number
    of runs may grow.  The plan travels to the workers once, as its JSON dict.

    Examples
    --------
    >>> robustness_study(None, runs=3)
    Traceback (most recent call last):
    ...
    ValueError: plan: expected a plan with params (a Plan)
    """
    import hashlib
    import json

    from nonprehensile.studies.study import RunSpec, Study

    runs = _check_int("runs", runs, 1, MAX_RUNS)
    cfg = _checked_cfg(seed=seed, mu_error=mu_error, mass_error=mass_error, camera=camera, feedback=feedback,
                       hold_s=hold_s, min_balance_s=min_balance_s, max_final_error_m=max_final_error_m,
                       plant=plant, actuator=actuator)
    from nonprehensile.planning.plan import as_plan
    from nonprehensile.planning.plan_file import plan_to_json_dict

    try:
        portable = as_plan(plan)
    except ValueError:
        raise ValueError("plan: expected a plan with params (a Plan)") from None
    # the plan's file JSON names it in the study's definition (floats round-trip exactly)
    text = json.dumps(plan_to_json_dict(portable), sort_keys=True, default=float)
    task = str(portable.task or "plan")
    planned = _planned(plan, [])
    definition = {"plan_kind": portable.level, "plan_digest": hashlib.sha256(text.encode()).hexdigest()[:16],
                  "task": task, "planned_sequence": list(planned),
                  **{k: v for k, v in cfg.items() if k not in ("camera", "plant", "actuator")},
                  "camera": _camera_dict(camera)}
    if cfg["plant"] != "simulator":  # a store written before plants had names holds the simulator's
        definition["plant"] = cfg["plant"]
    if cfg["actuator"] is not None:  # ... and one written before the actuator ran without one
        definition["actuator"] = cfg["actuator"].to_json_dict()
    specs = tuple(RunSpec(name, task.replace(":", "_"), None, k) for k in range(runs))
    return Study(name, "robustness", definition, specs, robustness_run,
                 context={"plan": portable, "digest": definition["plan_digest"], "cfg": cfg})


# a worker's plans, restored once from their JSON (by digest)
_PLANS: dict[str, Any] = {}


def robustness_run(context: dict[str, Any], spec: Any) -> dict[str, Any]:
    """The study's run function: run ``spec.seed`` (the index k) of the study, as a row."""
    plan = _PLANS.get(context["digest"])
    if plan is None:
        plan = _PLANS[context["digest"]] = _restore(context["plan"])
    t0 = time.perf_counter()
    o = _one_run(plan, spec.seed, context["cfg"])
    metrics = {f.name: getattr(o, f.name) for f in _fields(RunOutcome)}
    metrics["mode_sequence"] = list(o.mode_sequence)
    return {"status": "success" if o.success else "failure", "time_s": time.perf_counter() - t0, "compile_s": None,
            "metrics": metrics}


def _fields(cls: Any) -> Any:
    import dataclasses

    return dataclasses.fields(cls)


def _outcome(m: dict[str, Any]) -> RunOutcome:
    values = {}
    import dataclasses

    for f in _fields(RunOutcome):
        if f.name not in m and f.default is not dataclasses.MISSING:  # a row stored before the field
            values[f.name] = f.default
            continue
        v = m[f.name]
        if f.name == "limit_violation":
            v = None if v is None else dict(v)
        elif f.name == "mode_sequence":
            v = tuple(v)
        elif v is None:  # a NaN or inf was stored as null
            v = math.nan
        values[f.name] = v
    return RunOutcome(**values)


def robustness_from_rows(entry: dict[str, Any], rows: list[dict[str, Any]], *, runs_requested: int | None = None,
                         interrupted: bool = False, workers: int = 1, time_s: float = math.nan) -> RobustnessResult:
    """The :class:`RobustnessResult` of a stored robustness study (its rows alone)."""
    d = entry["definition"]
    cam = d["camera"]
    planned = tuple(d["planned_sequence"])
    outcomes = tuple(_outcome(r["metrics"]) for r in rows)
    return RobustnessResult(outcomes, len(outcomes) if runs_requested is None else runs_requested, interrupted,
                            planned, bool(planned) and planned[-1] == "FN", d["seed"], d["mu_error"],
                            d["mass_error"], 0.0, d["feedback"], None if cam is None else Camera(**cam),
                            d["hold_s"], d["min_balance_s"], d["max_final_error_m"], workers, time_s,
                            d.get("plant", "simulator"),
                            None if d.get("actuator") is None else Actuator(**d["actuator"]))


def summary_from_rows(entry: dict[str, Any], rows: list[dict[str, Any]]) -> dict[str, Any]:
    """:meth:`RobustnessResult.summary` of a stored study (``time_s`` the runs' summed time)."""
    r = robustness_from_rows(entry, rows, workers=len({row["worker"] for row in rows}),
                             time_s=float(sum(row["time_s"] or 0.0 for row in rows)))
    return {"task": entry["definition"]["task"], **r.summary()}


def summary_text(entry: dict[str, Any], s: dict[str, Any]) -> list[str]:
    lines = [f"{s['task']}: {s['runs']} runs ({'closed' if s['feedback'] else 'open'} loop; mu ±{100 * s['mu_error']:g} %, "
             f"m ±{100 * s['mass_error']:g} %, seed {s['seed']})"]
    if s["runs"]:
        lo, hi = s["ci95"]
        lines.append(f"  success {s['successes']}/{s['runs']} = {s['success_rate']:.3f} (95 % Wilson interval "
                     f"{lo:.3f}-{hi:.3f}); success: {s['success_rule']}")
        if s["failures"]:
            lines.append("  failed runs: " + ", ".join(str(k) for k in s["failures"][:20])
                         + (f" and {len(s['failures']) - 20} more" if len(s["failures"]) > 20 else ""))
    return lines


def plot_from_rows(entry: dict[str, Any], rows: list[dict[str, Any]]) -> Any:
    """The draws marked by outcome and the balance times (or final errors) of a stored study."""
    r = robustness_from_rows(entry, rows)
    return plot_robustness(r, title=f"{entry['definition']['task']}: {r.successes}/{r.runs_done} succeeded")


def plot_robustness(result: RobustnessResult, title: str | None = None) -> Any:
    """Each run's draw (μ and m scales), marked by its outcome; right: balance times or final errors."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    import numpy as np

    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(10, 4))
    ok = np.array([o.success for o in result.outcomes])
    mu = np.array([o.mu_scale for o in result.outcomes])
    m = np.array([o.m_scale for o in result.outcomes])
    ax0.scatter(mu[ok], m[ok], marker="o", color="tab:green", label="success")
    ax0.scatter(mu[~ok], m[~ok], marker="x", color="tab:red", label="failure")
    ax0.set_xlabel("mu / nominal")
    ax0.set_ylabel("m / nominal")
    ax0.legend(fontsize=8)
    if result.ends_balanced:
        vals = [o.balance_time_s for o in result.outcomes]
        ax1.hist(vals, bins=min(30, max(5, len(vals) // 3)), color="tab:blue")
        ax1.axvline(result.min_balance_s, color="k", ls="--", lw=1)
        ax1.set_xlabel("balance time after the transition (s)")
    else:
        vals = [o.final_error * 1e3 for o in result.outcomes if math.isfinite(o.final_error)]
        ax1.hist(vals, bins=min(30, max(5, len(vals) // 3)), color="tab:blue")
        ax1.set_xlabel("final error (mm)")
    ax1.set_ylabel("runs")
    for ax in (ax0, ax1):
        ax.grid(alpha=0.3)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig

