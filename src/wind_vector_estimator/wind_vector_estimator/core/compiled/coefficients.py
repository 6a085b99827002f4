"""A coefficient map's curves as flat arrays, and its inverse and the inflow, compiled.

:func:`pack` copies what :class:`~..propeller.characteristic.CoefficientMap` evaluates
into a :class:`PackedMap` once, at the map's construction: the knots and the cubics'
coefficients of every curve (``MonotoneCubic``: on segment k, with s = J - x_k,
C = a_k + s (b_k + s (c_k + s d_k))), the smoothing fits' curves and slope variances, the
inverse's starting guesses, the limit rows of every curve and curve pair and the curves'
values at those limits. :func:`invert` and :func:`inflow` then run element by element:

* the bracket in rpm: i = clip(searchsorted(rpm_k, rpm) - 1, 0, K - 2),
  t = clip((rpm - rpm_i) / (rpm_{i+1} - rpm_i), 0, 1); the blend C = C_i + t (C_{i+1} - C_i);
* the inverse of eq. 17 as ``CoefficientMap.invert``: outcome from the branch edges,
  piecewise-linear guess, safeguarded Newton (a Newton step only inside the bracket and
  while it halves the residual, else bisection);
* eqs. 16-17 and the variance of V_p as ``InflowModel.inflow_batch``
  (:func:`inflow_rows`: two samples at a time, :func:`inflow_pair`, so that the
  processor overlaps their chains of dependent divisions and Newton steps).

The helpers are inlined into the kernels (:data:`INLINE_JIT`) except
:func:`_slope_variance` and the segment search after a missed hint: numba's inlining
grows faster than the code, and inlining these too made ``inflow_rows`` take 50 to
90 s to compile instead of 36 s, for no measurable gain.

Comparisons, clips, minima and maxima follow numpy's rules (NaN propagates through
``np.clip``, ``np.minimum``, ``np.maximum``; a NaN sorts after every number), so the
numbers are those of the numpy paths, also for non-finite input.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

#: Compile options of the kernels: on-disk cache, no GIL held (rotors run on threads),
#: IEEE division (x / 0 is inf or NaN, as in numpy) and no fastmath.
JIT = {"cache": True, "nogil": True, "error_model": "numpy"}
#: :data:`JIT` without reference counting of arrays (numba's ``_nrt=False``), for kernels
#: that allocate nothing (every array they use comes from their Python caller): the
#: counts' atomic operations at every call of a helper with array arguments made the
#: rotor kernels 4 to 5 times slower (measured: the observer step 97 ns with them, 21 ns
#: without). A kernel with these options cannot create an array (it fails to compile).
NO_REFCOUNT_JIT = JIT | {"_nrt": False}
#: :data:`NO_REFCOUNT_JIT` for the kernels' helpers, inlined into their callers (numba
#: compiles each function apart and does not inline calls between them: a call passed
#: every array as its descriptor, 5 to 9 words each, and the rotor kernels' helpers take
#: up to 14 arrays). The arithmetic is the same (no fastmath: no reassociation, no
#: contraction into fused multiply-adds).
INLINE_JIT = NO_REFCOUNT_JIT | {"inline": "always"}

# Inversion outcomes and rotor statuses (the values of Inversion and RotorStatus).
_SOLVED, _FLAT, _ABOVE, _BELOW = 0, 1, 2, 3
_OK, _SATURATED, _OUT_OF_RANGE, _STALLED, _REVERSE_FLOW = 0, 1, 2, 3, 5


def kernel_array(x) -> np.ndarray:
    """``x`` as a writeable, C-contiguous float64 array, flattened: the one array type
    the kernels are compiled (and cached) for; copies only when needed."""
    a = np.ascontiguousarray(x, dtype=float).reshape(-1)
    return a if a.flags.writeable else a.copy()


class PackedMap(NamedTuple):
    """Flat arrays of a coefficient map (see the module docstring); per curve k, its
    entries of a concatenated array are ``[off[k], off[k + 1])``."""

    levels: np.ndarray    # (K,) rpm of the curves (one curve: [0])
    cubic: np.ndarray     # (5, N) knots x and coefficients a, b, c, d of the cubics
    cubic_off: np.ndarray
    smooth: np.ndarray    # (7, N') the smoothing fits' cubics, + slope var, cov at nodes
    smooth_off: np.ndarray
    guess: np.ndarray     # (2, G) the guesses' coefficient values (increasing) and J
    guess_off: np.ndarray
    measured: np.ndarray  # (1, M) the measured advance ratios of each curve
    measured_off: np.ndarray
    own: np.ndarray       # (K, 5) J_min, branch lo, branch hi, J_max, margin of curve k
    pair: np.ndarray      # (P, 5) the same of curve pair (k, k + 1)
    own_value: np.ndarray   # (K, 3) curve k at own[k, :3]
    pair_value: np.ndarray  # (P, 6) curve k, then curve k + 1, at pair[k, :3]
    smoothed: bool        # flatness from the fits (slope variances) or the cubic (0)
    data_gap: float


def _concatenate(rows: list[list[np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    """Per curve a list of equal-length arrays -> (stacked (fields, N), offsets)."""
    lengths = [len(r[0]) for r in rows]
    off = np.concatenate(([0], np.cumsum(lengths))).astype(np.int64)
    return np.ascontiguousarray(np.array([np.concatenate(f) for f in zip(*rows, strict=True)],
                                         dtype=float)), off


def _padded(values: np.ndarray, n: int) -> np.ndarray:
    out = np.zeros(n)
    out[:len(values)] = values
    return out


def pack(cq) -> PackedMap:
    """The :class:`PackedMap` of a ``CoefficientMap`` (its curves' numbers, copied)."""
    curves = cq.curves
    cubic = _concatenate([[c.cubic.x, _padded(c.cubic._a, len(c.cubic.x)),
                           _padded(c.cubic._b, len(c.cubic.x)),
                           _padded(c.cubic._c, len(c.cubic.x)),
                           _padded(c.cubic._d, len(c.cubic.x))] for c in curves])
    smooth_rows = []
    for c in curves:
        s, m = c.smooth, len(c.smooth.x)
        var = c.fit.slope_variance if c.fit is not None else np.zeros(m)
        cov = c.fit.slope_covariance if c.fit is not None else np.zeros(m - 1)
        smooth_rows.append([s.x, _padded(s._a, m), _padded(s._b, m), _padded(s._c, m),
                            _padded(s._d, m), _padded(var, m), _padded(cov, m)])
    smooth = _concatenate(smooth_rows)
    guess = _concatenate([[c._guess_c, c._guess_j] for c in curves])
    measured = [c._measured if c.fit is not None else np.zeros(0) for c in curves]
    measured_off = np.concatenate(([0], np.cumsum([len(m) for m in measured]))).astype(np.int64)
    own, pair = np.array(cq._own, dtype=float), np.array(cq._limits, dtype=float)
    own_value = np.array([[c.cubic.evaluate_scalar(own[k, m])[0] for m in range(3)]
                          for k, c in enumerate(curves)])
    nxt = [curves[min(k + 1, len(curves) - 1)] for k in range(len(pair))]
    pair_value = np.array([[curves[k].cubic.evaluate_scalar(pair[k, m])[0] for m in range(3)]
                           + [nxt[k].cubic.evaluate_scalar(pair[k, m])[0] for m in range(3)]
                           for k in range(len(pair))])
    levels = np.array(cq.rpm_levels, dtype=float) if cq.speed_dependent else np.zeros(1)
    from wind_vector_estimator.core.propeller.characteristic import DATA_GAP
    return PackedMap(levels, cubic[0], cubic[1], smooth[0], smooth[1], guess[0], guess[1],
                     np.concatenate(measured).reshape(1, -1), measured_off,
                     own, pair, own_value, pair_value, cq.smoothing != "none", DATA_GAP)


# ------------------------------------------------------------------ numpy's rules
@numba.njit(**INLINE_JIT)
def _max(a, b):
    """np.maximum: NaN in either gives NaN."""
    return a if (a != a or a >= b) else b


@numba.njit(**INLINE_JIT)
def _min(a, b):
    """np.minimum: NaN in either gives NaN."""
    return a if (a != a or a <= b) else b


@numba.njit(**INLINE_JIT)
def _clip(x, lo, hi):
    """np.clip(x, lo, hi) = np.minimum(np.maximum(x, lo), hi)."""
    return _min(_max(x, lo), hi)


@numba.njit(**INLINE_JIT)
def _search_right(x, lo, hi, value):
    """np.searchsorted(x[lo:hi], value, side="right") (NaN sorts last)."""
    a, b = 0, hi - lo
    while a < b:
        m = (a + b) >> 1
        if value < x[lo + m]:
            b = m
        else:
            a = m + 1
    return a


@numba.njit(**NO_REFCOUNT_JIT)
def _search_row(table, r, lo, hi, value):
    """_search_right on row r of a 2-D table (indexed in place: a row view would cost a
    reference count per call)."""
    a, b = 0, hi - lo
    while a < b:
        m = (a + b) >> 1
        if value < table[r, lo + m]:
            b = m
        else:
            a = m + 1
    return a


@numba.njit(**INLINE_JIT)
def _segment(table, lo, hi, value, hints, slot):
    """MonotoneCubic._segment on the knots (row 0 of ``table``): clip(searchsorted(...) - 1,
    0, n - 2), as a column of the table. ``hints[slot]`` is the last answer: it is checked
    first (consecutive samples mostly stay on their segment), then its two neighbours (a
    noisy input on a dense table mostly moves by one), the search runs only when none is
    the answer. The check, x_h <= value < x_{h+1} with the ends open, holds for exactly
    one segment, the search's, so the result is always the search's."""
    last = hi - 2
    h = hints[slot]
    if lo <= h <= last:
        if h == lo or table[0, h] <= value:
            if h == last or value < table[0, h + 1]:
                return h
            h += 1  # value >= x_{h+1}: the next segment, if value < x_{h+2}
            if h == last or value < table[0, h + 1]:
                hints[slot] = h
                return h
        elif value < table[0, h]:  # (a NaN value, whose segment is the last, searches)
            h -= 1  # the previous segment, if x_{h-1} <= value
            if h == lo or table[0, h] <= value:
                hints[slot] = h
                return h
    k = _search_row(table, 0, lo, hi, value) - 1
    k = lo + (0 if k < 0 else (last - lo if k > last - lo else k))
    hints[slot] = k
    return k


@numba.njit(**INLINE_JIT)
def _cubic(table, off, curve, J, hints, base):
    """(value, slope) of curve ``curve`` of a packed cubic table at J (segment hint
    ``hints[base + curve]``)."""
    k = _segment(table, off[curve], off[curve + 1], J, hints, base + curve)
    s = J - table[0, k]
    a, b, c, d = table[1, k], table[2, k], table[3, k], table[4, k]
    return a + s * (b + s * (c + s * d)), b + s * (2.0 * c + s * (3.0 * d))


@numba.njit(**INLINE_JIT)
def _bracket(levels, rpm):
    """(curve pair i, blend weight t) at ``rpm`` (CoefficientMap._bracket)."""
    if len(levels) == 1:
        return 0, 0.0
    i = _search_right(levels, 0, len(levels), rpm) - 1
    i = 0 if i < 0 else (len(levels) - 2 if i > len(levels) - 2 else i)
    return i, _clip((rpm - levels[i]) / (levels[i + 1] - levels[i]), 0.0, 1.0)


@numba.njit(**INLINE_JIT)
def _blend(table, off, i, t, J, hints, base):
    """(value, slope) of the blend of curves i and i + 1 at weight t."""
    v, s = _cubic(table, off, i, J, hints, base)
    if t != 0.0:
        v1, s1 = _cubic(table, off, i + 1, J, hints, base)
        v = v + t * (v1 - v)
        s = s + t * (s1 - s)
    return v, s


@numba.njit(**INLINE_JIT)
def _guess(guess, off, curve, value, hints, base):
    """Curve.guess: the piecewise-linear inverse through the branch's dense points."""
    k = _segment(guess, off[curve], off[curve + 1], value, hints, base + curve)
    frac = _clip((value - guess[0, k]) / (guess[0, k + 1] - guess[0, k]), 0.0, 1.0)
    return guess[1, k] + frac * (guess[1, k + 1] - guess[1, k])


@numba.njit(**INLINE_JIT)
def _invert_start(c, i, t, guess, guess_off, own, pair, own_value, pair_value,
                  edge_tolerance, hints):
    """CoefficientMap.invert up to its Newton iterations, for one value c at bracket
    (i, t): (J, outcome, lo, hi); outcome _SOLVED: J is the start of the iterations on
    the branch [lo, hi], else the final J of an edge outcome."""
    n_curves = len(guess_off) - 1
    if t == 0.0:
        jmin, lo, hi, jmax, margin = own[i, 0], own[i, 1], own[i, 2], own[i, 3], own[i, 4]
        c_top0, c_lo, c_hi = own_value[i, 0], own_value[i, 1], own_value[i, 2]
    else:
        jmin, lo, hi, jmax, margin = (pair[i, 0], pair[i, 1], pair[i, 2], pair[i, 3],
                                      pair[i, 4])
        c_top0 = pair_value[i, 0] + t * (pair_value[i, 3] - pair_value[i, 0])
        c_lo = pair_value[i, 1] + t * (pair_value[i, 4] - pair_value[i, 1])
        c_hi = pair_value[i, 2] + t * (pair_value[i, 5] - pair_value[i, 2])
    c_top = _max(c_top0, c_lo) + margin
    tol = edge_tolerance * _max(abs(c_lo), abs(c_hi))
    if c < c_hi - tol:
        return jmax, _BELOW, lo, hi
    if c > c_top + tol:
        return jmin, _ABOVE, lo, hi
    if c > c_lo + tol:
        return lo, _FLAT, lo, hi
    g = _guess(guess, guess_off, i, c, hints, 2 * n_curves)
    if t != 0.0:
        g = g + t * (_guess(guess, guess_off, i + 1, c, hints, 2 * n_curves) - g)
    return _min(_max(g, lo), hi), _SOLVED, lo, hi


@numba.njit(**INLINE_JIT)
def _newton_step(J, b_lo, b_hi, before, c, i, t, cubic, cubic_off, tolerance, hints):
    """One iteration of the inverse's safeguarded Newton from J in the bracket
    [b_lo, b_hi] (``before``: |residual| of the last step, inf at the first): (next J,
    b_lo, b_hi, |residual|, done)."""
    f, fp = _blend(cubic, cubic_off, i, t, J, hints, 0)
    f = f - c
    # The blend decreases on the branch: f > 0 means the root is above J.
    if f > 0.0:
        b_lo = J
    if f < 0.0:
        b_hi = J
    newton = J - f / fp
    residual = abs(f)
    inside = fp < 0.0 and newton > b_lo and newton < b_hi and residual <= 0.5 * before
    J_new = newton if inside else 0.5 * (b_lo + b_hi)
    if f == 0.0:
        J_new = J
    return J_new, b_lo, b_hi, residual, abs(J_new - J) <= tolerance


@numba.njit(**INLINE_JIT)
def _invert_one(c, i, t, cubic, cubic_off, guess, guess_off, own, pair, own_value,
                pair_value, max_iterations, tolerance, edge_tolerance, hints):
    """(J, outcome) of CoefficientMap.invert for one value c at bracket (i, t): outcome
    from the branch edges, piecewise-linear guess, safeguarded Newton (a Newton step only
    inside the bracket and while it halves the residual, else bisection); ``hints``
    (4 K, :func:`new_hints`) the segment hints of the K curves' cubics, smoothing fits,
    guesses and measured points."""
    J, outcome, b_lo, b_hi = _invert_start(c, i, t, guess, guess_off, own, pair, own_value,
                                           pair_value, edge_tolerance, hints)
    if outcome != _SOLVED:
        return J, outcome
    before = math.inf
    for _ in range(max_iterations):
        J, b_lo, b_hi, before, done = _newton_step(J, b_lo, b_hi, before, c, i, t, cubic,
                                                   cubic_off, tolerance, hints)
        if done:
            break
    return J, _SOLVED


@numba.njit(**NO_REFCOUNT_JIT)
def invert_kernel(value, rpm, levels, cubic, cubic_off, guess, guess_off, own, pair,
                  own_value, pair_value, max_iterations, tolerance, edge_tolerance, hints,
                  J, outcome):
    """CoefficientMap.invert over flat arrays ``value``, ``rpm`` into ``J``, ``outcome``;
    ``hints`` from :func:`new_hints`."""
    for k in range(len(value)):
        i, t = _bracket(levels, rpm[k])
        J[k], outcome[k] = _invert_one(value[k], i, t, cubic, cubic_off, guess, guess_off,
                                       own, pair, own_value, pair_value, max_iterations,
                                       tolerance, edge_tolerance, hints)


def new_hints(n_curves: int) -> np.ndarray:
    """Segment hints of a map of ``n_curves`` curves, none known yet (see _segment): the
    last segment of each curve's cubic, smoothing fit, guess and measured points."""
    return np.full(4 * n_curves, -1, dtype=np.int64)


@numba.njit(**NO_REFCOUNT_JIT)
def _slope_variance(smooth, smooth_off, measured, measured_off, curve, J, data_gap, hints):
    """Curve.slope_variance at J: inf where the measured points do not support it."""
    n_curves = len(smooth_off) - 1
    lo, hi = smooth_off[curve], smooth_off[curve + 1]
    k = _segment(smooth, lo, hi, J, hints, n_curves + curve)
    f = _clip((J - smooth[0, k]) / (smooth[0, k + 1] - smooth[0, k]), 0.0, 1.0)
    out = (1.0 - f) * (1.0 - f) * smooth[5, k] + 2.0 * f * (1.0 - f) * smooth[6, k] \
        + f * f * smooth[5, k + 1]
    # clip(searchsorted(m, J, "right"), 1, len(m) - 1) = the segment + 1
    i = _segment(measured, measured_off[curve], measured_off[curve + 1], J, hints,
                 3 * n_curves + curve) + 1
    if J < measured[0, i - 1] or J > measured[0, i] or \
            measured[0, i] - measured[0, i - 1] > 2.0 * data_gap:
        return math.inf
    return out


@numba.njit(**INLINE_JIT)
def _flatness(J, i, t, smooth, smooth_off, measured, measured_off, smoothed, n_curves,
              data_gap, hints):
    """CoefficientMap.flatness at one point: (slope, standard deviation of the slope)."""
    slope = _blend(smooth, smooth_off, i, t, J, hints, n_curves)[1]
    if not smoothed:
        return slope, 0.0
    # curve i with weight 1 - t, curve i + 1 with weight t (one curve: i = 0, t = 0); a
    # curve with weight 0 does not count (its variance may be inf)
    var = 0.0
    for m in range(2):
        weight = 1.0 - t if m == 0 else t
        if weight > 0.0:
            var = var + weight * weight * _slope_variance(smooth, smooth_off, measured,
                                                          measured_off, i + m, J, data_gap,
                                                          hints)
    return slope, math.sqrt(var)


@numba.njit(**INLINE_JIT)
def _inflow_start(w, constants, levels):
    """The inflow's arithmetic before the inversion at omega_hat ``w`` [rad/s]:
    (n, rho n^2 D^5, rpm, curve pair i, blend weight t)."""
    n = w / (2.0 * math.pi)
    rpm = 60.0 * n
    i, t = _bracket(levels, rpm)
    return n, constants[1] * n * n, rpm, i, t


@numba.njit(**INLINE_JIT)
def _inflow_finish(n, dyn, c, rpm, i, t, J, outcome, constants, levels, cubic, cubic_off,
                   smooth, smooth_off, measured, measured_off, own, pair, smoothed, data_gap,
                   hints):
    """The inflow after the inversion (J, outcome) of c at (i, t): (status, V_p, variance,
    J, c, slope, noise variance, model error, correlation)."""
    D = constants[2]
    c_ww, c_wq, c_qq, std_cq, rho = (constants[3], constants[4], constants[5], constants[6],
                                     constants[7])
    sat_slope, floor, confidence, unobserved = (constants[8], constants[9], constants[10],
                                                constants[11])
    two_pi = 2.0 * math.pi
    n_curves = len(levels)
    # the blend's slope and the slope over rpm from one evaluation of the two curves at J
    # (the values _blend and two _cubic calls would give)
    v0, slope = _cubic(cubic, cubic_off, i, J, hints, 0)
    rpm_slope = 0.0
    between = n_curves > 1 and rpm >= levels[0] and rpm <= levels[n_curves - 1]
    if t != 0.0 or between:
        v1, s1 = _cubic(cubic, cubic_off, i + 1, J, hints, 0)
        if t != 0.0:
            slope = slope + t * (s1 - slope)
        if between:
            rpm_slope = (v1 - v0) / (levels[i + 1] - levels[i])
    nD = n * D
    s = -floor if (-floor < slope and slope < floor) else slope
    h_q = nD / (s * dyn)
    h_w = D * (J - (2.0 * c + 60.0 * n * rpm_slope) / s) / two_pi
    noise = _min(h_w * h_w * c_ww + 2.0 * h_w * h_q * c_wq + h_q * h_q * c_qq, unobserved)
    mu = _clip(nD * std_cq / s, -1e3, 1e3)
    if outcome == _ABOVE:
        jmin = own[i, 0] if t == 0.0 else pair[i, 0]
        status = _REVERSE_FLOW if jmin <= 0.0 else _OUT_OF_RANGE
    elif outcome == _BELOW:
        status = _OUT_OF_RANGE
    elif outcome == _FLAT:
        status = _SATURATED
    else:
        flat_slope, flat_std = _flatness(J, i, t, smooth, smooth_off, measured, measured_off,
                                         smoothed, n_curves, data_gap, hints)
        status = _SATURATED if abs(flat_slope) < _max(sat_slope, confidence * flat_std) \
            else _OK
    return status, nD * J, _min(noise + mu * mu, unobserved), J, c, slope, noise, mu, rho


@numba.njit(**INLINE_JIT)
def inflow_pair(wa, qa, wb, qb, constants, levels, cubic, cubic_off, smooth, smooth_off,
                guess, guess_off, measured, measured_off, own, pair, own_value, pair_value,
                smoothed, data_gap, max_iterations, tolerance, edge_tolerance, hints):
    """InflowModel.inflow of two samples a and b (omega_hat ``wa``, Q_hat ``qa``, and
    ``wb``, ``qb``), interleaved: the same operations on each (so the same numbers), with
    the two Newton iterations in lockstep, so that the processor overlaps the two chains
    of dependent divisions (the inflow of one sample is one such chain). Returns (inflow
    of a, inflow of b), each (status, V_p, variance, J, c, slope, noise variance, model
    error, correlation); a sample below min_speed (or NaN) is STALLED.

    ``constants``: min_speed, rho D^5, D, C_ww, C_wq, C_qq, sigma_CQ, correlation,
    saturation_slope, slope floor, saturation confidence, unobserved variance."""
    min_speed, unobserved = constants[0], constants[11]
    stalled = (_STALLED, 0.0, unobserved, 0.0, 0.0, 0.0, unobserved, 0.0, 0.0)
    ok_a, ok_b = wa >= min_speed, wb >= min_speed  # False also for NaN
    na, dyn_a, rpm_a, ia, ta = _inflow_start(wa, constants, levels)
    nb, dyn_b, rpm_b, ib, tb = _inflow_start(wb, constants, levels)
    ca, cb = qa / dyn_a, qb / dyn_b
    Ja, oa, lo_a, hi_a = 0.0, _FLAT, 0.0, 0.0
    Jb, ob, lo_b, hi_b = 0.0, _FLAT, 0.0, 0.0
    if ok_a:
        Ja, oa, lo_a, hi_a = _invert_start(ca, ia, ta, guess, guess_off, own, pair,
                                           own_value, pair_value, edge_tolerance, hints)
    if ok_b:
        Jb, ob, lo_b, hi_b = _invert_start(cb, ib, tb, guess, guess_off, own, pair,
                                           own_value, pair_value, edge_tolerance, hints)
    run_a = ok_a and oa == _SOLVED and max_iterations > 0
    run_b = ok_b and ob == _SOLVED and max_iterations > 0
    before_a, before_b = math.inf, math.inf
    left_a, left_b = max_iterations, max_iterations
    while run_a or run_b:
        if run_a:
            Ja, lo_a, hi_a, before_a, done = _newton_step(Ja, lo_a, hi_a, before_a, ca, ia, ta,
                                                          cubic, cubic_off, tolerance, hints)
            left_a -= 1
            run_a = not done and left_a > 0
        if run_b:
            Jb, lo_b, hi_b, before_b, done = _newton_step(Jb, lo_b, hi_b, before_b, cb, ib, tb,
                                                          cubic, cubic_off, tolerance, hints)
            left_b -= 1
            run_b = not done and left_b > 0
    ra = _inflow_finish(na, dyn_a, ca, rpm_a, ia, ta, Ja, oa, constants, levels, cubic,
                        cubic_off, smooth, smooth_off, measured, measured_off, own, pair,
                        smoothed, data_gap, hints) if ok_a else stalled
    rb = _inflow_finish(nb, dyn_b, cb, rpm_b, ib, tb, Jb, ob, constants, levels, cubic,
                        cubic_off, smooth, smooth_off, measured, measured_off, own, pair,
                        smoothed, data_gap, hints) if ok_b else stalled
    return ra, rb


@numba.njit(**INLINE_JIT)
def _store_inflow(out, status, k, r):
    status[k] = r[0]
    out[2, k], out[3, k], out[4, k], out[5, k] = r[1], r[2], r[3], r[4]
    out[6, k], out[7, k], out[8, k], out[9, k] = r[5], r[6], r[7], r[8]


@numba.njit(**NO_REFCOUNT_JIT)
def inflow_rows(out, status, start, end, constants, levels, cubic, cubic_off, smooth,
                smooth_off, guess, guess_off, measured, measured_off, own, pair, own_value,
                pair_value, smoothed, data_gap, max_iterations, tolerance, edge_tolerance,
                hints):
    """InflowModel.inflow of the samples k in [start, end): from Q_hat ``out[0, k]`` and
    omega_hat ``out[1, k]`` (``out`` (10, n), the rows of RotorEstimate after its status)
    into V_p, variance, J, c, slope, noise variance, model error, correlation
    ``out[2:10, k]`` and ``status[k]`` (uint8), two samples at a time
    (:func:`inflow_pair`; an odd last sample with itself)."""
    for k in range(start, end, 2):
        kb = k + 1 if k + 1 < end else k
        ra, rb = inflow_pair(out[1, k], out[0, k], out[1, kb], out[0, kb], constants,
                             levels, cubic, cubic_off, smooth, smooth_off, guess, guess_off,
                             measured, measured_off, own, pair, own_value, pair_value,
                             smoothed, data_gap, max_iterations, tolerance, edge_tolerance,
                             hints)
        _store_inflow(out, status, kb, rb)
        _store_inflow(out, status, k, ra)
