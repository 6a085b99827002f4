r"""The wind over the ground from the air velocity relative to the body and the odometry.

Signs (all velocities in one frame; REP-103 axes, REP-105 frames):

* the estimate's ``velocity`` v_air is the velocity of the air *relative to the body*,
  in the body frame (where the air goes: flying forward at 3 m/s in still air, it is
  (-3, 0, 0));
* the odometry gives the body's velocity over the ground v_body (body frame) and the
  rotation R body -> odom;
* the wind over the ground (the air's velocity relative to the ground, odom frame) is

  .. math:: w = R v_{air} + R v_{body},

  so the example gives w = 0. Its covariance, to first order,

  .. math:: \Sigma_w = R \Sigma_{air} R^T + R \Sigma_{v} R^T + [w]_\times \Sigma_\theta
            [w]_\times^T,

  with the odometry's velocity covariance Sigma_v (body frame) and, if enabled, its
  attitude covariance Sigma_theta (small rotations about the odom axes).

Lag: the body-frame estimate at t is an average over the recent past (the observers'
and the fusion's group delay d, about sum 1/p_i of the observer's poles plus
lambda / (1 - lambda) T of the fusion): it is the air relative to the body of about
t - d, in the body's attitude of then. On a turning vehicle, rotating it with the
attitude of t turns it by omega d too far (20 deg/s and 0.2 s: 4 deg, 7 % of the
airflow). With ``estimate_lag`` = d the odometry is taken at tau = t - d, so w is the
wind of t - d (stamped t, as its estimate); 0: tau = t.

Stamp-driven (:class:`WorldWindTransform`): a wind sample at t waits for the first
odometry sample at or after tau; with it, and the last one at or before tau, the
odometry at tau is interpolated
(:func:`~wind_vector_estimator.core.frames.odometry.odometry_at`). A sample after tau
counts only if it is at most ``timeout`` after tau; when the wind stamps pass
t + ``timeout`` without one, the wind sample is decided with the sample before tau
alone (extrapolated at most ``max_extrapolation``, else STALE). So the
output depends only on the stamps (not on which of the two topics arrived first)
provided the odometry arrives within ``timeout`` of the wind of the same stamp.
STALE: no odometry within the limits; the last world velocity is held with the
variance 1e6 (``UNOBSERVED_VARIANCE``) on its diagonal, never the last numbers as if
fresh. A wind sample with a number that is not finite gives INVALID, held the same
way. Otherwise the status is the wind estimate's.
"""

from __future__ import annotations

from bisect import bisect_left, bisect_right
from collections import deque
from dataclasses import dataclass
from typing import Any, ClassVar, NamedTuple

import numpy as np

from wind_vector_estimator.core import validation as v
from wind_vector_estimator.core.frames.odometry import Frame, Odometry, odometry_at
from wind_vector_estimator.core.frames.rotation import skew
from wind_vector_estimator.core.fusion.base import UNOBSERVED_COVARIANCE
from wind_vector_estimator.core.rotor.gate import InputLimits
from wind_vector_estimator.core.status import WindStatus
from wind_vector_estimator.core.timebase import NS_PER_S

UNOBSERVED_3X3 = UNOBSERVED_COVARIANCE


@dataclass(frozen=True)
class WorldWindConfig:
    """Settings of the world-frame wind.

    Attributes
    ----------
    timeout : float
        A wind sample waits this long (in stamp time: until a wind sample this much
        newer arrives) for an odometry sample at or after its stamp [s]; in (0, 10].
        Default 0.25 (a 50 Hz period plus the stalls of a loaded machine).
    max_gap : float
        Two odometry samples further apart are not interpolated between [s]; in
        (0, 10]. Default 0.1.
    max_extrapolation : float
        How far from the nearest odometry sample a wind sample may be when it cannot be
        interpolated [s]; beyond, STALE; in [0, 1]. Default 0.02.
    orientation_covariance : bool
        Add the odometry's attitude covariance to the wind's (first order). Default True.
    restart_jump : float
        Stamps jumping back by more than this start a new run [s]; in (0, 1e4].
        Default 0.5.
    max_odometry : int
        Odometry samples kept when no wind sample needs them [-]; in [2, 1e6].
        Default 10000.
    estimate_lag : float
        The group delay d of the body-frame estimate: the odometry is taken at t - d
        [s]; in [0, 10]. Default 0.
    """

    timeout: float = 0.25
    max_gap: float = 0.1
    max_extrapolation: float = 0.02
    orientation_covariance: bool = True
    restart_jump: float = 0.5
    max_odometry: int = 10000
    estimate_lag: float = 0.0

    RANGES: ClassVar[dict[str, tuple[v.Interval, str]]] = {
        "timeout": (v.Interval(0.0, 10.0, low_open=True), "s"),
        "max_gap": (v.Interval(0.0, 10.0, low_open=True), "s"),
        "max_extrapolation": (v.Interval(0.0, 1.0), "s"),
        "restart_jump": InputLimits.RANGES["restart_jump"],
        "max_odometry": (v.Interval(2, 1e6), ""),
        "estimate_lag": (v.Interval(0.0, 10.0), "s"),
    }

    def __post_init__(self):
        v.check_ranges(self, self.RANGES)


class WorldWind(NamedTuple):
    """The wind over the ground at a wind sample's stamp (odom frame).

    ``status``: WindStatus (STALE: no odometry; else the wind estimate's);
    ``velocity`` [m/s]: the wind over the ground, w = R v_air + R v_body;
    ``velocity_covariance``: row-major 3x3 [m^2/s^2]; ``extrapolated``: the odometry
    was extrapolated (not interpolated) to the stamp.
    """

    status: int
    velocity: tuple[float, float, float]
    velocity_covariance: tuple[float, ...]
    extrapolated: bool = False


def world_wind(status: int, air_velocity, air_covariance, frame: Frame,
               orientation_covariance: bool = True) -> WorldWind:
    """w = R v_air + v_body,odom and its covariance (module docstring)."""
    R = frame.rotation
    va = np.asarray(air_velocity, dtype=float)
    Sa = np.asarray(air_covariance, dtype=float).reshape(3, 3)
    w = R @ va + frame.velocity
    S = R @ Sa @ R.T + frame.velocity_covariance
    if orientation_covariance:
        W = skew(w)
        S = S + W @ frame.orientation_covariance @ W.T
    S = 0.5 * (S + S.T)
    return WorldWind(int(status), tuple(float(x) for x in w),
                     tuple(float(x) for x in S.ravel()), frame.extrapolated)


class WorldWindTransform:
    """Stamp-driven pairing of wind samples with the odometry (module docstring).

    Feed :meth:`on_odometry` and :meth:`on_wind` as the samples arrive; each returns the
    decided wind samples, in stamp order, as ``(key, stamp, WorldWind or None)`` (None:
    a wind sample at or before the last one, dropped as late). ``key`` is the caller's
    (the replay's row index). :meth:`run_batch` is the same over whole arrays.
    """

    def __init__(self, config: WorldWindConfig):
        self.config = config
        self.timeout_ns = int(round(config.timeout * NS_PER_S))
        self.restart_ns = int(round(config.restart_jump * NS_PER_S))
        self.lag_ns = int(round(config.estimate_lag * NS_PER_S))
        self.odometry: list[Odometry] = []
        self.stamps: list[int] = []
        self.pending: deque = deque()
        self.last_wind: int | None = None
        self.held = (0.0, 0.0, 0.0)
        self.late_odometry = 0
        self.late_wind = 0
        self.restarts = 0
        self.counts = {"interpolated": 0, "extrapolated": 0, "stale": 0}

    # ------------------------------------------------------------------ input
    def on_odometry(self, o: Odometry) -> list:
        if self.stamps and o.stamp <= self.stamps[-1]:
            if self.stamps[-1] - o.stamp > self.restart_ns:
                self.stamps.clear()
                self.odometry.clear()
            else:
                self.late_odometry += 1
                return []
        self.odometry.append(o)
        self.stamps.append(o.stamp)
        if len(self.odometry) > self.config.max_odometry:
            del self.odometry[0], self.stamps[0]
        return self._decide(newest_wind=None)

    def on_wind(self, stamp: int, status: int, velocity, covariance, key: Any = None) -> list:
        out = []
        if self.last_wind is not None and stamp <= self.last_wind:
            if self.last_wind - stamp <= self.restart_ns:
                self.late_wind += 1
                return [(key, stamp, None)]
            out += self.flush()  # a new run: decide what waits with what there is
            self.restarts += 1
            self.odometry.clear()
            self.stamps.clear()
            self.held = (0.0, 0.0, 0.0)
        self.last_wind = stamp
        self.pending.append((key, stamp, status, velocity, covariance))
        return out + self._decide(newest_wind=stamp)

    def flush(self) -> list:
        """Decide every waiting wind sample now (end of the data)."""
        return self._decide(newest_wind=None, final=True)

    # ------------------------------------------------------------------ rules
    def _decide(self, newest_wind: int | None, final: bool = False) -> list:
        out = []
        while self.pending:
            key, t, status, velocity, covariance = self.pending[0]
            tau = t - self.lag_ns
            k = bisect_left(self.stamps, tau)
            after = self.odometry[k] if k < len(self.odometry) else None
            if after is not None and after.stamp - tau > self.timeout_ns:
                after = None  # too late to count: as if it had not come
            elif after is None and not final and (
                    newest_wind is None or newest_wind - t <= self.timeout_ns):
                break  # wait for the odometry after t
            j = bisect_right(self.stamps, tau) - 1
            before = self.odometry[j] if j >= 0 else None
            self.pending.popleft()
            out.append((key, t, self._world(status, velocity, covariance, tau, before, after)))
        self._prune()
        return out

    def _world(self, status, velocity, covariance, t, before, after) -> WorldWind:
        c = self.config
        if not (np.all(np.isfinite(velocity)) and np.all(np.isfinite(covariance))):
            return WorldWind(int(WindStatus.INVALID), self.held, UNOBSERVED_3X3, False)
        frame = odometry_at(t, before, after, c.max_gap, c.max_extrapolation)
        if frame is None:
            self.counts["stale"] += 1
            return WorldWind(int(WindStatus.STALE), self.held, UNOBSERVED_3X3, True)
        self.counts["extrapolated" if frame.extrapolated else "interpolated"] += 1
        result = world_wind(status, velocity, covariance, frame, c.orientation_covariance)
        self.held = result.velocity
        return result

    def _prune(self) -> None:
        """Keep the last odometry sample at or before the oldest wind stamp still to come
        (the newest decided one, or the oldest waiting) and everything after it."""
        if not self.stamps or self.last_wind is None:
            return
        oldest = (self.pending[0][1] if self.pending else self.last_wind) - self.lag_ns
        j = bisect_right(self.stamps, oldest) - 1
        if j > 0:
            del self.odometry[:j], self.stamps[:j]

    # ------------------------------------------------------------------ batch
    def run_batch(self, stamps, status, velocity, covariance,
                  odometry: list[Odometry]) -> dict[str, np.ndarray]:
        """The world wind of every wind row (``stamps`` [ns], ``status``, ``velocity``
        (n, 3), ``covariance`` (n, 9)), given every odometry sample, as the node would
        publish it with the odometry arriving in time: the two streams are fed merged
        in stamp order, then flushed. A row the node would drop as late gets the held
        velocity, INVALID, variances 1e6."""
        stamps = np.asarray(stamps, dtype=np.int64)
        n = len(stamps)
        o_stamps = np.array([o.stamp for o in odometry], dtype=np.int64)
        # odometry sample i goes in before the first wind row with stamp >= its own
        where = np.searchsorted(stamps, o_stamps, side="left") if n else \
            np.zeros(len(odometry), int)
        out_status = np.full(n, int(WindStatus.INVALID), dtype=np.int64)
        out_v = np.zeros((n, 3))
        out_c = np.tile(np.array(UNOBSERVED_3X3), (n, 1))
        extrapolated = np.zeros(n, dtype=bool)

        def store(results):
            for row, _, ww in results:
                if ww is None:
                    out_v[row] = self.held
                    continue
                out_status[row] = ww.status
                out_v[row] = ww.velocity
                out_c[row] = ww.velocity_covariance
                extrapolated[row] = ww.extrapolated

        i = 0
        for row in range(n):
            while i < len(odometry) and where[i] <= row:
                store(self.on_odometry(odometry[i]))
                i += 1
            store(self.on_wind(int(stamps[row]), int(status[row]), velocity[row],
                               covariance[row], key=row))
        while i < len(odometry):
            store(self.on_odometry(odometry[i]))
            i += 1
        store(self.flush())
        return {"status": out_status, "velocity": out_v, "velocity_covariance": out_c,
                "extrapolated": extrapolated}
