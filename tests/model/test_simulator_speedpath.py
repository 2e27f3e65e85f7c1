"""The compiled simulation path agrees with the pure-Python reference.

Events within 1e-9 s, the same combinations and guards, states within 1e-8, on the
tip-over, a toss and a block rolling back flat; and the kernels agree with the Python
functions they replace (contact solve, guards, classification, impacts).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from nonprehensile.hybrid import PiecewiseConstantInput
from nonprehensile.model import COMBINATIONS, Params, classify, flat_rest_state, guards, impact, make_state
from nonprehensile.model import _kernels as K
from nonprehensile.model.dynamics import state_derivative
from nonprehensile.model.simulator import _guard_spec, simulate

P = Params()


def _tilted(p: Params, th: float = 0.2) -> np.ndarray:
    """Block on corner A (face 0), tilted by ``th``, at rest."""
    r_ay = math.sin(th) * (-p.l_o) + math.cos(th) * (-p.w_o)
    return make_state(q_o=(0.0, p.w_m - r_ay, th))


SCENARIOS = {
    "tip-over": (flat_rest_state(P), PiecewiseConstantInput([0, 0.05, 0.2], [[4.0, 0, 0], [5.0, 0, 0], [0, 0, 0]]), 1.0),
    "toss": (flat_rest_state(P), PiecewiseConstantInput([0, 0.1], [[0, -6.0, 0], [0, 8.0, 0]]), 0.6),
    "toss-hard": (flat_rest_state(P), PiecewiseConstantInput([0, 0.1], [[0, -12.0, 0], [0, 8.0, 0]]), 0.6),
    "roll-back": (_tilted(P), PiecewiseConstantInput([0.0], [[0.0, 0.0, 0.0]]), 0.5),
}


def _timeline(traj) -> tuple[list[tuple[str, int]], list[float]]:
    """The runs of equal (combination, face) and the time each run after the first starts."""
    runs, starts = [(traj.combinations[0], int(traj.faces[0]))], []
    for k in range(1, traj.t.size):
        key = (traj.combinations[k], int(traj.faces[k]))
        if key != runs[-1]:
            runs.append(key)
            starts.append(float(traj.t[k]))
    return runs, starts


def _faces_at(traj, times) -> list[int]:
    idx = np.searchsorted(traj.t, np.asarray(times, dtype=float), side="right") - 1
    return [int(traj.faces[max(int(k), 0)]) for k in idx]


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_fast_path_matches_reference(name):
    z0, u, t_final = SCENARIOS[name]
    ref = simulate(P, z0, u, t_final, fast=False)
    fast = simulate(P, z0, u, t_final, fast=True)
    assert fast.termination == ref.termination
    assert len(fast.events) == len(ref.events) > 0
    for a, b in zip(fast.events, ref.events):
        assert (a.source, a.target, a.guard, a.kind, a.impact, a.note) == (b.source, b.target, b.guard,
                                                                           b.kind, b.impact, b.note)
        assert abs(a.t - b.t) <= 1e-9
    # The combination (and face) over time, not per sample: the samples themselves may
    # differ by round-off (one more accepted step on one path), so compare the runs of equal
    # combinations, the times they change (to the events' tolerance) and, at every sample
    # of either path away from an event, the combination the other path holds then.
    assert _timeline(fast)[0] == _timeline(ref)[0]
    np.testing.assert_allclose(_timeline(fast)[1], _timeline(ref)[1], atol=1e-9, rtol=0)
    event_t = np.array([e.t for e in ref.events])
    for a, b in ((fast, ref), (ref, fast)):
        away = np.min(np.abs(a.t[:, None] - event_t[None, :]), axis=1) > 1e-9
        assert list(np.asarray(a.combinations)[away]) == b.combination_at(a.t[away])
        assert list(a.faces[away]) == _faces_at(b, a.t[away])
    assert fast.notes == ref.notes
    # The step sequences may differ by round-off (where the flow is exactly polynomial, e.g.
    # a grasp under constant u, the error estimate is pure round-off noise): compare the
    # states where it matters, just before and after each jump, and at the end.
    for e in ref.events:
        i = int(np.argmin(np.abs(ref.t - e.t)))
        k = int(np.argmin(np.abs(fast.t - e.t)))
        np.testing.assert_allclose(fast.z[k:k + 2], ref.z[i:i + 2], atol=1e-8, rtol=0)
    np.testing.assert_allclose(fast.final_state, ref.final_state, atol=1e-8, rtol=0)
    assert math.isclose(fast.t[-1], ref.t[-1], rel_tol=0, abs_tol=1e-9)
    assert abs(fast.t.size - ref.t.size) <= max(3, ref.t.size // 10)


def test_tip_over_events():
    z0, u, t_final = SCENARIOS["tip-over"]
    traj = simulate(P, z0, u, t_final, fast=True)
    assert traj.events[0].guard == "separation_B" and abs(traj.events[0].t - 0.05) < 1e-12
    assert {e.guard for e in traj.events[1:]} == {"impact_A", "impact_B"}
    assert traj.final_combination == "FF"


def test_reference_env_var(monkeypatch):
    z0, u, _ = SCENARIOS["toss"]
    monkeypatch.setenv("NONPREHENSILE_REFERENCE", "1")
    a = simulate(P, z0, u, 0.3)
    monkeypatch.delenv("NONPREHENSILE_REFERENCE")
    b = simulate(P, z0, u, 0.3)
    assert [e.guard for e in a.events] == [e.guard for e in b.events]


def _random_states(rng, n):
    out = []
    for _ in range(n):
        th = rng.uniform(-0.9, 0.9)
        z = _tilted(P, th) if rng.random() < 0.5 else flat_rest_state(P)
        z = z + np.concatenate([rng.normal(0, 1e-8, 3) * (rng.random() < 0.5), rng.normal(0, 0.5, 3),
                                rng.normal(0, 0.3, 6)])
        out.append(z)
    return out


def test_kernels_match_python():
    rng = np.random.default_rng(0)
    pk = np.array(P.packed)
    for z in _random_states(rng, 60):
        u = rng.normal(0, 8, 3)
        face = 0
        for cid, comb in enumerate(COMBINATIONS):
            np.testing.assert_allclose(K.derivative(pk, z, u, cid, face),
                                       state_derivative(P, z, u, comb, face), rtol=1e-12, atol=1e-12)
            gs = guards(P, comb, face=face)
            vals = K.guard_values(pk, z, u, cid, face, _guard_spec(comb, gs))
            ref = np.array([g(z, u) for g in gs])
            np.testing.assert_allclose(vals, ref, rtol=1e-12, atol=1e-12)
        mask = K.classify_mask(pk, z, u, face)
        cls = classify(P, z, u, face)
        assert tuple(c for i, c in enumerate(COMBINATIONS) if mask[i] == 2) == cls.combinations
        assert tuple(c for i, c in enumerate(COMBINATIONS) if mask[i] >= 1) == cls.possible
        zp, c = K.impact(pk, z, face)
        res = impact(P, z, face=face)
        assert COMBINATIONS[c] == res.combination
        np.testing.assert_allclose(zp, res.z_plus, rtol=1e-12, atol=1e-12)
