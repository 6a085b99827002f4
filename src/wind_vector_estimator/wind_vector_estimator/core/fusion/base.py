"""What every fusion method shares: the wind sample it produces, and the rule for which
rotor estimates count as data.

A fusion method takes the estimates of its rotors at one stamp and returns one
:class:`WindSample`; per sample (``update``, the nodes) and over arrays
(``update_batch``, wind_replay), with the same numbers. It is reset when the stamps
start a new run, and :meth:`held` reports the last numbers with a status and
unobserved variances when no estimate can be made (a rotor missing).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple, Protocol

import numpy as np

from wind_vector_estimator.core.compiled.coefficients import kernel_array
from wind_vector_estimator.core.compiled.fusion_input import all_usable
from wind_vector_estimator.core.recursion import recursion
from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE, RotorStatus, WindStatus

#: Row-major 3x3 covariance of a quantity nobody observes [m^2/s^2].
UNOBSERVED_COVARIANCE = tuple((UNOBSERVED_VARIANCE * np.eye(3)).ravel().tolist())


class WindSample(NamedTuple):
    """One fused estimate (the fields of wind_msgs/WindEstimate)."""

    status: int
    speed: float                       # V [m/s]
    angle: float                       # alpha [rad], in the plane of the reference rotors
    velocity: tuple[float, float, float]  # air velocity, body frame [m/s]
    velocity_covariance: tuple[float, ...]  # row-major 3x3 [m^2/s^2]
    speed_variance: float              # [m^2/s^2]
    angle_variance: float              # [rad^2]
    azimuth: float = 0.0               # of the direction the air comes from, body frame [rad]
    elevation: float = 0.0             # [rad]
    azimuth_variance: float = UNOBSERVED_VARIANCE    # [rad^2]
    elevation_variance: float = UNOBSERVED_VARIANCE  # [rad^2]
    rotors_used: int = 0               # bit i: the i-th fused rotor's V_p was used


#: Before the first estimate: nothing known.
EMPTY_SAMPLE = WindSample(int(WindStatus.INVALID), 0.0, 0.0, (0.0, 0.0, 0.0),
                          UNOBSERVED_COVARIANCE, UNOBSERVED_VARIANCE, UNOBSERVED_VARIANCE)
#: The variances a held sample reports.
_UNOBSERVED_FIELDS = {"speed_variance": UNOBSERVED_VARIANCE,
                      "angle_variance": UNOBSERVED_VARIANCE,
                      "velocity_covariance": UNOBSERVED_COVARIANCE,
                      "azimuth_variance": UNOBSERVED_VARIANCE,
                      "elevation_variance": UNOBSERVED_VARIANCE}


#: An estimate whose numbers cannot be used (from a message: anything can arrive).
_BAD_NUMBERS = {"inflow_velocity": 0.0, "inflow_velocity_variance": UNOBSERVED_VARIANCE,
                "inflow_velocity_noise_variance": UNOBSERVED_VARIANCE,
                "inflow_velocity_model_error": 0.0, "inflow_velocity_correlation": 0.0,
                "angular_velocity": 0.0}


#: Largest |V_p| and |model error| [m/s] an estimate may carry (an observer's are below
#: n D J ~ 100 m/s and capped at 1e3): beyond, the fusion's products overflow.
MAX_INFLOW_VELOCITY = 1e3
#: Largest |omega| [rad/s] (about 1e6 rpm) an estimate may carry.
MAX_ANGULAR_VELOCITY = 1e5


def _good(vp, var, noise, mu, rho, omega):
    # "not a > b" and "a <= b" also refuse NaN; the bounds keep products finite
    return ((np.abs(vp) <= MAX_INFLOW_VELOCITY) & (var >= 0.0)
            & (var <= UNOBSERVED_VARIANCE) & (noise >= 0.0) & (noise <= UNOBSERVED_VARIANCE)
            & (np.abs(mu) <= MAX_INFLOW_VELOCITY) & (np.abs(rho) < 1.0)
            & (np.abs(omega) <= MAX_ANGULAR_VELOCITY))


def checked(estimate):
    """``estimate`` (a RotorEstimate), or INVALID_INPUT with neutral numbers if any number
    the fusion reads is not finite or out of its range (a variance below 0 or above the
    unobserved 1e6, a correlation of magnitude 1 or more, |V_p| or |model error| above
    1e3 m/s, |omega| above 1e5 rad/s)."""
    e = estimate
    if _good(e.inflow_velocity, e.inflow_velocity_variance, e.inflow_velocity_noise_variance,
             e.inflow_velocity_model_error, e.inflow_velocity_correlation, e.angular_velocity):
        return e
    return e._replace(status=int(RotorStatus.INVALID_INPUT), **_BAD_NUMBERS)


_CHECKED = ("inflow_velocity", "inflow_velocity_variance", "inflow_velocity_noise_variance",
            "inflow_velocity_model_error", "inflow_velocity_correlation", "angular_velocity")


#: checked_batches checks arrays of at least this many rows compiled, rotor by rotor
#: (shorter ones, e.g. a node's batch of 10 samples, with a few array operations over
#: them all stacked: a compiled call per rotor costs more there).
COMPILED_CHECK_ROWS = 512


def checked_batches(estimates: Sequence[dict[str, np.ndarray]]
                    ) -> list[dict[str, np.ndarray]]:
    """:func:`checked_batch` of every rotor's arrays: the same arrays when every number is
    usable (the usual case: one compiled pass over each rotor's long arrays,
    :func:`..compiled.fusion_input.all_usable`, or one check over short ones stacked),
    else each rotor's checked."""
    if len(np.asarray(estimates[0]["status"])) >= COMPILED_CHECK_ROWS:
        good = all(_all_good(e) for e in estimates)
    else:
        try:
            good = bool(_good(*(np.array([e[k] for e in estimates], dtype=float)
                                for k in _CHECKED)).all())
        except ValueError:  # arrays of different lengths: each on its own
            good = False
    if good:
        return list(estimates)
    return [checked_batch(e) for e in estimates]


def _all_good(estimate: dict[str, np.ndarray]) -> bool:
    """Is :func:`_good` true for every row of ``estimate``'s arrays (of one length)?"""
    columns = [kernel_array(estimate[k]) for k in _CHECKED]
    if any(len(c) != len(columns[0]) for c in columns):
        return False
    return all_usable(*columns, MAX_INFLOW_VELOCITY, UNOBSERVED_VARIANCE, MAX_ANGULAR_VELOCITY)


def checked_batch(estimate: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """:func:`checked` over arrays (a new dict where a row is replaced)."""
    e = estimate
    good = _good(*(np.asarray(e[k], dtype=float) for k in _CHECKED))
    if good.all():
        return e
    out = dict(e)
    out["status"] = np.where(good, e["status"], RotorStatus.INVALID_INPUT).astype(
        np.asarray(e["status"]).dtype)
    for name, value in _BAD_NUMBERS.items():
        out[name] = np.where(good, e[name], value)
    return out


def held(last: WindSample, status: WindStatus) -> WindSample:
    """The last numbers with ``status`` and unobserved variances (not fresh)."""
    return last._replace(status=int(status), rotors_used=0, **_UNOBSERVED_FIELDS)


def direction(velocity, covariance) -> tuple[float, float, float, float]:
    """(azimuth, elevation, their variances) of the direction the air comes from, u =
    -velocity / |velocity| (azimuth about body z from body x, elevation towards body z)
    [rad, rad^2], first order from the velocity's row-major 3x3 covariance; for no
    airflow, or a variance beyond the unobserved one, the unobserved variance."""
    qx, qy, qz = (-x for x in velocity)
    h2 = qx * qx + qy * qy
    r2 = h2 + qz * qz
    if h2 <= 1e-12:
        return 0.0, (math.copysign(0.5 * math.pi, qz) if r2 > 1e-12 else 0.0), \
            UNOBSERVED_VARIANCE, UNOBSERVED_VARIANCE
    h = math.sqrt(h2)
    az, el = math.atan2(qy, qx), math.atan2(qz, h)
    C = covariance
    g_az = (-qy / h2, qx / h2, 0.0)
    g_el = (-qx * qz / (h * r2), -qy * qz / (h * r2), h / r2)
    var = []
    for g in (g_az, g_el):
        total = 0.0
        for i in range(3):
            row = 0.0
            for j in range(3):
                row = row + C[3 * i + j] * g[j]
            total = total + g[i] * row
        var.append(min(total, UNOBSERVED_VARIANCE))
    return az, el, var[0], var[1]


def direction_batch(velocity: np.ndarray, covariance: np.ndarray):
    """:func:`direction` over arrays: velocity (N, 3), covariance (N, 9)."""
    az, el, flat, g_az, g_el = direction_gradients(velocity)
    C = np.asarray(covariance, dtype=float).reshape(-1, 3, 3)
    out = []
    for g in (g_az, g_el):
        var = np.einsum("ni,nij,nj->n", g, C, g)
        out.append(np.where(flat, UNOBSERVED_VARIANCE, np.minimum(var, UNOBSERVED_VARIANCE)))
    return az, el, out[0], out[1]


def direction_gradients(velocity: np.ndarray):
    """(azimuth, elevation, flat, g_az, g_el) of :func:`direction` over arrays: the angles,
    where the air has no horizontal direction (``flat``: the variances are the unobserved
    one there), and the angles' gradients (N, 3) in the air velocity q = -velocity."""
    q = -np.asarray(velocity, dtype=float)
    qx, qy, qz = q[:, 0], q[:, 1], q[:, 2]
    h2 = qx * qx + qy * qy
    r2 = h2 + qz * qz
    flat = h2 <= 1e-12
    h2s = np.where(flat, 1.0, h2)
    h = np.sqrt(h2s)
    r2s = np.where(flat, 1.0, r2)
    az = np.where(flat, 0.0, np.arctan2(qy, qx))
    el = np.where(flat, np.where(r2 > 1e-12, np.copysign(0.5 * np.pi, qz), 0.0),
                  np.arctan2(qz, np.sqrt(h2)))
    g_az = np.stack((-qy / h2s, qx / h2s, np.zeros_like(qx)), axis=1)
    g_el = np.stack((-qx * qz / (h * r2s), -qy * qz / (h * r2s), h / r2s), axis=1)
    return az, el, flat, g_az, g_el


def first_order(coefficient: np.ndarray, drive: np.ndarray, start) -> np.ndarray:
    """y[k] = coefficient[k] y[k-1] + drive[k], y[-1] = ``start``: linear filters over the
    runs of constant coefficient (:func:`..recursion.recursion`: the per-sample
    recursions to rounding).

    ``drive`` (n,) with a float ``start``, or (n, F) with ``start`` (F,): F filters of the
    same coefficient at once (each column's numbers are those of its own 1-D call)."""
    drive = np.asarray(drive, dtype=float)
    n = len(drive)
    out = np.empty(drive.shape)
    if n == 0:
        return out
    coefficient = np.asarray(coefficient, dtype=float)
    y = np.asarray(start, dtype=float)
    k0 = coefficient[0]
    bounds = np.flatnonzero(coefficient[1:] != coefficient[:-1]) + 1 if \
        (coefficient != k0).any() else ()
    a = 0
    for b in (*bounds, n):
        k = float(coefficient[a])
        out[a:b] = recursion(k, drive[a:b], y)
        y = out[b - 1]
        a = b
    return out


def hold_batch(out: dict[str, np.ndarray], mask: np.ndarray, status: np.ndarray,
               last: WindSample) -> None:
    """:func:`held` over arrays: where ``mask``, the numbers of the latest sample not in
    ``mask`` (``last`` before the first one), with ``status`` and unobserved variances."""
    n = len(mask)
    idx = np.maximum.accumulate(np.where(~mask, np.arange(n), -1)) if n else np.zeros(0, int)
    before = idx < 0
    src = np.maximum(idx, 0)
    for name in ("speed", "angle", "velocity", "azimuth", "elevation"):
        values = out[name][src]
        if before.any():
            values[before] = getattr(last, name)
        out[name][mask] = values[mask]
    out["status"][mask] = status[mask]
    out["rotors_used"][mask] = 0
    for name, value in _UNOBSERVED_FIELDS.items():
        out[name][mask] = value


def add_direction(out: dict[str, np.ndarray]) -> None:
    """Fill azimuth, elevation and their variances of batch outputs from their velocity
    and its covariance (:func:`direction_batch`)."""
    (out["azimuth"], out["elevation"], out["azimuth_variance"],
     out["elevation_variance"]) = direction_batch(out["velocity"], out["velocity_covariance"])


def last_sample(out: dict[str, np.ndarray]) -> WindSample:
    """The last row of batch outputs as a :class:`WindSample`."""
    return sample_at(out, -1)


def sample_at(out: dict[str, np.ndarray], k: int) -> WindSample:
    """Row ``k`` of batch outputs as a :class:`WindSample`."""
    values = {}
    for name in WindSample._fields:
        x = out[name][k]
        values[name] = tuple(x.tolist()) if np.ndim(x) else (
            int(x) if name in ("status", "rotors_used") else float(x))
    return WindSample(**values)


class FusionMethod(Protocol):
    """The interface of a fusion method (see the module docstring): estimates of its
    rotors, in the order of its configuration, in; one wind sample out."""

    last: WindSample

    def reset(self) -> None: ...

    def update(self, estimates) -> WindSample: ...

    def update_batch(self, estimates) -> dict[str, np.ndarray]: ...

    def held(self, status: WindStatus) -> WindSample: ...
