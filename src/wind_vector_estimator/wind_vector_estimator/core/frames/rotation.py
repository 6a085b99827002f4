"""Unit quaternions (x, y, z, w), as geometry_msgs/Quaternion, and rotations.

A quaternion q of a pose in nav_msgs/Odometry rotates vectors of the child (body) frame
into the parent (odom) frame: v_odom = R(q) v_body.
"""

from __future__ import annotations

import math

import numpy as np

#: Quaternions shorter than this are not rotations (invalid input).
MIN_NORM = 1e-6


def normalized(q) -> np.ndarray:
    """q / |q|; ValueError if q is not finite or (nearly) zero."""
    q = np.asarray(q, dtype=float)
    n = float(np.linalg.norm(q))
    if not math.isfinite(n) or n < MIN_NORM:
        raise ValueError(f"quaternion {q.tolist()} is not a rotation (norm {n:g})")
    return q / n


def matrix(q) -> np.ndarray:
    """Rotation matrix R(q) of a unit quaternion (x, y, z, w)."""
    x, y, z, w = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def multiply(a, b) -> np.ndarray:
    """Hamilton product a b (R(a b) = R(a) R(b))."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz])


def from_rotation_vector(phi) -> np.ndarray:
    """exp(phi / 2): the rotation by |phi| [rad] about phi / |phi|."""
    phi = np.asarray(phi, dtype=float)
    angle = float(np.linalg.norm(phi))
    if angle < 1e-12:
        return normalized(np.array([0.5 * phi[0], 0.5 * phi[1], 0.5 * phi[2], 1.0]))
    s = math.sin(0.5 * angle) / angle
    return np.array([s * phi[0], s * phi[1], s * phi[2], math.cos(0.5 * angle)])


def from_euler(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """q = Rz(yaw) Ry(pitch) Rx(roll) (REP-103 fixed-axis roll, pitch, yaw) [rad]."""
    return multiply(multiply(from_rotation_vector([0.0, 0.0, yaw]),
                             from_rotation_vector([0.0, pitch, 0.0])),
                    from_rotation_vector([roll, 0.0, 0.0]))


def slerp(a, b, f: float) -> np.ndarray:
    r"""Spherical linear interpolation of unit quaternions, the shorter way round.

    q(f) = a (a^{-1} b)^f: at f = 0 a, at f = 1 b (or -b: the same rotation), rotating
    at a constant rate about one axis in between.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    d = float(a @ b)
    if d < 0.0:  # q and -q are one rotation: take the shorter arc
        b, d = -b, -d
    if d > 1.0 - 1e-12:
        return normalized(a + f * (b - a))
    theta = math.acos(min(d, 1.0))
    s = math.sin(theta)
    return (math.sin((1.0 - f) * theta) / s) * a + (math.sin(f * theta) / s) * b


def skew(v) -> np.ndarray:
    """[v]x, the matrix of the cross product: [v]x u = v x u."""
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
