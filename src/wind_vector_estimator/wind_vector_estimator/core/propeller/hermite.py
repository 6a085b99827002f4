"""Shape-preserving (monotone) piecewise cubic Hermite interpolation.

The interpolant through (x_k, y_k) is, on segment k with s = x - x_k,

    p(s) = a_k + b_k s + c_k s^2 + d_k s^3

with the Hermite slopes m_k of Fritsch and Butland (weighted harmonic mean of the
neighbouring secants, zero where the data turn), so that it is monotone wherever
the data are and never overshoots. Evaluation has a vectorised path (numpy) and a
scalar path (plain floats, for 1 kHz per-sample callbacks) that perform the same
floating-point operations in the same order and give identical results.
"""

from __future__ import annotations

from bisect import bisect_right

import numpy as np


def _pchip_slopes(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    h = np.diff(x)
    delta = np.diff(y) / h
    m = np.zeros_like(y)
    if len(x) == 2:
        m[:] = delta[0]
        return m
    # Interior knots: weighted harmonic mean where the secants agree in sign, else 0.
    w1 = 2.0 * h[1:] + h[:-1]
    w2 = h[1:] + 2.0 * h[:-1]
    same_sign = delta[:-1] * delta[1:] > 0.0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        harmonic = (w1 + w2) / (w1 / delta[:-1] + w2 / delta[1:])
    m[1:-1] = np.where(same_sign, harmonic, 0.0)
    m[0] = _end_slope(h[0], h[1], delta[0], delta[1])
    m[-1] = _end_slope(h[-1], h[-2], delta[-1], delta[-2])
    return m


def _end_slope(h0: float, h1: float, d0: float, d1: float) -> float:
    """Three-point end slope, limited so the end segment stays shape-preserving."""
    m = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1)
    if np.sign(m) != np.sign(d0):
        return 0.0
    if np.sign(d0) != np.sign(d1) and abs(m) > 3.0 * abs(d0):
        return 3.0 * d0
    return float(m)


class MonotoneCubic:
    """Monotone piecewise cubic through strictly increasing knots ``x``.

    With ``slopes`` given the Hermite slopes are those (e.g. of a monotone smoothing fit,
    whose node values and slopes make an exact, monotone Hermite); else Fritsch-Butland's.
    Outside ``[x[0], x[-1]]`` the end cubics are extended; callers clamp first.
    """

    def __init__(self, x, y, slopes=None):
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if x.ndim != 1 or x.shape != y.shape or len(x) < 2:
            raise ValueError("need two or more knots, x and y of the same length")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
            raise ValueError("knots must be finite")
        if np.any(np.diff(x) <= 0.0):
            raise ValueError("knots must be strictly increasing")
        self.x = x
        self.y = y
        self.slopes = _pchip_slopes(x, y) if slopes is None else \
            np.asarray(slopes, dtype=float).copy()
        if self.slopes.shape != x.shape or not np.all(np.isfinite(self.slopes)):
            raise ValueError("slopes must be finite, one per knot")
        h = np.diff(x)
        delta = np.diff(y) / h
        m0, m1 = self.slopes[:-1], self.slopes[1:]
        self._a = y[:-1].copy()
        self._b = m0.copy()
        self._c = (3.0 * delta - 2.0 * m0 - m1) / h
        self._d = (m0 + m1 - 2.0 * delta) / (h * h)
        # Plain-float copies for the scalar path.
        self._xs = x.tolist()
        self._coef = list(zip(self._a.tolist(), self._b.tolist(), self._c.tolist(),
                              self._d.tolist(), strict=True))

    @property
    def domain(self) -> tuple[float, float]:
        return float(self.x[0]), float(self.x[-1])

    def _segment(self, xq: np.ndarray) -> np.ndarray:
        return np.clip(np.searchsorted(self.x, xq, side="right") - 1, 0, len(self.x) - 2)

    def evaluate(self, xq) -> tuple[np.ndarray, np.ndarray]:
        """Value and first derivative at ``xq`` (vectorised)."""
        xq = np.asarray(xq, dtype=float)
        k = self._segment(xq)
        s = xq - self.x[k]
        a, b, c, d = self._a[k], self._b[k], self._c[k], self._d[k]
        value = a + s * (b + s * (c + s * d))
        slope = b + s * (2.0 * c + s * (3.0 * d))
        return value, slope

    def __call__(self, xq) -> np.ndarray:
        return self.evaluate(xq)[0]

    def evaluate_scalar(self, xq: float) -> tuple[float, float]:
        """Value and first derivative at one point, plain floats (same arithmetic)."""
        k = min(max(bisect_right(self._xs, xq) - 1, 0), len(self._xs) - 2)
        s = xq - self._xs[k]
        a, b, c, d = self._coef[k]
        return a + s * (b + s * (c + s * d)), b + s * (2.0 * c + s * (3.0 * d))


class SegmentTracker:
    """Evaluates a :class:`MonotoneCubic` at points that move a little between calls.

    Keeps each point's segment and coefficients and re-locates only the points that
    left their segment, with the same segment rule as ``evaluate`` (so the results
    are identical). Used by iterative inversions.
    """

    def __init__(self, cubic: MonotoneCubic, xq: np.ndarray):
        self.cubic = cubic
        last = len(cubic.x) - 2
        self._lo_edge = np.concatenate(([-np.inf], cubic.x[1:-1]))   # per segment
        self._hi_edge = np.concatenate((cubic.x[1:-1], [np.inf]))
        self._last = last
        k = cubic._segment(xq)
        self.k = k
        self._gather(slice(None), k)

    def _gather(self, where, k) -> None:
        c = self.cubic
        fields = (("x0", c.x), ("lo", self._lo_edge), ("hi", self._hi_edge), ("a", c._a),
                  ("b", c._b), ("c", c._c), ("d", c._d))
        if isinstance(where, slice):
            for name, table in fields:
                setattr(self, name, table[k])
        else:
            for name, table in fields:
                getattr(self, name)[where] = table[k]
            self.k[where] = k

    def evaluate(self, xq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        moved = (xq < self.lo) | (xq >= self.hi)
        if moved.any():
            idx = np.flatnonzero(moved)
            self._gather(idx, self.cubic._segment(xq[idx]))
        s = xq - self.x0
        value = self.a + s * (self.b + s * (self.c + s * self.d))
        slope = self.b + s * (2.0 * self.c + s * (3.0 * self.d))
        return value, slope
