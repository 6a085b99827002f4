import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wind_vector_estimator.core.fusion.paper_rls import FusionConfig, TwoRotorFusion, TwoRotorGeometry
from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE, RotorStatus, WindStatus
from wind_vector_estimator.core.validation import ConfigError

SIGMA = math.radians(51.3)
GEOMETRY = TwoRotorGeometry((math.cos(SIGMA / 2), -math.sin(SIGMA / 2), 0.0),
                            (math.cos(SIGMA / 2), math.sin(SIGMA / 2), 0.0))
OK2 = (RotorStatus.OK, RotorStatus.OK)


def inflows(V, alpha, w=1.0, psi=0.0):
    """Eqs. 19-20: what the two rotors see."""
    return (V * math.cos(w * (SIGMA / 2 + alpha) + psi),
            V * math.cos(w * (SIGMA / 2 - alpha) + psi))


def test_geometry_from_the_axes():
    b, p, nu = GEOMETRY.frame()
    assert GEOMETRY.sigma == pytest.approx(SIGMA, abs=1e-12)
    np.testing.assert_allclose(b, [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(p, [0, 1, 0], atol=1e-15)   # towards rotor 2 (left)
    np.testing.assert_allclose(nu, [0, 0, 1], atol=1e-15)


@given(st.floats(-60.0, 60.0), st.floats(2.0, 15.0), st.floats(0.8, 1.2), st.floats(-0.2, 0.2))
@settings(max_examples=150, deadline=None)
def test_noiseless_inflows_give_speed_and_angle(alpha_deg, V, w, psi):
    alpha = math.radians(alpha_deg)
    vp = inflows(V, alpha, w, psi)
    if abs(sum(vp)) * math.sin(w * SIGMA / 2 + psi) <= 0.5:  # dead zone: nothing to learn
        return
    fusion = TwoRotorFusion(FusionConfig(GEOMETRY, sensitivity_gain=w, sensitivity_phase=psi))
    for _ in range(3000):
        out = fusion.update(vp, (1e-4, 1e-4), OK2)
    assert out.status == WindStatus.OK
    assert abs(out.angle - alpha) < 1e-6
    assert abs(out.speed - V) < 1e-6
    u = np.array([math.cos(alpha), math.sin(alpha), 0.0])
    np.testing.assert_allclose(out.velocity, -V * u, atol=1e-5)


def test_angle_follows_a_step_with_the_forgetting_factor():
    fusion = TwoRotorFusion(FusionConfig(GEOMETRY))
    for _ in range(2000):
        fusion.update(inflows(5.0, math.radians(10)), (1e-4, 1e-4), OK2)
    errs = []
    for _ in range(1500):
        errs.append(fusion.update(inflows(5.0, math.radians(15)), (1e-4, 1e-4), OK2).angle
                    - math.radians(15))
    tau = 1.0 / (1.0 - 0.995)  # 200 samples
    assert abs(errs[int(tau)]) < 0.5 * math.radians(5)
    assert abs(errs[int(5 * tau)]) < 0.02 * math.radians(5)


def test_dead_zone_holds_the_angle_and_says_no_airflow():
    fusion = TwoRotorFusion(FusionConfig(GEOMETRY))
    out = fusion.update((0.1, 0.12), (1e-4, 1e-4), OK2)
    assert out.status == WindStatus.NO_AIRFLOW
    assert out.angle_variance == UNOBSERVED_VARIANCE and fusion.theta == 0.0
    for _ in range(2000):
        fusion.update(inflows(5.0, math.radians(10)), (1e-4, 1e-4), OK2)
    theta = fusion.theta
    out = fusion.update((0.1, 0.3), (1e-4, 1e-4), OK2)
    assert out.status == WindStatus.NO_AIRFLOW and fusion.theta == theta
    assert out.angle == pytest.approx(math.radians(10), abs=1e-9)


def test_flagged_rotor_degrades_and_unusable_rotor_invalidates_with_held_numbers():
    fusion = TwoRotorFusion(FusionConfig(GEOMETRY))
    for _ in range(2000):
        good = fusion.update(inflows(5.0, 0.2), (1e-4, 1e-4), OK2)
    assert fusion.update(inflows(5.0, 0.2), (1e-4, 1e-4),
                         (RotorStatus.SATURATED, RotorStatus.OK)).status == WindStatus.DEGRADED
    out = fusion.update((float("nan"), 4.0), (1e-4, 1e-4),
                        (RotorStatus.INVALID_INPUT, RotorStatus.OK))
    assert out.status == WindStatus.INVALID
    assert out.speed == pytest.approx(good.speed) and out.speed_variance == UNOBSERVED_VARIANCE
    assert all(math.isfinite(x) for x in out.velocity_covariance)


def test_cosine_guard_uses_one_rotor():
    fusion = TwoRotorFusion(FusionConfig(GEOMETRY, min_cosine=0.3))
    alpha = math.radians(60)  # rotor 1 sees 85.65 deg: cos = 0.076
    for _ in range(3000):
        out = fusion.update(inflows(8.0, alpha), (1e-4, 1e-4), OK2)
    assert out.speed == pytest.approx(8.0, abs=1e-6)
    assert out.speed_variance < 1.0


def test_variances_shrink_as_the_rls_converges_and_scale_with_input_noise():
    fusion = TwoRotorFusion(FusionConfig(GEOMETRY))
    first = fusion.update(inflows(5.0, 0.2), (0.01, 0.01), OK2)
    for _ in range(3000):
        late = fusion.update(inflows(5.0, 0.2), (0.01, 0.01), OK2)
    # One accepted sample counts as 1 - lambda of the steady-state information.
    assert late.angle_variance == pytest.approx((1 - 0.995) * first.angle_variance, rel=0.05)
    quiet = TwoRotorFusion(FusionConfig(GEOMETRY))
    for _ in range(3000):
        low = quiet.update(inflows(5.0, 0.2), (0.0001, 0.0001), OK2)
    assert low.angle_variance == pytest.approx(late.angle_variance / 100, rel=1e-6)
    assert low.speed_variance < late.speed_variance


def test_batch_and_per_sample_paths_agree():
    rng = np.random.default_rng(11)
    n = 20000
    alpha = np.where(np.arange(n) < 8000, 0.17, 0.26)
    V = np.where(np.arange(n) < 2000, 0.1, 5.0)  # starts in the dead zone
    vp1 = V * np.cos(SIGMA / 2 + alpha) + rng.normal(0, 0.05, n)
    vp2 = V * np.cos(SIGMA / 2 - alpha) + rng.normal(0, 0.05, n)
    var = np.full(n, 0.0025)
    st1 = np.full(n, RotorStatus.OK)
    st1[9000:9010] = RotorStatus.STALLED
    st1[12000:12100] = RotorStatus.SATURATED
    st2 = np.full(n, RotorStatus.OK)
    scalar = TwoRotorFusion(FusionConfig(GEOMETRY))
    ref = [scalar.update((a, b), (c, d), (e, f)) for a, b, c, d, e, f in
           zip(vp1.tolist(), vp2.tolist(), var.tolist(), var.tolist(), st1, st2, strict=True)]
    batch = TwoRotorFusion(FusionConfig(GEOMETRY))
    out1 = batch.update_batch(vp1[:10000], vp2[:10000], var[:10000], var[:10000],
                              st1[:10000], st2[:10000])
    out2 = batch.update_batch(vp1[10000:], vp2[10000:], var[10000:], var[10000:],
                              st1[10000:], st2[10000:])
    for name in ("status", "speed", "angle", "speed_variance", "angle_variance",
                 "velocity", "velocity_covariance"):
        got = np.concatenate([out1[name], out2[name]])
        want = np.array([getattr(r, name) for r in ref])
        if name == "status":
            assert np.array_equal(got, want)
        else:
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12, err_msg=name)
    assert {WindStatus.NO_AIRFLOW, WindStatus.INVALID, WindStatus.DEGRADED,
            WindStatus.OK} <= set(np.concatenate([out1["status"], out2["status"]]).tolist())


@pytest.mark.parametrize("a1,a2,match", [
    ((1, 0, 0), (1, 0, 0), r"enclose 0.00 deg"),
    ((0, 0, 0), (1, 0, 0), r"rotors\[0\].axis = \[0.0, 0.0, 0.0\]: must be a non-zero vector"),
    ((1, 0), (1, 0, 0), r"must have 3 elements"),
])
def test_bad_geometry_is_refused(a1, a2, match):
    with pytest.raises(ConfigError, match=match):
        TwoRotorGeometry(a1, a2)


@pytest.mark.parametrize("field,value,match", [
    ("forgetting_factor", 1.0, r"forgetting_factor = 1: allowed range \(0, 1\)"),
    ("dead_zone", -0.5, r"dead_zone = -0.5"),
    ("sensitivity_phase", 2.0, r"sensitivity_phase = 2"),
])
def test_bad_settings_are_refused(field, value, match):
    with pytest.raises(ConfigError, match=match):
        FusionConfig(GEOMETRY, **{field: value})
