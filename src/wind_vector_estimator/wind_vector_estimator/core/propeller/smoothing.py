"""Measured coefficient curves C(J): monotone least-squares smoothing, and the measured
points made strictly decreasing.

A measured curve (a wind-tunnel sweep) scatters by a few 1e-5 in C_Q; cutting its
invertible branch at the first point that does not decrease throws away most of it
(a 2e-5 bump, one printed digit of the UIUC C_P, cut the 9x9E branch in half). Two
tools, with two jobs:

* :func:`strictly_decreasing` moves the points by the least amount (least squares)
  that makes them fall from each point to the next; where they already do they are
  unchanged. A cubic through these points is the map's value: it reproduces the
  measurement (a 1e-5 change of C_Q moves alpha by about 0.1 deg at the knee).
* :func:`fit_curve` is a smooth fit of the same points. It decides where the curve is
  flat (SATURATED, from its slope and the slope's uncertainty, not from one noisy
  point) and estimates the measurement scatter (the C_Q model's standard deviation).

The fit's slope is a non-positive linear spline on uniform nodes g_0 < ... < g_m
(spacing about :data:`SPACING` in J)::

    dC/dJ = - sum_k s_k phi_k(J),   s_k >= 0        (phi_k: hat function at g_k)
    C(J)  = c0 - sum_k s_k Phi_k(J)                 (Phi_k: integral of phi_k from g_0)

C is then non-increasing by construction, a piecewise quadratic with a continuous
slope, reproduced exactly by a cubic Hermite through the node values and node slopes.
The fit minimises

    sum_i w_i (C_i - C(J_i))^2 + lambda sum_k (s_{k-1} - 2 s_k + s_{k+1})^2

over c0 (free) and s >= 0 (bounded-variable least squares), with one lambda per table
chosen by restricted maximum likelihood over all its curves (they share one rig, one
noise level and one smoothness; per-curve criteria interpolate a sharp knee).

* Where the data rise or stay flat (the top below the knee, a windmilling tail) the
  bound is active and the fit is exactly flat there: not invertible. The branch is
  where the fit strictly decreases (inside it s_k >= :data:`MIN_SLOPE`).
* The scatter sigma is the residual standard deviation of the sweep points on the
  branch, with the fit's effective degrees of freedom; the covariance of the
  coefficients (sandwich form, active bounds fixed) gives the standard deviation of
  the slope anywhere, which decides SATURATED together with the slope itself.
* The knee (where the shallow part meets the steep one) is the breakpoint of the best
  continuous two-slope fit, for diagnostics.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Version of the fit: bump it when the fit's numbers may change (it keys the stored
#: fits of :mod:`fit_cache`, together with this file's bytes and the constants below).
FIT_VERSION = 1
#: Node spacing of the slope spline [-]: the penalty smooths, the spacing only bounds
#: how sharp a knee can be.
SPACING = 0.02
#: Candidate penalties of the REML search.
PENALTIES = np.logspace(-9, 0, 37)
#: Weight of a static test (J = 0) relative to a sweep point: static tests repeat to
#: about 1.4e-4 between neighbouring speeds, 2-5 times the sweep scatter.
STATIC_WEIGHT = 0.25
#: s_k at most this fraction of max(s) counts as zero (exactly flat).
ZERO_SLOPE = 1e-9
#: Least |dC/dJ| at the nodes inside the branch, so that it strictly decreases.
MIN_SLOPE = 1e-6
#: A curve needs this many points to estimate its scatter.
MIN_POINTS = 6
#: Least fall per step in J of a measured curve made strictly decreasing [-] (far below
#: any saturation threshold: a stretch this flat is SATURATED).
ADJUST_SLOPE = 1e-5


def _design(J: np.ndarray, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) with C(J) = A @ coef and dC/dJ(J) = B @ coef, coef = [c0, s_0..s_m]; the
    curve is continued flat outside [g_0, g_m]."""
    J = np.atleast_1d(np.asarray(J, dtype=float))
    m = len(nodes)
    h = np.diff(nodes)
    i = np.clip(np.searchsorted(nodes, J, side="right") - 1, 0, m - 2)
    u = np.clip(J - nodes[i], 0.0, h[i])
    # Phi_k at the start of segment i: full segments l < i give h_l / 2 to s_l and s_{l+1}.
    seg = np.zeros((m - 1, m))
    seg[np.arange(m - 1), np.arange(m - 1)] = h / 2.0
    seg[np.arange(m - 1), np.arange(1, m)] = h / 2.0
    before = np.vstack((np.zeros(m), np.cumsum(seg, axis=0)))
    rows = np.arange(len(J))
    A = np.zeros((len(J), m + 1))
    A[:, 0] = 1.0
    A[:, 1:] = -before[i]
    A[rows, 1 + i] -= u - u * u / (2.0 * h[i])
    A[rows, 2 + i] -= u * u / (2.0 * h[i])
    B = np.zeros((len(J), m + 1))
    inside = (J >= nodes[0]) & (J <= nodes[-1])
    B[rows, 1 + i] = np.where(inside, -(1.0 - u / h[i]), 0.0)
    B[rows, 2 + i] = np.where(inside, -u / h[i], 0.0)
    return A, B


def _roughness(m: int) -> np.ndarray:
    """R with |R coef|^2 the sum of squared second differences of s (c0 not penalised)."""
    return np.hstack((np.zeros((m - 2, 1)), np.diff(np.eye(m), n=2, axis=0)))


def _solve(A, y, w, R, penalty, floor=None) -> np.ndarray:
    sw = np.sqrt(w)
    M = np.vstack((A * sw[:, None], np.sqrt(penalty) * R))
    rhs = np.concatenate((y * sw, np.zeros(len(R))))
    scale = np.maximum(np.abs(M).max(axis=0), 1e-300)
    low = np.zeros(A.shape[1]) if floor is None else np.concatenate(([0.0], floor))
    low[0] = -np.inf
    from scipy.optimize import lsq_linear  # here: scipy.optimize's import costs 0.15 s

    res = lsq_linear(M / scale, rhs, bounds=(low * scale, np.inf), method="bvls", tol=1e-15,
                     max_iter=5000)
    return np.maximum(res.x / scale, low)


@dataclass(frozen=True)
class CurveFit:
    """A smoothed curve: Hermite knots (``nodes``, ``values``, ``slopes``), the branch
    where it strictly decreases, its scatter and the covariance of its node slopes."""

    nodes: np.ndarray
    values: np.ndarray            # C at the nodes (non-increasing)
    slopes: np.ndarray            # dC/dJ at the nodes (<= 0)
    slope_variance: np.ndarray    # Var of the node slopes
    slope_covariance: np.ndarray  # Cov of neighbouring node slopes (length m - 1)
    branch: tuple[float, float]
    scatter: float                # residual standard deviation [-]
    dof: float                    # its degrees of freedom
    knee: float
    penalty: float


def _setup(J, C, w, spacing):
    J, C = np.asarray(J, dtype=float), np.asarray(C, dtype=float)
    w = np.ones_like(J) if w is None else np.asarray(w, dtype=float)
    order = np.argsort(J, kind="stable")
    J, C, w = J[order], C[order], w[order]
    m = max(int(np.ceil((J[-1] - J[0]) / spacing)), 2) + 1
    nodes = np.linspace(J[0], J[-1], m)
    return J, C, w, nodes, _design(J, nodes)[0], _roughness(m)


def choose_penalty(curves, spacing: float = SPACING) -> float:
    """One penalty for the curves [(J, C, w)] of a table, by restricted maximum
    likelihood of the unconstrained penalised fit with one shared sigma:
    (n - p0) log(RSS + lambda b'Pb) + log det(A'WA + lambda P) - rank(P) log lambda."""
    parts = []
    for J, C, w in curves:
        J, C, w, _, A, R = _setup(J, C, w, spacing)
        P = R.T @ R
        rank = int(np.sum(np.linalg.eigvalsh(P) > 1e-10 * np.abs(P).max()))
        parts.append((A, C, w, P, A.T @ (A * w[:, None]), A.T @ (w * C), rank,
                      len(J) - (len(P) - rank)))
    best = (np.inf, PENALTIES[0])
    for penalty in PENALTIES:
        rss = logdet = 0.0
        for A, C, w, P, G, b, rank, _ in parts:
            M = G + penalty * P
            beta = np.linalg.solve(M, b)
            r = C - A @ beta
            rss += np.sum(w * r * r) + penalty * beta @ P @ beta
            logdet += np.linalg.slogdet(M)[1] - rank * np.log(penalty)
        value = sum(p[-1] for p in parts) * np.log(max(rss, 1e-300)) + logdet
        if value < best[0]:
            best = (value, penalty)
    return float(best[1])


def find_knee(J, C, min_points: int = 3) -> float:
    """Breakpoint k of the best continuous two-slope least-squares fit
    C ~ a + b1 min(J - k, 0) + b2 max(J - k, 0), k among the measured J."""
    J, C = np.asarray(J, dtype=float), np.asarray(C, dtype=float)
    best = (np.inf, float(np.median(J)))
    for k in J[min_points:len(J) - min_points]:
        X = np.column_stack((np.ones_like(J), np.minimum(J - k, 0.0), np.maximum(J - k, 0.0)))
        rss = float(np.sum((C - X @ np.linalg.lstsq(X, C, rcond=None)[0]) ** 2))
        if rss < best[0]:
            best = (rss, float(k))
    return best[1]


def fit_curve(J, C, w=None, penalty: float | None = None,
              spacing: float = SPACING) -> CurveFit:
    """Monotone (non-increasing) least-squares smoothing of one curve.

    Parameters
    ----------
    J, C : array
        Measured advance ratios and coefficients, any order (J = 0: a static test).
    w : array, optional
        Relative weights (Var C_i = sigma^2 / w_i); default 1.
    penalty : float, optional
        lambda (:func:`choose_penalty` over the table; default: this curve alone).

    Raises
    ------
    ValueError
        Fewer than :data:`MIN_POINTS` points, or a curve that never decreases.
    """
    if len(np.atleast_1d(J)) < MIN_POINTS:
        raise ValueError(f"{len(np.atleast_1d(J))} points: smoothing needs {MIN_POINTS} or "
                         "more to estimate the scatter")
    if penalty is None:
        penalty = choose_penalty([(J, C, w)], spacing)
    J, C, w, nodes, A, R = _setup(J, C, w, spacing)
    m = len(nodes)
    coef = _solve(A, C, w, R, penalty)
    s = coef[1:]
    pos = np.flatnonzero(s > ZERO_SLOPE * max(s.max(), 0.0))
    if s.max() <= 0.0 or len(pos) == 0:
        raise ValueError("the curve never decreases: no invertible branch")
    first, last = pos[0], pos[-1]
    branch = (float(nodes[max(first - 1, 0)]), float(nodes[min(last + 1, m - 1)]))
    floor = np.zeros(m)
    floor[first:last + 1] = MIN_SLOPE
    if np.any(s[first:last + 1] < MIN_SLOPE):  # no flat stretch inside the branch
        coef = _solve(A, C, w, R, penalty, floor)
    s = coef[1:]
    # Covariance of the free coefficients (the ones at a bound are fixed), sandwich form.
    free = np.concatenate(([True], s > floor + ZERO_SLOPE * s.max()))
    Af = A[:, free]
    G = Af.T @ (Af * w[:, None])
    P = (R.T @ R)[np.ix_(free, free)]
    Minv = np.linalg.pinv(G + penalty * P)
    hat = np.einsum("ij,jk,ik->i", Af, Minv, Af * w[:, None])
    r = C - A @ coef
    on = (J > 0.0) & (J >= branch[0]) & (J <= branch[1])  # sweep points on the branch
    dof = max(float(on.sum() - hat[on].sum()), 1.0)
    scatter = float(np.sqrt(np.sum(w[on] * r[on] ** 2) / dof))
    cov = np.zeros((m + 1, m + 1))
    cov[np.ix_(free, free)] = scatter ** 2 * (Minv @ G @ Minv)
    slope_cov = cov[1:, 1:]
    values = _design(nodes, nodes)[0] @ coef
    return CurveFit(nodes, values, -s, np.diag(slope_cov).copy(),
                    np.diag(slope_cov, 1).copy(), branch, scatter, dof,
                    find_knee(J[J > 0.0], C[J > 0.0]) if np.sum(J > 0.0) >= 7 else branch[0],
                    float(penalty))


def merge_close(J, C, w, distance: float = 0.01):
    """Points closer than ``distance`` in J to the first of their cluster merged into
    their weighted mean (two sweeps of one speed often measure nearly the same J)."""
    order = np.argsort(J, kind="stable")
    J, C, w = (np.asarray(a, dtype=float)[order] for a in (J, C, w))
    out, start = [], 0
    for k in range(1, len(J) + 1):
        if k == len(J) or J[k] - J[start] >= distance:
            sl = slice(start, k)
            total = w[sl].sum()
            out.append((float(np.dot(w[sl], J[sl]) / total),
                        float(np.dot(w[sl], C[sl]) / total), float(total)))
            start = k
    return tuple(np.array(col) for col in zip(*out, strict=True))


def strictly_decreasing(J, C, w, min_slope: float = ADJUST_SLOPE) -> np.ndarray:
    """The values y nearest to C (least squares, weights w) that fall from each point to
    the next by at least ``min_slope`` times the step in J: equal to C wherever C already
    does. The isotonic (non-increasing) regression of C + min_slope J by pooling adjacent
    violators, minus min_slope J."""
    J, w = np.asarray(J, dtype=float), np.asarray(w, dtype=float)
    z = np.asarray(C, dtype=float) + min_slope * J
    blocks: list[list[float]] = []  # [weighted mean, weight, count]
    for zi, wi in zip(z.tolist(), w.tolist(), strict=True):
        blocks.append([zi, wi, 1])
        while len(blocks) > 1 and blocks[-2][0] < blocks[-1][0]:  # violates non-increasing
            m2, w2, n2 = blocks.pop()
            m1, w1, n1 = blocks.pop()
            blocks.append([(m1 * w1 + m2 * w2) / (w1 + w2), w1 + w2, n1 + n2])
    y = np.concatenate([np.full(n, m) for m, _, n in blocks])
    return y - min_slope * J


def group_speeds(rpm, tolerance: float = 0.05) -> list[list[int]]:
    """Indices of the rows per curve: sweeps whose speeds lie within ``tolerance``
    (relative) of a group's mean speed are one curve (UIUC runs each sweep in two parts
    at nearly the same speed)."""
    rpm = np.asarray(rpm, dtype=float)
    groups: list[list[float]] = []
    for r in np.unique(rpm):
        for g in groups:
            if abs(r - np.mean(g)) <= tolerance * r:
                g.append(r)
                break
        else:
            groups.append([r])
    return [np.flatnonzero(np.isin(rpm, g)).tolist() for g in groups]
