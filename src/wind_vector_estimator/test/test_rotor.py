import math

import numpy as np
import pytest

from wind_vector_estimator.core.rotor.inflow import InflowConfig
from wind_vector_estimator.core.rotor.observer import ObserverConfig
from wind_vector_estimator.core.rotor.estimator import InputLimits, RotorEstimate, RotorEstimator
from wind_vector_estimator.core.status import RotorStatus

T = 1e-3


@pytest.fixture
def make(table1_motor, apce_9x75):
    def build(measurement="speed"):
        return RotorEstimator(ObserverConfig(table1_motor, T, measurement=measurement),
                              InflowConfig(apce_9x75[0]), InputLimits(max_current=20.0))
    return build


def steady(n, t0=0.0, omega=261.8, current=0.85):
    t = t0 + T * np.arange(n)
    return t, np.full(n, current), np.full(n, omega), omega * (t - t0)


def test_converging_then_ok(make):
    est = make()
    t, i, w, a = steady(1000)
    statuses = [est.process(*x).status for x in zip(t, i, w, a, strict=True)]
    settle = int(round(5 / 12 / T))
    assert set(statuses[:settle]) == {RotorStatus.CONVERGING}
    assert statuses[-1] != RotorStatus.CONVERGING


def test_a_missing_sample_is_predicted_over(make):
    a, b = make(), make()
    t, i, w, ang = steady(100)
    keep = np.ones(100, dtype=bool)
    keep[50] = False
    for x in zip(t[keep], i[keep], w[keep], ang[keep], strict=True):
        out_a = a.process(*x)
    for k in range(100):
        if keep[k]:
            out_b = b.process(t[k], i[k], w[k], ang[k])
        else:
            b.observer.predict()
            b.t_last = t[k]
    assert out_a == out_b


def test_out_of_order_and_duplicate_samples_are_rejected_without_changing_state(make):
    est = make()
    t, i, w, a = steady(10)
    for x in zip(t, i, w, a, strict=True):
        last = est.process(*x)
    prior = list(est.observer.prior)
    for bad_t in (t[-1], t[-3]):
        out = est.process(bad_t, 0.9, 262.0, 1.0)
        assert out.status == RotorStatus.INVALID_INPUT
        assert out._replace(status=last.status) == last
    assert est.observer.prior == prior


def test_a_jump_back_in_time_restarts(make):
    est = make()
    t, i, w, a = steady(1000, t0=100.0)
    for x in zip(t, i, w, a, strict=True):
        est.process(*x)
    out = est.process(1.0, 0.85, 261.8, 0.0)  # simulator restarted
    assert out.status == RotorStatus.CONVERGING and est.t_init == 1.0


@pytest.mark.parametrize("bad", [dict(current=math.nan), dict(current=50.0),
                                 dict(angular_velocity=math.inf), dict(angle=math.nan)])
def test_invalid_values_are_flagged_and_not_used(make, bad):
    est = make()
    t, i, w, a = steady(600)
    for x in zip(t, i, w, a, strict=True):
        est.process(*x)
    sample = dict(current=0.85, angular_velocity=261.8, angle=261.8 * 0.6)
    sample.update(bad)
    out = est.process(0.6, **sample)
    assert out.status == RotorStatus.INVALID_INPUT
    assert all(math.isfinite(x) for x in out)


def irregular_log(n=4000, seed=5):
    rng = np.random.default_rng(seed)
    t, i, w, a = steady(n)
    i = i + rng.normal(0, 0.005, n)
    w = w + rng.normal(0, 0.6, n)
    t = t.copy()
    t[1200:1203] = np.nan                 # unplaceable stamps
    i[1500] = np.nan                      # bad value
    w[1501] = 1e5                         # absurd speed
    t = np.delete(t, [2000, 2001, 2002])  # a gap of three samples
    i, w, a = (np.delete(x, [2000, 2001, 2002]) for x in (i, w, a))
    w[1800] += 300.0                      # encoder glitch: speed jump
    a = a.copy()
    a[1900:] += 0.5                       # angle glitch (angle mode sees a jump)
    t[2500] = t[2499]                     # duplicate stamp
    t[2700] = t[2600]                     # out of order
    t[2800:2810] += 0.05                  # samples 50 ms late: a gap, then out of order
    t[3000:] -= 5.0                       # clock jumps back (restart)
    return t, i, w, a


@pytest.mark.parametrize("measurement", ["speed", "angle"])
def test_batch_gives_the_same_numbers_as_per_sample_on_an_irregular_log(make, measurement):
    t, i, w, a = irregular_log()
    scalar = make(measurement)
    ref = [scalar.process(*x) for x in zip(t.tolist(), i.tolist(), w.tolist(), a.tolist(),
                                           strict=True)]
    out = make(measurement).process_batch(t, i, w, a)
    for name in RotorEstimate._fields:
        col = np.array([getattr(r, name) for r in ref])
        if name == "status":
            assert np.array_equal(col, out[name])
        else:
            np.testing.assert_allclose(out[name], col, rtol=1e-11, atol=1e-12, err_msg=name)
    assert all(np.all(np.isfinite(v)) for v in out.values())
    statuses = set(out["status"].tolist())
    assert RotorStatus.INVALID_INPUT in statuses and RotorStatus.CONVERGING in statuses


def test_a_speed_jump_is_rejected_and_does_not_disturb_the_estimate(make):
    est = make()
    t, i, w, a = steady(1000)
    for x in zip(t, i, w, a, strict=True):
        before = est.process(*x)
    glitch = est.process(1.0, 0.85, 261.8 + 300.0, 261.8)
    assert glitch.status == RotorStatus.INVALID_INPUT
    after = est.process(1.001, 0.85, 261.8, 261.8 * 1.001)
    assert after.status != RotorStatus.INVALID_INPUT
    assert after.counter_torque == pytest.approx(before.counter_torque, rel=1e-3)


def test_a_real_change_of_regime_is_accepted_after_max_gap(make):
    est = make()
    t, i, w, a = steady(1000)
    for x in zip(t, i, w, a, strict=True):
        est.process(*x)
    statuses = [est.process(1.0 + k * T, 0.85, 400.0, 0.0).status for k in range(100)]
    assert statuses[0] == RotorStatus.INVALID_INPUT
    restart = statuses.index(RotorStatus.CONVERGING)  # after max_gap = 20 ms rejected
    assert 19 <= restart <= 23


def test_a_gap_longer_than_max_gap_restarts_instead_of_predicting(make):
    est = make()
    t, i, w, a = steady(1000)
    for x in zip(t, i, w, a, strict=True):
        est.process(*x)
    assert est.process(1.005, 0.85, 261.8, 0.0).status != RotorStatus.CONVERGING  # 5 ms
    assert est.process(1.100, 0.85, 261.8, 0.0).status == RotorStatus.CONVERGING  # 95 ms
