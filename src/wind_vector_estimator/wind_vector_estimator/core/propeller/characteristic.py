"""Propeller characteristic: a coefficient (C_Q or C_F) as a function of J and rpm.

The torque coefficient C_Q(J) of method eq. 3, Q = C_Q(J) rho n^2 D^5, and the
thrust coefficient C_F(J) of eq. 2, F = C_F(J) rho n^2 D^4, with the advance ratio
J = V_p / (n D) of eq. 4. A characteristic is a table of one curve (1D:
``advance_ratio, torque_coefficient``) or of one curve per speed (2D: ``rpm,
advance_ratio, torque_coefficient``). Each curve is a shape-preserving cubic in J;
between speeds the two neighbouring curves are blended linearly in rpm, and
outside the table's speeds the nearest two are used with the weight clamped.

The inverse (method eq. 17, J = C_Q^{-1}(c)) is taken on the *invertible branch*
of each curve. Where the curve is flat ("saturation of C_Q") the inverse is
ill-conditioned; :meth:`CoefficientMap.evaluate` gives the local sensitivity
dC/dJ so callers can flag it. Two ways to build a curve from table points:

* ``smoothing="monotone"`` (for measured tables; the loaders' default): sweeps at
  speeds within ``speed_tolerance`` are one curve; its points (averaged within 0.01 in
  J) are made strictly decreasing with the least change (:mod:`smoothing`) and the cubic
  goes through them, so the map reproduces the measurement and its branch is the whole
  curve: one noisy point cannot cut it. A monotone least-squares fit of the same points
  estimates their scatter and decides where the curve is flat (:meth:`flatness`: its
  slope and the slope's standard deviation). A value above the table top by less than
  :data:`ABOVE_MARGIN` scatters is FLAT (noise), not ABOVE.
* ``smoothing="none"`` (hand-written or analytic tables): the cubic goes through the
  points, the branch is the longest run of points along which the coefficient
  strictly decreases, and a blend's branch is the intersection of the two.
"""

from __future__ import annotations

import csv
import math
from bisect import bisect_right
from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum
from pathlib import Path

import numpy as np

from wind_vector_estimator.core.compiled.coefficients import (
    invert_kernel,
    kernel_array,
    new_hints,
    pack,
)
from wind_vector_estimator.core.propeller import fit_cache
from wind_vector_estimator.core.propeller import smoothing as sm
from wind_vector_estimator.core.propeller.hermite import MonotoneCubic, SegmentTracker

#: Newton iterations stop when the step in J is below this [-].
INVERSE_TOLERANCE = 1e-13
#: Newton iterations are capped (bisection fallback guarantees progress).
INVERSE_MAX_ITERATIONS = 60
#: Points per knot interval of the inverse's starting guess (see Curve).
GUESS_POINTS = 16
#: A value this close (relative) to a branch end counts as on the branch (rounding).
EDGE_TOLERANCE = 1e-12
#: Above the table's top by more than this many scatters: ABOVE (else FLAT, noise).
ABOVE_MARGIN = 3.0
#: How a map is built from its points (see the module docstring).
SMOOTHINGS = ("monotone", "none")
#: A measured curve's slope is unknown farther than this from the measured points on
#: both sides [-], i.e. between neighbouring points more than twice this apart (e.g.
#: from a static test at J = 0 to the first point of a sweep, 0.12 to 0.2 for the APC
#: 9x7.5E: also right next to the static point), and outside the measured points.
DATA_GAP = 0.05


class TableError(ValueError):
    """A characteristic table that cannot be used; the message says what and where."""


class Inversion(IntEnum):
    """Outcome of inverting a coefficient value on the invertible branch."""

    SOLVED = 0  # J found on the branch
    FLAT = 1    # value between the branch top and the table top: J in the non-invertible
                # part below the branch; J clamped to the branch start
    ABOVE = 2   # value above everything in the table: J clamped to the table's lowest J
    BELOW = 3   # value below the branch end: J clamped to the table's highest J


@dataclass(frozen=True)
class Point:
    """One table row, with where it came from (for error messages)."""

    rpm: float
    advance_ratio: float
    value: float
    where: str


class Curve:
    """One speed's curve: cubic in J, its invertible branch and a linear inverse guess.

    From the points as given (``fit`` None): the cubic goes through them, the branch is
    the longest strictly decreasing run. For a measured curve (``fit`` a
    :class:`~smoothing.CurveFit` of the points): the cubic goes through the points made
    strictly decreasing (``points`` already are), so the branch is the whole curve, and
    the fit tells where it is flat and how uncertain its slope is.
    """

    def __init__(self, rpm: float, points: Sequence[Point], name: str, invertible: bool,
                 fit: sm.CurveFit | None = None, measured: Sequence[float] = ()):
        self.rpm = rpm
        self.fit = fit
        self._measured = np.unique(np.asarray(measured, dtype=float))
        J = np.array([p.advance_ratio for p in points])
        c = np.array([p.value for p in points])
        self.cubic = MonotoneCubic(J, c)
        if fit is None:
            start, stop = _longest_decreasing_run(c) if invertible else (0, len(c))
            if invertible and stop - start < 2:
                speed = "" if math.isnan(rpm) else f" at {rpm:g} rpm"
                raise TableError(
                    f"{name} table{speed} ({points[0].where} .. {points[-1].where}) has no "
                    f"invertible branch: {name} never strictly decreases between two "
                    "consecutive advance ratios")
            self.scatter = 0.0
            self.smooth = self.cubic
        else:
            start, stop = 0, len(c)
            self.scatter = fit.scatter
            self.smooth = MonotoneCubic(fit.nodes, fit.values, fit.slopes)
            self._var, self._cov = fit.slope_variance.tolist(), fit.slope_covariance.tolist()
            self._xs = fit.nodes.tolist()
        self.branch = (float(J[start]), float(J[stop - 1]))
        self.domain = (float(J[0]), float(J[-1]))
        # The piecewise-linear guess of the inverse: the cubic at GUESS_POINTS points per
        # interval of the branch's knots, in increasing coefficient order (strictly: a
        # flat stretch keeps its first point). Close to the root, Newton needs two or
        # three steps from it instead of about eight from the knots alone.
        knots = J[start:stop]
        if len(knots) >= 2:
            frac = np.arange((len(knots) - 1) * GUESS_POINTS + 1) / GUESS_POINTS
            dense = np.interp(frac, np.arange(len(knots)), knots)
            values = self.cubic(dense)
            keep = np.concatenate(([True], np.diff(values) < 0.0))
            dense, values = dense[keep], values[keep]
        else:
            dense, values = knots, c[start:stop]
        self._guess_c = values[::-1].copy()
        self._guess_j = dense[::-1].copy()
        self._guess_cs = self._guess_c.tolist()
        self._guess_js = self._guess_j.tolist()

    def guess(self, value: np.ndarray) -> np.ndarray:
        """Piecewise-linear inverse through the branch knots (clamped), vectorised."""
        gc, gj = self._guess_c, self._guess_j
        k = np.clip(np.searchsorted(gc, value, side="right") - 1, 0, len(gc) - 2)
        frac = np.clip((value - gc[k]) / (gc[k + 1] - gc[k]), 0.0, 1.0)
        return gj[k] + frac * (gj[k + 1] - gj[k])

    def guess_scalar(self, value: float) -> float:
        gc, gj = self._guess_cs, self._guess_js
        k = min(max(bisect_right(gc, value) - 1, 0), len(gc) - 2)
        frac = min(max((value - gc[k]) / (gc[k + 1] - gc[k]), 0.0), 1.0)
        return gj[k] + frac * (gj[k + 1] - gj[k])

    def slope_variance_scalar(self, J: float) -> float:
        """Var of dC/dJ at J [-] (0 for a curve through raw points; inf farther than
        :data:`DATA_GAP` from the measured points on both sides, and outside them)."""
        if self.fit is None:
            return 0.0
        m = self._measured
        k = min(max(bisect_right(m, J), 1), len(m) - 1)  # m[k-1] <= J < m[k] inside
        if not m[k - 1] <= J <= m[k] or m[k] - m[k - 1] > 2.0 * DATA_GAP:
            return math.inf
        xs = self._xs
        k = min(max(bisect_right(xs, J) - 1, 0), len(xs) - 2)
        f = min(max((J - xs[k]) / (xs[k + 1] - xs[k]), 0.0), 1.0)
        return (1.0 - f) ** 2 * self._var[k] + 2.0 * f * (1.0 - f) * self._cov[k] \
            + f * f * self._var[k + 1]

    def slope_variance(self, J: np.ndarray) -> np.ndarray:
        """:meth:`slope_variance_scalar`, vectorised."""
        if self.fit is None:
            return np.zeros(np.shape(J))
        x = self.fit.nodes
        k = np.clip(np.searchsorted(x, J, side="right") - 1, 0, len(x) - 2)
        f = np.clip((J - x[k]) / (x[k + 1] - x[k]), 0.0, 1.0)
        var, cov = self.fit.slope_variance, self.fit.slope_covariance
        out = (1.0 - f) ** 2 * var[k] + 2.0 * f * (1.0 - f) * cov[k] + f * f * var[k + 1]
        m = self._measured
        i = np.clip(np.searchsorted(m, J, side="right"), 1, len(m) - 1)
        unsupported = (J < m[i - 1]) | (J > m[i]) | (m[i] - m[i - 1] > 2.0 * DATA_GAP)
        return np.where(unsupported, np.inf, out)


def _values_and_slopes(curve: Curve, J: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return curve.cubic.evaluate(J)


def _smooth_slope(curve: Curve, J: np.ndarray) -> tuple[np.ndarray]:
    return (curve.smooth.evaluate(J)[1],)


def _guess(curve: Curve, value: np.ndarray) -> tuple[np.ndarray]:
    return (curve.guess(value),)


def _longest_decreasing_run(c: np.ndarray) -> tuple[int, int]:
    """[start, stop) of the longest run of strictly decreasing values (last one on ties)."""
    best = (0, 1)
    start = 0
    for k in range(1, len(c) + 1):
        if k == len(c) or not c[k] < c[k - 1]:
            if k - start >= best[1] - best[0]:
                best = (start, k)
            start = k
    return best


class CoefficientMap:
    """A propeller coefficient over advance ratio J [-] and, optionally, speed [rpm].

    Parameters
    ----------
    name : str
        ``"torque_coefficient"`` (C_Q, eq. 3) or ``"thrust_coefficient"`` (C_F, eq. 2).
    points : sequence of Point
        Table rows. With every ``rpm`` NaN the map is 1D (one curve, speed ignored).
    invertible : bool
        Require an invertible branch in every curve (C_Q); False for C_F, which is
        only evaluated. :meth:`invert` is then unavailable.

    Raises
    ------
    TableError
        For NaN or infinite entries, advance ratios not strictly increasing within a
        curve (unsorted or duplicate), fewer than two points in a curve, or a curve
        with no invertible (strictly decreasing) branch.
    """

    def __init__(self, name: str, points: Sequence[Point], invertible: bool = True,
                 smoothing: str = "none", speed_tolerance: float = 0.05,
                 static_weight: float = sm.STATIC_WEIGHT):
        self.name = name
        self.invertible = invertible
        if smoothing not in SMOOTHINGS:
            raise TableError(f"smoothing = {smoothing!r}: must be one of {', '.join(SMOOTHINGS)}")
        self.smoothing = smoothing if invertible else "none"  # C_F is evaluated only
        if not points:
            raise TableError(f"{name} table is empty")
        one_d = all(math.isnan(p.rpm) for p in points)
        for p in points:
            for label, v in (("rpm", p.rpm), ("advance_ratio", p.advance_ratio),
                             (name, p.value)):
                if label == "rpm" and one_d:
                    continue
                if not math.isfinite(v):
                    raise TableError(f"{name} table, {p.where}: {label} is {v}, must be finite")
            if p.rpm <= 0.0:
                raise TableError(f"{name} table, {p.where}: rpm is {p.rpm:g}, must be > 0")
        groups: dict[float, list[Point]] = {}
        for p in points:
            groups.setdefault(p.rpm, []).append(p)
        for rpm in sorted(groups):
            rows = groups[rpm]
            if len(rows) < 2:
                raise TableError(f"{name} table at {rpm:g} rpm has only one point "
                                 f"({rows[0].where}); a curve needs two or more")
            for prev, cur in zip(rows, rows[1:], strict=False):
                if cur.advance_ratio == prev.advance_ratio:
                    raise TableError(f"{name} table, {prev.where} and {cur.where}: duplicate "
                                     f"advance_ratio {cur.advance_ratio:g}")
                if cur.advance_ratio < prev.advance_ratio:
                    raise TableError(f"{name} table, {cur.where}: advance_ratio "
                                     f"{cur.advance_ratio:g} after {prev.advance_ratio:g}; "
                                     "advance ratios must increase within a curve")
        if self.smoothing == "monotone":
            curves = self._smoothed_curves(groups, one_d, speed_tolerance, static_weight)
        else:
            curves = [Curve(rpm, groups[rpm], name, invertible) for rpm in sorted(groups)]
        self.curves = curves
        self.speed_dependent = not math.isnan(curves[0].rpm)
        self.rpm_levels = np.array([c.rpm for c in curves]) if self.speed_dependent else None
        self._levels = self.rpm_levels.tolist() if self.speed_dependent else []
        self._bracket_memo: tuple[float, tuple[int, int, float]] = (math.nan, (0, 0, 0.0))
        self._edges_memo: tuple[float, tuple] = (math.nan, ())
        # Row k: (J_min, branch_lo, branch_hi, J_max, margin) of the pair (curve k, k+1);
        # a value above the top by less than the margin (ABOVE_MARGIN scatters) is FLAT.
        pairs = [(c, c) for c in curves] if len(curves) == 1 else list(
            zip(curves, curves[1:], strict=False))
        self._limits = np.array([(*self._pair_limits(a, b),
                                  ABOVE_MARGIN * max(a.scatter, b.scatter)) for a, b in pairs])
        self._limits_list = self._limits.tolist()
        # At blend weight t = 0 only curve k counts: its own limits apply, not the pair's.
        self._own = np.array([(c.domain[0], c.branch[0], c.branch[1], c.domain[1],
                               ABOVE_MARGIN * c.scatter) for c in curves])
        self._own_list = self._own.tolist()
        # The curves' values at the branch ends (columns 1, 2 of the rows above), for the
        # scalar inversion's edges: (own curve k at its own end, curve k and curve k + 1
        # at the pair's end); blended as evaluate_scalar blends (the same numbers).
        self._edge_values = [
            tuple((self.curves[k].cubic.evaluate_scalar(self._own_list[k][m])[0],
                   self.curves[k].cubic.evaluate_scalar(self._limits_list[k][m])[0],
                   self.curves[min(k + 1, len(curves) - 1)].cubic.evaluate_scalar(
                       self._limits_list[k][m])[0]) for m in (1, 2))
            for k in range(len(self._limits_list))]
        for k, (_jmin, lo, hi, _jmax, _margin) in enumerate(self._limits_list):
            if invertible and hi <= lo:
                a, b = pairs[k]
                fix = ("merge sweeps at nearly the same speed into one curve (speed_tolerance) "
                       "or measure overlapping advance ratios") if self.smoothing == "monotone" \
                    else "use torque_coefficient_smoothing: monotone for a measured table, or " \
                    "give curves whose decreasing parts overlap"
                raise TableError(
                    f"{name} table: the invertible branches of the curves at {a.rpm:g} and "
                    f"{b.rpm:g} rpm do not overlap in advance ratio ({a.branch} and "
                    f"{b.branch}; common J {max(a.domain[0], b.domain[0]):g}.."
                    f"{min(a.domain[1], b.domain[1]):g}): {fix}")
        # The curves as flat arrays for the compiled inverse and inflow (core.compiled).
        self.packed = pack(self)

    def _smoothed_curves(self, groups, one_d, speed_tolerance, static_weight) -> list[Curve]:
        """Measured curves: speeds within ``speed_tolerance`` merged, points within 0.01 in
        J averaged and made strictly decreasing; a monotone fit of each for its flatness
        and scatter (:mod:`smoothing`)."""
        speeds = sorted(groups)
        merged = [[speeds[0]]] if one_d else [[speeds[i] for i in g] for g in
                                              sm.group_speeds(speeds, speed_tolerance)]
        data = []
        for group in merged:
            rows = [p for r in group for p in groups[r]]
            J = np.array([p.advance_ratio for p in rows])
            c = np.array([p.value for p in rows])
            rpm = math.nan if one_d else float(np.mean([p.rpm for p in rows]))
            if len(J) < sm.MIN_POINTS:
                speed = "" if one_d else f" at {rpm:g} rpm"
                raise TableError(
                    f"{self.name} table{speed} ({rows[0].where} .. {rows[-1].where}) has "
                    f"{len(J)} points: a measured curve needs {sm.MIN_POINTS} or more to "
                    "estimate its scatter; for an exact (hand-written) table set "
                    "torque_coefficient_smoothing: none")
            data.append((rpm, rows, J, c, np.where(J == 0.0, static_weight, 1.0)))
        fits = fit_cache.cached_fits([(J, c, w) for _, _, J, c, w in data],
                                     lambda: self._fits(data, one_d))
        curves = []
        for (rpm, rows, J, c, w), fit in zip(data, fits, strict=True):
            speed = "" if one_d else f" at {rpm:g} rpm"
            Jm, cm, wm = sm.merge_close(J, c, w)
            if len(Jm) < 2:
                raise TableError(f"{self.name} table{speed}: all points within 0.01 in J")
            values = sm.strictly_decreasing(Jm, cm, wm)
            where = f"{rows[0].where} .. {rows[-1].where}"
            curves.append(Curve(rpm, [Point(rpm, float(x), float(y), where) for x, y in
                                      zip(Jm, values, strict=True)], self.name, True, fit, J))
        return curves

    def _fits(self, data, one_d) -> list[sm.CurveFit]:
        """The monotone fits of the curves ``data`` [(rpm, rows, J, C, w)] with one
        penalty for the table (:mod:`smoothing`; :mod:`fit_cache` stores them)."""
        penalty = sm.choose_penalty([(J, c, w) for _, _, J, c, w in data])
        fits = []
        for rpm, rows, J, c, w in data:
            try:
                fits.append(sm.fit_curve(J, c, w, penalty))
            except ValueError as exc:
                speed = "" if one_d else f" at {rpm:g} rpm"
                raise TableError(f"{self.name} table{speed} ({rows[0].where} .. "
                                 f"{rows[-1].where}): {exc}") from None
        return fits

    def _pair_limits(self, a: Curve, b: Curve) -> tuple[float, float, float, float]:
        """(J_min, branch_lo, branch_hi, J_max) of the blend of curves a and b: on their
        common range; the branch is the intersection of theirs (for measured curves, each
        strictly decreasing over its whole range, it is the common range)."""
        return (max(a.domain[0], b.domain[0]), max(a.branch[0], b.branch[0]),
                min(a.branch[1], b.branch[1]), min(a.domain[1], b.domain[1]))

    @property
    def scatter(self) -> float:
        """Measurement scatter of the table's points about its smoothed curves [-],
        pooled over the curves (0 for a table used as given)."""
        fits = [c.fit for c in self.curves if c.fit is not None]
        if not fits:
            return 0.0
        dof = np.array([f.dof for f in fits])
        return float(np.sqrt(np.sum(dof * np.array([f.scatter ** 2 for f in fits]))
                             / np.sum(dof)))

    # ----------------------------------------------------------------- construction
    @classmethod
    def from_arrays(cls, name: str, advance_ratio, value, rpm=None,
                    source: str = "parameters", invertible: bool = True,
                    smoothing: str = "none") -> CoefficientMap:
        """Build from arrays (e.g. ROS parameters); ``rpm`` None or empty for a 1D table."""
        advance_ratio = list(advance_ratio)
        value = list(value)
        rpm = list(rpm) if rpm is not None else []
        if len(advance_ratio) != len(value) or (rpm and len(rpm) != len(value)):
            raise TableError(f"{name} table from {source}: advance_ratio ({len(advance_ratio)}), "
                             f"{name} ({len(value)})"
                             + (f" and rpm ({len(rpm)})" if rpm else "")
                             + " must have the same length")
        points = [Point(float(rpm[i]) if rpm else math.nan, float(advance_ratio[i]),
                        float(value[i]), f"{source} index {i}") for i in range(len(value))]
        return cls(name, points, invertible, smoothing)

    @classmethod
    def from_csv(cls, path: str | Path, name: str = "torque_coefficient",
                 invertible: bool = True, smoothing: str = "monotone") -> CoefficientMap:
        """Load a CSV with columns ``[rpm,] advance_ratio, <name>`` (header row required);
        a measured table, smoothed by default (``smoothing="none"``: as given)."""
        path = Path(path)
        if not path.is_file():
            raise TableError(f"{name} table file not found: {path}")
        with path.open(newline="") as f:
            reader = csv.DictReader(f)
            fields = reader.fieldnames or []
            missing = [c for c in ("advance_ratio", name) if c not in fields]
            if missing:
                raise TableError(f"{path}: missing column(s) {', '.join(missing)}; "
                                 f"found {', '.join(fields) or 'no header'}; expected "
                                 f"[rpm,] advance_ratio, {name}")
            has_rpm = "rpm" in fields
            points = []
            for line, row in enumerate(reader, start=2):
                where = f"{path.name} line {line}"
                try:
                    vals = [float(row[c]) for c in (("rpm",) if has_rpm else ())
                            + ("advance_ratio", name)]
                except (TypeError, ValueError) as exc:
                    raise TableError(f"{where}: not a number ({exc})") from None
                if not has_rpm:
                    vals.insert(0, math.nan)
                points.append(Point(vals[0], vals[1], vals[2], where))
        return cls(name, points, invertible, smoothing)

    # ------------------------------------------------------------------- brackets
    def _bracket(self, rpm: np.ndarray):
        """Per-element curve pair: (groups, t); groups = [(curve k, element index)]."""
        if len(self.curves) == 1:
            return [(0, None)], None
        r = self.rpm_levels
        i = np.clip(np.searchsorted(r, rpm, side="right") - 1, 0, len(r) - 2)
        t = np.clip((rpm - r[i]) / (r[i + 1] - r[i]), 0.0, 1.0)
        if rpm.ndim == 0:
            return [(int(i), None)], t
        first, last = int(i.min()), int(i.max())
        if first == last:  # one curve pair for every element: no indexing needed
            return [(first, None)], t
        return [(k, np.flatnonzero(i == k)) for k in range(first, last + 1) if (i == k).any()], t

    def _bracket_scalar(self, rpm: float) -> tuple[int, int, float]:
        """(curve i, curve j, blend weight t) at ``rpm``. One sample's inversion, slope,
        flatness and thrust all ask at the same rpm (about a dozen times): the last
        answer is kept (the same numbers, computed once)."""
        if len(self.curves) == 1:
            return 0, 0, 0.0
        memo_rpm, memo = self._bracket_memo
        if rpm == memo_rpm:
            return memo
        r = self._levels
        i = min(max(bisect_right(r, rpm) - 1, 0), len(r) - 2)
        t = min(max((rpm - r[i]) / (r[i + 1] - r[i]), 0.0), 1.0)
        self._bracket_memo = (rpm, (i, i + 1, t))
        return i, i + 1, t

    def _limit_row(self, k: int, t: float) -> list[float]:
        """(J_min, branch_lo, branch_hi, J_max, margin) of curve pair k at blend weight t."""
        return self._own_list[k] if t == 0.0 else self._limits_list[k]

    def _per_element(self, groups, t, shape, column: int) -> np.ndarray:
        """Column of :meth:`_limit_row` for every element."""
        out = np.empty(shape)
        flat_t = None if t is None else np.broadcast_to(t, shape).reshape(-1)
        for k, idx in groups:
            own, pair = self._own[k, column], self._limits[k, column]
            if t is None:
                value = own
            else:
                ts = t if idx is None else flat_t[idx]
                value = np.where(ts == 0.0, own, pair)
            if idx is None:
                out[...] = value
            else:
                out.reshape(-1)[idx] = value
        return out

    def _blend(self, groups, t, x: np.ndarray, fn) -> tuple[np.ndarray, ...]:
        """Blend ``fn(curve, x)`` (a tuple of arrays) of curves k and k+1 on each group."""
        if len(self.curves) == 1:
            return fn(self.curves[0], x)
        out = None
        flat_x = x.reshape(-1)
        flat_t = np.broadcast_to(t, x.shape).reshape(-1)
        for k, idx in groups:
            xs, ts = (x, t) if idx is None else (flat_x[idx], flat_t[idx])
            lo = fn(self.curves[k], xs)
            # u + 0 (v - u) == u exactly: a group at t = 0 needs one curve only.
            hi = None if not np.any(ts) else fn(self.curves[k + 1], xs)
            if out is None:
                out = tuple(np.empty(x.shape) for _ in lo)
            for m, (o, u) in enumerate(zip(out, lo, strict=True)):
                value = u if hi is None else u + ts * (hi[m] - u)
                if idx is None:
                    o[...] = value
                else:
                    o.reshape(-1)[idx] = value
        return out

    def _blend_constants(self, groups, t, shape, column: int) -> np.ndarray:
        """The blended coefficient at the limit ``column`` of :meth:`_limit_row`, per element."""
        out = np.empty(shape)
        flat_t = None if t is None else np.broadcast_to(t, shape).reshape(-1)
        for k, idx in groups:
            own_J = self._own_list[k][column]
            u_own = self.curves[k].cubic.evaluate_scalar(own_J)[0]
            if t is None:
                value = u_own
            else:
                ts = t if idx is None else flat_t[idx]
                J = self._limits_list[k][column]
                u = self.curves[k].cubic.evaluate_scalar(J)[0]
                v1 = self.curves[k + 1].cubic.evaluate_scalar(J)[0]
                value = np.where(ts == 0.0, u_own, u + ts * (v1 - u))
            if idx is None:
                out[...] = value
            else:
                out.reshape(-1)[idx] = value
        return out

    def _tracked_evaluator(self, groups, t, J0: np.ndarray):
        """A function J -> (value, slope) of the blend, with segment tracking per curve."""
        parts = []
        flat_t = None if t is None else np.broadcast_to(t, J0.shape).reshape(-1)
        for k, idx in groups:
            xs = J0 if idx is None else J0.reshape(-1)[idx]
            ts = None if t is None else (t if idx is None else flat_t[idx])
            lo = SegmentTracker(self.curves[k].cubic, xs)
            hi = None if ts is None or not np.any(ts) else \
                SegmentTracker(self.curves[k + 1].cubic, xs)
            parts.append((idx, ts, lo, hi))

        def evaluate(J: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            if len(parts) == 1 and parts[0][0] is None:
                _, ts, lo, hi = parts[0]
                v, s = lo.evaluate(J)
                if hi is None:
                    return v, s
                v1, s1 = hi.evaluate(J)
                return v + ts * (v1 - v), s + ts * (s1 - s)
            value, slope = np.empty(J.shape), np.empty(J.shape)
            flat_J = J.reshape(-1)
            for idx, ts, lo, hi in parts:
                x = J if idx is None else flat_J[idx]
                v, s = lo.evaluate(x)
                if hi is not None:
                    v1, s1 = hi.evaluate(x)
                    v, s = v + ts * (v1 - v), s + ts * (s1 - s)
                value.reshape(-1)[idx if idx is not None else slice(None)] = v
                slope.reshape(-1)[idx if idx is not None else slice(None)] = s
            return value, slope

        return evaluate

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, advance_ratio, rpm=0.0) -> tuple[np.ndarray, np.ndarray]:
        """Coefficient and its slope d(coefficient)/dJ at (J, rpm), vectorised.

        J outside the curves' domain extends the end cubics: clamp with :meth:`domain`.
        """
        J, rpm = np.broadcast_arrays(np.asarray(advance_ratio, dtype=float),
                                     np.asarray(rpm, dtype=float))
        groups, t = self._bracket(rpm)
        return self._blend(groups, t, np.ascontiguousarray(J), _values_and_slopes)

    def evaluate_scalar(self, advance_ratio: float, rpm: float = 0.0) -> tuple[float, float]:
        """Coefficient and slope at one point (plain floats, same arithmetic)."""
        i, j, t = self._bracket_scalar(rpm)
        v0, s0 = self.curves[i].cubic.evaluate_scalar(advance_ratio)
        if i != j and t != 0.0:
            v1, s1 = self.curves[j].cubic.evaluate_scalar(advance_ratio)
            v0 = v0 + t * (v1 - v0)
            s0 = s0 + t * (s1 - s0)
        return v0, s0

    def domain(self, rpm: float = 0.0) -> tuple[float, float]:
        """Valid J range [J_min, J_max] at ``rpm`` (intersection of the blended curves)."""
        i, _, t = self._bracket_scalar(rpm)
        row = self._limit_row(i, t)
        return row[0], row[3]

    def domain_arrays(self, rpm) -> tuple[np.ndarray, np.ndarray]:
        """Vectorised :meth:`domain`: arrays (J_min, J_max) per element of ``rpm``."""
        rpm = np.ascontiguousarray(rpm, dtype=float)
        groups, t = self._bracket(rpm)
        return (self._per_element(groups, t, rpm.shape, 0),
                self._per_element(groups, t, rpm.shape, 3))

    def branch(self, rpm: float = 0.0) -> tuple[float, float]:
        """J range of the invertible branch at ``rpm``."""
        i, _, t = self._bracket_scalar(rpm)
        row = self._limit_row(i, t)
        return row[1], row[2]

    def rpm_slope_scalar(self, advance_ratio: float, rpm: float = 0.0) -> float:
        """d(coefficient)/d(rpm) at (J, rpm) [1/rpm]: of the linear blend between the two
        curves around ``rpm``; 0 outside the table's speeds (the nearest curve holds)."""
        if len(self.curves) == 1 or not self._levels[0] <= rpm <= self._levels[-1]:
            return 0.0
        i, j, _ = self._bracket_scalar(rpm)
        a, b = self.curves[i], self.curves[j]
        return (b.cubic.evaluate_scalar(advance_ratio)[0] -
                a.cubic.evaluate_scalar(advance_ratio)[0]) / (b.rpm - a.rpm)

    def evaluate_rpm_slope_scalar(self, advance_ratio: float, rpm: float = 0.0
                                  ) -> tuple[float, float, float]:
        """(:meth:`evaluate_scalar`, :meth:`rpm_slope_scalar`) at one point: the two
        curves are evaluated once for both (the same numbers as the two calls)."""
        i, j, t = self._bracket_scalar(rpm)
        v0, s0 = self.curves[i].cubic.evaluate_scalar(advance_ratio)
        inside = len(self.curves) > 1 and self._levels[0] <= rpm <= self._levels[-1]
        if not inside and not (i != j and t != 0.0):
            return v0, s0, 0.0
        v1, s1 = self.curves[j].cubic.evaluate_scalar(advance_ratio)
        d_rpm = (v1 - v0) / (self.curves[j].rpm - self.curves[i].rpm) if inside else 0.0
        if i != j and t != 0.0:
            v0 = v0 + t * (v1 - v0)
            s0 = s0 + t * (s1 - s0)
        return v0, s0, d_rpm

    def rpm_slope(self, advance_ratio, rpm=0.0) -> np.ndarray:
        """:meth:`rpm_slope_scalar`, vectorised."""
        J, rpm = np.broadcast_arrays(np.asarray(advance_ratio, dtype=float),
                                     np.asarray(rpm, dtype=float))
        out = np.zeros(J.shape)
        if len(self.curves) == 1:
            return out
        r = self.rpm_levels
        i = np.clip(np.searchsorted(r, rpm, side="right") - 1, 0, len(r) - 2)
        inside = (rpm >= r[0]) & (rpm <= r[-1])
        for k in np.unique(i[inside]):
            sel = inside & (i == k)
            a, b = self.curves[k], self.curves[k + 1]
            out[sel] = (b.cubic(J[sel]) - a.cubic(J[sel])) / (b.rpm - a.rpm)
        return out

    def flatness_scalar(self, advance_ratio: float, rpm: float = 0.0) -> tuple[float, float]:
        """(slope, standard deviation of the slope) that decide whether the curve is flat
        at (J, rpm): for a measured table the smoothing fit's (not the cubic's through
        the noisy points), else the cubic's slope with deviation 0. Between speeds the
        two curves' are blended, their variances as independent: (1-t)^2 va + t^2 vb."""
        i, j, t = self._bracket_scalar(rpm)
        a = self.curves[i]
        slope = a.smooth.evaluate_scalar(advance_ratio)[1]
        var = a.slope_variance_scalar(advance_ratio) if t != 1.0 else 0.0
        if i != j and t != 0.0:
            b = self.curves[j]
            slope = slope + t * (b.smooth.evaluate_scalar(advance_ratio)[1] - slope)
            var = (1.0 - t) ** 2 * var + t * t * b.slope_variance_scalar(advance_ratio)
        return slope, math.sqrt(var)

    def flatness(self, advance_ratio, rpm=0.0) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`flatness_scalar`, vectorised."""
        J, rpm = np.broadcast_arrays(np.asarray(advance_ratio, dtype=float),
                                     np.asarray(rpm, dtype=float))
        J = np.ascontiguousarray(J)
        groups, t = self._bracket(rpm)
        slope = self._blend(groups, t, J, _smooth_slope)[0]
        if self.smoothing == "none":
            return slope, np.zeros(J.shape)
        if len(self.curves) == 1:
            return slope, np.sqrt(self.curves[0].slope_variance(J))
        var = np.empty(J.shape)
        flat_J, flat_t = J.reshape(-1), np.broadcast_to(t, J.shape).reshape(-1)
        for k, idx in groups:
            x, ts = (flat_J, flat_t) if idx is None else (flat_J[idx], flat_t[idx])
            v = np.zeros(x.shape)
            for weight, curve in ((1.0 - ts, self.curves[k]), (ts, self.curves[k + 1])):
                weight = np.broadcast_to(weight, x.shape)
                # a curve with weight 0 does not count (its variance may be inf: a gap)
                with np.errstate(invalid="ignore"):
                    term = weight ** 2 * curve.slope_variance(x)
                np.add(v, term, out=v, where=weight > 0.0)
            var.reshape(-1)[slice(None) if idx is None else idx] = v
        return slope, np.sqrt(var)

    # --------------------------------------------------------------------- inverse
    def _require_invertible(self) -> None:
        if not self.invertible:
            raise TypeError(f"the {self.name} map was built with invertible=False")

    def invert(self, value, rpm=0.0) -> tuple[np.ndarray, np.ndarray]:
        """J with coefficient(J, rpm) = value on the invertible branch, vectorised
        (compiled: :func:`..compiled.coefficients.invert_kernel`, the arithmetic of
        :meth:`invert_numpy` element by element).

        Returns
        -------
        advance_ratio : ndarray
            The solution, or the clamped J (see :class:`Inversion`).
        outcome : ndarray of int
            :class:`Inversion` code per element.
        """
        self._require_invertible()
        c, rpm = np.broadcast_arrays(np.asarray(value, dtype=float),
                                     np.asarray(rpm, dtype=float))
        p = self.packed
        J, outcome = np.empty(c.shape), np.empty(c.shape, dtype=np.int64)
        invert_kernel(
            kernel_array(c), kernel_array(rpm), p.levels, p.cubic, p.cubic_off, p.guess,
            p.guess_off, p.own, p.pair, p.own_value, p.pair_value, INVERSE_MAX_ITERATIONS,
            INVERSE_TOLERANCE, EDGE_TOLERANCE, new_hints(len(self.curves)), J.reshape(-1),
            outcome.reshape(-1))
        return J, outcome

    def invert_numpy(self, value, rpm=0.0) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`invert` in numpy array operations (the reference of the compiled
        kernel, which the tests compare it with)."""
        self._require_invertible()
        c, rpm = np.broadcast_arrays(np.asarray(value, dtype=float),
                                     np.asarray(rpm, dtype=float))
        c = np.array(c, dtype=float)
        rpm = np.ascontiguousarray(rpm)
        groups, t = self._bracket(rpm)
        jmin, lo, hi, jmax, margin = (self._per_element(groups, t, c.shape, m)
                                      for m in range(5))
        c_lo = self._blend_constants(groups, t, c.shape, 1)
        c_hi = self._blend_constants(groups, t, c.shape, 2)
        c_top = np.maximum(self._blend_constants(groups, t, c.shape, 0), c_lo) + margin
        tol = EDGE_TOLERANCE * np.maximum(np.abs(c_lo), np.abs(c_hi))
        outcome = np.full(c.shape, int(Inversion.SOLVED))
        outcome[c > c_lo + tol] = Inversion.FLAT
        outcome[c > c_top + tol] = Inversion.ABOVE
        outcome[c < c_hi - tol] = Inversion.BELOW
        guess = self._blend(groups, t, c, _guess)[0]
        flat_J = np.array(np.minimum(np.maximum(guess, lo), hi), dtype=float).reshape(-1)
        self._solve(flat_J, c.reshape(-1), np.array(lo, dtype=float).reshape(-1),
                    np.array(hi, dtype=float).reshape(-1), rpm.reshape(-1),
                    np.flatnonzero(outcome.reshape(-1) == Inversion.SOLVED))
        J = flat_J.reshape(c.shape)
        J = np.where(outcome == Inversion.FLAT, lo, J)
        J = np.where(outcome == Inversion.ABOVE, jmin, J)
        J = np.where(outcome == Inversion.BELOW, jmax, J)
        return J, outcome

    def _solve(self, J, c, b_lo, b_hi, rpm, work) -> None:
        """Safeguarded Newton on the elements ``work`` of the flat arrays, in place: ``J``
        (start in, root out) with the bracket [``b_lo``, ``b_hi``] of the root of
        coefficient(J, rpm) = c. Converged elements leave the working set (it is compacted
        when it halves), so the late iterations cost only the slow elements; each
        element's arithmetic is that of the plain loop over all elements.

        A Newton step is taken only while the steps at least halve the residual; else the
        step bisects (near an inflection Newton can jump from side to side of the root
        with the bracket shrinking by a few percent per step: it then ran out of
        iterations on a wrong J, reported as solved)."""
        iterations = 0
        before = np.full(len(J), np.inf)  # |residual| of the last step
        while len(work) and iterations < INVERSE_MAX_ITERATIONS:
            groups, t = self._bracket(rpm[work])
            Jw, cw, lo_w, hi_w = J[work], c[work], b_lo[work], b_hi[work]
            width_w = before[work]  # |residual| of the last step
            evaluate = self._tracked_evaluator(groups, t, Jw)
            active = np.ones(len(work), dtype=bool)
            while iterations < INVERSE_MAX_ITERATIONS:
                iterations += 1
                f, fp = evaluate(Jw)
                f -= cw
                # The blend is decreasing on the branch: f > 0 means the root is above J.
                np.copyto(lo_w, Jw, where=active & (f > 0.0))
                np.copyto(hi_w, Jw, where=active & (f < 0.0))
                with np.errstate(divide="ignore", invalid="ignore"):
                    newton = Jw - f / fp
                residual = np.abs(f)
                inside = (fp < 0.0) & (newton > lo_w) & (newton < hi_w) & \
                    (residual <= 0.5 * width_w)
                np.copyto(width_w, residual, where=active)
                J_new = np.where(inside, newton, 0.5 * (lo_w + hi_w))
                np.copyto(J_new, Jw, where=f == 0.0)
                done = np.abs(J_new - Jw) <= INVERSE_TOLERANCE
                np.copyto(Jw, J_new, where=active)
                active &= ~done
                left = int(np.count_nonzero(active))
                if left == 0 or 2 * left < len(work):
                    break
            J[work], b_lo[work], b_hi[work], before[work] = Jw, lo_w, hi_w, width_w
            work = work[active]

    def invert_scalar(self, value: float, rpm: float = 0.0) -> tuple[float, int]:
        """One-point :meth:`invert` in plain floats (same arithmetic)."""
        self._require_invertible()
        memo_rpm, edges = self._edges_memo
        if rpm != memo_rpm:  # the branch's edges at this rpm (the same for every sample)
            i, j, t = self._bracket_scalar(rpm)
            jmin, lo, hi, jmax, margin = self._limit_row(i, t)
            # = evaluate_scalar(lo, rpm)[0], evaluate_scalar(hi, rpm)[0]
            (own_lo, u_lo, v_lo), (own_hi, u_hi, v_hi) = self._edge_values[i]
            if i != j and t != 0.0:
                c_lo, c_hi = u_lo + t * (v_lo - u_lo), u_hi + t * (v_hi - u_hi)
            else:
                c_lo, c_hi = (own_lo, own_hi) if t == 0.0 else (u_lo, u_hi)
            edges = (i, j, t, jmin, lo, hi, jmax, margin, c_lo, c_hi,
                     EDGE_TOLERANCE * max(abs(c_lo), abs(c_hi)))
            self._edges_memo = (rpm, edges)
        i, j, t, jmin, lo, hi, jmax, margin, c_lo, c_hi, tol = edges
        ci, cj = self.curves[i], self.curves[j]
        if value < c_hi - tol:
            return jmax, Inversion.BELOW
        if value > c_lo + tol:
            if value > max(self.evaluate_scalar(jmin, rpm)[0], c_lo) + margin + tol:
                return jmin, Inversion.ABOVE
            return lo, Inversion.FLAT
        g = ci.guess_scalar(value)
        if i != j and t != 0.0:
            g = g + t * (cj.guess_scalar(value) - g)
        J = min(max(g, lo), hi)
        b_lo, b_hi = lo, hi
        before = math.inf  # |residual| of the last step (see _solve)
        first, second = ci.cubic.evaluate_scalar, cj.cubic.evaluate_scalar
        blend = i != j and t != 0.0
        for _ in range(INVERSE_MAX_ITERATIONS):
            f, fp = first(J)  # evaluate_scalar(J, rpm), its bracket known
            if blend:
                f1, fp1 = second(J)
                f = f + t * (f1 - f)
                fp = fp + t * (fp1 - fp)
            f = f - value
            if f > 0.0:
                b_lo = J
            elif f < 0.0:
                b_hi = J
            else:
                break
            newton = J - f / fp if fp != 0.0 else math.nan
            residual = abs(f)
            J_new = newton if (fp < 0.0 and b_lo < newton < b_hi and residual <= 0.5 * before) \
                else 0.5 * (b_lo + b_hi)
            before = residual
            done = abs(J_new - J) <= INVERSE_TOLERANCE
            J = J_new
            if done:
                break
        return J, Inversion.SOLVED
