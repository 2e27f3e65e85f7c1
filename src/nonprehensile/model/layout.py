"""The model's array layouts, declared once with names (the planners' live with their layers:
``planning/search/layout.py`` and ``planning/palm/layout.py``).

Nothing outside these modules indexes a state, an input, a packed parameter vector, a contact
force vector or a scratch array by a bare number: it uses these names (compiled code too:
Numba freezes module-level integers as constants, so a name costs nothing).

State ``z`` (12,): object pose and velocity relative to the palm frame M, then the palm's
pose and velocity in the world W.  Input ``u`` (3,): the palm's acceleration in W.

Examples
--------
>>> STATE_NAMES[Y_O], STATE_NAMES[THD_M], INPUT_NAMES[UTH]
('y_o', 'thd_m', 'thdd_m')
>>> cm_gap(1) == CM_GAP_B, cm_r(0) == CM_RAX, force_n(1) == N_B
(True, True, True)
"""

from __future__ import annotations

__all__ = [
    # state and input
    "X_O", "Y_O", "TH_O", "XD_O", "YD_O", "THD_O", "X_M", "Y_M", "TH_M", "XD_M", "YD_M", "THD_M",
    "Q_O", "QD_O", "Q_M", "QD_M", "OBJECT", "PALM", "STATE_DIM", "INPUT_DIM", "CONTROL_STATE_DIM",
    "UX", "UY", "UTH", "STATE_NAMES", "INPUT_NAMES",
    # packed parameters
    "P_M", "P_MU", "P_G", "P_LM", "P_WM", "P_I", "P_SHAPE", "PACKED_FIELDS",
    # the object's shape (model.shape), packed after the parameters
    "SH_N", "SH_REACH", "SH_FACES", "FC_AX", "FC_AY", "FC_BX", "FC_BY", "FC_HEIGHT", "FC_REST",
    "FC_EXT_CCW", "FC_EXT_CW", "FACE_SIZE",
    # contact forces
    "F_A", "N_A", "F_B", "N_B", "FORCES_SIZE", "force_f", "force_n",
    # quantities common to every combination at (z, u)
    "CM_M", "CM_MU", "CM_I", "CM_Q0X", "CM_Q0Y", "CM_T0", "CM_RAX", "CM_RAY", "CM_RBX", "CM_RBY",
    "CM_THD", "CM_GAP_A", "CM_GAP_B", "CM_VAX", "CM_VAY", "CM_VBX", "CM_VBY", "CM_FTOL", "CM_ATOL",
    "CM_XD", "CM_YD", "CM_SIZE", "cm_r", "cm_gap", "cm_v",
    # solution of one combination
    "SOL_AX", "SOL_AY", "SOL_AT", "SOL_FORCES", "SOL_SIZE",
    # scratch of the compiled kernels
    "WS_CM", "WS_SOL", "WS_GR", "WS_GV", "WS_RR", "WS_RN", "WS_AM", "WS_BV", "WS_LAM", "WS_F4",
    "WS_MV", "WS_MT", "WS_MK", "WS_MC", "WS_SIZE",
    # inequality margins
    "MARGINS_MAX", "MG_N", "MG_CONE", "MG_SLIP", "MG_GAP", "MG_GAP_ACCEL", "MARGIN_KIND_NAMES",
    # compiled guard rows
    "GR_KIND", "GR_CORNER", "GR_SIGN", "GUARD_ROW_SIZE", "G_NORMAL", "G_TOTAL_NORMAL", "G_CONE",
    "G_SLIPV", "G_GAP", "G_PALM_END", "G_FLIP", "G_BOTH", "WITNESS_NAMES",
]

# ---------------------------------------------------------------------- state and input
X_O, Y_O, TH_O, XD_O, YD_O, THD_O = range(6)
X_M, Y_M, TH_M, XD_M, YD_M, THD_M = range(6, 12)
Q_O = slice(0, 3)
QD_O = slice(3, 6)
Q_M = slice(6, 9)
QD_M = slice(9, 12)
OBJECT = slice(0, 6)  # the object's pose and velocity relative to M
PALM = slice(6, 12)  # the palm's pose and velocity in W
STATE_DIM = 12
INPUT_DIM = 3
#: dimension of w = (z, u), the control-state vector
CONTROL_STATE_DIM = STATE_DIM + INPUT_DIM
UX, UY, UTH = range(3)

STATE_NAMES = ("x_o", "y_o", "th_o", "xd_o", "yd_o", "thd_o",
               "x_m", "y_m", "th_m", "xd_m", "yd_m", "thd_m")
INPUT_NAMES = ("xdd_m", "ydd_m", "thdd_m")

# ---------------------------------------------------------------------- packed parameters
#: ``Params.packed_array`` (the float vector the compiled kernels take): the mass, friction,
#: gravity, the palm's semi-length and semi-thickness, the object's inertia (its shape's), then
#: from ``P_SHAPE`` on the object's shape, ``Shape.packed()`` (its length depends on the shape).
PACKED_FIELDS = ("m", "mu", "g", "l_m", "w_m", "I_o")
P_M, P_MU, P_G, P_LM, P_WM, P_I = range(6)
P_SHAPE = 6

# ---------------------------------------------------------------------- the object's shape
#: ``Shape.packed()`` (:mod:`nonprehensile.model.shape`): the number of faces, the largest
#: ``|x| + |y|`` of a corner in B (the lever-arm scale of the tolerances), then from
#: ``SH_FACES`` on ``FACE_SIZE`` floats per face (face ``k mod n``, landing order): corner A's
#: and corner B's coordinates in B, the COM's rest height above the face, the rest angle θ_o,
#: and the exterior angles a one-corner roll turns before the next face lands (counterclockwise
#: about A, clockwise about B).
SH_N, SH_REACH, SH_FACES = 0, 1, 2
FC_AX, FC_AY, FC_BX, FC_BY, FC_HEIGHT, FC_REST, FC_EXT_CCW, FC_EXT_CW = range(8)
FACE_SIZE = 8

# ---------------------------------------------------------------------- contact forces
#: Per-corner forces in M: (tangential, normal) of corner A (index 0), then of corner B.
F_A, N_A, F_B, N_B = range(4)
FORCES_SIZE = 4


def force_f(i: int) -> int:
    """Slot of corner ``i``'s tangential force (0: A, 1: B)."""
    return 2 * i


def force_n(i: int) -> int:
    """Slot of corner ``i``'s normal force."""
    return 2 * i + 1


# ---------------------------------------------------------------------- common quantities
# What every combination needs at (z, u): mass, friction, inertia; the object's acceleration
# with no contact (gravity and fictitious forces, in M); the role corners' offsets from the
# COM (in M), gaps and relative velocities; the tolerances of the consistency tests.
CM_M, CM_MU, CM_I = 0, 1, 2
CM_Q0X, CM_Q0Y, CM_T0 = 3, 4, 5  # free acceleration (x, y, theta) relative to M
CM_RAX, CM_RAY, CM_RBX, CM_RBY = 6, 7, 8, 9  # corner offsets from the COM, in M
CM_THD = 10  # the object's angular velocity relative to M
CM_GAP_A, CM_GAP_B = 11, 12  # corner heights above the palm surface
CM_VAX, CM_VAY, CM_VBX, CM_VBY = 13, 14, 15, 16  # corner velocities relative to M
CM_FTOL, CM_ATOL = 17, 18  # force and acceleration tolerances
CM_XD, CM_YD = 19, 20  # the object's velocity relative to M
CM_SIZE = 21


def cm_r(i: int) -> int:
    """Slot of corner ``i``'s x offset (its y offset follows)."""
    return CM_RAX + 2 * i


def cm_gap(i: int) -> int:
    """Slot of corner ``i``'s gap."""
    return CM_GAP_A + i


def cm_v(i: int) -> int:
    """Slot of corner ``i``'s slip velocity (its normal velocity follows)."""
    return CM_VAX + 2 * i


# ---------------------------------------------------------------------- one combination's solution
SOL_AX, SOL_AY, SOL_AT = 0, 1, 2  # relative acceleration (x, y, theta) in M
SOL_FORCES = 3  # then FORCES_SIZE contact forces, laid out as F_A, N_A, F_B, N_B
SOL_SIZE = SOL_FORCES + FORCES_SIZE

# ---------------------------------------------------------------------- compiled scratch
# One flat float array per kernel call: the common quantities, the solution, and the rows of
# the small linear system (force directions, their moment arms, constraint rows, the matrix,
# right-hand side and multipliers, and the four per-corner forces).
WS_CM = 0  # CM_SIZE slots (24 reserved)
WS_SOL = 24  # SOL_SIZE slots (8 reserved)
WS_GR = 32  # moment arms of the force directions, 2 per unknown (4 unknowns)
WS_GV = 40  # force directions, 2 per unknown
WS_RR = 48  # constraint rows: corner offsets, 2 per row
WS_RN = 56  # constraint rows: directions, 2 per row
WS_AM = 64  # the 4x4 matrix, row-major
WS_BV = 80  # right-hand side, 4
WS_LAM = 84  # multipliers, 4
WS_F4 = 88  # per-corner forces, FORCES_SIZE (8 reserved)
WS_MV = 96  # inequality margins of a solved combination: values, MARGINS_MAX
WS_MT = 100  # ... their tolerances
WS_MK = 104  # ... their kinds (MG_*, as floats)
WS_MC = 108  # ... their corners (0 A, 1 B, -1 both)
WS_SIZE = 112

# ---------------------------------------------------------------------- margin kinds
#: At most this many inequality margins per combination (two per corner, three for FF).
MARGINS_MAX = 4
MG_N, MG_CONE, MG_SLIP, MG_GAP, MG_GAP_ACCEL = range(5)
#: name prefix of each margin kind (``N_A``, ``cone_B``, ``cone`` for FF's total, ...)
MARGIN_KIND_NAMES = ("N", "cone", "slip", "gap", "gap_accel")

# ---------------------------------------------------------------------- guard rows
#: A compiled guard row is ``(kind, corner, sign)``: GR_KIND one of the G_* witnesses,
#: GR_CORNER 0 A, 1 B or -1 both, GR_SIGN the side (+1/-1, or 0 when it has none).
GR_KIND, GR_CORNER, GR_SIGN = range(3)
GUARD_ROW_SIZE = 3
G_NORMAL, G_TOTAL_NORMAL, G_CONE, G_SLIPV, G_GAP, G_PALM_END, G_FLIP, G_BOTH = range(8)
#: witness of each G_* kind, as named in the guard table of :mod:`.guards`
WITNESS_NAMES = ("normal", "total-normal", "cone", "slip-velocity", "gap", "palm-end", "flip",
                 "both-gaps")


# ====================================================================== simulator
# Appended for the forward simulator's compiled segments (model.simulator on
# nonprehensile.hybrid.compiled); the lines above are the model's.

# ---------------------------------------------------------------------- mode int params
#: A mode's int parameters ``p_i`` handed to the compiled integrator: its combination id, its
#: face, then its guard rows (GUARD_ROW_SIZE each, in the mode's guard order) flattened.
PI_COMB, PI_FACE, PI_SPEC = range(3)

__all__ += ["PI_COMB", "PI_FACE", "PI_SPEC"]

# ====================================================================== body state in W
# A rigid body's world state: the grasp's closed-form flow (model.grasp_flow) integrates the
# block in it, and the MuJoCo validation reads MuJoCo's bodies in it.

# ---------------------------------------------------------------------- body state in W
#: A planar body's pose and velocity in W, ``(x, y, theta, xd, yd, thd)``: the MuJoCo
#: block's and palm's world states (MuJoCo's ``qpos`` then ``qvel`` of a body); the palm's
#: slots of ``z`` (``z[PALM]``) are in this order.
BW_X, BW_Y, BW_TH, BW_XD, BW_YD, BW_THD = range(6)
BW_POS = slice(BW_X, BW_Y + 1)  # position (x, y)
BW_POSE = slice(BW_X, BW_TH + 1)  # pose (x, y, theta): a body's qpos
BW_VEL = slice(BW_XD, BW_YD + 1)  # velocity (xd, yd)
BW_TWIST = slice(BW_XD, BW_THD + 1)  # velocity (xd, yd, thd): a body's qvel
BODY_DIM = 6

__all__ += ["BW_X", "BW_Y", "BW_TH", "BW_XD", "BW_YD", "BW_THD", "BW_POS", "BW_POSE", "BW_VEL",
            "BW_TWIST", "BODY_DIM"]

# ====================================================================== rigid-grasp flow
# Appended for the model's closed-form flow of the flat grasp (model.grasp_flow); the lines
# above are others'.

# ---------------------------------------------------------------------- grasp-flow parameters
#: The packed vector of :mod:`nonprehensile.model.grasp_flow`: the block's mass, gravity,
#: friction, the flat face's corners (``GF_AX``, ``GF_BX``: A's and B's x in B, both at height
#: ``-GF_H``, the COM's rest height) and the inertia, then the COM's constant position (c_x, c_y)
#: in M.
#: The planner's grasp vector (``GP_*``) starts with these same slots, in this order.
GF_M, GF_G, GF_MU, GF_AX, GF_BX, GF_H, GF_I, GF_CX, GF_CY = range(9)
GF_SIZE = 9

__all__ += ["GF_M", "GF_G", "GF_MU", "GF_AX", "GF_BX", "GF_H", "GF_I", "GF_CX", "GF_CY", "GF_SIZE"]
