import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from wind_vector_estimator.core.fusion.paper_rls import (
    PaperRlsConfig,
    PaperRlsFusion,
    TwoRotorGeometry,
)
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
    assume(abs(sum(vp)) * math.sin(w * SIGMA / 2 + psi) > 0.5)  # else: the dead zone
    fusion = PaperRlsFusion(PaperRlsConfig(GEOMETRY, sensitivity_gain=w, sensitivity_phase=psi))
    for _ in range(3000):
        out = fusion.update(vp, (1e-4, 1e-4), OK2)
    assert out.status == WindStatus.OK
    assert abs(out.angle - alpha) < 1e-6
    assert abs(out.speed - V) < 1e-6
    u = np.array([math.cos(alpha), math.sin(alpha), 0.0])
    np.testing.assert_allclose(out.velocity, -V * u, atol=1e-5)


def test_angle_follows_a_step_with_the_forgetting_factor():
    fusion = PaperRlsFusion(PaperRlsConfig(GEOMETRY))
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
    fusion = PaperRlsFusion(PaperRlsConfig(GEOMETRY))
    out = fusion.update((0.1, 0.12), (1e-4, 1e-4), OK2)
    assert out.status == WindStatus.NO_AIRFLOW
    assert out.angle_variance == UNOBSERVED_VARIANCE and fusion.theta == 0.0
    for _ in range(2000):
        fusion.update(inflows(5.0, math.radians(10)), (1e-4, 1e-4), OK2)
    theta = fusion.theta
    out = fusion.update((0.1, 0.3), (1e-4, 1e-4), OK2)
    assert out.status == WindStatus.NO_AIRFLOW and fusion.theta == theta
    assert out.angle == pytest.approx(math.radians(10), abs=1e-9)


@pytest.mark.parametrize("flag", [RotorStatus.SATURATED, RotorStatus.OUT_OF_RANGE,
                                  RotorStatus.REVERSE_FLOW])
def test_a_rotor_without_a_measurement_never_updates_the_estimate(flag):
    fusion = PaperRlsFusion(PaperRlsConfig(GEOMETRY))
    for _ in range(2000):
        good = fusion.update(inflows(5.0, 0.2), (1e-4, 1e-4), OK2)
    theta, P = fusion.theta, fusion.P
    for _ in range(500):  # wrong values with the flag: they must not move anything
        out = fusion.update((0.0, 4.0), (1e-4, 1e-4), (flag, RotorStatus.OK))
    assert (fusion.theta, fusion.P) == (theta, P)
    assert out.status == WindStatus.DEGRADED
    assert (out.speed, out.angle, out.velocity) == (good.speed, good.angle, good.velocity)
    assert out.speed_variance == out.angle_variance == UNOBSERVED_VARIANCE
    assert np.allclose(np.diag(np.reshape(out.velocity_covariance, (3, 3))),
                       UNOBSERVED_VARIANCE)


def test_reverse_flow_at_80_deg_is_not_fused_as_a_confident_wrong_wind():
    """Defect: at alpha = 80 deg, V = 5 m/s rotor 1's air comes from behind; its V_p
    clamped to 0 went into the RLS and eq. 29 and gave 3.73 m/s, 64.3 deg, DEGRADED, with
    a speed sigma of 0.05 m/s."""
    fusion = PaperRlsFusion(PaperRlsConfig(GEOMETRY))
    for _ in range(2000):
        fusion.update(inflows(5.0, math.radians(30)), (1e-4, 1e-4), OK2)
    vp1, vp2 = inflows(5.0, math.radians(80))
    assert vp1 < 0 < vp2
    for _ in range(3000):
        out = fusion.update((0.0, vp2), (1e-3, 1e-3), (RotorStatus.REVERSE_FLOW, RotorStatus.OK))
    assert out.status == WindStatus.DEGRADED
    err_v, err_a = abs(out.speed - 5.0), abs(out.angle - math.radians(80))
    assert err_v < 2.0 * math.sqrt(out.speed_variance)
    assert err_a < 2.0 * math.sqrt(out.angle_variance)


def test_an_unusable_rotor_invalidates_with_held_numbers():
    fusion = PaperRlsFusion(PaperRlsConfig(GEOMETRY))
    for _ in range(2000):
        good = fusion.update(inflows(5.0, 0.2), (1e-4, 1e-4), OK2)
    out = fusion.update((float("nan"), 4.0), (1e-4, 1e-4),
                        (RotorStatus.INVALID_INPUT, RotorStatus.OK))
    assert out.status == WindStatus.INVALID
    assert out.speed == pytest.approx(good.speed) and out.speed_variance == UNOBSERVED_VARIANCE
    assert all(math.isfinite(x) for x in out.velocity_covariance)


def test_the_angle_of_a_velocity_is_the_estimate_definition():
    for alpha in (-0.7, 0.0, 0.2, 1.2):
        u = np.array([math.cos(alpha), math.sin(alpha), 0.3])  # any elevation off the plane
        assert GEOMETRY.angle_of(-4.0 * u) == pytest.approx(alpha, abs=1e-12)
    assert GEOMETRY.angle_of((0.0, 0.0, 0.0)) == 0.0


def test_cosine_guard_uses_one_rotor():
    fusion = PaperRlsFusion(PaperRlsConfig(GEOMETRY, min_cosine=0.3))
    alpha = math.radians(60)  # rotor 1 sees 85.65 deg: cos = 0.076
    for _ in range(3000):
        out = fusion.update(inflows(8.0, alpha), (1e-4, 1e-4), OK2)
    assert out.speed == pytest.approx(8.0, abs=1e-6)
    assert out.speed_variance < 1.0


def test_variances_shrink_as_the_rls_converges_and_scale_with_input_noise():
    fusion = PaperRlsFusion(PaperRlsConfig(GEOMETRY))
    first = fusion.update(inflows(5.0, 0.2), (0.01, 0.01), OK2)
    for _ in range(3000):
        late = fusion.update(inflows(5.0, 0.2), (0.01, 0.01), OK2)
    # One accepted sample counts as 1 - lambda of the steady-state information.
    assert late.angle_variance == pytest.approx((1 - 0.995) * first.angle_variance, rel=0.05)
    quiet = PaperRlsFusion(PaperRlsConfig(GEOMETRY))
    for _ in range(3000):
        low = quiet.update(inflows(5.0, 0.2), (0.0001, 0.0001), OK2)
    assert low.angle_variance == pytest.approx(late.angle_variance / 100, rel=1e-6)
    assert low.speed_variance < late.speed_variance


def test_batch_and_per_sample_paths_agree(twins):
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
    scalar = PaperRlsFusion(PaperRlsConfig(GEOMETRY))
    ref = [scalar.update((a, b), (c, d), (e, f)) for a, b, c, d, e, f in
           zip(vp1.tolist(), vp2.tolist(), var.tolist(), var.tolist(), st1, st2, strict=True)]
    batch = PaperRlsFusion(PaperRlsConfig(GEOMETRY))
    parts = [batch.update_batch((vp1[s], vp2[s]), (var[s], var[s]), (st1[s], st2[s]))
             for s in (slice(0, 10000), slice(10000, n))]
    out = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    twins(ref, out, ("status", "speed", "angle", "speed_variance", "angle_variance",
                     "velocity", "velocity_covariance"), rtol=1e-12, atol=1e-12)
    assert {WindStatus.NO_AIRFLOW, WindStatus.INVALID, WindStatus.DEGRADED,
            WindStatus.OK} <= set(out["status"].tolist())


@pytest.mark.parametrize("a1,a2,match", [
    ((1, 0, 0), (1, 0, 0), r"the axes of front \[1.0, 0.0, 0.0\] and left .* enclose 0.00 deg"),
    ((0, 0, 0), (1, 0, 0), r"front.axis = \[0.0, 0.0, 0.0\]: must be a non-zero vector"),
    ((1, 0), (1, 0, 0), r"must have 3 elements"),
])
def test_bad_geometry_is_refused_naming_the_rotors(a1, a2, match):
    with pytest.raises(ConfigError, match=match):
        TwoRotorGeometry(a1, a2, ("front", "left"))


@pytest.mark.parametrize("field,value,match", [
    ("forgetting_factor", 1.0, r"forgetting_factor = 1: allowed range \(0, 1\)"),
    ("dead_zone", -0.5, r"dead_zone = -0.5"),
    ("sensitivity_phase", 2.0, r"sensitivity_phase = 2"),
])
def test_bad_settings_are_refused(field, value, match):
    with pytest.raises(ConfigError, match=match):
        PaperRlsConfig(GEOMETRY, **{field: value})
