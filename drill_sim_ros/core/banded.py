"""Symmetric banded linear algebra for the step loop (numba-compiled).

The factorisation itself is LAPACK's ``dpbtrf`` (done rarely); the solves and matrix–vector
products run every iteration and are compiled so they cost no Python overhead. Storage is
LAPACK's upper band form ``ab[kd + i - j, j] = A[i, j]`` for ``i <= j``; the compiled kernels
take its transpose ``abt = ab.T`` (C-contiguous, shape (n, kd+1)) so that the inner loops over
a column's band walk memory contiguously (measured 4–5× faster than the LAPACK layout).
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray
from scipy.linalg import lapack

from .errors import SolverDivergedError

FAST = {"nsz", "arcp", "contract", "afn", "reassoc"}
"""numba fastmath flags without nnan/ninf: the kernels must still see (and report) NaN and inf."""

__all__ = ["KD", "band_cholesky", "band_cholesky_solve", "band_matvec2", "band_symv"]

FloatArray = NDArray[np.float64]


def band_cholesky(ab: FloatArray, time_s: float = 0.0) -> FloatArray:
    """Cholesky factor U (A = Uᵀ U) of a symmetric positive definite banded matrix.

    Args:
        ab: upper band storage (kd+1, n).
        time_s: simulation time for the error message (s).

    Returns:
        The factor, transposed for the kernels: shape (n, kd+1), C-contiguous.

    Raises:
        SolverDivergedError: if the matrix is not positive definite.
    """
    factor, info = lapack.dpbtrf(ab, lower=0)
    if info != 0:
        raise SolverDivergedError(
            time_s=time_s, what=f"iteration matrix not positive definite (dpbtrf info {info})"
        )
    if factor.shape[0] != KD + 1:
        msg = f"the compiled kernels need half-bandwidth {KD}, got {factor.shape[0] - 1}"
        raise ValueError(msg)
    return np.ascontiguousarray(factor.T)


KD = 11
"""Half-bandwidth the compiled kernels are specialised for (6 DOF per node, 2-node elements).

A compile-time trip count lets LLVM unroll and vectorise the inner loops; with the reciprocal
of the diagonal precomputed, a solve costs ~20 µs for the default case (n = 1722) against
~40 µs for the generic loop or LAPACK's dpbtrs on this machine.
"""


@numba.njit(cache=True, fastmath=FAST, error_model="numpy")
def band_cholesky_solve(
    u: FloatArray, inv_diag: FloatArray, b: FloatArray, x: FloatArray
) -> None:  # pragma: no cover
    """Solve Uᵀ U x = b with the banded Cholesky factor ``u``; writes ``x``.

    Args:
        u: transposed factor from :func:`band_cholesky` (n, KD+1).
        inv_diag: 1 / diagonal of the factor (n,).
        b: right-hand side (n,).
        x: output (n,), may alias ``b``.
    """
    n = u.shape[0]
    for j in range(min(KD, n)):
        s = b[j]
        for i in range(j):
            s -= u[j, KD + i - j] * x[i]
        x[j] = s * inv_diag[j]
    for j in range(KD, n):
        s = 0.0
        for k in range(KD):
            s += u[j, k] * x[j - KD + k]
        x[j] = (b[j] - s) * inv_diag[j]
    # Backward pass column-oriented (x_j known → remove it from the rows above) so that it
    # also reads the transposed factor contiguously.
    for j in range(n - 1, KD - 1, -1):
        xj = x[j] * inv_diag[j]
        x[j] = xj
        for k in range(KD):
            x[j - KD + k] -= u[j, k] * xj
    for j in range(min(KD, n) - 1, -1, -1):
        xj = x[j] * inv_diag[j]
        x[j] = xj
        for i in range(j):
            x[i] -= u[j, KD + i - j] * xj


@numba.njit(cache=True, fastmath=FAST, error_model="numpy")
def band_symv(a: FloatArray, x: FloatArray, y: FloatArray) -> None:  # pragma: no cover
    """y = A x for a symmetric matrix in transposed upper band storage (n, KD+1).

    Args:
        a: the matrix.
        x: the vector (n,).
        y: output (n,).
    """
    n = a.shape[0]
    for j in range(n):
        y[j] = a[j, KD] * x[j]
    for j in range(min(KD, n)):
        acc = 0.0
        xj = x[j]
        for i in range(j):
            y[i] += a[j, KD + i - j] * xj
            acc += a[j, KD + i - j] * x[i]
        y[j] += acc
    for j in range(KD, n):
        acc = 0.0
        xj = x[j]
        for k in range(KD):
            y[j - KD + k] += a[j, k] * xj
            acc += a[j, k] * x[j - KD + k]
        y[j] += acc


@numba.njit(cache=True, fastmath=FAST, error_model="numpy")
def band_matvec2(
    a: FloatArray, xa: FloatArray, b: FloatArray, xb: FloatArray, y: FloatArray
) -> None:  # pragma: no cover
    """y = A xa + B xb for two symmetric banded matrices of the same shape.

    Args:
        a: first matrix, transposed upper band storage (n, kd+1).
        xa: vector multiplied by ``a``.
        b: second matrix, transposed upper band storage (n, kd+1).
        xb: vector multiplied by ``b``.
        y: output (n,).
    """
    kd = a.shape[1] - 1
    n = a.shape[0]
    for j in range(n):
        y[j] = a[j, kd] * xa[j] + b[j, kd] * xb[j]
    for j in range(n):
        i0 = j - kd if j > kd else 0
        acc = 0.0
        xaj = xa[j]
        xbj = xb[j]
        for i in range(i0, j):
            aij = a[j, kd + i - j]
            bij = b[j, kd + i - j]
            y[i] += aij * xaj + bij * xbj
            acc += aij * xa[i] + bij * xb[i]
        y[j] += acc
