"""Capping a covariance at the unobserved variance, keeping it positive semi-definite."""

from __future__ import annotations

import numpy as np

from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE


def capped(cov: np.ndarray, cap: float = UNOBSERVED_VARIANCE) -> np.ndarray:
    """``cov`` (..., k, k) scaled as D C D, D = diag(min(1, sqrt(cap / C_ii))): every
    variance at most ``cap``, correlations kept, still positive semi-definite. A new
    array; only the matrices with a variance above ``cap`` are scaled."""
    k = cov.shape[-1]
    flat = np.array(cov, dtype=float).reshape(-1, k, k)
    diag = np.diagonal(flat, axis1=-2, axis2=-1)
    rows = np.flatnonzero((diag > cap).any(axis=-1))
    if len(rows):
        sub, dsub = flat[rows], diag[rows]
        with np.errstate(divide="ignore", invalid="ignore"):
            d = np.where(dsub > cap, np.sqrt(cap / dsub), 1.0)
        sub = sub * d[:, :, None] * d[:, None, :]
        idx = np.arange(k)
        sub[:, idx, idx] = np.where(dsub > cap, cap, dsub)
        flat[rows] = sub
    return flat.reshape(cov.shape)
