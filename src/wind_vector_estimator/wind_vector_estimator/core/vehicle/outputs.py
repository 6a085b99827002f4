"""The fusion's vehicle outputs at each stamp: the propulsion wrench and the wind force.

The fusion node gets each rotor's loads (thrust, counter-torque and their variances) with
its airflow estimate; :class:`VehicleOutputs` keeps them by stamp until the wind of that
stamp is published, then gives the wrench of all rotors at that stamp (eqs. W1-W3) and
the drag force of the fused air velocity (eqs. D1-D2). wind_replay computes the same over
a log's aligned rows with :meth:`VehicleOutputs.wrench_batch` and
:meth:`VehicleOutputs.force_batch` (the same arithmetic, one row or many).

A stamp at which a rotor's loads are missing (the wind is STALE) gives the last wrench,
held, STALE, with the unobserved covariance. Stamps jumping back by more than
``restart_jump`` start a new run (the buffer is cleared).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from wind_vector_estimator.core.compiled.coefficients import kernel_array
from wind_vector_estimator.core.compiled.drag import repeats
from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE, RotorStatus
from wind_vector_estimator.core.vehicle.drag import DragConfig, DragModel
from wind_vector_estimator.core.vehicle.wrench import (
    PropulsionWrench,
    RotorGeometry,
    WrenchStatus,
    wrench_status,
    wrench_status_columns,
    wrench_status_one,
)

#: The wrench before the first stamp, or held.
UNOBSERVED_WRENCH = UNOBSERVED_VARIANCE * np.eye(6)


class VehicleOutputs:
    """Per-stamp wrench (if ``geometry``) and wind force (if ``drag``)."""

    def __init__(self, geometry: RotorGeometry | None, drag: DragConfig | None,
                 restart_jump_ns: int = 500_000_000):
        self.geometry = geometry
        self.rotors = geometry.names if geometry is not None else ()
        self.wrench = PropulsionWrench(geometry) if geometry is not None else None
        self.drag = DragModel(drag) if drag is not None else None
        self.restart_jump_ns = restart_jump_ns
        self._pending: dict[int, dict[str, tuple]] = {}
        self._newest: dict[str, int] = {}  # per rotor, as the fusion's pairing
        self._force_last: tuple | None = None  # ((velocity, covariance), force, covariance)
        self.last_wrench = (int(WrenchStatus.INVALID), np.zeros(6), UNOBSERVED_WRENCH.copy())

    # ------------------------------------------------------------------ per stamp
    def add(self, rotor: str, stamp: int, status: int, thrust: float, thrust_variance: float,
            counter_torque: float, counter_torque_variance: float,
            thrust_available: bool) -> None:
        """One rotor's loads at ``stamp`` [ns] (ignored for a rotor not in the geometry).
        Numbers that are not finite or a negative variance (anything can arrive in a
        message) count as an invalid input: thrust and torque 0 with variance 1e6."""
        if self.wrench is None or rotor not in self.rotors:
            return
        numbers = (thrust, thrust_variance, counter_torque, counter_torque_variance)
        if not all(math.isfinite(x) for x in numbers) or thrust_variance < 0.0 or \
                counter_torque_variance < 0.0:
            status = int(RotorStatus.INVALID_INPUT)
            thrust, counter_torque = 0.0, 0.0
            thrust_variance = counter_torque_variance = UNOBSERVED_VARIANCE
        # a new run when this rotor's own stamps jump back (one lagging behind the others
        # is no new run: the fusion's rule, core/fusion/pipeline.py)
        newest = self._newest.get(rotor)
        if newest is not None and newest - stamp > self.restart_jump_ns:
            self._pending.clear()
            self._newest.clear()
            newest = None
        self._newest[rotor] = stamp if newest is None else max(newest, stamp)
        self._pending.setdefault(stamp, {})[rotor] = (
            int(status), float(thrust), float(thrust_variance), float(counter_torque),
            float(counter_torque_variance), bool(thrust_available))

    def wrench_at(self, stamp: int, stale: bool = False
                  ) -> tuple[int, np.ndarray, np.ndarray]:
        """(WrenchStatus, wrench (6,), covariance (6, 6)) at ``stamp`` [ns]; the loads of
        this and earlier stamps are dropped."""
        row = self._pending.pop(stamp, {})
        for old in [s for s in self._pending if s < stamp]:
            del self._pending[old]
        if stale or len(row) != len(self.rotors):
            _, w, _ = self.last_wrench
            self.last_wrench = (int(WrenchStatus.STALE), w, UNOBSERVED_WRENCH.copy())
            return self.last_wrench
        status, thrust, var_f, torque, var_q, available = zip(
            *(row[r] for r in self.rotors), strict=True)
        w, cov = self.wrench.compute_one(thrust, var_f, torque, var_q)
        self.last_wrench = (wrench_status_one(status, available), w, cov)
        return self.last_wrench

    def wrench_aligned(self, stamps: np.ndarray, rotors: dict[str, dict[str, np.ndarray]],
                       rows) -> list[tuple[int, np.ndarray, np.ndarray]]:
        """[(WrenchStatus, wrench (6,), covariance (6, 6))] at ``stamps[rows]`` of every
        rotor's loads at all ``stamps`` [ns] (dicts by rotor name of arrays: status,
        thrust, thrust_variance, counter_torque, counter_torque_variance,
        thrust_available): :meth:`add` of each rotor's sample and :meth:`wrench_at` at
        those stamps (the fusion's aligned batches: every rotor at every stamp, none
        STALE; the wrench is asked only where published). The loads of the other stamps
        are not kept."""
        out = []
        columns = {r: [np.asarray(x[k]) for k in (
            "status", "thrust", "thrust_variance", "counter_torque", "counter_torque_variance",
            "thrust_available")] for r, x in rotors.items()}
        for k in rows:
            stamp = int(stamps[k])
            for rotor, (status, f, var_f, q, var_q, available) in columns.items():
                self.add(rotor, stamp, int(status[k]), float(f[k]), float(var_f[k]),
                         float(q[k]), float(var_q[k]), bool(available[k]))
            out.append(self.wrench_at(stamp))
        end = int(stamps[-1])
        for old in [s for s in self._pending if s <= end]:
            del self._pending[old]
        for rotor in self.rotors:
            newest = self._newest.get(rotor)
            self._newest[rotor] = end if newest is None else max(newest, end)
        return out

    def force_of(self, velocity: Sequence[float], velocity_covariance: Sequence[float],
                 status: int) -> tuple[int, np.ndarray, np.ndarray]:
        """(status of the wind, force (3,), covariance (3, 3)) of one wind sample. A held
        sample (STALE, DEGRADED: the same numbers again) reuses the last result."""
        key = (tuple(velocity), tuple(velocity_covariance))
        if self._force_last is None or self._force_last[0] != key:
            self._force_last = (key, *self.drag.force_one(velocity, velocity_covariance))
        _, f, cov = self._force_last
        return int(status), f.copy(), cov.copy()

    # ---------------------------------------------------------------------- batch
    def wrench_batch(self, status, thrust, thrust_variance, counter_torque,
                     counter_torque_variance, thrust_available, variances_only: bool = False
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(WrenchStatus (M,), wrench (M, 6), covariance (M, 6, 6)) of arrays (M, N) in the
        order of the geometry's rotors (``variances_only``: its diagonal (M, 6))."""
        w, cov = self.wrench.compute(thrust, thrust_variance, counter_torque,
                                     counter_torque_variance, variances_only)
        return wrench_status(status, thrust_available), w, cov

    def wrench_of_rotors(self, rotors: dict[str, dict[str, np.ndarray]],
                         variances_only: bool = False
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`wrench_batch` of the rotors' estimate arrays (dicts by rotor name with
        the RotorEstimate and RotorLoads fields)."""
        by_rotor = [rotors[r] for r in self.rotors]
        loads = np.array([r["thrust"] for r in by_rotor] + [r["counter_torque"]
                                                            for r in by_rotor], dtype=float)
        variances = np.array([r["thrust_variance"] for r in by_rotor]
                             + [r["counter_torque_variance"] for r in by_rotor], dtype=float)
        w, cov = self.wrench.compute_rows(loads, variances, variances_only)
        status = wrench_status_columns([r["status"] for r in by_rotor],
                                       [r["thrust_available"] for r in by_rotor])
        return status, w, cov

    def force_batch(self, wind: dict[str, np.ndarray]
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(status (M,), force (M, 3), covariance (M, 3, 3)) of a batch of wind samples
        (the fields of WindSample as arrays)."""
        vel = np.asarray(wind["velocity"], dtype=float)
        if vel.ndim != 2 or vel.shape[1] != 3:
            raise ValueError(f"velocity of shape {vel.shape}: give (M, 3) [m/s]")
        vel = kernel_array(vel).reshape(len(vel), 3)
        flat = kernel_array(wind["velocity_covariance"]).reshape(len(vel), 9)
        # a row that repeats the one before (a held sample) reuses its result, as force_of
        fresh = np.empty(len(vel), dtype=bool)
        if repeats(vel, flat, fresh) == len(vel):
            f, cov = self.drag.force(vel, flat)
        else:
            f, cov = self.drag.force(vel[fresh], flat[fresh])
            source = np.cumsum(fresh) - 1
            f, cov = f[source], cov[source]
        return np.asarray(wind["status"]).astype(np.uint8), f, cov
