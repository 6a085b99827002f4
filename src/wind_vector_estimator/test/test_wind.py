import math

import numpy as np

from wind_vector_estimator.core.fusion.paper_rls import FusionConfig, TwoRotorGeometry
from wind_vector_estimator.core.fusion.notch import NotchConfig
from wind_vector_estimator.config.schema import FusionSetup
from wind_vector_estimator.core.rotor.estimator import RotorEstimate
from wind_vector_estimator.core.status import RotorStatus, WindStatus
from wind_vector_estimator.core.fusion.pipeline import WindEstimator

S = math.radians(51.3)
GEOMETRY = TwoRotorGeometry((math.cos(S / 2), -math.sin(S / 2), 0.0),
                            (math.cos(S / 2), math.sin(S / 2), 0.0))


def setup(notch: bool) -> FusionSetup:
    return FusionSetup(("rotor1", "rotor2"), FusionConfig(GEOMETRY),
                       NotchConfig(1e-3) if notch else None, 0.1, 1000)


def rotor_streams(n=6000, seed=0):
    rng = np.random.default_rng(seed)
    k = np.arange(n)
    omega = 2 * math.pi * 2500 / 60 * np.ones(n)
    ripple = 0.2 * np.sin(2 * math.pi * 2500 / 60 * k * 1e-3)  # rotation harmonic
    out = []
    for angle in (S / 2 + 0.17, S / 2 - 0.17):
        vp = 5 * math.cos(angle) + ripple + rng.normal(0, 0.02, n)
        status = np.full(n, RotorStatus.OK, dtype=np.uint8)
        status[3000:3005] = RotorStatus.INVALID_INPUT
        out.append({"status": status, "counter_torque": np.zeros(n), "angular_velocity": omega,
                    "inflow_velocity": vp, "inflow_velocity_variance": np.full(n, 4e-4),
                    "advance_ratio": np.zeros(n), "torque_coefficient": np.zeros(n),
                    "torque_coefficient_slope": np.zeros(n)})
    return out


def per_sample(estimator, streams):
    res = []
    for k in range(len(streams[0]["status"])):
        ests = [RotorEstimate(*(s[f][k] for f in RotorEstimate._fields)) for s in streams]
        res.append(estimator.update(*ests))
    return res


def test_batch_equals_per_sample_with_and_without_notch():
    streams = rotor_streams()
    for notch in (False, True):
        ref = per_sample(WindEstimator(setup(notch)), streams)
        out = WindEstimator(setup(notch)).update_batch(*streams)
        for name in ("speed", "angle", "speed_variance", "angle_variance", "velocity"):
            want = np.array([getattr(r, name) for r in ref])
            np.testing.assert_allclose(out[name], want, rtol=1e-11, atol=1e-11, err_msg=name)
        assert np.array_equal(out["status"], [r.status for r in ref])


def test_notch_removes_the_rotation_ripple_from_the_speed():
    streams = rotor_streams()
    raw = WindEstimator(setup(False)).update_batch(*streams)["speed"][1000:3000]
    filtered = WindEstimator(setup(True)).update_batch(*streams)["speed"][1000:3000]
    assert np.std(filtered) < 0.5 * np.std(raw)
    assert abs(np.mean(filtered) - 5.0) < 0.02


def test_held_estimate_is_flagged():
    est = WindEstimator(setup(False))
    per_sample(est, rotor_streams(1000))
    held = est.held(WindStatus.STALE)
    assert held.status == WindStatus.STALE and held.speed_variance == 1e6
    assert abs(held.speed - 5.0) < 0.2
