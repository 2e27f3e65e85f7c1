"""Forward hybrid simulation of the palm–object system on the generic core.

The hybrid automaton has one mode per (combination, face): the flow map is the
combination's contact dynamics (:func:`~nonprehensile.model.dynamics.state_derivative`),
its jump sets are the combination's guards (:func:`~nonprehensile.model.guards.guards`:
separation, slip, stick, impact, flip, palm end, and in flight the turn onto the next face)
and its jump maps are the identity (a change of contact pattern, or of the face below a
flying object) or the plastic frictional impact
(:func:`~nonprehensile.model.impacts.impact`), followed by mode selection at the new state.

Mode selection after a jump never picks silently. When exactly one combination is
consistent it is taken. Otherwise a documented rule decides and a note is recorded:

* **several** consistent (e.g. the seed's u = −g, or slide-roll and flight in the Painlevé
  regime): prefer the jumping guard's own targets, then the combination that keeps the most
  contacts (rigid contact persists unless forced to break), then :data:`COMBINATIONS` order;
* **none** consistent (Painlevé inconsistency of a sliding corner): a *tangential impact*
  — an impulsive transition to sticking at the touching corners (the impact map with
  zero normal approach velocity) — and selection again; if still none, the run ends.
"""

from __future__ import annotations

import math
import os
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nonprehensile import checks
from nonprehensile.hybrid import Guard as CoreGuard
from nonprehensile.hybrid import (
    HybridSystem,
    Mode,
    PiecewiseConstantInput,
    Priority,
    Termination,
)
from nonprehensile.hybrid import compiled as HC
from nonprehensile.hybrid import simulate as simulate_hybrid
from nonprehensile.hybrid.simulator import SegmentResult
from nonprehensile.model import _kernels as K
from nonprehensile.model.dynamics import COMBINATIONS, CORNERS, MODE_OF, _common, _kernel_pk, _kernels, combination_id
from nonprehensile.model.geometry import face_index
from nonprehensile.model.guards import Guard as ModelGuard
from nonprehensile.model.guards import guards as combination_guards
from nonprehensile.model.impacts import IMPACT_GAP_TOL, impact, put_down, touching_corners
from nonprehensile.model.layout import (
    CM_GAP_A,
    CM_GAP_B,
    CM_RAX,
    CM_VAX,
    CM_VAY,
    CM_VBX,
    CM_VBY,
    GR_SIGN,
    GUARD_ROW_SIZE,
    PI_COMB,
    PI_FACE,
    PI_SPEC,
    WS_SIZE,
)
from nonprehensile.model.modes import _check_comb, _project, classify
from nonprehensile.model.params import Params
from nonprehensile.model.state import STATE_DIM, TH_O, X_O, as_state
from nonprehensile.model.state import as_input as as_input_vector

__all__ = ["ModelEvent", "ModelTrajectory", "simulate", "select_combination", "palm_object_system"]


def _faces(params: Params) -> range:
    """The faces a block can land on in one run: a full turn either way, ``-n .. n`` for an
    ``n``-sided object (``range(-4, 5)`` for the rectangle)."""
    n = params.shape.n_faces
    return range(-n, n + 1)


#: Longest horizon accepted [s] and most samples a run may record (``sample_dt``).
MAX_T_FINAL = 1e5
MAX_SAMPLES = 10_000_000
MAX_JUMPS = 1_000_000
#: |g| within which a guard counts as on its zero level where the run decides whether to jump
GUARD_TOL = 1e-12
#: |g| within which a guard that starts a flow is watched from its boundary (the core's
#: ``boundary_tol``): above the drift of a contact constraint over a flow (a pivot corner held
#: on the palm to the integrator's tolerances ends its flow ~1e-11 m off).  When the block
#: rocks over to the other corner the old pivot starts the new flow that far below its impact
#: guard; with GUARD_TOL there its landing was never watched for (the corner sank through
#: the palm unseen; found on roll-back, where it made a plan's chain of jumps depend on the
#: integrator's steps)
BOUNDARY_TOL = 1e-9
#: A witness at or below this counts as crossed when an event is named (see _event_name).
_NAME_TOL = 1e-9

_CHANGE = {("F", "L"): ("slip", "slip_onset_{}_left"), ("F", "R"): ("slip", "slip_onset_{}_right"),
           ("L", "F"): ("stick", "stick_{}"), ("R", "F"): ("stick", "stick_{}"),
           ("L", "R"): ("slip", "slip_reversal_{}"), ("R", "L"): ("slip", "slip_reversal_{}"),
           ("F", "N"): ("separation", "separation_{}"), ("L", "N"): ("separation", "separation_{}"),
           ("R", "N"): ("separation", "separation_{}"), ("N", "F"): ("contact", "contact_{}"),
           ("N", "L"): ("contact", "contact_{}"), ("N", "R"): ("contact", "contact_{}")}


def transition_name(source: str, target: str) -> tuple[str, str]:
    """``(name, kind)`` saying what a change of combination does to each corner.

    Examples
    --------
    >>> transition_name("FN", "RN")
    ('slip_onset_A_right', 'slip')
    >>> transition_name("FF", "NN")
    ('separation_AB', 'separation')
    >>> transition_name("FF", "NL")
    ('separation_A+slip_onset_B_left', 'separation')
    """
    changes = [(c, _CHANGE[(a, b)]) for c, a, b in zip("AB", source, target) if a != b]
    if not changes:
        return "none", "none"
    if len(changes) == 2 and changes[0][1] == changes[1][1]:
        changes = [("AB", changes[0][1])]
    return "+".join(fmt.format(c) for c, (_, fmt) in changes), changes[0][1][0]


def _event_name(g: ModelGuard, source: str, target: str | None, witnesses: Callable,
                both_touch: bool) -> tuple[str, str, str]:
    """``(name, kind, note)`` of the event of guard ``g`` from ``source`` to ``target``.

    The core fires the first guard of a mode that crossed (at an input step several may
    cross at once, e.g. N_A and the cone of A in slide-roll); the event is named by what
    happened: the fired guard when the outcome is one of its targets, else another guard
    of the mode that crossed too and leads there, else the change of combination itself.
    """
    if g.impact:
        if source == "NN" and both_touch and target is not None and "N" not in target:
            return "impact_AB", g.kind, ""  # landing flat: the impulse acts at both corners
        return g.name, g.kind, ""
    if target is None or target in g.targets:
        return g.name, g.kind, ""
    for g2, value in witnesses():
        if not g2.impact and target in g2.targets and value <= _NAME_TOL:
            return g2.name, g2.kind, f"{g.name} crossed too"
    name, kind = transition_name(source, target)
    return name, kind, f"fired by {g.name}"


@dataclass(frozen=True)
class ModelEvent:
    """A change of contact combination (or an impact) at time ``t``."""

    t: float
    source: str
    target: str | None
    guard: str
    kind: str
    impact: bool
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {"t": self.t, "from": self.source, "to": self.target, "guard": self.guard,
                "kind": self.kind, "impact": self.impact, "note": self.note}


@dataclass(frozen=True)
class ModelTrajectory:
    """The hybrid trajectory of the palm–object system.

    ``t`` (N,), ``z`` (N, 12) and ``u`` (N, 3) samples; ``combinations`` and ``faces`` per
    sample; ``events`` the changes of combination; ``notes`` every decision taken by a
    rule where mode selection was not unique; ``termination`` a
    :class:`~nonprehensile.hybrid.Termination`.  The trajectory is immutable: its arrays are
    read-only copies (writing one raises ``ValueError``).
    """

    t: NDArray[np.float64]
    z: NDArray[np.float64]
    u: NDArray[np.float64]
    combinations: tuple[str, ...]
    faces: NDArray[np.int64]
    events: tuple[ModelEvent, ...]
    termination: Termination
    notes: tuple[str, ...] = field(default=())
    message: str = ""

    def __post_init__(self) -> None:
        for name, dtype in (("t", np.float64), ("z", np.float64), ("u", np.float64), ("faces", np.int64)):
            a = np.array(getattr(self, name), dtype=dtype)  # a copy of its own, then frozen
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        object.__setattr__(self, "combinations", tuple(self.combinations))
        object.__setattr__(self, "events", tuple(self.events))
        object.__setattr__(self, "notes", tuple(self.notes))
        object.__setattr__(self, "termination", Termination(self.termination))

    @property
    def final_combination(self) -> str:
        return self.combinations[-1]

    @property
    def final_state(self) -> NDArray[np.float64]:
        return self.z[-1]

    def combination_at(self, times: ArrayLike) -> list[str]:
        """The combination holding at each of ``times`` (the last sample at or before it)."""
        idx = np.searchsorted(self.t, np.asarray(times, dtype=float), side="right") - 1
        return [self.combinations[max(int(k), 0)] for k in np.atleast_1d(idx)]

    def state_at(self, times: ArrayLike) -> NDArray[np.float64]:
        """Linear interpolation of z at ``times`` within each flow interval."""
        times = np.atleast_1d(np.asarray(times, dtype=float))
        out = np.empty((times.size, STATE_DIM))
        for k, tk in enumerate(times):
            i = int(np.searchsorted(self.t, tk, side="right")) - 1
            i = min(max(i, 0), self.t.size - 1)
            if i + 1 < self.t.size and self.t[i + 1] > self.t[i]:
                w = (tk - self.t[i]) / (self.t[i + 1] - self.t[i])
                out[k] = (1 - w) * self.z[i] + w * self.z[i + 1]
            else:
                out[k] = self.z[i]
        return out

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "t": self.t.tolist(),
            "z": self.z.tolist(),
            "u": self.u.tolist(),
            "combinations": list(self.combinations),
            "faces": self.faces.tolist(),
            "events": [e.to_dict() for e in self.events],
            "termination": str(self.termination),
            "final_combination": self.final_combination,
            "final_state": self.final_state.tolist(),
            "notes": list(self.notes),
        }


def _flow(pk: tuple, z: NDArray[np.float64], u: NDArray[np.float64], comb: str, face: int) -> NDArray[np.float64]:
    """:func:`~nonprehensile.model.dynamics.state_derivative` without its argument checks:
    the integrator's trial stages may be non-finite (an extreme input), and the run must
    then end as a NaN state or a solver failure, not raise."""
    return _kernels().derivative(_arg(pk), _arg(z),
                                 _arg(u), combination_id(comb), int(face))


#: guard kinds whose jump moves the block onto a neighbouring face: a roll landing it, or a
#: turn in the air; the witness's sign says which (+1: face + 1, counterclockwise)
_FACE_KINDS = ("flip", "turn")


def _next_face(g: ModelGuard, face: int) -> int:
    """The face after guard ``g``'s jump from ``face``: ``face`` ± 1 for a roll-over or a turn
    in flight (the sign of its witness, ``GR_SIGN``), else ``face``."""
    return face + int(g.witness[GR_SIGN]) if g.kind in _FACE_KINDS else face


def _beyond(face: int, faces: range) -> str:
    """The note of a jump onto a face outside the run's faces (the run ends there), else ''."""
    if face in faces:
        return ""
    return f"face {face} is beyond a full turn (faces {faces[0]}..{faces[-1]}): the run ends"


def _join(*parts: str) -> str:
    return "; ".join(p for p in parts if p)


def _contacts(comb: str) -> int:
    return sum(c != "N" for c in comb)


def select_combination(params: Params, z: NDArray[np.float64], u: NDArray[np.float64], face: int,
                       preferred: tuple[str, ...] = (),
                       ) -> tuple[str | None, NDArray[np.float64], str]:
    """Mode selection at (z, u) with the rules of this module's docstring.

    Returns ``(combination or None, z (possibly after a tangential impact), note)``; the
    note is empty when the choice was unique.

    Examples
    --------
    >>> from nonprehensile.model.state import flat_rest_state
    >>> p = Params(); z = flat_rest_state(p)
    >>> select_combination(p, z, np.array([4.4, 0.0, 0.0]), 0)[0]
    'FN'
    """
    cls = classify(params, z, u, face)
    if cls.status == "unique":
        return cls.combinations[0], z, ""
    if cls.status == "several":
        ranked = sorted(cls.combinations,
                        key=lambda c: (c not in preferred, -_contacts(c), COMBINATIONS.index(c)))
        return ranked[0], z, (f"several consistent {list(cls.combinations)}: chose {ranked[0]} "
                              "(guard targets, then most contacts)")
    corners = touching_corners(params, z, face=face)
    if corners:
        res = impact(params, z, corners=corners, face=face)
        cls2 = classify(params, res.z_plus, u, face)
        if cls2.combinations:
            ranked = sorted(cls2.combinations,
                            key=lambda c: (c not in preferred, -_contacts(c), COMBINATIONS.index(c)))
            return ranked[0], res.z_plus, (f"no consistent combination (Painlevé): tangential impact "
                                           f"({res.combination}), then {ranked[0]}")
    return None, z, "no consistent combination and no tangential impact resolves it"


def palm_object_system(params: Params, notes: list[str], events: list[ModelEvent]) -> HybridSystem:
    """The hybrid automaton: modes ``(combination, face)``, guards and jump maps.

    ``notes`` and ``events`` collect what the jump maps decide, in order.
    """
    modes: dict[tuple[str, int], Mode] = {}
    pk = params.packed
    gs_of: dict[tuple[str, int], tuple[ModelGuard, ...]] = {}

    def make_jump(g: ModelGuard, comb: str, face: int) -> Callable:
        def jump(t: float, x: NDArray[np.float64], u: NDArray[np.float64]):
            if g.kind == "palm-end":
                events.append(ModelEvent(float(t), comb, None, g.name, g.kind, False, "object reached the palm's end"))
                return None
            z = np.array(x, dtype=float)
            new_face = _next_face(g, face)
            if g.impact:
                corners = touching_corners(params, z, face=new_face) or None
                res = impact(params, z, corners=corners, face=new_face)
                z = put_down(params, res.z_plus, new_face)
            comb_next, z, note = select_combination(params, z, u, new_face, g.targets)
            if comb_next is not None:
                z = _project(pk, z, comb_next, new_face)  # the state matches its label
            name, kind, why = _event_name(
                g, comb, comb_next, lambda: [(g2, float(g2.function(x, u))) for g2 in gs_of[(comb, face)]],
                len(touching_corners(params, x, face=new_face)) == 2)
            events.append(ModelEvent(float(t), comb, comb_next, name, kind, g.impact,
                                     _join(note, why, _beyond(new_face, faces))))
            if note:
                notes.append(f"t={t:.6f}: {note}")
            if comb_next is None:
                return None
            if new_face not in faces:
                return None
            return (comb_next, new_face), z
        return jump

    faces = _faces(params)
    for face in faces:
        for comb in COMBINATIONS:
            gs = gs_of[(comb, face)] = combination_guards(params, comb, face=face)
            core_guards = tuple(
                CoreGuard(g.name, (lambda t, x, u, _f=g.function: float(_f(x, u))), make_jump(g, comb, face),
                          direction=g.direction)
                for g in gs)
            flow = (lambda t, x, u, _c=comb, _k=face: _flow(pk, x, u, _c, _k))
            modes[(comb, face)] = Mode((comb, face), flow, guards=core_guards)
    return HybridSystem(modes, priority=Priority.JUMP, name="palm–object system")


# ------------------------------------------------------------------------ fast path
#
# The same automaton with compiled flow maps, guards, jump maps and flow segments
# (:mod:`nonprehensile.model._kernels` on the hybrid core's :mod:`nonprehensile.hybrid.compiled`),
# built once per parameter set.  Set the environment variable ``NONPREHENSILE_REFERENCE=1``
# (or pass ``fast=False``) for the pure-Python path.

# Cached under the package's source digest (K.cached_njit), not by Numba's own key: these
# compile the model's flow and guards and the core's integrator (other files) into themselves.
@K.cached_njit(error_model="numpy")
def _model_segment(pk, p_i, n_guards, t0, x0, u, t_stop, rtol, atol, max_step, first_step,
                   event_tol, guard_tol):
    """The core's segment integrator on the model's flow map and guards (mode ``p_i``).

    Bound here, in compiled code, so that the two functions are called directly and the whole
    is cached with this function (see :mod:`nonprehensile.hybrid.compiled`)."""
    return HC.segment_kernel(K.flow_adapter, K.guards_adapter, pk, p_i, n_guards, WS_SIZE, t0, x0, u,
                             t_stop, rtol, atol, max_step, first_step, event_tol, guard_tol)


@K.cached_njit(error_model="numpy")
def _model_look_ahead(pk, p_i, n_guards, x, u, k, lookahead, ambiguity_tol):
    """The core's look-ahead on the model (see :func:`_model_segment`)."""
    return HC.look_ahead_kernel(K.flow_adapter, K.guards_adapter, pk, p_i, n_guards, WS_SIZE, 0.0, x,
                                u, k, lookahead, ambiguity_tol)


_ZERO3 = np.zeros(3)
_NO_PREFERENCE = np.zeros(len(COMBINATIONS), dtype=np.int64)
#: the core's segment statuses, by nonprehensile.hybrid.compiled's SEG_* codes
_SEG_STATUS = ("end", "event", "failed", "nan", "failed")  # by HC.SEG_* (the step cap is a failure)


def _guard_spec(comb: str, gs: tuple[ModelGuard, ...]) -> NDArray[np.int64]:
    """Kernel rows ``(kind, corner, sign)`` of the guards of ``comb``, in their order (from
    the one guard table of :mod:`nonprehensile.model.guards`)."""
    for g in gs:
        if g.direction != -1:
            raise ValueError(f"guard {g.name}: the kernels handle direction -1 only")
    return np.array([g.witness for g in gs], dtype=np.int64).reshape(-1, GUARD_ROW_SIZE)


@dataclass(frozen=True)
class _FastMode(Mode):
    """A mode with the core's optional compiled hooks (see :mod:`nonprehensile.hybrid.simulator`)."""

    witness_vector: Callable | None = None
    segment: Callable | None = None
    look_ahead: Callable | None = None


class _RunContext(threading.local):
    notes: list[str]
    events: list[ModelEvent]


def _arg(a: ArrayLike) -> NDArray[np.float64]:
    """``a`` as the kernels' one array type, a C-contiguous, writable float64 array (a copy
    only when it is not one already): Numba compiles a kernel anew for every argument type,
    read-only (an input's frozen values) and strided arrays included (several seconds each,
    cold)."""
    a = np.ascontiguousarray(a, dtype=float)
    return a if a.flags.writeable else a.copy()


def _jump_fast(pk: NDArray[np.float64], x: NDArray[np.float64], u: NDArray[np.float64], face: int,
               with_impact: bool, preferred: NDArray[np.int64] = _NO_PREFERENCE,
               ) -> tuple[str | None, NDArray[np.float64], str, bool]:
    """The compiled jump map (``_kernels.jump_map``: impact if asked, :func:`select_combination`'s
    rules, projection onto the chosen combination) with the notes of the Python path:
    ``(combination or None, z, note, both corners of x touching)``."""
    z = np.empty(STATE_DIM)
    st, chosen, c_imp, mask, c_tan, mask2, both = K.jump_map(pk, _arg(x), _arg(u), face, with_impact, preferred, z)
    if st == K.JM_NO_IMPULSE:
        raise RuntimeError("impact: no admissible impulse (please report this state)")
    if st == K.JM_NONE:
        return None, z, "no consistent combination and no tangential impact resolves it", bool(both)
    comb = COMBINATIONS[chosen]
    if c_tan >= 0:
        note = (f"no consistent combination (Painlevé): tangential impact "
                f"({COMBINATIONS[c_tan]}), then {comb}")
    else:
        flags = mask.tolist()
        act = [COMBINATIONS[c] for c, k in enumerate(flags) if k == 2] if flags.count(2) > 1 else ()
        note = f"several consistent {act}: chose {comb} (guard targets, then most contacts)" if act else ""
    return comb, z, note, bool(both)


def _preference(targets: tuple[str, ...]) -> NDArray[np.int64]:
    """The jump map's ``preferred`` flags (1 per combination among ``targets``)."""
    return np.array([c in targets for c in COMBINATIONS], dtype=np.int64)


class _FastSystem:
    """The compiled automaton of one parameter set; runs record into :attr:`ctx`."""

    def __init__(self, params: Params) -> None:
        self.pk = pk = _kernel_pk(params)
        faces = _faces(params)
        self.ctx = ctx = _RunContext()
        modes: dict[tuple[str, int], Mode] = {}

        def make_jump(g: ModelGuard, comb: str, face: int, gs: tuple[ModelGuard, ...],
                      witness_vector: Callable) -> Callable:
            new_face = _next_face(g, face)
            preferred = _preference(g.targets)
            with_impact = bool(g.impact)

            def jump(t: float, x: NDArray[np.float64], u: NDArray[np.float64]):
                if g.kind == "palm-end":
                    ctx.events.append(ModelEvent(float(t), comb, None, g.name, g.kind, False,
                                                 "object reached the palm's end"))
                    return None
                xx = np.array(x, dtype=float)
                uu = np.array(u, dtype=float)
                # impact, selection and projection (the state matches its label) in one call
                comb_next, z, note, both_touch = _jump_fast(pk, xx, uu, new_face, with_impact, preferred)
                name, kind, why = _event_name(
                    g, comb, comb_next, lambda: list(zip(gs, witness_vector(t, xx, uu).tolist())),
                    both_touch)
                ctx.events.append(ModelEvent(float(t), comb, comb_next, name, kind, g.impact,
                                             _join(note, why, _beyond(new_face, faces))))
                if note:
                    ctx.notes.append(f"t={t:.6f}: {note}")
                if comb_next is None or new_face not in faces:
                    return None
                return (comb_next, new_face), z
            return jump

        def make_mode(comb: str, face: int) -> Mode:
            cid = COMBINATIONS.index(comb)
            gs = combination_guards(params, comb, face=face)
            spec = _guard_spec(comb, gs)

            def witness_vector(t, x, u):
                return K.guard_values(pk, _arg(x), _arg(u),
                                      cid, face, spec)

            def flow(t, x, u):
                return K.derivative(pk, _arg(x), _arg(u), cid, face)

            # the mode's int parameters for the compiled integrator (layout PI_*)
            p_i = np.empty(PI_SPEC + spec.size, dtype=np.int64)
            p_i[PI_COMB], p_i[PI_FACE] = cid, face
            p_i[PI_SPEC:] = spec.reshape(-1)
            ng = spec.shape[0]

            def segment(t0, x0, u, t_stop, opts):
                if opts.method != "DOP853":
                    return None
                first = -1.0 if opts.first_step is None else min(opts.first_step, t_stop - t0)
                st, ts, xs, t_end, x_end, rt, rk, rv = _model_segment(
                    pk, p_i, ng, float(t0), _arg(x0), _arg(u),
                    float(t_stop), float(opts.rtol), float(opts.atol), float(opts.max_step), float(first),
                    float(opts.event_tol), float(opts.boundary_tolerance))
                return SegmentResult(_SEG_STATUS[st], ts, xs, float(t_end), x_end,
                                     tuple(zip(rt.tolist(), rk.tolist(), rv.tolist())),
                                     "Required step size is less than spacing between numbers."
                                     if st == HC.SEG_FAILED else
                                     f"more than {HC.MAX_SEGMENT_STEPS:,} integration steps in one segment"
                                     if st == HC.SEG_STEP_CAP else "")

            def look_ahead(t, x, u, k, opts):
                return float(_model_look_ahead(pk, p_i, ng, _arg(x),
                                               _arg(u), int(k), float(opts.lookahead),
                                               float(opts.ambiguity_tol)))

            core_guards = tuple(
                CoreGuard(g.name, (lambda t, x, u, _k=k: float(witness_vector(t, x, u)[_k])),
                          make_jump(g, comb, face, gs, witness_vector), direction=g.direction)
                for k, g in enumerate(gs))
            return _FastMode((comb, face), flow, guards=core_guards,
                             witness_vector=witness_vector, segment=segment, look_ahead=look_ahead)

        for face in faces:
            for comb in COMBINATIONS:
                modes[(comb, face)] = make_mode(comb, face)
        self.system = HybridSystem(modes, priority=Priority.JUMP, name="palm–object system")


def _fast_system(params: Params) -> _FastSystem:
    """The compiled automaton of ``params``, built once and cached on the (frozen) object."""
    return params.derived("fast-system", _FastSystem)


def _use_fast(fast: bool | None) -> bool:
    if fast is not None:
        return bool(fast)
    return os.environ.get("NONPREHENSILE_REFERENCE", "") in ("", "0")


def _positive(name: str, value: object, allow_inf: bool = False, cap: float = math.inf) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name}: expected a number, got {value!r}")
    v = float(value)
    if math.isnan(v) or (math.isinf(v) and not allow_inf) or v <= 0.0:
        raise ValueError(f"{name}: must be a {'' if allow_inf else 'finite '}number > 0 (got {v})")
    if v > cap:
        raise ValueError(f"{name}: at most {cap:g} (got {v:g})")
    return v


def _check_arguments(params, z0, inputs, t_final, combination, face, max_jumps, rtol, atol,
                     max_step, sample_dt, fast):
    """The checks of :func:`simulate`: ``(z0, input, u(0), face)`` or a one-line ValueError."""
    from nonprehensile.hybrid import as_input

    if not isinstance(params, Params):
        raise ValueError(f"params: expected a Params, got {type(params).__name__}")
    z = as_state(z0, "z0")
    t_final = _positive("t_final", t_final, cap=MAX_T_FINAL)
    if isinstance(max_jumps, bool) or not isinstance(max_jumps, (int, np.integer)) \
            or not 0 <= max_jumps <= MAX_JUMPS:
        raise ValueError(f"max_jumps: must be an integer in [0, {MAX_JUMPS}] (got {max_jumps!r})")
    _positive("rtol", rtol, cap=1.0)
    _positive("atol", atol, cap=1.0)
    _positive("max_step", max_step, allow_inf=True)
    if sample_dt is not None:
        dt = _positive("sample_dt", sample_dt)
        if t_final / dt > MAX_SAMPLES:
            raise ValueError(f"sample_dt: {dt:g} s gives more than {MAX_SAMPLES} samples over {t_final:g} s")
    if fast is not None and not checks.is_flag(fast):
        raise ValueError(f"fast: expected True, False or None, got {fast!r}")
    if isinstance(inputs, PiecewiseConstantInput):
        v = inputs.values
        if v.ndim != 2 or v.shape[1] != 3:
            raise ValueError(f"inputs: expected rows of 3 values (xdd_m, ydd_m, thdd_m), got shape {v.shape}")
    try:
        uin = as_input(inputs)
    except TypeError:
        raise ValueError(f"inputs: expected a PiecewiseConstantInput or a callable u(t, z), "
                         f"got {type(inputs).__name__}") from None
    if inputs is None:
        raise ValueError("inputs: a palm acceleration is needed (xdd_m, ydd_m, thdd_m)")
    u0 = as_input_vector(uin.right_limit(0.0, z), "inputs")
    faces = _faces(params)
    if face is None:
        k0 = face_index(params, float(z[TH_O]))
    else:
        if isinstance(face, bool) or not isinstance(face, (int, np.integer)) or int(face) not in faces:
            raise ValueError(f"face: expected an integer in [{faces[0]}, {faces[-1]}], got {face!r}")
        k0 = int(face)
        # the block must be within its roll of that face (the flip guard ends it where the next
        # face lands: the shape's exterior angle on that side)
        shape, d = params.shape, float(z[TH_O]) - params.shape.rest_angle(k0)
        if abs(d) > shape.exterior_angle(k0, 1 if d >= 0.0 else -1) + 1e-9:
            raise ValueError(f"face: {k0} does not rest under the block (theta_o = {float(z[TH_O]):.6g} rad)")
    if k0 not in faces:
        shape = params.shape
        lo = shape.rest_angle(faces[0]) - 0.5 * shape.exterior_angle(faces[0], -1)
        hi = shape.rest_angle(faces[-1]) + 0.5 * shape.exterior_angle(faces[-1], 1)
        raise ValueError(f"z0: theta_o must be within [{lo:.4g}, {hi:.4g}] rad (got {float(z[TH_O]):.6g})")
    # The palm's surface is a segment: a corner on its line beyond the palm's end would be
    # taken as touching it (and the palm-end guard fires only on a crossing).
    # (one call of the corner kinematics: the gaps and the offsets of corner_gaps and
    # corner_positions_palm, which would each compute them again)
    cm = _common(params.packed_array, z, _ZERO3, k0)
    for i, c in enumerate(CORNERS):
        along = float(z[X_O]) + float(cm[CM_RAX + 2 * i])  # the corner's x in M
        if cm[CM_GAP_A + i] <= IMPACT_GAP_TOL and abs(along) > params.l_m:
            raise ValueError(f"z0: corner {c} lies on the palm surface's line at x = {along:.4g} m, beyond "
                             f"the palm's end (|x| <= {params.l_m:g} m): the block overhangs the palm")
    if combination is not None:
        _check_comb(combination)
        if not _kernels().geometric(cm, combination_id(combination)):
            cm = cm.tolist()
            raise ValueError(
                f"combination: {combination} does not hold at z0 (corner gaps {cm[CM_GAP_A]:.3g}, "
                f"{cm[CM_GAP_B]:.3g} m; relative corner velocities ({cm[CM_VAX]:.3g}, {cm[CM_VAY]:.3g}), "
                f"({cm[CM_VBX]:.3g}, {cm[CM_VBY]:.3g}) m/s; "
                "contact needs gap and normal speed near 0, F also no slip)")
    return z, uin, u0, k0


def simulate(params: Params, z0: ArrayLike, inputs: object, t_final: float, *,
             combination: str | None = None, face: int | None = None, max_jumps: int = 200,
             rtol: float = 1e-9, atol: float = 1e-11, max_step: float = np.inf,
             sample_dt: float | None = None, fast: bool | None = None) -> ModelTrajectory:
    """Simulate the object on the palm under a palm acceleration profile.

    Parameters
    ----------
    params
        Physical parameters.
    z0
        Initial state (12,), see :mod:`nonprehensile.model.state`.
    inputs
        :class:`~nonprehensile.hybrid.PiecewiseConstantInput` of (ẍ_m, ÿ_m, θ̈_m) in W, or a
        callable ``u(t, z)``.
    t_final
        Horizon (s).
    combination, face
        Initial combination and face; by default selected at (z0, u(0)).
    fast
        Use the compiled path (Numba kernels for the contact solve, guards, impacts and the
        flow segments under piecewise-constant inputs); ``False`` runs the pure-Python
        reference. Default: compiled unless the environment variable
        ``NONPREHENSILE_REFERENCE`` is set to a non-zero value. Both give the same events
        and combinations (to round-off; see ``tests/model/test_simulator_speedpath.py``).

    Every argument is checked first (one-line ``ValueError`` naming it): ``params`` a
    :class:`Params`, ``z0`` 12 finite numbers, ``t_final`` in (0, 1e5] s, the input 3
    finite values, ``combination`` one of :data:`COMBINATIONS` that holds at ``z0`` (its
    contact corners on the palm), ``face`` the face under the block, ``sample_dt > 0``.
    The start state and every state after a jump are projected onto their combination's
    constraints (:func:`~nonprehensile.model.modes.project_state`), so labels are exact.

    Returns
    -------
    ModelTrajectory
    """
    z, uin, u0, k0 = _check_arguments(params, z0, inputs, t_final, combination, face, max_jumps,
                                      rtol, atol, max_step, sample_dt, fast)
    given = combination is not None
    t_final = float(t_final)
    notes: list[str] = []
    events: list[ModelEvent] = []
    use_fast = _use_fast(fast)
    entry = _fast_system(params) if use_fast else None
    if combination is None:
        if entry is not None:  # selection and projection in one compiled call
            combination, z, note, _ = _jump_fast(entry.pk, z, u0, k0, False)
        else:
            combination, z, note = select_combination(params, z, u0, k0)
        if note:
            notes.append(f"t=0: {note}")
        if combination is None:
            raise ValueError("z0: no consistent contact combination at the initial state")
    if entry is None or given:
        # The start matches its label exactly, as every state after a jump does.
        z = _project(params.packed, z, combination, k0)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        # an extreme input ends the run as a solver failure or a NaN state (termination)
        if entry is not None:
            system = entry.system
            saved = getattr(entry.ctx, "notes", None), getattr(entry.ctx, "events", None)
            entry.ctx.notes, entry.ctx.events = notes, events
            try:
                sol = simulate_hybrid(system, (combination, k0), z, t_final, uin, max_jumps=max_jumps,
                                      rtol=rtol, atol=atol, max_step=max_step, sample_dt=sample_dt,
                                      guard_tol=GUARD_TOL, boundary_tol=BOUNDARY_TOL)
            finally:
                entry.ctx.notes, entry.ctx.events = saved
        else:
            system = palm_object_system(params, notes, events)
            sol = simulate_hybrid(system, (combination, k0), z, t_final, uin, max_jumps=max_jumps,
                                  rtol=rtol, atol=atol, max_step=max_step, sample_dt=sample_dt,
                                  guard_tol=GUARD_TOL, boundary_tol=BOUNDARY_TOL)
    if isinstance(uin, PiecewiseConstantInput):
        idx = np.maximum(np.searchsorted(uin.times, sol.t, side="right") - 1, 0)
        us = np.array(uin.values[idx], dtype=float).reshape(len(sol.t), 3)
    else:
        us = np.array([uin(t, x) for t, x in zip(sol.t, sol.x)], dtype=float).reshape(len(sol.t), 3)
    combos = tuple(comb for comb, _ in sol.modes)
    faces = np.array([face for _, face in sol.modes], dtype=np.int64)
    return ModelTrajectory(sol.t, sol.x, us, combos, faces, tuple(events), sol.termination,
                           tuple(notes), sol.message)


def mode_sequence(traj: ModelTrajectory) -> list[str]:
    """The distinct consecutive modes visited (grasp, roll, ...)."""
    out: list[str] = []
    for c in traj.combinations:
        m = MODE_OF[c]
        if not out or out[-1] != m:
            out.append(m)
    return out
