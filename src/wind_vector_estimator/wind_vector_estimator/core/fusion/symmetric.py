"""Symmetric 3x3 matrices over samples, in components: the batch fusion's algebra.

A stack of n symmetric 3x3 matrices is held as its upper triangle, an (n, 6) array of
the entries (00, 01, 02, 11, 12, 22) (:data:`UPPER`); every operation is a handful of
operations along the samples. Inverses go through the Cholesky factor M = L L'
(positive definite M: the fusion's information matrix R, and 2 Cov q + floor), which
is backward stable as LAPACK's factorisations are (:func:`cholesky`, :func:`solve`,
:func:`inverse`), so that the batch path agrees with
the per-sample one (numpy.linalg) to rounding also for the badly conditioned R of
rotors that observe only a plane::

    l00 = sqrt(m00)   l10 = m01 / l00   l20 = m02 / l00
    l11 = sqrt(m11 - l10^2)   l21 = (m12 - l20 l10) / l11   l22 = sqrt(m22 - l20^2 - l21^2)
    M^-1 = L^-T L^-1
"""

from __future__ import annotations

import numpy as np

#: (row, column) of the six stored entries.
UPPER = (np.array([0, 0, 0, 1, 1, 2]), np.array([0, 1, 2, 1, 2, 2]))
#: Positions of the diagonal entries among the six.
DIAGONAL = [0, 3, 5]
#: The full matrix's entries as positions among the six.
FULL = np.array([[0, 1, 2], [1, 3, 4], [2, 4, 5]])


def full(m6: np.ndarray) -> np.ndarray:
    """(n, 3, 3) of (n, 6)."""
    return m6[:, FULL]


def cholesky(m6: np.ndarray) -> tuple[np.ndarray, ...]:
    """The factor L of positive definite M (n, 6): its entries (l00, l10, l20, l11, l21,
    l22), each (n,)."""
    m00, m01, m02, m11, m12, m22 = m6.T
    l00 = np.sqrt(m00)
    l10, l20 = m01 / l00, m02 / l00
    l11 = np.sqrt(m11 - l10 * l10)
    l21 = (m12 - l20 * l10) / l11
    l22 = np.sqrt(m22 - l20 * l20 - l21 * l21)
    return l00, l10, l20, l11, l21, l22


def solve(factor: tuple[np.ndarray, ...], b: np.ndarray) -> np.ndarray:
    """M^-1 b (n, 3) by the two triangular solves with L = ``factor`` (:func:`cholesky`):
    backward stable, as numpy.linalg.solve is."""
    l00, l10, l20, l11, l21, l22 = factor
    y0 = b[:, 0] / l00
    y1 = (b[:, 1] - l10 * y0) / l11
    y2 = (b[:, 2] - l20 * y0 - l21 * y1) / l22
    x2 = y2 / l22
    x1 = (y1 - l21 * x2) / l11
    x0 = (y0 - l10 * x1 - l20 * x2) / l00
    return np.column_stack((x0, x1, x2))


def inverse(factor: tuple[np.ndarray, ...]) -> np.ndarray:
    """M^-1 (n, 6) = L^-T L^-1 of L = ``factor`` (:func:`cholesky`)."""
    l00, l10, l20, l11, l21, l22 = factor
    # L^-1 = [[a, 0, 0], [b, d, 0], [c, e, f]]
    a, d, f = 1.0 / l00, 1.0 / l11, 1.0 / l22
    b = -l10 * a * d
    e = -l21 * d * f
    c = -(l20 * a + l21 * b) * f
    return np.column_stack((a * a + b * b + c * c, b * d + c * e, c * f,
                            d * d + e * e, e * f, f * f))


def cofactor_inverse(m6: np.ndarray) -> np.ndarray:
    """M^-1 (n, 6) of any invertible symmetric M (n, 6) by its cofactors (adj M / det M);
    less accurate than :func:`inverse` for a badly conditioned M, for tests such as a
    gate's quadratic form."""
    m00, m01, m02, m11, m12, m22 = m6.T
    c00 = m11 * m22 - m12 * m12
    c01 = m02 * m12 - m01 * m22
    c02 = m01 * m12 - m02 * m11
    det = m00 * c00 + m01 * c01 + m02 * c02
    return np.column_stack((c00, c01, c02, m00 * m22 - m02 * m02, m01 * m02 - m00 * m12,
                            m00 * m11 - m01 * m01)) / det[:, None]


def times_vector(m6: np.ndarray, v: np.ndarray) -> np.ndarray:
    """M v (n, 3) of M (n, 6) and v (n, 3)."""
    m00, m01, m02, m11, m12, m22 = m6.T
    x, y, z = v.T
    return np.column_stack((m00 * x + m01 * y + m02 * z, m01 * x + m11 * y + m12 * z,
                            m02 * x + m12 * y + m22 * z))


def quadratic(m6: np.ndarray, g: np.ndarray) -> np.ndarray:
    """g' M g (n,) of M (n, 6) and g (n, 3)."""
    m00, m01, m02, m11, m12, m22 = m6.T
    x, y, z = g.T
    return (m00 * x * x + m11 * y * y + m22 * z * z
            + 2.0 * (m01 * x * y + m02 * x * z + m12 * y * z))


def sandwich(a6: np.ndarray, m6: np.ndarray) -> np.ndarray:
    """A M A (n, 6) of symmetric A and M (n, 6): B = A M, then (B A)_jk for j <= k."""
    a = [np.ascontiguousarray(c) for c in a6.T]
    m = [np.ascontiguousarray(c) for c in m6.T]
    A = [[a[FULL[j, k]] for k in range(3)] for j in range(3)]
    M = [[m[FULL[j, k]] for k in range(3)] for j in range(3)]
    B = [[A[j][0] * M[0][k] + A[j][1] * M[1][k] + A[j][2] * M[2][k] for k in range(3)]
         for j in range(3)]
    return np.column_stack([B[j][0] * A[0][k] + B[j][1] * A[1][k] + B[j][2] * A[2][k]
                            for j, k in zip(*UPPER, strict=True)])
