"""The hybrid core's compiled segment integrator (nonprehensile.hybrid.compiled) on a system
that is not a palm: the bouncing ball, with its flow map and guards compiled here.

The palm–object system's use of it is checked against the pure-Python core in
``tests/model/test_simulator_speedpath.py``.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from numba import njit

from nonprehensile.hybrid import compiled as HC

G = 9.81
#: the ball's float parameters p_f: gravity, the alarm time of the clock guard
PF_G, PF_ALARM = range(2)
#: its int parameters p_i: whether the clock guard is watched
PI_CLOCK = 0
#: its state: height, vertical velocity
H, V = range(2)


@njit(cache=True)
def ball_flow(p_f, p_i, t, x, u, out, ws):
    out[H] = x[V]
    out[V] = -p_f[PF_G] + u[0]


@njit(cache=True)
def ball_guards(p_f, p_i, t, x, u, out, ws):
    ws[0] = x[H]  # the scratch is the system's own
    out[0] = ws[0]
    if p_i[PI_CLOCK]:
        out[1] = p_f[PF_ALARM] - t  # a guard on time: the flow gets t


def _segment(x0, t0, t_stop, alarm=math.inf, clock=False, u=(0.0,)):
    pf = np.array([G, alarm])
    pi = np.array([int(clock)], dtype=np.int64)
    return HC.segment(ball_flow, ball_guards, pf, pi, 2 if clock else 1, 1, t0, x0, u, t_stop,
                      rtol=1e-10, atol=1e-12, event_tol=1e-13, guard_tol=1e-12)


def test_tableau_equals_scipys_exactly():
    from scipy.integrate._ivp import dop853_coefficients as dc

    assert (HC.N_STAGES, HC.N_STAGES_EXTENDED, HC.INTERPOLATOR_POWER) == \
        (dc.N_STAGES, dc.N_STAGES_EXTENDED, dc.INTERPOLATOR_POWER)
    for name in ("A", "B", "C", "E3", "E5", "D"):
        ours, theirs = getattr(HC, "DOP853_" + name), getattr(dc, name)
        assert ours.shape == theirs.shape and ours.dtype == theirs.dtype, name
        assert np.array_equal(ours, theirs), name  # bit for bit
        assert not ours.flags.writeable


def test_the_model_kernels_do_not_import_scipy_integrate():
    code = "import sys, nonprehensile.model._kernels; print('scipy.integrate' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize("e", [0.8, 0.5])
def test_bouncing_ball_impact_times_equal_the_closed_form(e):
    h0, n = 1.0, 8
    t1 = math.sqrt(2 * h0 / G)
    # closed form: the k-th flight lasts 2 e^k t1 (speed e^k g t1 after the k-th impact)
    exact = [t1 + 2 * t1 * sum(e ** i for i in range(1, k + 1)) for k in range(n)]
    t, x = 0.0, np.array([h0, 0.0])
    for k in range(n):
        st, ts, xs, t_end, x_end, rt, rk, rv = _segment(x, t, 10.0)
        assert st == HC.SEG_EVENT
        assert abs(t_end - exact[k]) < 1e-12, (k, t_end - exact[k])
        assert rk.tolist() == [0] and abs(rv[0]) < 1e-9 and abs(x_end[H]) < 1e-9
        assert (np.diff(ts) > 0).all() and (xs[:, H] > 0).all()  # steps before the impact
        t, x = t_end, np.array([0.0, -e * x_end[V]])  # the jump map; starts on its guard


def test_events_are_sorted_by_time_then_guard_and_lie_on_their_guards():
    t1 = math.sqrt(2 / G)
    exact = {0: t1}
    for alarm in (0.3, t1 + 1e-3):
        exact[1] = alarm
        st, _, _, t_end, x_end, rt, rk, rv = _segment([1.0, 0.0], 0.0, 5.0, alarm=alarm, clock=True)
        # every crossing within the event's step is reported, earliest first
        assert st == HC.SEG_EVENT and rk[0] == (1 if alarm < t1 else 0)
        assert (np.diff(rt) >= 0).all() and len(set(rk.tolist())) == rk.size
        for tk, k, v in zip(rt, rk, rv):
            assert abs(tk - exact[int(k)]) < 1e-12 and abs(v) < 1e-9
        assert t_end == rt[0] and abs(x_end[H] - (1.0 - G * t_end ** 2 / 2)) < 1e-12


def test_no_event_reaches_t_stop_and_a_held_ball_stays():
    st, ts, xs, t_end, x_end, rt, rk, rv = _segment([1.0, 0.0], 0.0, 0.2)
    assert st == HC.SEG_END and t_end == 0.2 and ts[-1] == 0.2 and rk.size == 0
    assert abs(x_end[H] - (1.0 - G * 0.04 / 2)) < 1e-12
    # on the guard and held there (u = g): it never reaches the jump side
    st, *_, rk, _ = _segment([0.0, 0.0], 0.0, 1.0, u=(G,))
    assert st == HC.SEG_END and rk.size == 0
    # on the guard and pulled down: an event at once
    st, _, _, t_end, *_ = _segment([0.0, 0.0], 0.0, 1.0)
    assert st == HC.SEG_EVENT and t_end == 0.0


def test_look_ahead_says_where_a_boundary_point_goes():
    pf, pi = np.array([G, math.inf]), np.zeros(1, dtype=np.int64)
    up = HC.look_ahead(ball_flow, ball_guards, pf, pi, 1, 1, 0.0, [0.0, 1.0], [0.0], 0,
                       lookahead=1e-6, ambiguity_tol=1e-14)
    down = HC.look_ahead(ball_flow, ball_guards, pf, pi, 1, 1, 0.0, [0.0, -1.0], [0.0], 0,
                         lookahead=1e-6, ambiguity_tol=1e-14)
    assert up == pytest.approx(1e-6, rel=1e-4) and down == pytest.approx(-1e-6, rel=1e-4)


@pytest.mark.slow
@pytest.mark.skipif(os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0"), reason="no JIT")
def test_a_second_process_loads_the_integrator_from_the_cache(tmp_path):
    # one signature whatever the system: the integrator's disk cache is hit by a new process
    (tmp_path / "ballsys.py").write_text(textwrap.dedent("""
        import numpy as np
        from numba import njit
        from nonprehensile.hybrid import compiled as HC

        @njit(cache=True)
        def flow(p_f, p_i, t, x, u, out, ws):
            out[0] = x[1]; out[1] = -p_f[0]

        @njit(cache=True)
        def guards(p_f, p_i, t, x, u, out, ws):
            out[0] = x[0]

        HC.segment(flow, guards, np.array([9.81]), np.zeros(0, np.int64), 1, 0, 0.0, [1.0, 0.0],
                   [0.0], 2.0, rtol=1e-10, atol=1e-12)
        print(sum(HC._segment_fc.stats.cache_hits.values()), sum(HC._segment_fc.stats.cache_misses.values()))
    """))
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), PYTHONPATH=os.pathsep.join(
        [str(tmp_path)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))
    runs = [subprocess.run([sys.executable, "-c", "import ballsys"], env=env, cwd=tmp_path,
                           capture_output=True, text=True, check=True).stdout.split() for _ in range(2)]
    assert runs[0] == ["0", "1"]  # compiled and written
    assert runs[1] == ["1", "0"]  # loaded, not compiled


@njit(cache=True)
def fast_oscillator(p_f, p_i, t, x, u, out, ws):
    out[H] = p_f[PF_G] * x[V]
    out[V] = -p_f[PF_G] * x[H]


@njit(cache=True)
def never_crossed(p_f, p_i, t, x, u, out, ws):
    out[0] = 1.0


def test_a_segment_that_needs_too_many_steps_ends_at_the_cap():
    # omega = 1e5 rad/s for 100 s is ~1.6e6 periods: far more steps than a segment may take.
    # The run must end (not creep for hours keeping every state), saying why.
    pf = np.array([1e5, 0.0])
    st, ts, xs, t_end, x_end, *_ = HC.segment(
        fast_oscillator, never_crossed, pf, np.zeros(1, dtype=np.int64), 1, 1, 0.0,
        np.array([1.0, 0.0]), np.zeros(1), 100.0, rtol=1e-9, atol=1e-11, event_tol=1e-13, guard_tol=1e-12)
    assert st == HC.SEG_STEP_CAP
    assert len(ts) == HC.MAX_SEGMENT_STEPS and 0.0 < t_end < 100.0
    assert abs(np.hypot(*x_end) - 1.0) < 1e-3  # still on its circle when it stopped


def test_the_compiled_segment_watches_a_guard_from_its_boundary_within_its_tolerance():
    # as the core's test: a ball hopping from 5e-12 below its floor within the first step lands
    # at 2 v / g when its guard is watched from the boundary (tolerance 1e-9), and sinks unseen
    # with 1e-12
    pf, pi = np.array([G, math.inf]), np.array([0], dtype=np.int64)
    for tol, lands in ((1e-9, True), (1e-12, False)):
        st, _, _, t_end, x_end, rt, rk, rv = HC.segment(ball_flow, ball_guards, pf, pi, 1, 1, 0.0, [-5e-12, 1.0],
                                                         (0.0,), 0.5, rtol=1e-10, atol=1e-12, event_tol=1e-13,
                                                         guard_tol=tol, first_step=0.3)
        assert (st == HC.SEG_EVENT) is lands
        if lands:
            assert t_end == pytest.approx(2.0 / G, abs=1e-9)
        else:
            assert x_end[0] < -0.1
