"""Reference corner kinematics (tests only): complex numbers and a search over the corners.

The product's role corners and their kinematics come from the compiled kernels
(``_kernels.role_corners`` and ``common_into``, wrapped by :mod:`nonprehensile.model.geometry`).
This second formulation shares no code with them: the role corners are *found* (of the
four body corners, the two lowest once the block is turned by ``face * pi/2``, A the left
one) instead of read from a table, and the kinematics are written with complex numbers,
``s = q + e^{i θ} c`` and ``ṡ = q̇ + i θ̇ e^{i θ} c`` (palm frame M).
"""

from __future__ import annotations

import cmath
import math

import numpy as np

from nonprehensile.model.layout import TH_O, THD_O, X_O, XD_O, Y_O, YD_O

__all__ = ["role_corners", "corner_kinematics"]


def role_corners(l_o, w_o, theta_o, face=None) -> np.ndarray:
    """Body coordinates of the corners playing roles A (row 0) and B (row 1)."""
    k = round(theta_o / (math.pi / 2)) if face is None else int(face)
    turn = cmath.exp(1j * k * math.pi / 2)
    corners = [complex(-l_o, -w_o), complex(l_o, -w_o), complex(l_o, w_o), complex(-l_o, w_o)]
    # the two lowest after the turn (ties broken by rounding away the turn's float error),
    # ordered left to right
    lowest = sorted(corners, key=lambda c: round((turn * c).imag, 12))[:2]
    a, b = sorted(lowest, key=lambda c: (turn * c).real)
    return np.array([[a.real, a.imag], [b.real, b.imag]])


def corner_kinematics(params, z, face=None) -> dict:
    """Offsets from the COM (M axes), positions in M, velocities relative to M and gaps
    above the surface ``y_M = w_m`` of the role corners (rows A, B)."""
    x, y, th, xd, yd, thd = (float(z[i]) for i in (X_O, Y_O, TH_O, XD_O, YD_O, THD_O))
    offsets, positions, velocities, gaps = [], [], [], []
    for cx, cy in role_corners(params.l_o, params.w_o, th, face):
        rho = cmath.exp(1j * th) * complex(cx, cy)
        s = complex(x, y) + rho
        v = complex(xd, yd) + 1j * thd * rho
        offsets.append((rho.real, rho.imag))
        positions.append((s.real, s.imag))
        velocities.append((v.real, v.imag))
        gaps.append(s.imag - params.w_m)
    return {"offsets": np.array(offsets), "positions": np.array(positions),
            "velocities": np.array(velocities), "gaps": np.array(gaps)}
