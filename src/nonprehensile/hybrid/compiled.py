"""A compiled flow-segment integrator for any hybrid system: DOP853 with dense output, Brent
event location on the guards and the core's look-ahead, in Numba.

It knows nothing of the system it integrates.  A system hands it two compiled functions and
its packed parameters; the functions are Numba first-class functions (``@njit`` dispatchers
passed as arguments) of one signature each,

``flow(p_f, p_i, t, x, u, out, ws)``
    writes the flow map ``ẋ = f(t, x, u)`` into ``out`` (length of ``x``);
``guards(p_f, p_i, t, x, u, out, ws)``
    writes every guard value at ``(t, x, u)`` into ``out`` (``n_guards``), each positive
    while the flow may go on and crossed towards ``<= 0`` at a jump (direction −1: a system
    writes a guard of direction +1 with its sign changed);

with ``p_f`` a float64 and ``p_i`` an int64 1-D array of the system's parameters (e.g. its
physical constants, and a mode's ids and guard rows), ``t`` the time, ``x`` and ``u`` the
state and the (constant) input, and ``ws`` a float64 scratch array of ``ws_size`` for the
functions' own use.  All arrays are C-contiguous and writable (:func:`segment` copies the
caller's ``x0`` and ``u``).

Two ways in.  From Python, :func:`segment` and :func:`look_ahead` take the functions as
first-class function values of that one signature, so their compiled code is cached on disk
once and loaded, not recompiled, by every later process whatever the system; each call then
pays Numba's unboxing of the two functions (~50 µs).  Where that matters, a system calls
:func:`segment_kernel` / :func:`look_ahead_kernel` from its own ``@njit(cache=True)`` function
with its functions as globals there: they are then called directly (as fast as a hand-written
integrator) and cached with that caller (as :mod:`nonprehensile.model.simulator` does).

:func:`segment` follows the generic loop of :mod:`nonprehensile.hybrid.simulator` step for
step (SciPy's ``DOP853`` step-size control, every accepted step checked, sign changes
root-found with SciPy's ``brentq`` on the dense output, guards starting on their zero level
watched for reaching the jump side), so that both give the same events;
``tests/model/test_simulator_speedpath.py`` compares them on the palm–object system and
``tests/hybrid/test_compiled.py`` checks this module on the bouncing ball.

The DOP853 tableau is written here as literals equal to SciPy's
``scipy.integrate._ivp.dop853_coefficients`` (checked by a test) so that importing the
integrator does not import ``scipy.integrate``.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from numba import njit as _njit
from numba import types

__all__ = [
    "FLOW_TYPE", "GUARDS_TYPE", "SEG_END", "SEG_EVENT", "SEG_FAILED", "SEG_NAN", "SEG_STEP_CAP", "MAX_SEGMENT_STEPS",
    "N_STAGES", "N_STAGES_EXTENDED", "INTERPOLATOR_POWER",
    "DOP853_A", "DOP853_B", "DOP853_C", "DOP853_E3", "DOP853_E5", "DOP853_D",
    "segment", "look_ahead", "segment_kernel", "look_ahead_kernel",
]

#: segment statuses: reached ``t_stop``; an event; step size too small; non-finite state or
#: derivative (the step size collapsed on it); more than MAX_SEGMENT_STEPS steps
SEG_END, SEG_EVENT, SEG_FAILED, SEG_NAN, SEG_STEP_CAP = range(5)
#: Accepted steps one segment may take: a flow that creeps (a palm spun at hundreds of rad/s)
#: ends as a failure instead of running for hours with every step kept (~100 MB at the cap).
MAX_SEGMENT_STEPS = 1_000_000

_F1 = types.float64[::1]
_I1 = types.int64[::1]
#: the type of ``flow`` and of ``guards``: ``(p_f, p_i, t, x, u, out, ws) -> None``
FLOW_TYPE = types.FunctionType(types.void(_F1, _I1, types.float64, _F1, _F1, _F1, _F1))
GUARDS_TYPE = FLOW_TYPE

# Float division by zero gives inf/nan as in NumPy and SciPy (the generic loop's stepper)
# instead of raising: an extreme input ends the segment as a failure or a NaN state there too.
njit = functools.partial(_njit, error_model="numpy")

# ------------------------------------------------------------------ DOP853 tableau
# Dormand & Prince's 8(5,3) pair with its 7th-order dense output, as in SciPy (Hairer's
# dop853.f); every digit is SciPy's.
N_STAGES = 12
N_STAGES_EXTENDED = 16
INTERPOLATOR_POWER = 7
DOP853_A = np.array([
    [0.0, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0],
    [0.05260015195876773, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0],
    [0.0197250569845379, 0.0591751709536137, 0.0,
     0.0, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0],
    [0.02958758547680685, 0.0, 0.08876275643042054,
     0.0, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0],
    [0.2413651341592667, 0.0, -0.8845494793282861,
     0.924834003261792, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0],
    [0.037037037037037035, 0.0, 0.0,
     0.17082860872947386, 0.12546768756682242, 0.0,
     0.0, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0],
    [0.037109375, 0.0, 0.0,
     0.17025221101954405, 0.06021653898045596, -0.017578125,
     0.0, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0],
    [0.03709200011850479, 0.0, 0.0,
     0.17038392571223998, 0.10726203044637328, -0.015319437748624402,
     0.008273789163814023, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0],
    [0.6241109587160757, 0.0, 0.0,
     -3.3608926294469414, -0.868219346841726, 27.59209969944671,
     20.154067550477894, -43.48988418106996, 0.0,
     0.0, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0],
    [0.47766253643826434, 0.0, 0.0,
     -2.4881146199716677, -0.590290826836843, 21.230051448181193,
     15.279233632882423, -33.28821096898486, -0.020331201708508627,
     0.0, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0],
    [-0.9371424300859873, 0.0, 0.0,
     5.186372428844064, 1.0914373489967295, -8.149787010746927,
     -18.52006565999696, 22.739487099350505, 2.4936055526796523,
     -3.0467644718982196, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.0],
    [2.273310147516538, 0.0, 0.0,
     -10.53449546673725, -2.0008720582248625, -17.9589318631188,
     27.94888452941996, -2.8589982771350235, -8.87285693353063,
     12.360567175794303, 0.6433927460157636, 0.0,
     0.0, 0.0, 0.0,
     0.0],
    [0.054293734116568765, 0.0, 0.0,
     0.0, 0.0, 4.450312892752409,
     1.8915178993145003, -5.801203960010585, 0.3111643669578199,
     -0.1521609496625161, 0.20136540080403034, 0.04471061572777259,
     0.0, 0.0, 0.0,
     0.0],
    [0.056167502283047954, 0.0, 0.0,
     0.0, 0.0, 0.0,
     0.25350021021662483, -0.2462390374708025, -0.12419142326381637,
     0.15329179827876568, 0.00820105229563469, 0.007567897660545699,
     -0.008298, 0.0, 0.0,
     0.0],
    [0.03183464816350214, 0.0, 0.0,
     0.0, 0.0, 0.028300909672366776,
     0.053541988307438566, -0.05492374857139099, 0.0,
     0.0, -0.00010834732869724932, 0.0003825710908356584,
     -0.00034046500868740456, 0.1413124436746325, 0.0,
     0.0],
    [-0.42889630158379194, 0.0, 0.0,
     0.0, 0.0, -4.697621415361164,
     7.683421196062599, 4.06898981839711, 0.3567271874552811,
     0.0, 0.0, 0.0,
     -0.0013990241651590145, 2.9475147891527724, -9.15095847217987,
     0.0],
])

DOP853_B = np.array([
    0.054293734116568765, 0.0, 0.0,
    0.0, 0.0, 4.450312892752409,
    1.8915178993145003, -5.801203960010585, 0.3111643669578199,
    -0.1521609496625161, 0.20136540080403034, 0.04471061572777259,
])

DOP853_C = np.array([
    0.0, 0.05260015195876773, 0.0789002279381516,
    0.1183503419072274, 0.2816496580927726, 0.3333333333333333,
    0.25, 0.3076923076923077, 0.6512820512820513,
    0.6, 0.8571428571428571, 1.0,
    1.0, 0.1, 0.2,
    0.7777777777777778,
])

DOP853_E3 = np.array([
    -0.18980075407240762, 0.0, 0.0,
    0.0, 0.0, 4.450312892752409,
    1.8915178993145003, -5.801203960010585, -0.4226823213237919,
    -0.1521609496625161, 0.20136540080403034, 0.02265179219836082,
    0.0,
])

DOP853_E5 = np.array([
    0.01312004499419488, 0.0, 0.0,
    0.0, 0.0, -1.2251564463762044,
    -0.4957589496572502, 1.6643771824549864, -0.35032884874997366,
    0.3341791187130175, 0.08192320648511571, -0.022355307863886294,
    0.0,
])

DOP853_D = np.array([
    [-8.428938276109013, 0.0, 0.0,
     0.0, 0.0, 0.5667149535193777,
     -3.0689499459498917, 2.38466765651207, 2.117034582445028,
     -0.871391583777973, 2.2404374302607883, 0.6315787787694688,
     -0.08899033645133331, 18.148505520854727, -9.194632392478356,
     -4.436036387594894],
    [10.427508642579134, 0.0, 0.0,
     0.0, 0.0, 242.28349177525817,
     165.20045171727028, -374.5467547226902, -22.113666853125306,
     7.733432668472264, -30.674084731089398, -9.332130526430229,
     15.697238121770845, -31.139403219565178, -9.35292435884448,
     35.81684148639408],
    [19.985053242002433, 0.0, 0.0,
     0.0, 0.0, -387.0373087493518,
     -189.17813819516758, 527.8081592054236, -11.57390253995963,
     6.8812326946963, -1.0006050966910838, 0.7777137798053443,
     -2.778205752353508, -60.19669523126412, 84.32040550667716,
     11.99229113618279],
    [-25.69393346270375, 0.0, 0.0,
     0.0, 0.0, -154.18974869023643,
     -231.5293791760455, 357.6391179106141, 93.40532418362432,
     -37.45832313645163, 104.0996495089623, 29.8402934266605,
     -43.53345659001114, 96.32455395918828, -39.17726167561544,
     -149.72683625798564],
])

for _a in (DOP853_A, DOP853_B, DOP853_C, DOP853_E3, DOP853_E5, DOP853_D):
    _a.setflags(write=False)
del _a

_NS, _NSE, _IP = N_STAGES, N_STAGES_EXTENDED, INTERPOLATOR_POWER
_A, _B, _C, _E3, _E5, _D = DOP853_A, DOP853_B, DOP853_C, DOP853_E3, DOP853_E5, DOP853_D
_EPS = 2.220446049250313e-16  # float64 machine epsilon (brentq's rtol is 4 eps, as in SciPy)
_GRID = 32  # points of the generic core's grid for a guard leaving its zero level


# ------------------------------------------------------------------ integrator kernels

@njit(cache=True)
def _rms(v):
    return math.sqrt(np.sum(v * v) / v.size)


@njit(cache=True)
def _dense_eval(F, y_old, t_old, h, t, out):
    """DOP853's dense output at ``t`` (SciPy's ``Dop853DenseOutput``)."""
    x = (t - t_old) / h
    for k in range(out.size):
        out[k] = 0.0
    for i in range(_IP):
        f = F[_IP - 1 - i]
        for k in range(out.size):
            out[k] += f[k]
            if i % 2 == 0:
                out[k] *= x
            else:
                out[k] *= 1 - x
    for k in range(out.size):
        out[k] += y_old[k]


@njit
def _g_at(guards, p_f, p_i, u, k, F, y_old, t_old, h, t, ybuf, gbuf, ws):
    """Guard ``k`` on the dense output at ``t``."""
    _dense_eval(F, y_old, t_old, h, t, ybuf)
    guards(p_f, p_i, t, ybuf, u, gbuf, ws)
    return gbuf[k]


@njit
def _brentq(guards, p_f, p_i, u, k, F, y_old, t_old, h, xa, xb, xtol, rtol, ybuf, gbuf, ws):
    """SciPy's ``brentq`` (scipy/optimize/Zeros/brentq.c) on guard ``k`` of the dense output."""
    xpre, xcur = xa, xb
    xblk, fblk, spre, scur = 0.0, 0.0, 0.0, 0.0
    fpre = _g_at(guards, p_f, p_i, u, k, F, y_old, t_old, h, xpre, ybuf, gbuf, ws)
    fcur = _g_at(guards, p_f, p_i, u, k, F, y_old, t_old, h, xcur, ybuf, gbuf, ws)
    if fpre == 0.0:
        return xpre
    if fcur == 0.0:
        return xcur
    for _ in range(100):
        if fpre != 0.0 and fcur != 0.0 and (math.copysign(1.0, fpre) != math.copysign(1.0, fcur)):
            xblk = xpre
            fblk = fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre = xcur
            xcur = xblk
            xblk = xpre
            fpre = fcur
            fcur = fblk
            fblk = fpre
        delta = (xtol + rtol * abs(xcur)) / 2
        sbis = (xblk - xcur) / 2
        if fcur == 0.0 or abs(sbis) < delta:
            return xcur
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2 * abs(stry) < min(abs(spre), 3 * abs(sbis) - delta):
                spre = scur
                scur = stry
            else:
                spre = sbis
                scur = sbis
        else:
            spre = sbis
            scur = sbis
        xpre = xcur
        fpre = fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0 else -delta
        fcur = _g_at(guards, p_f, p_i, u, k, F, y_old, t_old, h, xcur, ybuf, gbuf, ws)
    return xcur


@njit
def _stage(flow, p_f, p_i, u, K, t, y, h, s, ytmp, ws):
    """Runge–Kutta stage ``s``: K[s] = f(t + C[s] h, y + h Σ_{r<s} A[s, r] K[r])."""
    for q in range(y.size):
        acc = 0.0
        for r in range(s):
            acc += K[r, q] * _A[s, r]
        ytmp[q] = y[q] + acc * h
    flow(p_f, p_i, t + _C[s] * h, ytmp, u, K[s], ws)


@njit
def _dense_prepare(flow, p_f, p_i, u, K, y_old, y_new, f_old, f_new, t_old, h, F, ytmp, ws):
    """DOP853's dense output: the three extra stages and the interpolant's coefficients."""
    n = y_old.size
    for s in range(_NS + 1, _NSE):
        _stage(flow, p_f, p_i, u, K, t_old, y_old, h, s, ytmp, ws)
    for q in range(n):
        dy = y_new[q] - y_old[q]
        F[0, q] = dy
        F[1, q] = h * f_old[q] - dy
        F[2, q] = 2 * dy - h * (f_new[q] + f_old[q])
        for p in range(_IP - 3):
            acc = 0.0
            for r in range(_NSE):
                acc += _D[p, r] * K[r, q]
            F[3 + p, q] = h * acc


@njit
def segment_kernel(flow, guards, p_f, p_i, n_guards, ws_size, t0, x0, u, t_stop, rtol, atol, max_step,
             first_step, event_tol, guard_tol):
    """The compiled :func:`segment`, to be called from a system's own ``@njit(cache=True)``
    function with its flow and guard functions (globals there): positional arguments as for
    :func:`segment`, plus ``ws_size`` after ``n_guards``; ``x0`` and ``u`` writable and
    contiguous.  Compiled so, the functions are called directly (and may be inlined) and the
    whole is cached with the caller; see the module docstring."""
    n = x0.size
    ng = n_guards
    ws = np.empty(ws_size)
    y = x0.copy()
    t = t0
    f = np.empty(n)
    flow(p_f, p_i, t, y, u, f, ws)
    nonfinite = not np.all(np.isfinite(f))
    K = np.empty((_NSE, n))
    ytmp = np.empty(n)
    ybuf = np.empty(n)
    gbuf = np.empty(ng)
    prev = np.empty(ng)
    curr = np.empty(ng)
    guards(p_f, p_i, t, y, u, prev, ws)
    on_boundary = np.empty(ng, dtype=np.bool_)
    for k in range(ng):
        on_boundary[k] = abs(prev[k]) <= guard_tol
    interval = abs(t_stop - t0)
    error_exponent = -1.0 / (7 + 1)
    # initial step (SciPy's select_initial_step)
    if first_step > 0.0:
        h_abs = first_step
    else:
        scale = atol + np.abs(y) * rtol
        d0 = _rms(y / scale)
        d1 = _rms(f / scale)
        if d0 < 1e-5 or d1 < 1e-5:
            h0 = 1e-6
        else:
            h0 = 0.01 * d0 / d1
        h0 = min(h0, interval)
        y1 = y + h0 * f
        f1 = np.empty(n)
        flow(p_f, p_i, t + h0, y1, u, f1, ws)
        if not np.all(np.isfinite(f1)):
            nonfinite = True
        d2 = _rms((f1 - f) / scale) / h0
        if d1 <= 1e-15 and d2 <= 1e-15:
            h1 = max(1e-6, h0 * 1e-3)
        else:
            h1 = (0.01 / max(d1, d2)) ** (1.0 / (7 + 1))
        h_abs = min(100 * h0, h1, interval, max_step)
    cap = 64
    ts = np.empty(cap)
    xs = np.empty((cap, n))
    nsteps = 0
    F = np.empty((_IP, n))
    roots_t = np.empty(ng)
    roots_k = np.empty(ng, dtype=np.int64)
    roots_v = np.empty(ng)
    y_new = np.empty(n)
    f_new = np.empty(n)
    while True:
        # ---- one step (SciPy's RungeKutta._step_impl)
        min_step = 10 * abs(np.nextafter(t, np.inf) - t)
        if h_abs > max_step:
            h_abs = max_step
        elif not h_abs >= min_step:  # also a NaN step size (non-finite initial estimate)
            h_abs = min_step
        step_rejected = False
        while True:
            if not h_abs >= min_step:
                return ((SEG_NAN if nonfinite else SEG_FAILED), ts[:nsteps], xs[:nsteps], t, y,
                        roots_t[:0], roots_k[:0], roots_v[:0])
            h = h_abs
            t_new = t + h
            if t_new - t_stop > 0:
                t_new = t_stop
            h = t_new - t
            h_abs = abs(h)
            K[0] = f
            for s in range(1, _NS):
                _stage(flow, p_f, p_i, u, K, t, y, h, s, ytmp, ws)
            for q in range(n):
                acc = 0.0
                for r in range(_NS):
                    acc += K[r, q] * _B[r]
                y_new[q] = y[q] + h * acc
            flow(p_f, p_i, t_new, y_new, u, f_new, ws)
            K[_NS] = f_new
            e5 = 0.0
            e3 = 0.0
            for q in range(n):
                sc = atol + max(abs(y[q]), abs(y_new[q])) * rtol
                a5 = 0.0
                a3 = 0.0
                for r in range(_NS + 1):
                    a5 += K[r, q] * _E5[r]
                    a3 += K[r, q] * _E3[r]
                e5 += (a5 / sc) ** 2
                e3 += (a3 / sc) ** 2
            if e5 == 0 and e3 == 0:
                error_norm = 0.0
            else:
                error_norm = abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n)
            if error_norm < 1:
                if error_norm == 0:
                    factor = 10.0
                else:
                    factor = 0.9 * error_norm ** error_exponent
                    if not factor < 10.0:
                        factor = 10.0
                if step_rejected and factor > 1.0:
                    factor = 1.0
                h_abs *= factor
                break
            fac = 0.9 * error_norm ** error_exponent
            if not fac > 0.2:
                fac = 0.2
            if not np.all(np.isfinite(y_new)) or not np.all(np.isfinite(f_new)):
                nonfinite = True
            h_abs *= fac
            step_rejected = True
        t_old = t
        y_old = y.copy()
        if not np.all(np.isfinite(y_new)):
            return (SEG_NAN, ts[:nsteps], xs[:nsteps], t_new, y_new.copy(),
                    roots_t[:0], roots_k[:0], roots_v[:0])
        # ---- events on this step
        guards(p_f, p_i, t_new, y_new, u, curr, ws)
        have_dense = False
        nroots = 0
        for k in range(ng):
            before, after = prev[k], curr[k]
            t_lo, t_hi = t_old, t_new
            if on_boundary[k]:
                if abs(after) > guard_tol:
                    on_boundary[k] = False
                if not after < -guard_tol:
                    continue
                if not have_dense:
                    _dense_prepare(flow, p_f, p_i, u, K, y_old, y_new, f, f_new, t_old, h, F, ytmp, ws)
                    have_dense = True
                # the grid of the generic core: last point on the allowed side
                step_g = (t_hi - t_lo) / _GRID
                i_last = -1
                v0 = 0.0
                for i in range(_GRID + 1):
                    s_ = t_lo + i * step_g if i < _GRID else t_hi
                    v = _g_at(guards, p_f, p_i, u, k, F, y_old, t_old, h, s_, ybuf, gbuf, ws)
                    if i == 0:
                        v0 = v
                    if v > 0.0:
                        i_last = i
                if i_last < 0:
                    roots_t[nroots] = t_lo
                    roots_k[nroots] = k
                    roots_v[nroots] = v0
                    nroots += 1
                    continue
                t_lo = t_lo + i_last * step_g if i_last < _GRID else t_hi
            elif not (before > 0.0 and 0.0 >= after):
                continue
            if not have_dense:
                _dense_prepare(flow, p_f, p_i, u, K, y_old, y_new, f, f_new, t_old, h, F, ytmp, ws)
                have_dense = True
            if after == 0.0:
                root = t_hi
            else:
                root = _brentq(guards, p_f, p_i, u, k, F, y_old, t_old, h, t_lo, t_hi,
                               event_tol, 4 * _EPS, ybuf, gbuf, ws)
            roots_t[nroots] = root
            roots_k[nroots] = k
            roots_v[nroots] = _g_at(guards, p_f, p_i, u, k, F, y_old, t_old, h, root, ybuf, gbuf, ws)
            nroots += 1
        if nroots > 0:
            # sort by (time, guard index)
            for a in range(1, nroots):
                b_ = a
                while b_ > 0 and (roots_t[b_] < roots_t[b_ - 1] or
                                  (roots_t[b_] == roots_t[b_ - 1] and roots_k[b_] < roots_k[b_ - 1])):
                    tt = roots_t[b_]
                    roots_t[b_] = roots_t[b_ - 1]
                    roots_t[b_ - 1] = tt
                    kk = roots_k[b_]
                    roots_k[b_] = roots_k[b_ - 1]
                    roots_k[b_ - 1] = kk
                    vv = roots_v[b_]
                    roots_v[b_] = roots_v[b_ - 1]
                    roots_v[b_ - 1] = vv
                    b_ -= 1
            x_ev = np.empty(n)
            _dense_eval(F, y_old, t_old, h, roots_t[0], x_ev)
            return (SEG_EVENT, ts[:nsteps], xs[:nsteps], roots_t[0], x_ev,
                    roots_t[:nroots], roots_k[:nroots], roots_v[:nroots])
        if nsteps == MAX_SEGMENT_STEPS:
            return SEG_STEP_CAP, ts[:nsteps], xs[:nsteps], t, y, roots_t[:0], roots_k[:0], roots_v[:0]
        if nsteps == cap:
            cap *= 2
            ts2 = np.empty(cap)
            xs2 = np.empty((cap, n))
            ts2[:nsteps] = ts[:nsteps]
            xs2[:nsteps] = xs[:nsteps]
            ts, xs = ts2, xs2
        ts[nsteps] = t_new
        xs[nsteps] = y_new
        nsteps += 1
        t = t_new
        y = y_new.copy()
        f = f_new.copy()
        for k in range(ng):
            prev[k] = curr[k]
        if t_new - t_stop >= 0:
            return SEG_END, ts[:nsteps], xs[:nsteps], t, y, roots_t[:0], roots_k[:0], roots_v[:0]


@njit
def look_ahead_kernel(flow, guards, p_f, p_i, n_guards, ws_size, t, x, u, k, lookahead, ambiguity_tol):
    """The compiled :func:`look_ahead` (see :func:`segment_kernel`)."""
    n = x.size
    ws = np.empty(ws_size)
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    xt = np.empty(n)
    g = np.empty(n_guards)
    ahead = 0.0
    for i in range(4):
        h = lookahead * 10.0 ** i
        flow(p_f, p_i, t, x, u, k1, ws)
        for q in range(n):
            xt[q] = x[q] + h / 2 * k1[q]
        flow(p_f, p_i, t + h / 2, xt, u, k2, ws)
        for q in range(n):
            xt[q] = x[q] + h / 2 * k2[q]
        flow(p_f, p_i, t + h / 2, xt, u, k3, ws)
        for q in range(n):
            xt[q] = x[q] + h * k3[q]
        flow(p_f, p_i, t + h, xt, u, k4, ws)
        for q in range(n):
            xt[q] = x[q] + h / 6 * (k1[q] + 2 * k2[q] + 2 * k3[q] + k4[q])
        guards(p_f, p_i, t + h, xt, u, g, ws)
        ahead = g[k]
        if abs(ahead) > ambiguity_tol:
            return ahead
    return ahead


# Called from Python, the kernels take the functions as FunctionType values of the one
# signature of the interface (not as per-function Dispatcher types, which are keyed by the
# object and would recompile in every process), so that this disk cache is shared by every
# process and every system.  Compiled (or loaded) on first use, never at import.  The
# kernels above are not cached themselves: compiled into a caller, they are cached with it.
_SIGS = {
    "segment": (FLOW_TYPE, GUARDS_TYPE, _F1, _I1, types.int64, types.int64, types.float64, _F1, _F1,
                types.float64, types.float64, types.float64, types.float64, types.float64,
                types.float64, types.float64),
    "look_ahead": (FLOW_TYPE, GUARDS_TYPE, _F1, _I1, types.int64, types.int64, types.float64, _F1,
                   _F1, types.int64, types.float64, types.float64),
}
_segment_fc = njit(cache=True)(getattr(segment_kernel, "py_func", segment_kernel))
_look_ahead_fc = njit(cache=True)(getattr(look_ahead_kernel, "py_func", look_ahead_kernel))
_ready: dict = {}


def _kernel(name: str, dispatcher):
    if name not in _ready:
        if hasattr(dispatcher, "compile"):  # not under NUMBA_DISABLE_JIT=1
            dispatcher.compile(_SIGS[name])
            dispatcher.disable_compile()  # no per-function specialisation (see above)
        _ready[name] = dispatcher
    return _ready[name]


def _vector(v) -> np.ndarray:
    """A C-contiguous, writable float64 copy (the kernels' one array type)."""
    return np.array(v, dtype=np.float64, order="C").reshape(-1)


def segment(flow, guards, p_f, p_i, n_guards: int, ws_size: int, t0: float, x0, u, t_stop: float, *,
            rtol: float, atol: float, max_step: float = math.inf, first_step: float = -1.0,
            event_tol: float = 1e-13, guard_tol: float = 1e-10):
    """Integrate one flow segment under the constant input ``u`` until ``t_stop`` or an event.

    Parameters
    ----------
    flow, guards
        The system's compiled functions (``@njit`` dispatchers; see the module docstring).
    p_f, p_i
        The packed parameters handed to them: C-contiguous, writable float64 and int64
        1-D arrays.
    n_guards, ws_size
        Number of guard values ``guards`` writes; size of the scratch array ``ws``.
    t0, x0, u, t_stop
        Start time and state, constant input, end of the interval (``t_stop > t0``).
    rtol, atol, max_step, first_step
        DOP853's tolerances, largest step and first step (``<= 0``: SciPy's estimate).
    event_tol, guard_tol
        Root-finding tolerance on t (s); ``|g| <= guard_tol`` at ``t0`` counts as on the
        guard's zero level (watched for reaching the jump side, ``g < -guard_tol``).

    Returns
    -------
    tuple
        ``(status, ts, xs, t_end, x_end, roots_t, roots_k, roots_v)``: status one of
        ``SEG_END`` (``x_end`` at ``t_stop``), ``SEG_EVENT`` (roots sorted by time, then
        guard index; ``x_end`` the dense state at the first), ``SEG_FAILED`` (step size too
        small), ``SEG_NAN`` (non-finite state or derivative); ``ts, xs`` the accepted steps
        (for an event, those before the event's step).

    Examples
    --------
    A ball falling from 1 m under g = 10 hits the ground (guard ``x[0]``) at √0.2 s:

    >>> import numpy as np
    >>> from numba import njit
    >>> @njit
    ... def fall(p_f, p_i, t, x, u, out, ws):
    ...     out[0] = x[1]; out[1] = -p_f[0]
    >>> @njit
    ... def ground(p_f, p_i, t, x, u, out, ws):
    ...     out[0] = x[0]
    >>> st, ts, xs, t_end, x_end, rt, rk, rv = segment(
    ...     fall, ground, np.array([10.0]), np.zeros(0, np.int64), 1, 0, 0.0, [1.0, 0.0], [],
    ...     2.0, rtol=1e-10, atol=1e-12)
    >>> st == SEG_EVENT, abs(t_end - 0.2 ** 0.5) < 1e-12
    (True, True)
    """
    kern = _kernel("segment", _segment_fc)
    return kern(flow, guards, p_f, p_i, int(n_guards), int(ws_size), float(t0), _vector(x0),
                _vector(u), float(t_stop), float(rtol), float(atol), float(max_step),
                float(first_step), float(event_tol), float(guard_tol))


def look_ahead(flow, guards, p_f, p_i, n_guards: int, ws_size: int, t: float, x, u, k: int, *,
               lookahead: float, ambiguity_tol: float) -> float:
    """The core's look-ahead of guard ``k`` under the constant input ``u``: RK4 steps of
    growing length ``lookahead * 10**i`` (i < 4) from ``(t, x)`` until the guard's value
    exceeds ``ambiguity_tol`` in magnitude; returns that value (the last one otherwise).
    Arguments as for :func:`segment`."""
    kern = _kernel("look_ahead", _look_ahead_fc)
    return float(kern(flow, guards, p_f, p_i, int(n_guards), int(ws_size), float(t), _vector(x),
                      _vector(u), int(k), float(lookahead), float(ambiguity_tol)))
