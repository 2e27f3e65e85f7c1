"""Infinite-horizon continuous LQR from the algebraic Riccati equation (SciPy).

Minimises ∫ xᵀQx + uᵀRu dt for ẋ = Ax + Bu: S solves AᵀS + SA − SBR⁻¹BᵀS + Q = 0 and
u = −Kx with K = R⁻¹BᵀS.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

__all__ = ["LQRGains", "lqr"]


@dataclass(frozen=True)
class LQRGains:
    """Gain ``K`` (m, n), Riccati solution ``S`` (n, n) and closed-loop eigenvalues ``E``."""

    K: NDArray[np.float64]
    S: NDArray[np.float64]
    E: NDArray[np.complex128]

    def __post_init__(self) -> None:
        for name in ("K", "S", "E"):
            a = np.array(getattr(self, name))
            a.setflags(write=False)
            object.__setattr__(self, name, a)


def _matrix(name: str, a: ArrayLike, shape: tuple[int, int]) -> NDArray[np.float64]:
    try:
        m = np.asarray(a, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a real matrix") from None
    if m.ndim != 2 or m.shape != shape:
        raise ValueError(f"{name}: expected shape {shape}, got {m.shape}")
    if not np.all(np.isfinite(m)):
        raise ValueError(f"{name}: must be finite (NaN or inf found)")
    return m


def lqr(A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike) -> LQRGains:
    """Continuous LQR gains by :func:`scipy.linalg.solve_continuous_are`.

    ``Q`` must be symmetric positive semidefinite and ``R`` symmetric positive definite.

    Examples
    --------
    A double integrator, unit weights: K = (1, √3).

    >>> g = lqr([[0, 1], [0, 0]], [[0], [1]], np.eye(2), [[1.0]])
    >>> np.round(g.K, 6).tolist()
    [[1.0, 1.732051]]
    """
    A = np.asarray(A, dtype=float) if np.ndim(A) == 2 else _matrix("A", A, (0, 0))
    n = A.shape[0]
    A = _matrix("A", A, (n, n))
    B = np.asarray(B, dtype=float)
    if B.ndim != 2:
        raise ValueError(f"B: expected a matrix with {n} rows")
    B = _matrix("B", B, (n, B.shape[1]))
    m = B.shape[1]
    Q = _matrix("Q", Q, (n, n))
    R = _matrix("R", R, (m, m))
    if not np.allclose(Q, Q.T, rtol=1e-12, atol=0) or np.linalg.eigvalsh(Q).min() < -1e-12 * max(1.0, abs(Q).max()):
        raise ValueError("Q: must be symmetric positive semidefinite")
    if not np.allclose(R, R.T, rtol=1e-12, atol=0) or np.linalg.eigvalsh(R).min() <= 0:
        raise ValueError("R: must be symmetric positive definite")
    try:
        S = scipy.linalg.solve_continuous_are(A, B, Q, R)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise ValueError(f"A: no stabilising Riccati solution for (A, B, Q, R) ({exc})") from None
    K = np.linalg.solve(R, B.T @ S)
    return LQRGains(K, S, np.linalg.eigvals(A - B @ K))
