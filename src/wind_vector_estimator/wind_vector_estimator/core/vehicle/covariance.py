"""Capping a covariance at the unobserved variance, keeping it positive semi-definite."""

from __future__ import annotations

import numpy as np

from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE


def capped(cov: np.ndarray, cap: float = UNOBSERVED_VARIANCE) -> np.ndarray:
    """``cov`` (..., k, k) scaled as D C D, D = diag(min(1, sqrt(cap / C_ii))): every
    variance at most ``cap``, correlations kept, still positive semi-definite."""
    diag = np.diagonal(cov, axis1=-2, axis2=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.where(diag > cap, np.sqrt(cap / diag), 1.0)
    out = cov * d[..., :, None] * d[..., None, :]
    idx = np.arange(cov.shape[-1])
    out[..., idx, idx] = np.where(diag > cap, cap, diag)
    return out
