"""First-order linear recursions over samples, y[k] = a y[k-1] + x[k], in blocks.

The batch paths of the observer and the fusions run their recursions over whole logs.
A run of constant coefficient a is evaluated in blocks of :data:`BLOCK` samples: within
a block from its zero start as one matrix product with the lower-triangular Toeplitz
matrix T[i, j] = a^(i - j), then each block's start from the block before, which is the
same recursion over the blocks' ends with coefficient a^BLOCK (run the same way, until
few blocks are left)::

    y[bL + i] = sum_{j <= i} a^(i-j) x[bL + j] + a^(i+1) y[bL - 1]

Each result is a sum of at most BLOCK products more than the sample-by-sample loop
adds, so the two agree to rounding (relative differences of order 1e-15 for the
decaying recursions here, |a| <= 1); a run of at most BLOCK samples is the plain loop,
the per-sample path's operations exactly. Pure numpy (no scipy.signal, whose import
alone costs wind_replay a third of a second).
"""

from __future__ import annotations

import numpy as np

#: Samples per block.
BLOCK = 16
_POWERS = np.arange(BLOCK)


def recursion(a: float, x: np.ndarray, start) -> np.ndarray:
    """y (shape of ``x``) of y[k] = a y[k-1] + x[k] along axis 0, y[-1] = ``start``
    (a float for x (n,), an array (F,) for x (n, F): F recursions of one coefficient)."""
    x = np.asarray(x, dtype=float)
    n = len(x)
    y0 = np.asarray(start, dtype=float).reshape(-1 if x.ndim > 1 else 1)
    if n <= BLOCK:  # the plain loop
        out = np.empty(x.shape)
        y = y0 if x.ndim > 1 else float(y0[0])
        for k in range(n):
            y = a * y + x[k]
            out[k] = y
        return out
    rows = np.ascontiguousarray(x.T) if x.ndim > 1 else x[None]          # (F, n)
    y = _blocked(float(a), rows, y0)
    return y.T if x.ndim > 1 else y[0]


def _blocked(a: float, x: np.ndarray, y0: np.ndarray) -> np.ndarray:
    """:func:`recursion` of rows: x (F, n), y0 (F,)."""
    f, n = x.shape
    if n <= BLOCK:
        out = np.empty((f, n))
        y = y0
        for k in range(n):
            y = a * y + x[:, k]
            out[:, k] = y
        return out
    blocks = -(-n // BLOCK)
    if blocks * BLOCK != n:
        x = np.concatenate((x, np.zeros((f, blocks * BLOCK - n))), axis=1)
    lags = _POWERS[:, None] - _POWERS[None, :]
    T = np.where(lags >= 0, a ** np.maximum(lags, 0).astype(float), 0.0)
    # every block's response from a zero start: (F * blocks, BLOCK) @ T'
    local = (x.reshape(f * blocks, BLOCK) @ T.T).reshape(f, blocks, BLOCK)
    ends = _blocked(a ** BLOCK, np.ascontiguousarray(local[:, :, -1]), y0)   # (F, blocks)
    before = np.concatenate((y0[:, None], ends[:, :-1]), axis=1)
    local += before[:, :, None] * a ** (_POWERS + 1.0)                 # + a^(i+1) y_before
    return local.reshape(f, blocks * BLOCK)[:, :n]
