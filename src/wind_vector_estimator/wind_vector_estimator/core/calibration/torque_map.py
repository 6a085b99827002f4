"""A smooth, monotone C_Q(J [, rpm]) fitted to calibration samples, for airspeed accuracy.

Model (method eq. 3, with an optional speed dependence, e.g. of the Reynolds number)::

    ln C_Q(J, rpm) = p(J) + k (rpm - rpm_0)

p a polynomial of degree ``degree`` in J, k = 0 for a 1D map. The fit minimises the
*airspeed* error the map causes, not the C_Q error: a relative C_Q error e moves J by
e / (d ln C_Q / dJ) and V_p by n D times that, so each sample's residual in ln C_Q is
weighted by (n D / |d ln C_Q / dJ|)^2 (iteratively reweighted, the slope floored at
``SLOPE_FLOOR``): where C_Q is flat a C_Q error costs much airspeed, and the fit spends
its freedom there. The curve must fall strictly over the table's range (invertible,
eq. 17); a fit that does not is refitted with a lower degree.

The table (:meth:`TorqueMapFit.table`) spans the data's J range and ``margin`` beyond
it on either side, where ln C_Q continues linearly with the end slope (a polynomial's
extrapolation bends arbitrarily); beyond the table the estimator clamps J and flags
OUT_OF_RANGE. A 2D map is tabulated at speeds across the data's range (the estimator
blends between them and holds the end curves beyond).

:func:`choose_rpm_dependence` decides whether the data support the speed term:
leave-one-airspeed-out, the term must lower the held-out airspeed error by
``RPM_GAIN``, and it needs three or more airspeeds (with two, nothing checks it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: |d ln C_Q / dJ| floor of the airspeed weights [-].
SLOPE_FLOOR = 0.3
#: Reweighting iterations of the fit.
ITERATIONS = 6
#: The rpm term is kept when it lowers the held-out airspeed RMS to this fraction or less.
RPM_GAIN = 0.9
#: Speeds of a 2D table [-] (fractions of the data's rpm range).
RPM_LEVELS = (0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0)


class CalibrationError(ValueError):
    """Data a C_Q map cannot be calibrated from; the message says why."""


@dataclass(frozen=True)
class TorqueMapFit:
    """A fitted ln C_Q(J, rpm) (see the module docstring).

    Attributes
    ----------
    coefficients : ndarray
        p, highest power first (``numpy.polyval``).
    rpm_coefficient : float
        k [1/rpm] (0: a 1D map).
    reference_rpm : float
        rpm_0 [rpm].
    advance_ratio_range, rpm_range : (float, float)
        Range of the fitted samples' J [-] and rpm [rpm].
    residual_std : float
        RMS of the weighted fit's relative C_Q residuals [-].
    """

    coefficients: np.ndarray
    rpm_coefficient: float
    reference_rpm: float
    advance_ratio_range: tuple[float, float]
    rpm_range: tuple[float, float]
    residual_std: float

    @property
    def degree(self) -> int:
        return len(self.coefficients) - 1

    @property
    def rpm_dependent(self) -> bool:
        return self.rpm_coefficient != 0.0

    def log_torque_coefficient(self, J, rpm=None) -> np.ndarray:
        """ln C_Q at J [-] (and rpm), continued linearly beyond the data's J range."""
        J = np.asarray(J, dtype=float)
        lo, hi = self.advance_ratio_range
        d = np.polyder(self.coefficients)
        inner = np.clip(J, lo, hi)
        out = np.polyval(self.coefficients, inner) + np.polyval(d, inner) * (J - inner)
        if rpm is not None and self.rpm_dependent:
            out = out + self.rpm_coefficient * (np.asarray(rpm, dtype=float)
                                                - self.reference_rpm)
        return out

    def torque_coefficient(self, J, rpm=None) -> np.ndarray:
        return np.exp(self.log_torque_coefficient(J, rpm))

    def log_slope(self, J) -> np.ndarray:
        """d ln C_Q / dJ [-] (constant beyond the data's range)."""
        lo, hi = self.advance_ratio_range
        return np.polyval(np.polyder(self.coefficients), np.clip(np.asarray(J, float), lo, hi))

    def elasticity(self, J) -> np.ndarray:
        """E = -d ln C_Q / d ln J [-]: a 1 % C_Q error is a 1/E % airspeed error."""
        return -np.asarray(J, float) * self.log_slope(J)

    def table_range(self, margin: float) -> tuple[float, float]:
        lo, hi = self.advance_ratio_range
        return max(lo - margin, 0.0), hi + margin

    def table(self, margin: float, step: float = 0.01) -> dict[str, np.ndarray]:
        """Rows of the C_Q table: ``advance_ratio``, ``torque_coefficient`` and, for a 2D
        map, ``rpm`` (one curve per level)."""
        lo, hi = self.table_range(margin)
        count = max(int(math.ceil((hi - lo) / step - 1e-9)), 1)
        J = np.linspace(lo, hi, count + 1)
        if not self.rpm_dependent:
            return {"advance_ratio": J, "torque_coefficient": self.torque_coefficient(J)}
        r0, r1 = self.rpm_range
        levels = [round(r0 + f * (r1 - r0), -1) for f in RPM_LEVELS]
        rpm = np.repeat(levels, len(J))
        JJ = np.tile(J, len(levels))
        return {"rpm": rpm, "advance_ratio": JJ, "torque_coefficient":
                self.torque_coefficient(JJ, rpm)}

    def monotone(self, margin: float) -> bool:
        """Does C_Q fall strictly over the table's range?"""
        lo, hi = self.table_range(margin)
        J = np.linspace(lo, hi, 400)
        return bool(np.all(self.log_slope(J) < 0.0))

    def airspeed_error(self, J, torque_coefficient, rpm, speed, diameter: float) -> np.ndarray:
        """Linearised V_p error of samples [m/s]: n D (ln c - ln C_Q(J)) / (d ln C_Q/dJ)."""
        resid = np.log(torque_coefficient) - self.log_torque_coefficient(J, rpm)
        slope = np.minimum(self.log_slope(J), -SLOPE_FLOOR)
        return -speed * diameter * resid / slope


def _design(J, rpm, degree, rpm_term, rpm0):
    cols = [J ** p for p in range(degree, -1, -1)]
    if rpm_term:
        cols.append(rpm - rpm0)
    return np.column_stack(cols)


def _fit_once(J, lc, rpm, speed, degree, rpm_term, rpm0, diameter):
    X = _design(J, rpm, degree, rpm_term, rpm0)
    weights = np.ones_like(J)
    for _ in range(ITERATIONS):
        sw = np.sqrt(weights)
        beta = np.linalg.lstsq(X * sw[:, None], lc * sw, rcond=None)[0]
        slope = np.polyval(np.polyder(beta[:degree + 1]), J)
        weights = (speed * diameter / np.maximum(np.abs(slope), SLOPE_FLOOR)) ** 2
        weights = weights / np.mean(weights)
    resid = lc - X @ beta
    return beta, float(np.sqrt(np.average(resid ** 2, weights=weights)))


def fit_torque_map(advance_ratio, torque_coefficient, rpm, diameter: float,
                   degree: int = 3, rpm_term: bool = False, margin: float = 0.1
                   ) -> TorqueMapFit:
    """Fit ln C_Q(J [, rpm]) to samples (J [-], C_Q [-] > 0, rpm [rpm]); D [m].

    Lowers the degree until the curve falls strictly over the table's range (J range
    plus ``margin``); CalibrationError if not even a line does.
    """
    J = np.asarray(advance_ratio, dtype=float)
    c = np.asarray(torque_coefficient, dtype=float)
    rpm = np.asarray(rpm, dtype=float)
    good = np.isfinite(J) & np.isfinite(c) & np.isfinite(rpm) & (c > 0.0) & (rpm > 0.0)
    J, c, rpm = J[good], c[good], rpm[good]
    if len(J) < degree + 2 or np.ptp(J) <= 0.0:
        raise CalibrationError(f"{len(J)} usable samples over J {_range(J)}: too few, or "
                               "one advance ratio only, to fit a C_Q curve")
    speed = rpm / 60.0
    rpm0 = float(np.round(np.mean(rpm), -1))
    lc = np.log(c)
    for deg in range(degree, 0, -1):
        beta, std = _fit_once(J, lc, rpm, speed, deg, rpm_term, rpm0, diameter)
        fit = TorqueMapFit(beta[:deg + 1], float(beta[deg + 1]) if rpm_term else 0.0, rpm0,
                           (float(J.min()), float(J.max())),
                           (float(rpm.min()), float(rpm.max())), std)
        if fit.monotone(margin):
            return fit
    raise CalibrationError(f"C_Q does not fall with J over {_range(J)} (even a straight "
                           "line rises): no invertible C_Q curve in these data")


def _range(J) -> str:
    return f"[{np.min(J):.3f}, {np.max(J):.3f}]" if len(J) else "(none)"


def choose_rpm_dependence(advance_ratio, torque_coefficient, rpm, airspeed, diameter: float,
                          degree: int = 3, margin: float = 0.1) -> tuple[bool, dict]:
    """Do the data support the speed term? (choice, {"none": rms, "linear": rms} of the
    held-out airspeed error [m/s], leaving out one airspeed at a time)."""
    J = np.asarray(advance_ratio, dtype=float)
    c = np.asarray(torque_coefficient, dtype=float)
    rpm = np.asarray(rpm, dtype=float)
    labels = np.round(np.asarray(airspeed, dtype=float), 6)
    speeds = np.unique(labels)
    if len(speeds) < 3:
        return False, {}
    errors: dict[str, list[np.ndarray]] = {"none": [], "linear": []}
    for held in speeds:
        train, test = labels != held, labels == held
        for name, term in (("none", False), ("linear", True)):
            try:
                fit = fit_torque_map(J[train], c[train], rpm[train], diameter, degree, term,
                                     margin)
            except CalibrationError:
                return False, {}
            errors[name].append(fit.airspeed_error(J[test], c[test], rpm[test],
                                                   rpm[test] / 60.0, diameter))
    rms = {k: float(np.sqrt(np.mean(np.concatenate(e) ** 2))) for k, e in errors.items()}
    return rms["linear"] <= RPM_GAIN * rms["none"], rms
