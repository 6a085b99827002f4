r"""The vehicle's odometry at a given stamp: interpolated, extrapolated a little, or none.

An :class:`Odometry` sample is nav_msgs/Odometry's content in REP-105's frames: the
attitude q of the body in the odom frame (``header.frame_id``), the body's linear
velocity over the ground and its angular velocity, both in the body frame
(``child_frame_id``), with their covariances.

:func:`odometry_at` gives the odometry at a stamp t from the samples before
(``before``: stamp <= t) and after (``after``: stamp >= t) it:

* interpolated when both exist and are at most ``max_gap`` apart: the attitude by
  slerp, the velocity over the ground *in the odom frame* linearly (a vehicle flying
  straight while it yaws keeps its odom-frame velocity; its body-frame velocity turns),
  the covariances linearly (as odom-frame matrices);
* else extrapolated from the nearer of the two if it is at most ``max_extrapolation``
  from t: the attitude turned at the sample's angular velocity,
  q(t) = q_k exp(omega_k (t - t_k) / 2), the velocity over the ground held (in the
  odom frame, as the interpolation assumes it changes linearly there);
* else None (the caller reports STALE).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from wind_vector_estimator.core.frames import rotation
from wind_vector_estimator.core.timebase import NS_PER_S


class Odometry(NamedTuple):
    """One odometry sample (nav_msgs/Odometry in numbers).

    Attributes
    ----------
    stamp : int
        Its time [ns].
    orientation : ndarray (4,)
        Unit quaternion (x, y, z, w) of the body in the odom frame (R(q): body -> odom).
    velocity : ndarray (3,)
        Linear velocity of the body over the ground, body frame [m/s].
    velocity_covariance : ndarray (3, 3)
        Its covariance, body frame [m^2/s^2].
    angular_velocity : ndarray (3,)
        Angular velocity of the body, body frame [rad/s] (extrapolates the attitude).
    orientation_covariance : ndarray (3, 3)
        Covariance of the attitude as a small rotation about the odom frame's fixed x, y,
        z axes [rad^2] (nav_msgs/Odometry's pose covariance, lower-right block).
    rotation : ndarray (3, 3)
        R(q), body -> odom.
    odom_velocity, odom_velocity_covariance : ndarray (3,), (3, 3)
        ``velocity`` and its covariance in the odom frame, R v and R S R' (a sample is
        used by every wind sample around it: converted once).
    """

    stamp: int
    orientation: np.ndarray
    velocity: np.ndarray
    velocity_covariance: np.ndarray
    angular_velocity: np.ndarray
    orientation_covariance: np.ndarray
    rotation: np.ndarray
    odom_velocity: np.ndarray
    odom_velocity_covariance: np.ndarray


class Frame(NamedTuple):
    """The odometry at a wind sample's stamp, in the odom frame.

    ``rotation``: R body -> odom; ``velocity``: the body's velocity over the ground,
    odom frame [m/s]; ``velocity_covariance`` [m^2/s^2] and ``orientation_covariance``
    [rad^2], odom frame; ``extrapolated``: True when not interpolated between two samples.
    """

    rotation: np.ndarray
    velocity: np.ndarray
    velocity_covariance: np.ndarray
    orientation_covariance: np.ndarray
    extrapolated: bool


def make_odometry(stamp: int, orientation, velocity, velocity_covariance=None,
                  angular_velocity=None, orientation_covariance=None) -> Odometry:
    """An :class:`Odometry` from numbers, checked: ValueError if the attitude is not a
    rotation or a number is not finite. A covariance with a negative or non-finite
    diagonal (unknown, e.g. -1 in some drivers) is rejected the same way."""
    q = rotation.normalized(orientation)
    v = np.asarray(velocity, dtype=float).reshape(3)
    w = np.zeros(3) if angular_velocity is None else \
        np.asarray(angular_velocity, dtype=float).reshape(3)
    covs = []
    for name, c in (("velocity_covariance", velocity_covariance),
                    ("orientation_covariance", orientation_covariance)):
        c = np.zeros((3, 3)) if c is None else np.asarray(c, dtype=float).reshape(3, 3)
        if not np.all(np.isfinite(c)) or np.any(np.diag(c) < 0.0):
            raise ValueError(f"{name} {c.ravel().tolist()}: not a covariance (finite, "
                             "non-negative diagonal)")
        covs.append(0.5 * (c + c.T))
    if not (np.all(np.isfinite(v)) and np.all(np.isfinite(w))):
        raise ValueError(f"velocity {v.tolist()} / angular velocity {w.tolist()}: not finite")
    R = rotation.matrix(q)
    return Odometry(int(stamp), q, v, covs[0], w, covs[1], R, R @ v, R @ covs[0] @ R.T)


def _frame(o: Odometry, dt: float, extrapolated: bool) -> Frame:
    R = o.rotation if dt == 0.0 else rotation.matrix(rotation.normalized(
        rotation.multiply(o.orientation, rotation.from_rotation_vector(o.angular_velocity * dt))))
    # the velocity is held in the odom frame
    return Frame(R, o.odom_velocity, o.odom_velocity_covariance, o.orientation_covariance,
                 extrapolated)


def odometry_at(t: int, before: Odometry | None, after: Odometry | None, max_gap: float,
                max_extrapolation: float) -> Frame | None:
    """The odometry at stamp ``t`` [ns] (see the module docstring); None if there is none
    within the limits [s]."""
    if before is not None and after is not None and \
            (after.stamp - before.stamp) <= max_gap * NS_PER_S:
        if after.stamp == before.stamp:
            return _frame(before, 0.0, False)
        f = (t - before.stamp) / (after.stamp - before.stamp)
        q = rotation.slerp(before.orientation, after.orientation, f)
        velocity = (1.0 - f) * before.odom_velocity + f * after.odom_velocity
        cov = (1.0 - f) * before.odom_velocity_covariance + f * after.odom_velocity_covariance
        att = (1.0 - f) * before.orientation_covariance + f * after.orientation_covariance
        return Frame(rotation.matrix(q), velocity, cov, att, False)
    candidates = [o for o in (before, after) if o is not None]
    if not candidates:
        return None
    nearest = min(candidates, key=lambda o: abs(t - o.stamp))
    dt = (t - nearest.stamp) / NS_PER_S
    if abs(dt) > max_extrapolation or not math.isfinite(dt):
        return None
    return _frame(nearest, dt, True)
