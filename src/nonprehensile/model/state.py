"""The 12-D state ``z`` and the 3-D input ``u``: named slots (from :mod:`.layout`), assembly
and the one check of a state or input handed in by a caller.

``z = (x_o, y_o, th_o, xd_o, yd_o, thd_o, x_m, y_m, th_m, xd_m, yd_m, thd_m)``: object pose
and velocity relative to the palm frame M, then palm pose and velocity in the world W.
``u = (xdd_m, ydd_m, thdd_m)`` is the palm acceleration in W.  Logic should use these
names, never bare indices.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "X_O", "Y_O", "TH_O", "XD_O", "YD_O", "THD_O",
    "X_M", "Y_M", "TH_M", "XD_M", "YD_M", "THD_M",
    "Q_O", "QD_O", "Q_M", "QD_M", "STATE_DIM", "INPUT_DIM", "CONTROL_STATE_DIM",
    "UX", "UY", "UTH", "STATE_NAMES", "INPUT_NAMES",
    "make_state", "split_state", "flat_rest_state", "as_state", "as_input",
]

# The names are declared once, in the layout module; re-exported here for the model's API.
from nonprehensile.model.layout import (  # noqa: E402
    CONTROL_STATE_DIM, INPUT_DIM, INPUT_NAMES, Q_M, Q_O, QD_M, QD_O, STATE_DIM, STATE_NAMES, TH_M, TH_O,
    THD_M, THD_O, UTH, UX, UY, X_M, X_O, XD_M, XD_O, Y_M, Y_O, YD_M, YD_O,
)


def make_state(q_o=(0.0, 0.0, 0.0), qd_o=(0.0, 0.0, 0.0),
               q_m=(0.0, 0.0, 0.0), qd_m=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Assemble ``z`` from its four named 3-vectors.

    Examples
    --------
    >>> z = make_state(q_o=(0.01, 0.0325, 0.0))
    >>> float(z[Y_O])
    0.0325
    """
    z = np.empty(STATE_DIM)
    z[Q_O] = q_o
    z[QD_O] = qd_o
    z[Q_M] = q_m
    z[QD_M] = qd_m
    return z


def split_state(z) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Inverse of :func:`make_state`: ``(q_o, qd_o, q_m, qd_m)``."""
    z = np.asarray(z, dtype=float)
    return z[Q_O], z[QD_O], z[Q_M], z[QD_M]


def flat_rest_state(params, x_o: float = 0.0, q_m=(0.0, 0.0, 0.0),
                    qd_m=(0.0, 0.0, 0.0), qd_o=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Object lying flat on face 0 (theta_o at its rest angle, 0) on the palm surface at ``x_o``.

    ``y_o = w_m`` plus the shape's rest height on face 0 puts both of its corners on the contact
    surface.

    Examples
    --------
    >>> from nonprehensile.model.params import Params
    >>> z = flat_rest_state(Params(), x_o=0.02)
    >>> round(float(z[Y_O]), 4)
    0.0325
    """
    shape = params.shape
    return make_state((x_o, params.w_m + shape.rest_height(0), shape.rest_angle(0)), qd_o, q_m, qd_m)


def as_state(z, name: str = "z") -> np.ndarray:
    """``z`` as a finite float array of shape (12,); a one-line ``ValueError`` naming ``name``.

    The one check of a state handed in by a caller (public functions call it first).

    Examples
    --------
    >>> as_state([0.0] * 12).shape
    (12,)
    >>> try:
    ...     as_state([0.0] * 5)
    ... except ValueError as exc:
    ...     print(exc)
    z: expected 12 values (x_o ... thd_m), got shape (5,)
    """
    return _finite_vector(z, STATE_DIM, name, "x_o ... thd_m")


def as_input(u, name: str = "u") -> np.ndarray:
    """``u`` as a finite float array of shape (3,) (palm acceleration in W), or ``ValueError``.

    Examples
    --------
    >>> try:
    ...     as_input((float("nan"), 0.0, 0.0))
    ... except ValueError as exc:
    ...     print(exc)
    u: must be finite (xdd_m is nan)
    """
    return _finite_vector(u, INPUT_DIM, name, "xdd_m, ydd_m, thdd_m", INPUT_NAMES)


def _finite_vector(v, size: int, name: str, what: str, names: tuple[str, ...] = STATE_NAMES) -> np.ndarray:
    if isinstance(v, (str, bytes)):
        raise ValueError(f"{name}: expected {size} numbers, got a string")
    try:
        arr = np.asarray(v, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected {size} numbers ({what})") from None
    if arr.shape != (size,):
        raise ValueError(f"{name}: expected {size} values ({what}), got shape {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise ValueError(f"{name}: must be finite ({names[bad[0]]} is {arr[bad[0]]})")
    return arr
