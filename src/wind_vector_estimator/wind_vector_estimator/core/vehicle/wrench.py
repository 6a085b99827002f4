"""The propulsion wrench of the rotors on the body, in the body frame.

Rotor i at r_i [m] (body frame) with unit thrust axis a_i, spin s_i (+1: the propeller
turns counter-clockwise about +a_i, i.e. its angular velocity is +|omega| a_i; -1:
clockwise), thrust F_i [N] and counter-torque Q_i >= 0 [N m] (the air's drag torque on
the propeller, which the motor balances; its reaction on the body is opposite to the
spin)::

    F   = sum_i F_i a_i                                        (eq. W1)
    tau = sum_i (r_i x a_i) F_i - s_i Q_i a_i                  (eq. W2)

about the body origin. Both are linear in x = (F_1..F_N, Q_1..Q_N): w = (F, tau) = G x,
G = [[a_i, 0], [r_i x a_i, -s_i a_i]] per rotor, so with independent rotors, and F_i
and Q_i of one rotor taken as independent (the thrust's error comes mostly from the
C_Q model through J, the torque's from the observer noise):

    Cov w = G diag(Var F_i, Var Q_i) G^T                       (eq. W3)

capped at the unobserved variance (1e6) per component, correlations kept.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from wind_vector_estimator.core import validation as v
from wind_vector_estimator.core.status import ROTOR_UNUSABLE, UNOBSERVED_VARIANCE, RotorStatus
from wind_vector_estimator.core.vehicle.covariance import capped


class WrenchStatus(IntEnum):
    """Status of a propulsion wrench (mirrored by wind_msgs/WrenchEstimate)."""

    OK = 0           # every rotor's estimate OK
    DEGRADED = 1     # a rotor's V_p is flagged (saturated, out of range, reverse flow):
                     # its thrust is from a clamped or poorly observed J, variance large
    UNAVAILABLE = 2  # a rotor's table has no thrust coefficient: its thrust is unknown
    STALE = 3        # a rotor's samples are missing: the last numbers, held
    INVALID = 4      # a rotor stalled, invalid input, or its observer converging


@dataclass(frozen=True)
class RotorGeometry:
    """Where the rotors are and how they turn.

    Attributes
    ----------
    positions : tuple of (x, y, z)
        r_i, hub position of each rotor in the body frame [m], each component in
        [-100, 100].
    axes : tuple of (x, y, z)
        a_i, thrust axis of each rotor (normalised here).
    spins : tuple of int
        s_i, +1 (counter-clockwise about +a_i) or -1 (clockwise).
    names : tuple of str
        The rotors, for messages.
    """

    positions: tuple[tuple[float, float, float], ...]
    axes: tuple[tuple[float, float, float], ...]
    spins: tuple[int, ...]
    names: tuple[str, ...] = ()

    def __post_init__(self):
        n = len(self.axes)
        names = self.names or tuple(f"rotor {i + 1}" for i in range(n))
        if not n or len(self.positions) != n or len(self.spins) != n or len(names) != n:
            raise v.ConfigError(f"positions ({len(self.positions)}), axes ({n}), spins "
                                f"({len(self.spins)}): give one of each per rotor")
        object.__setattr__(self, "names", tuple(names))
        object.__setattr__(self, "axes", tuple(v.unit_vector(f"{m}.axis", a)
                                               for m, a in zip(names, self.axes, strict=True)))
        for name, r, s in zip(names, self.positions, self.spins, strict=True):
            if len(r) != 3:
                raise v.ConfigError(f"{name}.position = {list(r)}: give [x, y, z] [m]")
            for k, x in enumerate(r):
                v.in_range(f"{name}.position[{k}]", x, -100.0, 100.0, "m")
            if s not in (-1, 1):
                raise v.ConfigError(f"{name}.spin = {s}: must be -1 (clockwise about the "
                                    "axis) or 1 (counter-clockwise)")

    def matrix(self) -> np.ndarray:
        """G (6, 2N) of eq. W3: columns F_1..F_N, then Q_1..Q_N."""
        n = len(self.axes)
        G = np.zeros((6, 2 * n))
        for i, (r, a, s) in enumerate(zip(self.positions, self.axes, self.spins,
                                          strict=True)):
            a = np.asarray(a, dtype=float)
            G[:3, i] = a
            G[3:, i] = np.cross(np.asarray(r, dtype=float), a)
            G[3:, n + i] = -s * a
        return G


def wrench_status(statuses: np.ndarray, available: np.ndarray) -> np.ndarray:
    """WrenchStatus per row of the rotors' statuses and thrust availability (M, N):
    :func:`wrench_status_columns` of their columns."""
    statuses = np.asarray(statuses)
    available = np.broadcast_to(np.asarray(available, dtype=bool), statuses.shape)
    rows = statuses.reshape(-1, statuses.shape[-1])
    have = available.reshape(rows.shape)
    return wrench_status_columns(list(rows.T), list(have.T)).reshape(statuses.shape[:-1])


#: WrenchStatus of one rotor's status (0-255) alone, ordered so that the worst rotor's
#: is the row's (INVALID > DEGRADED > OK).
_STATUS_OF_ROTOR = np.array([WrenchStatus.INVALID if s in {int(u) for u in ROTOR_UNUSABLE}
                             else WrenchStatus.OK if s == RotorStatus.OK
                             else WrenchStatus.DEGRADED for s in range(256)], dtype=np.uint8)


def wrench_status_columns(statuses: Sequence[np.ndarray], available: Sequence[np.ndarray]
                          ) -> np.ndarray:
    """:func:`wrench_status` of the rotors' columns (one array (M,) of integer statuses,
    and one of thrust availability, per rotor): the worst rotor's, UNAVAILABLE where a
    rotor has no thrust."""
    out = _rotor_codes(statuses[0])
    have = np.array(available[0], dtype=bool)
    for s, a in zip(statuses[1:], available[1:], strict=True):
        np.maximum(out, _rotor_codes(s), out=out)
        have &= np.asarray(a, dtype=bool)
    out[~have] = WrenchStatus.UNAVAILABLE
    return out


def _rotor_codes(status) -> np.ndarray:
    """:data:`_STATUS_OF_ROTOR` of integer statuses (a value beyond 0-255: DEGRADED, as
    :func:`wrench_status` has it: not OK, not unusable)."""
    s = np.asarray(status)
    if s.dtype == np.uint8:
        return _STATUS_OF_ROTOR[s]
    inside = (s >= 0) & (s <= 255)
    return np.where(inside, _STATUS_OF_ROTOR[np.where(inside, s, 0)],
                    WrenchStatus.DEGRADED).astype(np.uint8)


_UNUSABLE = frozenset(int(s) for s in ROTOR_UNUSABLE)


def wrench_status_one(statuses: Sequence[int], available: Sequence[bool]) -> int:
    """:func:`wrench_status` of one stamp (plain Python, the same rule)."""
    if not all(available):
        return int(WrenchStatus.UNAVAILABLE)
    if any(int(s) in _UNUSABLE for s in statuses):
        return int(WrenchStatus.INVALID)
    if any(int(s) != RotorStatus.OK for s in statuses):
        return int(WrenchStatus.DEGRADED)
    return int(WrenchStatus.OK)


class PropulsionWrench:
    """Eqs. W1-W3 over rows of the rotors' loads (one row per stamp)."""

    def __init__(self, geometry: RotorGeometry):
        self.geometry = geometry
        self.G = geometry.matrix()
        self._outer = np.einsum("ik,jk->kij", self.G, self.G).reshape(self.G.shape[1], 36)
        self._GT = self.G.T
        self._G2T = (self.G * self.G).T

    def compute(self, thrust, thrust_variance, counter_torque, counter_torque_variance,
                variances_only: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """(wrench (M, 6) = (F [N], tau [N m]), covariance (M, 6, 6)) of arrays (M, N);
        ``variances_only``: the covariance's diagonal (M, 6) instead (capped as the
        covariance is: min(variance, 1e6)), without the full matrices."""
        x = np.concatenate([np.atleast_2d(thrust).T, np.atleast_2d(counter_torque).T])
        var = np.concatenate([np.atleast_2d(thrust_variance).T,
                              np.atleast_2d(counter_torque_variance).T])
        return self.compute_rows(x, var, variances_only)

    def compute_rows(self, loads: np.ndarray, variances: np.ndarray,
                     variances_only: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`compute` of the loads x = (F_1..F_N, Q_1..Q_N) and their variances as
        rows (2N, M) (each row one rotor's column, contiguous)."""
        x = np.asarray(loads, dtype=float).T
        var = np.asarray(variances, dtype=float).T
        # np.dot of the (M, 2N) transposed rows: one BLAS product, the numbers of x @ G'
        w = np.dot(x, self._GT)
        if variances_only:
            return w, np.minimum(np.dot(var, self._G2T), UNOBSERVED_VARIANCE)
        # G diag(var) G' = sum_k var_k g_k g_k': one product with the columns' outer products
        cov = np.dot(var, self._outer).reshape(var.shape[:-1] + (6, 6))
        return w, capped(cov)

    def compute_one(self, thrust: Sequence[float], thrust_variance: Sequence[float],
                    counter_torque: Sequence[float], counter_torque_variance: Sequence[float]
                    ) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`compute` of one stamp: (wrench (6,), covariance (6, 6)) (the same
        products; sums in another order differ by rounding, about 1e-16 relative)."""
        x = np.concatenate([np.asarray(thrust, float), np.asarray(counter_torque, float)])
        var = np.concatenate([np.asarray(thrust_variance, float),
                              np.asarray(counter_torque_variance, float)])
        G = self.G
        return G @ x, capped((G * var) @ G.T)
