"""Propeller characteristic: a coefficient (C_Q or C_F) as a function of J and rpm.

The torque coefficient C_Q(J) of method eq. 3, Q = C_Q(J) rho n^2 D^5, and the
thrust coefficient C_F(J) of eq. 2, F = C_F(J) rho n^2 D^4, with the advance ratio
J = V_p / (n D) of eq. 4. A characteristic is a table of one curve (1D:
``advance_ratio, torque_coefficient``) or of one curve per speed (2D: ``rpm,
advance_ratio, torque_coefficient``). Each curve is a shape-preserving cubic in J;
between speeds the two neighbouring curves are blended linearly in rpm, and
outside the table's speeds the nearest two are used with the weight clamped.

The inverse (method eq. 17, J = C_Q^{-1}(c)) is taken on the *invertible branch*
of each curve: the longest run of table points along which the coefficient
strictly decreases. Where the curve is flat ("saturation of C_Q") the inverse is
ill-conditioned; :meth:`CoefficientMap.evaluate` gives the local sensitivity
dC/dJ so callers can flag it.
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

from wind_vector_estimator.core.propeller.hermite import MonotoneCubic, SegmentTracker

#: Newton iterations stop when the step in J is below this [-].
INVERSE_TOLERANCE = 1e-13
#: Newton iterations are capped (bisection fallback guarantees progress).
INVERSE_MAX_ITERATIONS = 60
#: A value this close (relative) to a branch end counts as on the branch (rounding).
EDGE_TOLERANCE = 1e-12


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
    """One speed's curve: cubic in J, its invertible branch and a linear inverse guess."""

    def __init__(self, rpm: float, points: Sequence[Point], name: str, invertible: bool):
        self.rpm = rpm
        J = np.array([p.advance_ratio for p in points])
        c = np.array([p.value for p in points])
        self.cubic = MonotoneCubic(J, c)
        self.domain = (float(J[0]), float(J[-1]))
        start, stop = _longest_decreasing_run(c) if invertible else (0, len(c))
        if invertible and stop - start < 2:
            speed = "" if math.isnan(rpm) else f" at {rpm:g} rpm"
            raise TableError(
                f"{name} table{speed} ({points[0].where} .. {points[-1].where}) has no "
                f"invertible branch: {name} never strictly decreases between two "
                "consecutive advance ratios")
        self.branch = (float(J[start]), float(J[stop - 1]))
        # Branch knots in increasing coefficient order for the piecewise-linear guess.
        self._guess_c = c[start:stop][::-1].copy()
        self._guess_j = J[start:stop][::-1].copy()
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


def _values_and_slopes(curve: Curve, J: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return curve.cubic.evaluate(J)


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

    def __init__(self, name: str, points: Sequence[Point], invertible: bool = True):
        self.name = name
        self.invertible = invertible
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
        curves = []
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
            curves.append(Curve(rpm, rows, name, invertible))
        self.curves = curves
        self.speed_dependent = not math.isnan(curves[0].rpm)
        self.rpm_levels = np.array([c.rpm for c in curves]) if self.speed_dependent else None
        self._levels = self.rpm_levels.tolist() if self.speed_dependent else []
        # Row k: (J_min, branch_lo, branch_hi, J_max) of the pair (curve k, curve k+1).
        pairs = [(c, c) for c in curves] if len(curves) == 1 else list(
            zip(curves, curves[1:], strict=False))
        self._limits = np.array([
            (max(a.domain[0], b.domain[0]), max(a.branch[0], b.branch[0]),
             min(a.branch[1], b.branch[1]), min(a.domain[1], b.domain[1]))
            for a, b in pairs])
        self._limits_list = self._limits.tolist()
        # At blend weight t = 0 only curve k counts: its own limits apply, not the pair's.
        self._own = np.array([(c.domain[0], c.branch[0], c.branch[1], c.domain[1])
                              for c in curves])
        self._own_list = self._own.tolist()
        for k, (_jmin, lo, hi, _jmax) in enumerate(self._limits_list):
            if invertible and hi <= lo:
                raise TableError(
                    f"{name} table: the invertible branches of the curves at "
                    f"{pairs[k][0].rpm:g} and {pairs[k][1].rpm:g} rpm do not overlap in "
                    f"advance ratio ({pairs[k][0].branch} and {pairs[k][1].branch})")

    # ----------------------------------------------------------------- construction
    @classmethod
    def from_arrays(cls, name: str, advance_ratio, value, rpm=None,
                    source: str = "parameters", invertible: bool = True) -> CoefficientMap:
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
        return cls(name, points, invertible)

    @classmethod
    def from_csv(cls, path: str | Path, name: str = "torque_coefficient",
                 invertible: bool = True) -> CoefficientMap:
        """Load a CSV with columns ``[rpm,] advance_ratio, <name>`` (header row required)."""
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
        return cls(name, points, invertible)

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
        if len(self.curves) == 1:
            return 0, 0, 0.0
        r = self._levels
        i = min(max(bisect_right(r, rpm) - 1, 0), len(r) - 2)
        t = min(max((rpm - r[i]) / (r[i + 1] - r[i]), 0.0), 1.0)
        return i, i + 1, t

    def _limit_row(self, k: int, t: float) -> list[float]:
        """(J_min, branch_lo, branch_hi, J_max) of curve pair k at blend weight t."""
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

    # --------------------------------------------------------------------- inverse
    def _require_invertible(self) -> None:
        if not self.invertible:
            raise TypeError(f"the {self.name} map was built with invertible=False")

    def invert(self, value, rpm=0.0) -> tuple[np.ndarray, np.ndarray]:
        """J with coefficient(J, rpm) = value on the invertible branch, vectorised.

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
        c = np.array(c, dtype=float)
        rpm = np.ascontiguousarray(rpm)
        groups, t = self._bracket(rpm)
        jmin, lo, hi, jmax = (self._per_element(groups, t, c.shape, m) for m in range(4))
        c_lo = self._blend_constants(groups, t, c.shape, 1)
        c_hi = self._blend_constants(groups, t, c.shape, 2)
        c_top = np.maximum(self._blend_constants(groups, t, c.shape, 0), c_lo)
        tol = EDGE_TOLERANCE * np.maximum(np.abs(c_lo), np.abs(c_hi))
        outcome = np.full(c.shape, int(Inversion.SOLVED))
        outcome[c > c_lo + tol] = Inversion.FLAT
        outcome[c > c_top + tol] = Inversion.ABOVE
        outcome[c < c_hi - tol] = Inversion.BELOW
        guess = self._blend(groups, t, c, _guess)[0]
        J = np.minimum(np.maximum(guess, lo), hi)
        b_lo, b_hi = lo.copy(), hi.copy()
        active = outcome == Inversion.SOLVED
        evaluate = self._tracked_evaluator(groups, t, J)
        for _ in range(INVERSE_MAX_ITERATIONS):
            if not active.any():
                break
            f, fp = evaluate(J)
            f -= c
            # The blend is decreasing on the branch: f > 0 means the root is above J.
            np.copyto(b_lo, J, where=active & (f > 0.0))
            np.copyto(b_hi, J, where=active & (f < 0.0))
            with np.errstate(divide="ignore", invalid="ignore"):
                newton = J - f / fp
            inside = (fp < 0.0) & (newton > b_lo) & (newton < b_hi)
            J_new = np.where(inside, newton, 0.5 * (b_lo + b_hi))
            np.copyto(J_new, J, where=f == 0.0)
            done = np.abs(J_new - J) <= INVERSE_TOLERANCE
            np.copyto(J, J_new, where=active)
            active &= ~done
        J = np.where(outcome == Inversion.FLAT, lo, J)
        J = np.where(outcome == Inversion.ABOVE, jmin, J)
        J = np.where(outcome == Inversion.BELOW, jmax, J)
        return J, outcome

    def invert_scalar(self, value: float, rpm: float = 0.0) -> tuple[float, int]:
        """One-point :meth:`invert` in plain floats (same arithmetic)."""
        self._require_invertible()
        i, j, t = self._bracket_scalar(rpm)
        ci, cj = self.curves[i], self.curves[j]
        jmin, lo, hi, jmax = self._limit_row(i, t)
        c_lo = self.evaluate_scalar(lo, rpm)[0]
        c_hi = self.evaluate_scalar(hi, rpm)[0]
        tol = EDGE_TOLERANCE * max(abs(c_lo), abs(c_hi))
        if value < c_hi - tol:
            return jmax, Inversion.BELOW
        if value > c_lo + tol:
            if value > max(self.evaluate_scalar(jmin, rpm)[0], c_lo) + tol:
                return jmin, Inversion.ABOVE
            return lo, Inversion.FLAT
        g = ci.guess_scalar(value)
        if i != j and t != 0.0:
            g = g + t * (cj.guess_scalar(value) - g)
        J = min(max(g, lo), hi)
        b_lo, b_hi = lo, hi
        for _ in range(INVERSE_MAX_ITERATIONS):
            f, fp = self.evaluate_scalar(J, rpm)
            f = f - value
            if f > 0.0:
                b_lo = J
            elif f < 0.0:
                b_hi = J
            else:
                break
            newton = J - f / fp if fp != 0.0 else math.nan
            J_new = newton if (fp < 0.0 and b_lo < newton < b_hi) else 0.5 * (b_lo + b_hi)
            done = abs(J_new - J) <= INVERSE_TOLERANCE
            J = J_new
            if done:
                break
        return J, Inversion.SOLVED
