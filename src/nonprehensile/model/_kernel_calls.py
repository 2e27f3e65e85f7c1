"""The Python side of a call into the compiled kernels (:mod:`nonprehensile.model._kernels`):
the kernels loaded on first use, the parameters packed as the float array the kernels take,
and the float vectors they read.

The lowest layer above the kernels: :mod:`.geometry` (the role corners' kinematics) and
:mod:`.dynamics` (the contact solve) both call the kernels through it, and neither imports the
other for it.
"""

from __future__ import annotations

import numpy as np

#: the zero input, for a kernel call at a state alone
_ZERO3 = np.zeros(3)


def _kernels():
    # imported on first use: importing the model does not load Numba
    from . import _kernels as K
    return K


def _kernel_pk(params):
    """The packed parameters as the float array the kernels take (``P_*`` layout), one per
    ``Params`` (cached on it).  A private writable copy of ``packed_array``: Numba's
    dispatcher types a read-only array on a slow path (measured: the simulator ran ~40 %
    slower on tip-over with the read-only array); no kernel writes it."""
    return params.derived("kernel-packed", lambda p: np.array(p.packed, dtype=float))


def _pk(params):
    """:func:`_kernel_pk` of a ``Params``, or a packed tuple as an array."""
    if hasattr(params, "derived"):
        return _kernel_pk(params)
    return np.asarray(params, dtype=float)


def _as_list(x):
    return x.tolist() if isinstance(x, np.ndarray) else list(x)


def _vec(x):
    return x if type(x) is np.ndarray and x.dtype == np.float64 else np.asarray(x, dtype=float)

