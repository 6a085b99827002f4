"""Calibration fits for the user's wind-tunnel workflow (least squares, with residuals).

* :func:`fit_torque_coefficient`: a C_Q(J) table (optionally per speed) from samples
  of rotor speed n, counter-torque Q and inflow velocity V_p, via J = V_p / (n D)
  (eq. 4) and C_Q = Q / (rho n^2 D^5) (eq. 3). The curve is piecewise linear in J
  between given knots, its knot values the least-squares solution; the result is a
  :class:`CoefficientMap` (validated: it must have an invertible branch).
* :func:`fit_angular_sensitivity`: (w, psi) of eq. 18, V_p / V = cos(w a + psi),
  from samples of the angle a [rad] and the ratio V_p / V, by nonlinear least
  squares started from the linear fit of arccos(V_p / V) = w a + psi.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from wind_vector_estimator.core.propeller.characteristic import CoefficientMap, Point, TableError


@dataclass(frozen=True)
class TorqueCoefficientFit:
    """Result of :func:`fit_torque_coefficient`.

    ``rpm`` (per curve, NaN for 1D), ``advance_ratio`` and ``torque_coefficient`` are
    the table rows; ``residuals`` are sample C_Q minus the fitted curve [-].
    """

    table: CoefficientMap
    rpm: np.ndarray
    advance_ratio: np.ndarray
    torque_coefficient: np.ndarray
    residuals: np.ndarray

    @property
    def rms(self) -> float:
        return float(np.sqrt(np.mean(self.residuals ** 2)))


def _hat_basis(J: np.ndarray, knots: np.ndarray) -> np.ndarray:
    """Design matrix of piecewise-linear interpolation (one column per knot)."""
    A = np.zeros((len(J), len(knots)))
    k = np.clip(np.searchsorted(knots, J, side="right") - 1, 0, len(knots) - 2)
    frac = (J - knots[k]) / (knots[k + 1] - knots[k])
    rows = np.arange(len(J))
    A[rows, k] = 1.0 - frac
    A[rows, k + 1] = frac
    return A


def fit_torque_coefficient(speed, counter_torque, inflow_velocity, diameter: float,
                           air_density: float, knots, rpm_levels=None) -> TorqueCoefficientFit:
    """Fit C_Q(J) [and its rpm dependence] to measured samples.

    Parameters
    ----------
    speed : array
        Rotor speed n [rev/s], > 0.
    counter_torque : array
        Aerodynamic torque Q [N m] (measured on a torque stand, or Q_hat).
    inflow_velocity : array
        Axial inflow V_p [m/s] (tunnel speed times the cosine of the axis angle).
    diameter, air_density : float
        D [m] and rho [kg/m^3].
    knots : array
        Strictly increasing advance ratios of the table [-]; samples outside are
        dropped; every interval between knots needs samples.
    rpm_levels : array, optional
        Speeds [rpm] of the curves of a 2D table; each sample goes to the nearest.
    """
    n = np.asarray(speed, dtype=float)
    Q = np.asarray(counter_torque, dtype=float)
    V_p = np.asarray(inflow_velocity, dtype=float)
    knots = np.asarray(knots, dtype=float)
    if not (len(n) == len(Q) == len(V_p)):
        raise ValueError("speed, counter_torque and inflow_velocity must have the same length")
    if len(knots) < 2 or np.any(np.diff(knots) <= 0):
        raise ValueError("knots must be two or more strictly increasing advance ratios")
    good = np.isfinite(n) & np.isfinite(Q) & np.isfinite(V_p) & (n > 0)
    J = np.where(good, V_p / np.where(good, n * diameter, 1.0), np.nan)
    cq = Q / (air_density * np.where(good, n, 1.0) ** 2 * diameter ** 5)
    inside = good & (knots[0] <= J) & (knots[-1] >= J)
    levels = [math.nan] if rpm_levels is None else sorted(float(r) for r in rpm_levels)
    group = (np.zeros(len(n), dtype=int) if rpm_levels is None else
             np.argmin(np.abs(60.0 * n[:, None] - np.array(levels)[None, :]), axis=1))
    rows_rpm, rows_J, rows_c = [], [], []
    residuals = np.full(len(n), np.nan)
    for g, level in enumerate(levels):
        sel = inside & (group == g)
        A = _hat_basis(J[sel], knots)
        empty = np.flatnonzero(A.sum(axis=0) == 0.0)
        if len(empty) or np.linalg.matrix_rank(A) < len(knots):
            where = "" if math.isnan(level) else f" at {level:g} rpm"
            raise ValueError(f"not enough samples{where} to fit every knot "
                             f"(knots without data: {knots[empty].tolist()})")
        values, *_ = np.linalg.lstsq(A, cq[sel], rcond=None)
        residuals[sel] = cq[sel] - A @ values
        rows_rpm += [level] * len(knots)
        rows_J += knots.tolist()
        rows_c += values.tolist()
    points = [Point(r, j, c, f"fitted knot {i}")
              for i, (r, j, c) in enumerate(zip(rows_rpm, rows_J, rows_c, strict=True))]
    try:
        table = CoefficientMap("torque_coefficient", points)
    except TableError as exc:
        raise ValueError(f"the fitted table is not usable: {exc}") from None
    return TorqueCoefficientFit(table, np.array(rows_rpm), np.array(rows_J), np.array(rows_c),
                                residuals[inside])


@dataclass(frozen=True)
class SensitivityFit:
    """(w, psi) of eq. 18 and the residuals V_p/V - cos(w a + psi) [-]."""

    gain: float
    phase: float
    residuals: np.ndarray

    @property
    def rms(self) -> float:
        return float(np.sqrt(np.mean(self.residuals ** 2)))


def fit_angular_sensitivity(angle, ratio) -> SensitivityFit:
    """Fit V_p / V = cos(w a + psi) (eq. 18) to samples of a [rad] and V_p / V [-]."""
    a = np.asarray(angle, dtype=float)
    r = np.asarray(ratio, dtype=float)
    good = np.isfinite(a) & np.isfinite(r)
    a, r = a[good], r[good]
    if len(a) < 3 or np.ptp(a) <= 0:
        raise ValueError("need three or more samples at two or more different angles")
    w0, psi0 = np.polyfit(a, np.arccos(np.clip(r, -1.0, 1.0)), 1)
    fit = least_squares(lambda x: np.cos(x[0] * a + x[1]) - r, x0=[w0, psi0])
    w, psi = fit.x
    return SensitivityFit(float(w), float(psi), r - np.cos(w * a + psi))
