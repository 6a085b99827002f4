import math

import numpy as np
import pytest

from wind_vector_estimator.core.rotor.estimator import RotorEstimate, RotorEstimator
from wind_vector_estimator.core.rotor.gate import InputLimits
from wind_vector_estimator.core.rotor.inflow import InflowConfig
from wind_vector_estimator.core.rotor.observer import ObserverConfig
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
    """A sample that never came is predicted across exactly as an unusable one: the
    estimates after it are those of a run where that sample was invalid, and close to
    those of the complete run."""
    t, i, w, ang = steady(1000)
    complete, missing, invalid = make(), make(), make()
    out_complete = [complete.process(*x) for x in zip(t, i, w, ang, strict=True)]
    out_missing = [missing.process(*x) for k, x in enumerate(zip(t, i, w, ang, strict=True))
                   if k != 700]
    out_invalid = [invalid.process(t[k], i[k], math.nan if k == 700 else w[k], ang[k])
                   for k in range(1000)]
    assert out_invalid[700].status == RotorStatus.INVALID_INPUT
    assert out_missing[700:] == out_invalid[701:]
    assert out_missing[-1].counter_torque == pytest.approx(out_complete[-1].counter_torque,
                                                           rel=1e-6)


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
    assert out.status == RotorStatus.CONVERGING
    # a new run: converging for five time constants of the slowest pole from t = 1 s
    statuses = [est.process(1.0 + k * T, 0.85, 261.8, 261.8 * k * T).status
                for k in range(1, 500)]
    settle = int(round(5 / 12 / T))
    assert set(statuses[:settle - 1]) == {RotorStatus.CONVERGING}
    assert RotorStatus.CONVERGING not in statuses[settle:]


@pytest.mark.parametrize("measurement,bad", [
    ("speed", dict(current=math.nan)), ("speed", dict(current=50.0)),
    ("speed", dict(angular_velocity=math.inf)), ("angle", dict(angle=math.nan)),
    ("angle", dict(current=math.nan))])
def test_invalid_values_are_flagged_and_not_used(make, measurement, bad):
    est = make(measurement)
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


def test_status_priority_is_the_documented_one(make, apce_9x75):
    """When several conditions hold, the first of INVALID_INPUT, STALLED, CONVERGING,
    REVERSE_FLOW, OUT_OF_RANGE, SATURATED is reported (README, RotorAirflow.msg)."""
    est = make()
    # converging and reverse flow (a current below the static torque's): CONVERGING
    t, i, w, a = steady(50, current=0.3)
    assert est.inflow.inflow(261.8, 0.03)[0] == RotorStatus.REVERSE_FLOW
    assert {est.process(*x).status for x in zip(t, i, w, a, strict=True)} == \
        {RotorStatus.CONVERGING}
    # invalid input while stalled: INVALID_INPUT
    stalled = make()
    t, i, w, a = steady(600, omega=10.0, current=0.05)
    for x in zip(t, i, w, a, strict=True):
        last = stalled.process(*x)
    assert last.status == RotorStatus.STALLED
    assert stalled.process(0.6, math.nan, 10.0, 6.0).status == RotorStatus.INVALID_INPUT
    # stalled and young: STALLED, not CONVERGING
    young = make()
    assert young.process(0.0, 0.05, 10.0, 0.0).status == RotorStatus.STALLED
    # out of range and flat at once (a C_Q below the branch end): OUT_OF_RANGE
    status = est.inflow.inflow(261.8, -0.05)[0]
    assert status == RotorStatus.OUT_OF_RANGE


def test_the_speed_measurement_needs_no_angle(make):
    est = make("speed")
    t, i, w, _ = steady(600)
    outs = [est.process(*x, math.nan) for x in zip(t, i, w, strict=True)]
    assert outs[-1].status != RotorStatus.INVALID_INPUT


def test_auto_measures_the_angle_when_the_samples_carry_one(table1_motor, apce_9x75):
    angle_cfg = ObserverConfig(table1_motor, T, measurement="angle")
    speed_cfg = ObserverConfig(table1_motor, T, measurement="speed")
    inflow = InflowConfig(apce_9x75[0])
    est = RotorEstimator(angle_cfg, inflow, InputLimits(max_current=20.0),
                         alternative=(speed_cfg, inflow))
    t, i, w, a = steady(100)
    est.process_batch(t, i, w, a)
    assert est.measurement == "angle"
    est.process_batch(t + 10.0, i, w, np.full(100, np.nan))  # a new run without angles
    assert est.measurement == "speed"
    single = RotorEstimator(speed_cfg, inflow, InputLimits(max_current=20.0))
    ref = single.process_batch(t, i, w)
    again = est.process_batch(t, i, w)  # jumped back: new run, no angle column
    np.testing.assert_array_equal(again["counter_torque"], ref["counter_torque"])


def test_the_electrical_power_input_needs_a_known_voltage(apce_9x75):
    """With torque_input electrical_power, a sample without a bus voltage (0 or NaN, the
    MotorState default) is invalid input; with the current input the voltage is ignored;
    per-sample and batch agree."""
    from wind_vector_estimator.core.rotor.drive import DriveConfig
    from wind_vector_estimator.core.rotor.observer import MotorParameters

    motor = MotorParameters(2.2e-5, 0.0, 0.0, 8.06e-3)
    inflow = InflowConfig(apce_9x75[0], 0.2032, 1.225)
    n = 400
    t = 0.002 * np.arange(n)
    current, omega = np.full(n, 6.0), np.full(n, 900.0)
    voltage = np.full(n, 15.5)
    voltage[[200, 201]] = [0.0, math.nan]
    for drive, flagged in ((DriveConfig("electrical_power", 1.0, 0.173), {200, 201}),
                           (DriveConfig(), set())):
        def make_one(drive=drive):
            return RotorEstimator(ObserverConfig(motor, 0.002, (15.0, 30.0), drive=drive),
                                  inflow)
        scalar = make_one()
        ref = [scalar.process(tk, ik, wk, math.nan, uk) for tk, ik, wk, uk in
               zip(t.tolist(), current.tolist(), omega.tolist(), voltage.tolist(),
                   strict=True)]
        out = make_one().process_batch(t, current, omega, None, voltage)
        invalid = {k for k, r in enumerate(ref) if r.status == RotorStatus.INVALID_INPUT}
        assert invalid == flagged
        for name in RotorEstimate._fields:
            col = np.array([getattr(r, name) for r in ref])
            np.testing.assert_allclose(out[name], col, rtol=1e-12, atol=1e-15, err_msg=name)


@pytest.mark.parametrize("measurement", ["speed", "angle"])
def test_batches_of_any_size_are_the_per_sample_path_and_chunks_continue(make, measurement):
    """A batch of any size (the nodes' ~10 samples, one sample, a whole log) gives the
    numbers of process() to rounding; any chunking of a log gives the numbers of one call
    bit for bit (each sample takes the same path and arithmetic however the log is cut)."""
    t, i, w, a = irregular_log()
    scalar = make(measurement)
    ref = [scalar.process(*x) for x in zip(t.tolist(), i.tolist(), w.tolist(), a.tolist(),
                                           strict=True)]
    whole = make(measurement).process_batch(t, i, w, a)
    for step in (1, 3, 10, 32, 250, 257):  # 257: across the kernel's blocks of 256
        est = make(measurement)
        parts = [est.process_batch(t[s:s + step], i[s:s + step], w[s:s + step], a[s:s + step])
                 for s in range(0, len(t), step)]
        out = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
        assert out["status"].dtype == np.uint8
        assert est.last == make_last(whole)
        for name in RotorEstimate._fields:
            col = np.array([getattr(r, name) for r in ref])
            assert np.array_equal(out[name], whole[name]), name
            if name == "status":
                assert np.array_equal(out[name], col)
            else:
                np.testing.assert_allclose(out[name], col, rtol=1e-13, atol=1e-15,
                                           err_msg=name)


def make_last(out):
    """The RotorEstimate of a batch's last sample."""
    return RotorEstimate(int(out["status"][-1]),
                         *(float(out[name][-1]) for name in RotorEstimate._fields[1:]))


def test_the_batch_path_holds_statuses_as_process_does(make):
    """Through OK, SATURATED, OUT_OF_RANGE and REVERSE_FLOW and back (the recovery hold
    and CONVERGING in the compiled run): 10-sample batches give process()'s statuses
    exactly and its numbers to rounding."""
    n = 6000
    t = T * np.arange(n)
    rng = np.random.default_rng(3)
    i = 0.85 + 0.9 * np.sin(2 * np.pi * t * 1.5) + rng.normal(0, 0.01, n)
    w = 261.8 + 40.0 * np.sin(2 * np.pi * t * 0.7) + rng.normal(0, 0.6, n)
    a = np.cumsum(w) * T
    scalar = make()
    ref = [scalar.process(*x) for x in zip(t.tolist(), i.tolist(), w.tolist(), a.tolist(),
                                           strict=True)]
    est = make()
    parts = [est.process_batch(t[s:s + 10], i[s:s + 10], w[s:s + 10], a[s:s + 10])
             for s in range(0, n, 10)]
    out = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    statuses = np.array([r.status for r in ref])
    assert np.array_equal(out["status"], statuses)
    assert {RotorStatus.OK, RotorStatus.SATURATED, RotorStatus.OUT_OF_RANGE,
            RotorStatus.REVERSE_FLOW, RotorStatus.CONVERGING} <= set(statuses.tolist())
    for name in RotorEstimate._fields[1:]:
        col = np.array([getattr(r, name) for r in ref])
        np.testing.assert_allclose(out[name], col, rtol=1e-13, atol=1e-15, err_msg=name)
    assert est.hold.since == scalar.hold.since and est.hold.flag == scalar.hold.flag


def test_regular_samples_take_the_compiled_path(make, monkeypatch):
    """Only what the compiled run refuses goes through process(): on a regular log the
    first sample of the run (it starts the observer), in every later batch none."""
    t, i, w, a = steady(1000)
    est = make()
    calls = []
    real = est.process
    monkeypatch.setattr(est, "process", lambda *x: calls.append(x[0]) or real(*x))
    for s in range(0, 1000, 10):
        est.process_batch(t[s:s + 10], i[s:s + 10], w[s:s + 10], a[s:s + 10])
    assert calls == [t[0]]
    late = est.process_batch(t[-1:] + 0.5 * T, i[-1:], w[-1:], a[-1:])  # half a period
    assert calls == [t[0], t[-1] + 0.5 * T]
    assert late["status"][0] == RotorStatus.INVALID_INPUT  # rejected, by process()
