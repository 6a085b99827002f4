import math

import numpy as np
import pytest

from wind_vector_estimator.core.frames import rotation
from wind_vector_estimator.core.frames.odometry import make_odometry, odometry_at
from wind_vector_estimator.core.frames.world import (
    UNOBSERVED_3X3,
    WorldWindConfig,
    WorldWindTransform,
    world_wind,
)
from wind_vector_estimator.core.status import WindStatus
from wind_vector_estimator.core.validation import ConfigError

MS = 1_000_000
OK, STALE = int(WindStatus.OK), int(WindStatus.STALE)
RATE = math.radians(20.0)
COV = tuple(np.diag([0.01, 0.04, 0.09]).ravel())


def test_signs_hand_computed_example():
    """Yawed 90 deg left (body x = odom y), flying forward at 3 m/s, in a wind over the
    ground of 5 m/s towards odom +x. The air relative to the body, in odom, is
    (5, 0, 0) - (0, 3, 0) = (5, -3, 0); in the body frame (x_b = y_o, y_b = -x_o) it is
    (-3, -5, 0): the estimate's velocity. Back: w = R (-3, -5, 0) + R (3, 0, 0) = (5, 0, 0)."""
    odo = make_odometry(0, rotation.from_euler(0, 0, math.pi / 2), (3.0, 0.0, 0.0),
                        np.diag([1e-3, 2e-3, 3e-3]), orientation_covariance=np.diag([0, 0, 1e-4]))
    frame = odometry_at(0, odo, odo, 0.1, 0.0)
    np.testing.assert_allclose(frame.velocity, [0.0, 3.0, 0.0], atol=1e-15)
    ww = world_wind(OK, (-3.0, -5.0, 0.0), COV, frame)
    np.testing.assert_allclose(ww.velocity, [5.0, 0.0, 0.0], atol=1e-14)
    # R S_air R^T swaps x and y; the odometry's body covariance likewise; a yaw error of
    # 1e-2 rad moves the 5 m/s wind sideways: 25e-4 m^2/s^2 along odom y
    expected = np.diag([0.04 + 2e-3, 0.01 + 1e-3 + 25e-4, 0.09 + 3e-3])
    np.testing.assert_allclose(np.reshape(ww.velocity_covariance, (3, 3)), expected,
                               atol=1e-15)
    without = world_wind(OK, (-3.0, -5.0, 0.0), COV, frame, orientation_covariance=False)
    assert without.velocity_covariance[4] == pytest.approx(0.01 + 1e-3)


def test_flying_in_still_air_gives_no_wind():
    odo = make_odometry(0, rotation.from_euler(0.1, -0.2, 2.0), (3.0, -1.0, 0.5))
    ww = world_wind(OK, (-3.0, 1.0, -0.5), COV, odometry_at(0, odo, odo, 0.1, 0.0))
    np.testing.assert_allclose(ww.velocity, 0.0, atol=1e-14)


def yawing(stamp_ms, rate=RATE, speed=3.0):
    """A vehicle flying at ``speed`` along odom x while yawing at ``rate``."""
    yaw = rate * stamp_ms * 1e-3
    q = rotation.from_euler(0.0, 0.0, yaw)
    v_body = rotation.matrix(q).T @ [speed, 0.0, 0.0]
    return make_odometry(stamp_ms * MS, q, v_body, angular_velocity=(0.0, 0.0, rate))


def air_in_body(stamp_ms, wind=(5.0, 2.0, 0.0), rate=RATE, speed=3.0):
    q = rotation.from_euler(0.0, 0.0, rate * stamp_ms * 1e-3)
    return rotation.matrix(q).T @ (np.array(wind) - [speed, 0.0, 0.0])


def run(transform, events):
    out = []
    for kind, *args in events:
        out += transform.on_odometry(*args) if kind == "o" else transform.on_wind(*args)
    return out


def test_wind_waits_for_the_odometry_after_it_and_order_of_arrival_does_not_matter():
    config = WorldWindConfig(timeout=0.1, max_extrapolation=0.0)
    winds = [("w", k * MS, OK, air_in_body(k), COV) for k in range(0, 41)]
    odo = [("o", yawing(k)) for k in range(0, 41, 10)]          # 100 Hz odometry
    in_order = sorted(winds + odo, key=lambda e: (e[1] if e[0] == "w" else e[1].stamp))
    late_odometry = winds[:25] + odo[:2] + winds[25:] + odo[2:]  # odometry 15 ms late
    results = []
    for events in (in_order, late_odometry):
        t = WorldWindTransform(config)
        got = run(t, events) + t.flush()
        assert [s for _, s, _ in got] == [k * MS for k in range(41)]   # each once, in order
        results.append(np.array([w.velocity for _, _, w in got]))
        assert all(w.status == OK and not w.extrapolated for _, _, w in got)
    np.testing.assert_array_equal(results[0], results[1])
    # the linear interpolation of the odom velocity and slerp are exact for this motion
    np.testing.assert_allclose(results[0], np.tile([5.0, 2.0, 0.0], (41, 1)), atol=1e-12)


def test_nothing_is_decided_before_the_odometry_after_it_or_the_timeout():
    t = WorldWindTransform(WorldWindConfig(timeout=0.05))
    assert t.on_odometry(yawing(0)) == []
    assert [s for _, s, _ in t.on_wind(0, OK, air_in_body(0), COV)] == [0]
    assert t.on_wind(5 * MS, OK, air_in_body(5), COV) == []            # waits
    assert [s for _, s, _ in t.on_odometry(yawing(10))] == [5 * MS]


def test_when_odometry_stops_the_output_extrapolates_then_goes_stale_in_stamp_time():
    config = WorldWindConfig(timeout=0.05, max_extrapolation=0.02)
    t = WorldWindTransform(config)
    out = run(t, [("o", yawing(0)), ("o", yawing(10))])
    for k in range(0, 200):
        out += t.on_wind(k * MS, OK, air_in_body(k), COV)
    got = {s // MS: w for _, s, w in out}
    assert max(got) == 148   # up to 50 ms behind the newest wind wait for odometry
    assert all(got[k].status == OK and not got[k].extrapolated for k in range(11))
    ext = [k for k in got if got[k].extrapolated and got[k].status == OK]
    assert ext == list(range(11, 31))                          # up to 20 ms after the last
    np.testing.assert_allclose(got[30].velocity, [5.0, 2.0, 0.0], atol=1e-9)
    stale = [k for k in got if got[k].status == STALE]
    assert stale == list(range(31, 149))
    assert got[31].velocity == got[30].velocity                # held, not fresh
    assert got[31].velocity_covariance == UNOBSERVED_3X3
    flushed = t.flush()
    assert [s // MS for _, s, _ in flushed] == list(range(149, 200))
    assert {w.status for _, _, w in flushed} == {STALE}


def test_late_wind_is_dropped_and_a_jump_back_restarts():
    t = WorldWindTransform(WorldWindConfig())
    run(t, [("o", yawing(0)), ("w", 0, OK, air_in_body(0), COV)])
    assert t.on_wind(0, OK, air_in_body(0), COV, "k")[0][2] is None
    assert t.late_wind == 1
    run(t, [("w", 2000 * MS, OK, air_in_body(0), COV), ("o", yawing(2000))])
    out = t.on_wind(1 * MS, OK, air_in_body(1), COV)   # back by 2 s: a new run
    assert t.restarts == 1 and out == []
    assert t.on_odometry(yawing(0)) == []                 # its odometry too (old samples gone)
    assert [w.status for _, _, w in t.on_odometry(yawing(10))] == [OK]


def test_batch_equals_the_samples_fed_one_by_one():
    config = WorldWindConfig(timeout=0.05, max_extrapolation=0.01)
    stamps = np.arange(0, 300) * MS
    vel = np.array([air_in_body(k) for k in range(300)])
    cov = np.tile(COV, (300, 1))
    status = np.full(300, OK)
    odo = [yawing(k) for k in range(0, 200, 20)] + [yawing(k) for k in range(260, 300, 20)]
    batch = WorldWindTransform(config).run_batch(stamps, status, vel, cov, odo)
    t = WorldWindTransform(config)
    streamed = {}
    o = list(odo)
    for k in range(300):
        while o and o[0].stamp <= k * MS:
            streamed.update({s: w for _, s, w in t.on_odometry(o.pop(0))})
        streamed.update({s: w for _, s, w in t.on_wind(int(stamps[k]), OK, vel[k], COV)})
    for rest in o:
        streamed.update({s: w for _, s, w in t.on_odometry(rest)})
    streamed.update({s: w for _, s, w in t.flush()})
    np.testing.assert_array_equal(batch["velocity"], [streamed[s].velocity for s in stamps])
    np.testing.assert_array_equal(batch["status"], [streamed[s].status for s in stamps])
    # no odometry from 180 to 260 ms: 10 ms extrapolated from 180, then STALE until the
    # sample at 260 is within the 50 ms timeout; from 210 ms interpolated (80 ms <= max_gap)
    stale = np.flatnonzero(batch["status"] == STALE)
    assert stale.tolist() == list(range(191, 210)) + list(range(291, 300))  # and at the end
    assert batch["extrapolated"][181:191].all() and not batch["extrapolated"][210:281].any()
    fresh = batch["status"] == OK
    np.testing.assert_allclose(batch["velocity"][fresh], np.tile([5.0, 2.0, 0.0],
                                                                 (fresh.sum(), 1)), atol=1e-9)


def test_config_is_validated():
    with pytest.raises(ConfigError, match="timeout"):
        WorldWindConfig(timeout=0.0)
    with pytest.raises(ConfigError, match="max_extrapolation"):
        WorldWindConfig(max_extrapolation=-1.0)


def test_estimate_lag_rotates_a_lagging_estimate_with_the_attitude_it_was_made_in():
    """An estimate that is the airflow of 150 ms ago: taken at the stamp, the turn of
    20 deg/s rotates it 3 deg too far (5 % of the 7 m/s airflow); with estimate_lag it
    is the wind again."""
    lag = 150
    stamps = np.arange(200, 400) * MS
    vel = np.array([air_in_body(k - lag) for k in range(200, 400)])
    odo = [yawing(k) for k in range(0, 410, 10)]
    errors = {}
    for d in (0.0, lag * 1e-3):
        out = WorldWindTransform(WorldWindConfig(estimate_lag=d)).run_batch(
            stamps, np.full(200, OK), vel, np.tile(COV, (200, 1)), odo)
        assert set(out["status"].tolist()) == {OK}
        errors[d] = np.max(np.linalg.norm(out["velocity"] - [5.0, 2.0, 0.0], axis=1))
    relative = np.linalg.norm(np.array([5.0, 2.0, 0.0]) - [3.0, 0.0, 0.0])
    assert errors[0.0] == pytest.approx(2 * relative * math.sin(math.radians(1.5)), rel=1e-6)
    assert errors[lag * 1e-3] < 1e-9


def test_odometry_before_the_first_sample_minus_the_lag_is_stale():
    t = WorldWindTransform(WorldWindConfig(estimate_lag=0.1, max_extrapolation=0.02))
    run(t, [("o", yawing(0)), ("o", yawing(10))])
    got = {s // MS: w.status for _, s, w in
           [r for k in range(0, 200) for r in t.on_wind(k * MS, OK, air_in_body(k), COV)]}
    assert [k for k in got if got[k] == STALE] == list(range(0, 80))  # tau < -20 ms
    assert all(got[k] == OK for k in range(80, 111))  # back-extrapolated, interpolated
    assert max(got) == 110  # tau after the last odometry: waits for the next


def test_a_wind_sample_that_is_not_finite_is_invalid_and_held():
    t = WorldWindTransform(WorldWindConfig())
    run(t, [("o", yawing(0)), ("o", yawing(10))])
    good = t.on_wind(0, OK, air_in_body(0), COV)[0][2]
    bad = t.on_wind(1 * MS, OK, (math.nan, 0.0, 0.0), COV)[0][2]
    assert bad.status == int(WindStatus.INVALID) and bad.velocity == good.velocity
    assert bad.velocity_covariance == UNOBSERVED_3X3
