"""Compiled (Numba, ``cache=True``) planner loop of the non-grasp modes.

One contact combination (slide LL/RR, roll FN/NF, slide-roll LN/NL/RN/NR, flight NN) on one
face, with the model's own compiled contact solve (:mod:`nonprehensile.model._kernels`).

Inputs.  The contact forces of a combination are affine in the palm acceleration u at a
fixed state: ``F(u) = A u + b`` (the per-corner forces ``(f_A, N_A, f_B, N_B)``; ``A`` and
``b`` are read off four solves).  An input is drawn as the thesis does (docs/planning.md): the
*independent* force parameters of the combination — cone coefficients ``k1, k2 ~ U(0, coef)``
of a fixed corner, ``(f, N) = ((k2 − k1) sin σ, (k1 + k2) cos σ)``, the normal force
``N ~ U(0, coef)`` of a sliding corner (its friction is ``±μN``) — and a palm acceleration
``u_box`` uniform in ``center ± bounds``; ``u`` is the smallest correction of ``u_box`` that
produces the sampled forces, ``u = u_box − Pᵀ(PPᵀ)⁻¹(P u_box + b_P − F*)`` (P: the rows of A
of the parameters).  Flight has no force: ``u = u_box``.

Extension.  RK4 over Δt in ``n_sub`` substeps of the combination's compiled
``state_derivative``; the combination must pass the model's consistency test (``consistent``
of ``model/_kernels.py``, i.e. ``contact_dynamics(...).consistent``) *and* strict margins at
the start of the step and at the end of every substep, else the extension is dropped:

* normal force of every contact corner ``N ≥ n_min``; fixed corner ``μN − |f| ≥ n_min``;
* sliding corner: slip speed in the friction's direction ``≥ v_min`` (no stick);
* free corner: gap ``≥ gap_min`` (no impact) — or, with the lift-off flag (a segment that starts
  as a contact breaks), moving away from the palm (:func:`lifting`);
* one-point contact: ``π/2 − |θ_o − kπ/2| ≥ flip_min`` (no flip);
* contact corners ``≥ palm_min`` from the palm's ends.

So every guard of the combination stays strictly positive and the forward simulator, fed the
same piecewise-constant u, cannot switch combination at a step boundary.

The propagator protocol (the end of this module): ``params = (pk, margins, box, ints, reals)``
— the packed model parameters, the margins (layout ``PM_*``), the input box (centre, bounds),
``(combination, face, n_sub)`` and ``(dt, coef)`` — and ``scratch = (ws, A, b, us, p, rows,
tgt, ub)``, allocated once per planner run.
"""

from __future__ import annotations

import math

import numpy as np

from nonprehensile.model import _kernels as K
from nonprehensile.model._kernels import cached_njit
from nonprehensile.model.constants import GAP_TOL, VEL_TOL
from nonprehensile.model.layout import (
    CM_GAP_A,
    CM_GAP_B,
    CM_RAX,
    CM_RAY,
    CM_RBX,
    CM_THD,
    CM_VAX,
    CM_VAY,
    CM_VBX,
    F_A,
    F_B,
    FORCES_SIZE,
    INPUT_DIM,
    N_A,
    N_B,
    P_LM,
    P_MU,
    SOL_AT,
    SOL_AY,
    SOL_FORCES,
    STATE_DIM,
    TH_M,
    TH_O,
    THD_M,
    UTH,
    UX,
    UY,
    WS_CM,
    WS_SOL,
    X_M,
    X_O,
    XD_M,
    Y_M,
    YD_M,
)
from nonprehensile.planning.palm._palm_limits import palm_within
from nonprehensile.planning.palm.layout import (
    PM_FLIP,
    PM_GAP,
    PM_LIFT,
    PM_LIMITS,
    PM_MUF,
    PM_NMIN,
    PM_PALM,
    PM_VMIN,
)

LETTERS = K.LETTERS
NN_ID = K.NN_ID
# corner letter codes of LETTERS
L_NONE, L_FIXED, L_LEFT, L_RIGHT = 0, 1, 2, 3
# params[3] (int64): combination, face, RK4 substeps; params[4] (float64): Δt, coef
MI_COMB, MI_FACE, MI_NSUB = range(3)
MR_DT, MR_COEF = range(2)
# params[2] (2, 3): the input box
BOX_CENTER, BOX_BOUNDS = range(2)


# corner i's slots (layout.force_f / force_n / cm_gap / cm_v / cm_r, in compiled form)
@cached_njit
def force_f(i):
    return F_A + i * (F_B - F_A)


@cached_njit
def force_n(i):
    return N_A + i * (N_B - N_A)


@cached_njit
def cm_gap(i):
    return CM_GAP_A + i * (CM_GAP_B - CM_GAP_A)


@cached_njit
def cm_v(i):
    return CM_VAX + i * (CM_VBX - CM_VAX)


@cached_njit
def cm_r(i):
    return CM_RAX + i * (CM_RBX - CM_RAX)


@cached_njit
def lifting(ws, i):
    """Free corner i, below the gap margin, moves away from the palm: not below the surface,
    and its normal velocity relative to the palm positive — or zero with a positive normal
    acceleration (the instant it lifts off).  The lift-off rule of a segment that starts as a
    contact breaks: its corner starts at zero gap, and the gap margin holds once reached."""
    gap = ws[WS_CM + cm_gap(i)]
    if gap < -GAP_TOL:
        return False
    vn = ws[WS_CM + CM_VAY + i * (CM_VBX - CM_VAX)]
    if vn > VEL_TOL:
        return True
    if vn < -VEL_TOL:
        return False
    rx = ws[WS_CM + cm_r(i)]
    ry = ws[WS_CM + CM_RAY + i * (CM_RBX - CM_RAX)]
    thd = ws[WS_CM + CM_THD]
    an = ws[WS_SOL + SOL_AY] + ws[WS_SOL + SOL_AT] * rx - thd * thd * ry
    return an > 0.0


@cached_njit
def n_params(comb):
    n = 0
    for i in range(2):
        c = LETTERS[comb, i]
        if c == L_FIXED:
            n += 2
        elif c >= L_LEFT:
            n += 1
    return n


@cached_njit
def check(pk, z, u, comb, face, mg, ws):
    """The model's consistency test plus the strict margins (module docstring)."""
    for i in range(STATE_DIM):
        if not math.isfinite(z[i]):
            return False
    K.common_into(pk, z, u, face, ws)
    if not K.consistent(ws, comb, ws):
        return False
    mu = pk[P_MU] * mg[PM_MUF]  # a fixed corner plans with μ less the friction margin
    l_m = pk[P_LM]
    ncontact = 0
    for i in range(2):
        c = LETTERS[comb, i]
        if c == L_NONE:
            if ws[WS_CM + cm_gap(i)] < mg[PM_GAP] and not (mg[PM_LIFT] != 0.0 and lifting(ws, i)):
                return False
            continue
        ncontact += 1
        f = ws[WS_SOL + SOL_FORCES + force_f(i)]
        N = ws[WS_SOL + SOL_FORCES + force_n(i)]
        if N < mg[PM_NMIN]:
            return False
        if c == L_FIXED:
            if mu * N - abs(f) < mg[PM_NMIN]:
                return False
        else:
            v = ws[WS_CM + cm_v(i)]
            if c == L_LEFT and -v < mg[PM_VMIN]:
                return False
            if c == L_RIGHT and v < mg[PM_VMIN]:
                return False
        if l_m - abs(z[X_O] + ws[WS_CM + cm_r(i)]) < mg[PM_PALM]:
            return False
    if ncontact == 1:
        d = z[TH_O] - K.rest_angle(pk, face)
        if (K.exterior_angle(pk, face, 1) - d if d >= 0.0 else K.exterior_angle(pk, face, -1) + d) < mg[PM_FLIP]:
            return False
    return palm_within(mg, PM_LIMITS, z[X_M], z[Y_M], z[TH_M], z[XD_M], z[YD_M], z[THD_M], u[UX], u[UY], u[UTH])


@cached_njit
def forces_at(pk, z, u, comb, face, ws, out):
    """Per-corner forces (f_A, N_A, f_B, N_B) of the combination at (z, u); False if singular."""
    K.common_into(pk, z, u, face, ws)
    if not K.solve(comb, ws):
        return False
    for k in range(FORCES_SIZE):
        out[k] = ws[WS_SOL + SOL_FORCES + k]
    return True


@cached_njit
def force_map(pk, z, comb, face, ws, A, b):
    """F(u) = A u + b at state z (A (4, 3), b (4,)); False if singular."""
    u = np.zeros(INPUT_DIM)
    tmp = np.empty(FORCES_SIZE)
    if not forces_at(pk, z, u, comb, face, ws, b):
        return False
    for j in range(INPUT_DIM):
        u[:] = 0.0
        u[j] = 1.0
        if not forces_at(pk, z, u, comb, face, ws, tmp):
            return False
        for k in range(FORCES_SIZE):
            A[k, j] = tmp[k] - b[k]
    return True


@cached_njit
def param_targets(comb, mu, p, rows, tgt):
    """Force-parameter vector p (n,) -> constrained rows of F and their target values."""
    s = math.sin(math.atan(mu))
    c = math.cos(math.atan(mu))
    n = 0
    k = 0
    for i in range(2):
        letter = LETTERS[comb, i]
        if letter == L_FIXED:
            k1, k2 = p[k], p[k + 1]
            rows[n] = force_f(i)
            tgt[n] = (k2 - k1) * s
            rows[n + 1] = force_n(i)
            tgt[n + 1] = (k1 + k2) * c
            n += 2
            k += 2
        elif letter >= L_LEFT:
            rows[n] = force_n(i)
            tgt[n] = p[k]
            n += 1
            k += 1
    return n


@cached_njit
def input_for(A, b, ub, rows, tgt, n, u):
    """Smallest correction of ub giving F[rows] = tgt; False when degenerate."""
    for j in range(INPUT_DIM):
        u[j] = ub[j]
    if n == 0:
        return True
    M = np.zeros((n, n))
    e = np.empty(n)
    for r in range(n):
        acc = b[rows[r]] - tgt[r]
        for j in range(INPUT_DIM):
            acc += A[rows[r], j] * ub[j]
        e[r] = acc
        for q in range(n):
            s = 0.0
            for j in range(INPUT_DIM):
                s += A[rows[r], j] * A[rows[q], j]
            M[r, q] = s
    # Gauss elimination with partial pivoting (n <= 3)
    big = 0.0
    for r in range(n):
        big = max(big, abs(M[r, r]))
    if big == 0.0:
        return False
    for k in range(n):
        p = k
        for r in range(k + 1, n):
            if abs(M[r, k]) > abs(M[p, k]):
                p = r
        if abs(M[p, k]) <= 1e-12 * big:
            return False
        if p != k:
            for c in range(n):
                t = M[k, c]
                M[k, c] = M[p, c]
                M[p, c] = t
            t = e[k]
            e[k] = e[p]
            e[p] = t
        for r in range(k + 1, n):
            f = M[r, k] / M[k, k]
            for c in range(k, n):
                M[r, c] -= f * M[k, c]
            e[r] -= f * e[k]
    y = np.empty(n)
    for k in range(n - 1, -1, -1):
        acc = e[k]
        for c in range(k + 1, n):
            acc -= M[k, c] * y[c]
        y[k] = acc / M[k, k]
    for r in range(n):
        for j in range(INPUT_DIM):
            u[j] -= A[rows[r], j] * y[r]
    return True


@cached_njit
def step(pk, z, u, comb, face, dt, n_sub, mg, ws, out, do_check):
    """RK4 over dt in n_sub substeps; checked at the start and after every substep."""
    if do_check and not check(pk, z, u, comb, face, mg, ws):
        return False
    h = dt / n_sub
    k1 = np.empty(STATE_DIM)
    k2 = np.empty(STATE_DIM)
    k3 = np.empty(STATE_DIM)
    k4 = np.empty(STATE_DIM)
    y = np.empty(STATE_DIM)
    for i in range(STATE_DIM):
        out[i] = z[i]
    for _ in range(n_sub):
        K.derivative_into(pk, out, u, comb, face, k1, ws)
        for i in range(STATE_DIM):
            y[i] = out[i] + 0.5 * h * k1[i]
        K.derivative_into(pk, y, u, comb, face, k2, ws)
        for i in range(STATE_DIM):
            y[i] = out[i] + 0.5 * h * k2[i]
        K.derivative_into(pk, y, u, comb, face, k3, ws)
        for i in range(STATE_DIM):
            y[i] = out[i] + h * k3[i]
        K.derivative_into(pk, y, u, comb, face, k4, ws)
        for i in range(STATE_DIM):
            out[i] = out[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        if do_check:
            if not check(pk, out, u, comb, face, mg, ws):
                return False
        else:
            for i in range(STATE_DIM):
                if not math.isfinite(out[i]):
                    return False
    return True


@cached_njit
def sample_input(pk, z, comb, face, mg, A, b, center, bounds, coef, rng, p, rows, tgt, ub, u):
    """One input: u_box (three draws), then the force parameters (one draw each)."""
    for j in range(INPUT_DIM):
        ub[j] = center[j] + bounds[j] * (2.0 * rng.random() - 1.0)
    npar = n_params(comb)
    for k in range(npar):
        p[k] = coef * rng.random()
    n = param_targets(comb, pk[P_MU] * mg[PM_MUF], p, rows, tgt)
    return input_for(A, b, ub, rows, tgt, n, u)


@cached_njit
def reach_inputs(comb, mu, A, b, center, bounds, coef, us):
    """Inputs of the reachable-set approximation R(z): force parameters at their extremes
    (each at 0 / coef, the others at coef/2) with u_box = centre, and the box's six axis
    extremes with the forces at coef/2; plus the centre.  Returns the count."""
    npar = n_params(comb)
    p = np.full(FORCES_SIZE, 0.5 * coef)
    rows = np.empty(FORCES_SIZE, np.int64)
    tgt = np.empty(FORCES_SIZE)
    ub = np.empty(INPUT_DIM)
    u = np.empty(INPUT_DIM)
    cnt = 0
    for k in range(-1, npar):
        for side in range(2):
            if k < 0 and side == 1:
                continue
            for q in range(FORCES_SIZE):
                p[q] = 0.5 * coef
            if k >= 0:
                p[k] = coef if side == 1 else 0.0
            n = param_targets(comb, mu, p, rows, tgt)
            if input_for(A, b, center, rows, tgt, n, u):
                us[cnt] = u
                cnt += 1
    for q in range(FORCES_SIZE):
        p[q] = 0.5 * coef
    n = param_targets(comb, mu, p, rows, tgt)
    for j in range(INPUT_DIM):
        for side in range(2):
            for q in range(INPUT_DIM):
                ub[q] = center[q]
            ub[j] += bounds[j] if side == 1 else -bounds[j]
            if input_for(A, b, ub, rows, tgt, n, u):
                us[cnt] = u
                cnt += 1
    return cnt


@cached_njit
def _reach(pk, z, comb, face, dt, n_sub, mg, ws, center, bounds, coef, A, b, us, out):
    """R(z) states (planning part) into out (R, 6); rows beyond the count are NaN."""
    out[:] = np.nan
    if not force_map(pk, z, comb, face, ws, A, b):
        return
    cnt = reach_inputs(comb, pk[P_MU] * mg[PM_MUF], A, b, center, bounds, coef, us)
    zn = np.empty(STATE_DIM)
    for r in range(cnt):
        if step(pk, z, us[r], comb, face, dt, n_sub, mg, ws, zn, False):
            for i in range(out.shape[1]):
                out[r, i] = zn[i]


R_MAX = 15


# ------------------------------------------------------------------ the propagator protocol

def make_scratch():
    """Scratch of one planner run: (ws, A, b, us, p, rows, tgt, ub)."""
    return (np.empty(K.WS_SIZE), np.zeros((FORCES_SIZE, INPUT_DIM)), np.zeros(FORCES_SIZE),
            np.zeros((R_MAX, INPUT_DIM)), np.empty(FORCES_SIZE), np.empty(FORCES_SIZE, np.int64),
            np.empty(FORCES_SIZE), np.empty(INPUT_DIM))


@cached_njit(inline="always")
def prepare(params, scratch, z):
    """The force map F(u) = A u + b at the node (False: singular, every input fails)."""
    pk, mg, box, ints, reals = params
    ws, A, b, us, p, rows, tgt, ub = scratch
    return force_map(pk, z, ints[MI_COMB], ints[MI_FACE], ws, A, b)


@cached_njit(inline="always")
def sample(params, scratch, z, rng, u, extra):
    """One input at the prepared node (docstring of the module); False when degenerate."""
    pk, mg, box, ints, reals = params
    ws, A, b, us, p, rows, tgt, ub = scratch
    return sample_input(pk, z, ints[MI_COMB], ints[MI_FACE], mg, A, b, box[BOX_CENTER], box[BOX_BOUNDS],
                        reals[MR_COEF], rng, p, rows, tgt, ub, u)


@cached_njit(inline="always")
def step_checked(params, scratch, z, u, out):
    """RK4 step with the consistency test and margins at the start and every substep."""
    pk, mg, box, ints, reals = params
    ws, A, b, us, p, rows, tgt, ub = scratch
    return step(pk, z, u, ints[MI_COMB], ints[MI_FACE], reals[MR_DT], ints[MI_NSUB], mg, ws, out, True)


@cached_njit
def reach(params, scratch, z, rows_out):
    """R(z) in planning coordinates (rows beyond the count NaN)."""
    pk, mg, box, ints, reals = params
    ws, A, b, us, p, rows, tgt, ub = scratch
    _reach(pk, z, ints[MI_COMB], ints[MI_FACE], reals[MR_DT], ints[MI_NSUB], mg, ws, box[BOX_CENTER],
           box[BOX_BOUNDS], reals[MR_COEF], A, b, us, rows_out)


@cached_njit
def forces(params, scratch, z, u, extra, out):
    """The model's contact forces (f_A, N_A, f_B, N_B) at the step's start (z, u)."""
    pk, mg, box, ints, reals = params
    ws, A, b, us, p, rows, tgt, ub = scratch
    K.common_into(pk, z, u, ints[MI_FACE], ws)
    K.solve(ints[MI_COMB], ws)
    for k in range(FORCES_SIZE):
        out[k] = ws[WS_SOL + SOL_FORCES + k]
