"""What the viewers read from results: an execution's samples (in memory or from its file), the
world it ran in, the plan file it names, a segment's first sample, and a contact's forces.

:mod:`~nonprehensile.viz.animation` and :mod:`~nonprehensile.viz.time_plots` draw the same
results; reading them here, once, keeps the two pictures of one run from drifting apart.

* :func:`execution_samples`: an execution's samples up to its last finite one, with the
  faces it ran with (recorded by :class:`~nonprehensile.control.execute.ExecutionResult`; an
  older file without them: :func:`~nonprehensile.control.execute.run_faces`).
* :func:`read_trajectory`: the same from an execution file's ``trajectory`` object, each
  error one line naming the field.
* :func:`world_params`, :func:`execution_plan`, :func:`first_face`: the execution's world (the
  plan's parameters with its μ and m), its plan (the file it names, relative to the execution's
  own folder, checked against the task, seed and SHA-256 it records), the plan's first face.
* :func:`plan_reference`: what a file made from a plan file records of it (the writing side).
* :func:`is_simulation`, :func:`read_simulation`: a simulation file (``simulate --out``,
  :data:`SIMULATION_FORMAT`): the scenario's parameters (its object's shape among them), its
  samples and its events.
* :func:`segment_starts`: the first sample of each segment.
* :func:`corner_forces`: the model's contact solve at one point, as ``(f, N)`` per corner.

Examples
--------
>>> import numpy as np
>>> s = execution_samples([0.0, 0.1, 0.2], np.zeros((3, 12)), np.zeros((3, 3)), ["FF"] * 3)
>>> s.t.tolist(), s.faces.tolist()
([0.0, 0.1, 0.2], [0, 0, 0])
>>> segment_starts([0, 0, 1, 1, 1, 2]).tolist()
[0, 2, 5]
"""

from __future__ import annotations

import hashlib
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["ExecutionSamples", "frozen", "freeze_fields", "execution_samples", "read_trajectory", "world_params", "find_plan",
           "PLAN_FIELDS", "file_sha256", "relative_path", "plan_reference", "is_execution", "execution_plan", "first_face", "segment_starts", "corner_forces"]
__all__ += ["SIMULATION_FORMAT", "SIMULATION_VERSION", "is_simulation", "read_simulation"]  # simulation files


def frozen(a: Any, dtype: Any = np.float64) -> NDArray[Any]:
    """A read-only copy of ``a``."""
    out = np.array(a, dtype=dtype)
    out.setflags(write=False)
    return out


def freeze_fields(obj: Any, floats: tuple[str, ...] = (), ints: tuple[str, ...] = (), bools: tuple[str, ...] = (),
                  tuples: tuple[str, ...] = ()) -> None:
    """In a frozen dataclass's ``__post_init__``: the named fields become read-only float, int
    or bool arrays, or tuples (a result's data cannot be changed after it is made)."""
    for names, dtype in ((floats, np.float64), (ints, np.int64), (bools, np.bool_)):
        for name in names:
            object.__setattr__(obj, name, frozen(getattr(obj, name), dtype))
    for name in tuples:
        object.__setattr__(obj, name, tuple(getattr(obj, name)))


@dataclass(frozen=True)
class ExecutionSamples:
    """An execution's samples (read-only): times ``t`` (N,), states ``z`` (N, 12), the input
    ``u`` (N, 3) held from each sample on, the world's ``combinations`` and ``faces`` there."""

    t: NDArray[np.float64]
    z: NDArray[np.float64]
    u: NDArray[np.float64]
    combinations: tuple[str, ...]
    faces: NDArray[np.int64]


def execution_samples(t: Any, z: Any, u: Any, combinations: Any, faces: Any = None, *, face0: int | None = None,
                      where: str = "", params: Any = None) -> ExecutionSamples:
    """An execution's samples up to its last finite one (a simulation that stopped on a NaN
    state is shown up to there), with its faces (``None``: inferred by
    :func:`~nonprehensile.control.execute.run_faces`, the first run's face ``face0`` where
    given, the faces those of ``params``'s shape, default ``Params()``).  The arrays must agree
    in length (one ``ValueError`` line after ``where``)."""
    from nonprehensile.control.execute import run_faces

    t, z, u = np.asarray(t, dtype=float), np.asarray(z, dtype=float), np.asarray(u, dtype=float)
    combinations = tuple(str(c) for c in combinations)
    n = len(combinations)
    if t.shape != (n,) or z.shape != (n, 12) or u.shape != (n, 3) or n == 0:
        raise ValueError(f"{where}trajectory: t, z, u and combinations must have one entry per sample "
                         "(and one at least)")
    ok = np.isfinite(t) & np.all(np.isfinite(z), axis=1) & np.all(np.isfinite(u), axis=1)
    m = n if ok.all() else int(np.argmin(ok))
    if m == 0:
        raise ValueError(f"{where}trajectory: the first sample is not finite")
    if np.any(np.diff(t[:m]) < 0):
        raise ValueError(f"{where}trajectory.t: must be non-decreasing")
    if faces is None:
        from nonprehensile.model import Params

        faces = run_faces(Params() if params is None else params, z[:m], combinations[:m], face0)
    faces = np.asarray(faces)
    if faces.shape != (n,) and faces.shape != (m,):
        raise ValueError(f"{where}trajectory.faces: expected one face per sample ({n}), got shape {faces.shape}")
    return ExecutionSamples(frozen(t[:m]), frozen(z[:m]), frozen(u[:m]), combinations[:m],
                            frozen(faces[:m], np.int64))


def _rows(value: Any, width: int | None, name: str) -> NDArray[np.float64]:
    what = "numbers" if width is None else f"rows of {width} numbers"
    try:
        arr = np.array([np.nan if v is None else v for v in value] if width is None else
                       [[np.nan if v is None else v for v in row] for row in value], dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected {what}") from None
    if (width is None and arr.ndim != 1) or (width is not None and (arr.ndim != 2 or arr.shape[1] != width)):
        raise ValueError(f"{name}: expected {'a list of numbers' if width is None else what}")
    return arr


def read_trajectory(data: Any, where: str = "", *, face0: int | None = None, params: Any = None) -> ExecutionSamples:
    """The samples of an execution file's JSON object (``execute --out``: its ``trajectory``
    holds ``t``, ``z``, ``u``, ``combinations`` and, since they are recorded, ``faces``), up to
    the last finite one.  Errors are one-line ``ValueError`` s naming the field, after ``where``.

    Examples
    --------
    >>> read_trajectory({"trajectory": {"t": [0.0], "z": [[0.0] * 12], "u": [[0.0] * 3],
    ...                                 "combinations": ["XX"]}}, "run.json: ")
    Traceback (most recent call last):
    ...
    ValueError: run.json: trajectory.combinations.0: unknown combination 'XX'
    """
    from nonprehensile.model.constants import COMBINATIONS

    if not isinstance(data, dict):
        raise ValueError(f"{where}expected a JSON object")
    tr = data.get("trajectory")
    if not isinstance(tr, dict):
        raise ValueError(f"{where}trajectory: missing (not an execution file: `execute --out DIR` writes one)")
    for key in ("t", "z", "u", "combinations"):
        if not isinstance(tr.get(key), list):
            raise ValueError(f"{where}trajectory.{key}: expected a list")
    t = _rows(tr["t"], None, f"{where}trajectory.t")
    z = _rows(tr["z"], 12, f"{where}trajectory.z")
    u = _rows(tr["u"], 3, f"{where}trajectory.u")
    for i, c in enumerate(tr["combinations"]):
        if c not in COMBINATIONS:
            raise ValueError(f"{where}trajectory.combinations.{i}: unknown combination {c!r}")
    faces = tr.get("faces")
    if faces is not None and not (isinstance(faces, list) and all(
            isinstance(f, int) and not isinstance(f, bool) for f in faces)):
        raise ValueError(f"{where}trajectory.faces: expected a list of whole numbers")
    return execution_samples(t, z, u, tr["combinations"], faces, face0=face0, where=where, params=params)


def world_params(base: Any, world: Any, where: str = "") -> Any:
    """The world an execution ran in: ``base`` (its plan's parameters) with the world's μ and m,
    the inertia scaled with the mass (as :func:`~nonprehensile.control.execute.draw_world`
    draws it; ``m_scale``, where the file has it, is the mass's scale)."""
    from nonprehensile.model import Params

    if not isinstance(world, dict):
        raise ValueError(f"{where}world: missing")
    try:
        mu = float(world["mu"])
        m_scale = float(world.get("m_scale", float(world["m"]) / base.m))
    except (KeyError, TypeError, ValueError) as exc:
        raise ValueError(f"{where}world: expected mu, m (and m_scale) numbers ({exc})") from None
    return Params(**{**base.model_dump(), "mu": mu, "m": base.m * m_scale, "I_o": base.I_o * m_scale})


#: What a file made from a plan file records of it (:func:`plan_reference`): the path, relative to the
#: recording file's own folder, and the plan's task, seed and the SHA-256 of its bytes.
PLAN_FIELDS = ("plan", "plan_task", "plan_seed", "plan_sha256")


def file_sha256(path: str | os.PathLike[str]) -> str:
    """The SHA-256 of a file's bytes, as 64 hex digits."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def relative_path(target: str | os.PathLike[str], folder: str | os.PathLike[str]) -> str:
    """``target`` named relative to ``folder`` (where a file written into ``folder`` will find it
    from itself, wherever the two are moved together); absolute where no relative path exists
    (another drive).  The folders are resolved (symbolic links followed), the target's own name
    is kept as it is (a plan that is itself a link stays that link)."""
    target = Path(target)
    where = Path(os.path.realpath(target.parent)) / target.name
    try:
        return os.path.relpath(where, os.path.realpath(folder))
    except ValueError:  # pragma: no cover - another drive (Windows)
        return str(where)


def plan_reference(plan_file: str | os.PathLike[str], folder: str | os.PathLike[str], plan: Any) -> dict[str, Any]:
    """What a file written into ``folder`` (``execute --out DIR``'s ``execution.json``) records of
    the plan file it ran: ``plan``, the path relative to ``folder`` (:func:`relative_path`), and the
    plan's ``plan_task``, ``plan_seed`` and ``plan_sha256`` (:func:`file_sha256`), by which a reader
    refuses another plan found there (:func:`execution_plan`)."""
    return {"plan": relative_path(plan_file, folder), "plan_task": getattr(plan, "task", None),
            "plan_seed": getattr(plan, "seed", None), "plan_sha256": file_sha256(plan_file)}


def find_plan(given: str, execution_path: str | Path) -> Path | None:
    """The plan file an older execution file (one without ``plan_sha256``) names, looked for
    beside the execution only, never in the current folder: in its folder or the one above, by
    the path or by its name; ``None`` if none is there.  (Such files recorded the path as typed,
    relative to the folder ``execute`` was run in, usually the execution folder's parent.)"""
    p, here = Path(given), Path(execution_path).parent
    for cand in (here / p, here / p.name, here.parent / p, here.parent / p.name):
        if cand.is_file():
            return cand
    return None


def _what(task: Any, seed: Any) -> str:
    return f"task {task if task is not None else '(none)'}, seed {seed}"


def _check_task_seed(data: dict, plan: Any, where: str) -> None:
    for key, attr in (("plan_task", "task"), ("plan_seed", "seed")):
        if key in data and data[key] != getattr(plan, attr, None):
            raise ValueError(f"{where} is the plan of {_what(plan.task, plan.seed)}, not the one the execution "
                             f"ran ({_what(data.get('plan_task'), data.get('plan_seed'))})")


#: The ``format`` and ``version`` a simulation file (``simulate --out``) says it is: besides the
#: summary and the ``trajectory``, it records the scenario's ``params`` (``Params.to_dict``: the
#: object's ``polygon`` among them), so that it is drawn from its own data.
SIMULATION_FORMAT, SIMULATION_VERSION = "nonprehensile-simulation", 1


def is_simulation(data: Any) -> bool:
    """Whether a read JSON document is a simulation file (``simulate --out``)."""
    return isinstance(data, dict) and data.get("format") == SIMULATION_FORMAT


def read_simulation(data: Any, where: str = "") -> tuple[Any, ExecutionSamples, tuple[tuple[float, bool], ...]]:
    """``(params, samples, jumps)`` of a simulation file's JSON object: the scenario's
    :class:`~nonprehensile.model.Params` (its ``params``), the samples up to the last finite one
    (:func:`read_trajectory`) and the events' times with whether each was an impact.  Errors are
    one-line ``ValueError`` s naming the field, after ``where``.

    Examples
    --------
    >>> read_simulation({"format": SIMULATION_FORMAT, "version": 1}, "traj.json: ")
    Traceback (most recent call last):
    ...
    ValueError: traj.json: params: missing (a file of `simulate --out` of this version records its scenario's params)
    """
    from nonprehensile.model import Params

    if not is_simulation(data):
        raise ValueError(f"{where}format: expected {SIMULATION_FORMAT!r} (a file of `simulate --out`)")
    if data.get("version") != SIMULATION_VERSION:
        raise ValueError(f"{where}version: expected {SIMULATION_VERSION} (got {data.get('version')!r})")
    raw = data.get("params")
    if not isinstance(raw, dict):
        raise ValueError(f"{where}params: missing (a file of `simulate --out` of this version records its "
                         "scenario's params)")
    try:
        params = Params.from_mapping(raw)
    except ValueError as exc:
        raise ValueError(f"{where}params.{exc}") from None
    samples = read_trajectory(data, where, params=params)
    events = data["trajectory"].get("events", [])
    if not isinstance(events, list) or not all(
            isinstance(e, dict) and isinstance(e.get("t"), (int, float)) and not isinstance(e.get("t"), bool)
            and isinstance(e.get("impact"), bool) for e in events):
        raise ValueError(f"{where}trajectory.events: expected a list of {{t, impact, ...}} objects")
    jumps = tuple((float(e["t"]), bool(e["impact"])) for e in events if float(e["t"]) <= float(samples.t[-1]))
    return params, samples, jumps


def is_execution(data: Any) -> bool:
    """Whether a read JSON document is an execution file (``execute --out``): it has a
    ``trajectory`` and no ``format`` (plan and simulation files say their format)."""
    return isinstance(data, dict) and "trajectory" in data and "format" not in data


def execution_plan(data: Any, execution_path: str | os.PathLike[str], plan_path: str | os.PathLike[str] | None = None,
                   *, required: bool = True) -> tuple[Any, Path | None]:
    """The plan an execution file's JSON object ``data`` ran, and its file: ``(plan, path)``.

    ``plan_path`` (``--plan``) is used where given; its task and seed must be the recorded ones.
    Otherwise the file's ``plan`` is resolved against the execution file's own folder, never
    the current one: the file must be there and, where the execution records them
    (:func:`plan_reference`), its SHA-256, task and seed must be the recorded ones.  An older
    execution file (no ``plan_sha256``) is looked for beside it (:func:`find_plan`).  Errors are
    one-line ``ValueError`` s naming the execution file and the field (``plan``); with
    ``required=False`` an older file whose plan is not there (or does not load) gives
    ``(None, None)``.
    """
    from nonprehensile.planning.plan_file import load_plan

    src = f"{os.fspath(execution_path)}: "
    if not isinstance(data, dict):
        raise ValueError(f"{src}expected a JSON object")
    if plan_path is not None:
        plan = load_plan(plan_path)
        _check_task_seed(data, plan, f"--plan: {os.fspath(plan_path)}")
        return plan, Path(plan_path)
    given = data.get("plan")
    if not isinstance(given, str) or not given.strip() or "\0" in given:
        if not required and given is None:
            return None, None
        raise ValueError(f"{src}plan: the execution names no plan file (give its plan with --plan)")
    digest = data.get("plan_sha256")
    if digest is None:  # an older file: beside the execution, by path or by name
        found = find_plan(given, execution_path)
        if found is None:
            if not required:
                return None, None
            raise ValueError(f"{src}plan: its plan file {given!r} was not found beside the execution (give it "
                             "with --plan)")
        try:
            plan = load_plan(found)
        except ValueError:
            if not required:
                return None, None
            raise
        _check_task_seed(data, plan, f"{src}plan: {found}")
        return plan, found
    if not (isinstance(digest, str) and len(digest) == 64 and all(c in "0123456789abcdef" for c in digest)):
        raise ValueError(f"{src}plan_sha256: expected 64 hex digits (the SHA-256 of the plan file)")
    found = Path(execution_path).parent / given
    try:
        ok = found.is_file()
    except (OSError, ValueError):
        ok = False
    if not ok:
        raise ValueError(f"{src}plan: its plan file {given!r} was not found (relative to the execution's "
                         f"folder: {found}; give it with --plan)")
    if file_sha256(found) == digest:
        return load_plan(found), found
    try:
        other: Any = load_plan(found)
    except ValueError:
        other = None
    if other is not None:
        _check_task_seed(data, other, f"{src}plan: {found}")  # another task or seed: said so
    raise ValueError(f"{src}plan: {found} is not the plan the execution ran (its SHA-256 differs from "
                     f"plan_sha256: re-planned or edited since; give the plan with --plan)")


def first_face(plan: Any) -> int | None:
    """The face a :class:`~nonprehensile.planning.plan.Plan` starts on (its first segment's);
    ``None`` without a plan or a segment."""
    if plan is None:
        return None
    from nonprehensile.planning.plan import as_plan

    segs = as_plan(plan).segments
    return int(segs[0].face) if segs else None


def segment_starts(segment: Any) -> NDArray[np.int64]:
    """The index of each segment's first sample (``segment`` non-decreasing)."""
    seg = np.asarray(segment)
    return np.flatnonzero(np.r_[True, np.diff(seg) != 0]).astype(np.int64)


def corner_forces(params: Any, z: Any, u: Any, combination: str, face: int) -> tuple[Any, NDArray[np.float64]]:
    """The model's contact solve at ``(z, u)`` in ``combination`` on ``face``
    (:func:`~nonprehensile.model.dynamics.contact_dynamics`) and the force on the block at
    corners A and B as rows ``(f, N)`` in M (NaN for a corner out of contact, or both where the
    solve is singular).

    Examples
    --------
    >>> from nonprehensile.model import Params
    >>> from nonprehensile.model.state import flat_rest_state
    >>> p = Params()
    >>> sol, fn = corner_forces(p, flat_rest_state(p), np.zeros(3), "FN", 0)
    >>> bool(np.isnan(fn[1]).all()), bool(fn[0, 1] > 0)
    (True, True)
    """
    from nonprehensile.model.dynamics import contact_dynamics

    sol = contact_dynamics(params, np.asarray(z, dtype=float), np.asarray(u, dtype=float), combination, int(face))
    out = np.full((2, 2), math.nan)
    if not sol.singular:
        for i, corner in enumerate("AB"):
            if combination[i] != "N":
                out[i] = np.asarray(sol.forces[corner], dtype=float)
    return sol, out
