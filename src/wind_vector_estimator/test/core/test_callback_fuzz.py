"""Property-based fuzzing of the nodes' callback cores: no exception, finite outputs.

The observer node's callback is RotorEstimator.process plus a message conversion; the
fusion node's is WindPipeline.on_estimate. Random sample sequences (NaN, inf, absurd
values, stopped or reversed rotors, duplicated, late, out-of-order and missing stamps,
clock jumps) must never raise and never produce a non-finite number, and the batch
path (wind_replay) must give the per-sample numbers.
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from wind_vector_estimator.core.fusion.notch import NotchConfig
from wind_vector_estimator.core.fusion.paper_rls import PaperRlsConfig, TwoRotorGeometry
from wind_vector_estimator.core.fusion.pipeline import PipelineConfig, WindPipeline
from wind_vector_estimator.core.fusion.vector import VectorConfig
from wind_vector_estimator.core.rotor.estimator import RotorEstimate, RotorEstimator
from wind_vector_estimator.core.rotor.inflow import InflowConfig
from wind_vector_estimator.core.rotor.observer import MotorParameters, ObserverConfig
from wind_vector_estimator.core.status import RotorStatus, WindStatus

MOTOR = MotorParameters(7.2e-5, 6.0e-6, 1.5e-3, 30.2e-3)
S = math.radians(51.3)

odd = st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -1e308, 0.0, -0.0, 1e-300])
current = st.one_of(st.floats(-2.0, 2.0), odd, st.floats(-1e6, 1e6))
speed = st.one_of(st.floats(-400.0, 700.0), odd, st.floats(-1e7, 1e7))
angle = st.one_of(st.floats(-1e4, 1e4), odd)
# stamp steps in periods: normal, duplicate, back, gap, long gap, restart, non-finite
step = st.one_of(st.just(1.0), st.sampled_from([0.0, -1.0, -3.0, 2.0, 5.0, 700.0, -2000.0,
                                                math.nan]))
samples = st.lists(st.tuples(step, current, speed, angle), min_size=1, max_size=120)


def estimator(apce_9x75, measurement):
    return RotorEstimator(ObserverConfig(MOTOR, 1e-3, measurement=measurement),
                          InflowConfig(apce_9x75[0]))


def as_arrays(seq):
    t, out = 0.0, []
    for dt, i, w, a in seq:
        t = t + dt * 1e-3 if math.isfinite(dt) else math.nan
        out.append((t, i, w, a))
        if not math.isfinite(t):
            t = 0.0
    return [np.array(c, dtype=float) for c in zip(*out, strict=True)]


@given(samples, st.sampled_from(["speed", "angle"]))
@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_rotor_core_never_raises_and_stays_finite(apce_9x75, twins, seq, measurement):
    t, i, w, a = as_arrays(seq)
    est = estimator(apce_9x75, measurement)
    ref = [est.process(*x) for x in zip(t.tolist(), i.tolist(), w.tolist(), a.tolist(),
                                        strict=True)]
    for r in ref:
        assert all(math.isfinite(x) for x in r), r
        assert r.status in set(RotorStatus)
    batch = estimator(apce_9x75, measurement).process_batch(t, i, w, a)
    twins(ref, batch, RotorEstimate._fields, rtol=1e-9)


#: Anything a message can carry: also NaN, inf, negative variances, |rho| >= 1.
wild = st.floats(allow_nan=True, allow_infinity=True)
rotor_estimate = st.builds(
    RotorEstimate, st.sampled_from(list(RotorStatus)), st.floats(-1, 1),
    st.one_of(st.floats(0, 800), wild),
    st.one_of(st.floats(-20.0, 30.0), st.just(0.0), wild),
    st.one_of(st.floats(0.0, 1e6), wild), st.floats(-1, 2), st.floats(-0.1, 0.1),
    st.floats(-1, 1), st.one_of(st.floats(0.0, 1e6), wild),
    st.one_of(st.floats(-1.0, 1.0), wild), st.one_of(st.floats(-0.99, 0.99), wild))
events = st.lists(st.tuples(st.sampled_from(["rotor1", "rotor2"]),
                            st.integers(-2000, 3000), rotor_estimate,
                            st.floats(0.0, 0.3)), min_size=1, max_size=150)


@given(events, st.booleans(), st.booleans())
@settings(max_examples=150, deadline=None)
def test_fusion_core_never_raises_stays_finite_and_publishes_in_stamp_order(seq, notch,
                                                                           paper):
    geometry = TwoRotorGeometry((math.cos(S / 2), -math.sin(S / 2), 0.0),
                                (math.cos(S / 2), math.sin(S / 2), 0.0))
    method = PaperRlsConfig(geometry) if paper else \
        VectorConfig((geometry.axis_1, geometry.axis_2), ("rotor1", "rotor2"))
    core = WindPipeline(PipelineConfig(("rotor1", "rotor2"), method,
                                       NotchConfig(1e-3) if notch else None, 0.05, 50, 0.5))
    now, published = 0.0, []
    for rotor, stamp_ms, est, dt in seq:
        now += dt
        for stamp, sample in core.on_estimate(rotor, stamp_ms * 1_000_000, est, now):
            published.append((core.restarts, stamp))
            values = [sample.speed, sample.angle, sample.speed_variance, sample.angle_variance,
                      *sample.velocity, *sample.velocity_covariance, sample.azimuth,
                      sample.elevation, sample.azimuth_variance, sample.elevation_variance]
            assert all(math.isfinite(x) for x in values), sample
    # strictly in stamp order within a run (a restart begins a new run)
    for (run_a, a), (run_b, b) in zip(published, published[1:], strict=False):
        assert run_b > run_a or b > a


@pytest.mark.parametrize("paper", [True, False])
@pytest.mark.parametrize("vp", [3.097402908460788e153, 3e152, -1e200, 1.5e3])
def test_an_absurd_inflow_is_flagged_not_a_crash(paper, vp):
    """Defect (found by the fuzz test above): a finite but absurd V_p (3e153 m/s, status
    OK, variance 0) passed the input check, and the paper RLS's P underflowed to 0 (1 / P:
    ZeroDivisionError) or its angle came out NaN. |V_p| above 1e3 m/s is an invalid
    input now."""
    geometry = TwoRotorGeometry((math.cos(S / 2), -math.sin(S / 2), 0.0),
                                (math.cos(S / 2), math.sin(S / 2), 0.0))
    method = PaperRlsConfig(geometry) if paper else \
        VectorConfig((geometry.axis_1, geometry.axis_2), ("rotor1", "rotor2"))
    core = WindPipeline(PipelineConfig(("rotor1", "rotor2"), method, None, 0.05, 50, 0.5))
    zero = RotorEstimate(RotorStatus.OK, *([0.0] * 10))
    absurd = zero._replace(inflow_velocity=vp)
    out = []
    for rotor, stamp, est in (("rotor1", 0, zero), ("rotor2", 0, zero), ("rotor1", 1, absurd),
                              ("rotor2", 1, zero)):
        out += core.on_estimate(rotor, stamp * 1_000_000, est, 0.0)
    assert out, "something is published"
    for _, sample in out:
        assert all(math.isfinite(x) for x in (sample.speed, sample.angle, *sample.velocity,
                                              *sample.velocity_covariance))
    # the absurd stamp: rotor 1 not used (the RLS needs both: INVALID; the vector fusion
    # has rotor 2 alone: PARTIAL)
    flagged = dict(out)[1_000_000]
    assert flagged.status != WindStatus.OK and not flagged.rotors_used & 1
