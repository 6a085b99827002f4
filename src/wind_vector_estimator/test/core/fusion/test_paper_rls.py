import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.signal import lfilter

from wind_vector_estimator.core.fusion.paper_rls import (
    PaperRlsConfig,
    PaperRlsFusion,
    TwoRotorGeometry,
)
from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE, RotorStatus, WindStatus
from wind_vector_estimator.core.validation import ConfigError
from wind_vector_estimator.testing.estimates import inflow_arrays, inflow_estimates

SIGMA = math.radians(51.3)
GEOMETRY = TwoRotorGeometry((math.cos(SIGMA / 2), -math.sin(SIGMA / 2), 0.0),
                            (math.cos(SIGMA / 2), math.sin(SIGMA / 2), 0.0))
OK2 = (RotorStatus.OK, RotorStatus.OK)


def fuse(fusion, vp, var, status=OK2):
    return fusion.update(inflow_estimates(vp, var, status))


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
        out = fuse(fusion, vp, (1e-4, 1e-4), OK2)
    assert out.status == WindStatus.OK
    assert abs(out.angle - alpha) < 1e-6
    assert abs(out.speed - V) < 1e-6
    u = np.array([math.cos(alpha), math.sin(alpha), 0.0])
    np.testing.assert_allclose(out.velocity, -V * u, atol=1e-5)


def test_angle_follows_a_step_with_the_forgetting_factor():
    fusion = PaperRlsFusion(PaperRlsConfig(GEOMETRY))
    for _ in range(2000):
        fuse(fusion, inflows(5.0, math.radians(10)), (1e-4, 1e-4), OK2)
    errs = []
    for _ in range(1500):
        errs.append(fuse(fusion, inflows(5.0, math.radians(15)), (1e-4, 1e-4), OK2).angle
                    - math.radians(15))
    tau = 1.0 / (1.0 - 0.995)  # 200 samples
    assert abs(errs[int(tau)]) < 0.5 * math.radians(5)
    assert abs(errs[int(5 * tau)]) < 0.02 * math.radians(5)


def test_dead_zone_holds_the_angle_and_says_no_airflow():
    fusion = PaperRlsFusion(PaperRlsConfig(GEOMETRY))
    out = fuse(fusion, (0.1, 0.12), (1e-4, 1e-4), OK2)
    assert out.status == WindStatus.NO_AIRFLOW
    assert out.angle_variance == UNOBSERVED_VARIANCE and fusion.theta == 0.0
    for _ in range(2000):
        fuse(fusion, inflows(5.0, math.radians(10)), (1e-4, 1e-4), OK2)
    theta = fusion.theta
    out = fuse(fusion, (0.1, 0.3), (1e-4, 1e-4), OK2)
    assert out.status == WindStatus.NO_AIRFLOW and fusion.theta == theta
    assert out.angle == pytest.approx(math.radians(10), abs=1e-9)


@pytest.mark.parametrize("flag", [RotorStatus.SATURATED, RotorStatus.OUT_OF_RANGE,
                                  RotorStatus.REVERSE_FLOW])
def test_a_rotor_without_a_measurement_never_updates_the_estimate(flag):
    fusion = PaperRlsFusion(PaperRlsConfig(GEOMETRY))
    for _ in range(2000):
        good = fuse(fusion, inflows(5.0, 0.2), (1e-4, 1e-4), OK2)
    theta, P = fusion.theta, fusion.P
    for _ in range(500):  # wrong values with the flag: they must not move anything
        out = fuse(fusion, (0.0, 4.0), (1e-4, 1e-4), (flag, RotorStatus.OK))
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
        fuse(fusion, inflows(5.0, math.radians(30)), (1e-4, 1e-4), OK2)
    vp1, vp2 = inflows(5.0, math.radians(80))
    assert vp1 < 0 < vp2
    for _ in range(3000):
        out = fuse(fusion, (0.0, vp2), (1e-3, 1e-3), (RotorStatus.REVERSE_FLOW, RotorStatus.OK))
    assert out.status == WindStatus.DEGRADED
    err_v, err_a = abs(out.speed - 5.0), abs(out.angle - math.radians(80))
    assert err_v < 2.0 * math.sqrt(out.speed_variance)
    assert err_a < 2.0 * math.sqrt(out.angle_variance)


def test_an_unusable_rotor_invalidates_with_held_numbers():
    fusion = PaperRlsFusion(PaperRlsConfig(GEOMETRY))
    for _ in range(2000):
        good = fuse(fusion, inflows(5.0, 0.2), (1e-4, 1e-4), OK2)
    out = fuse(fusion, (float("nan"), 4.0), (1e-4, 1e-4),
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
        out = fuse(fusion, inflows(8.0, alpha), (1e-4, 1e-4), OK2)
    assert out.speed == pytest.approx(8.0, abs=1e-6)
    assert out.speed_variance < 1.0


def test_variances_shrink_as_the_rls_converges_and_scale_with_input_noise():
    fusion = PaperRlsFusion(PaperRlsConfig(GEOMETRY))
    first = fuse(fusion, inflows(5.0, 0.2), (0.01, 0.01), OK2)
    for _ in range(3000):
        late = fuse(fusion, inflows(5.0, 0.2), (0.01, 0.01), OK2)
    # White noise averaged by the forgetting factor: (1 - lambda) / (1 + lambda) of one
    # sample's variance (first: nearly one sample, with the prior P[0] = 100).
    lam = 0.995
    assert late.angle_variance == pytest.approx((1 - lam) / (1 + lam) * first.angle_variance,
                                                rel=0.05)
    quiet = PaperRlsFusion(PaperRlsConfig(GEOMETRY))
    for _ in range(3000):
        low = fuse(quiet, inflows(5.0, 0.2), (0.0001, 0.0001), OK2)
    assert low.angle_variance == pytest.approx(late.angle_variance / 100, rel=1e-6)
    assert low.speed_variance < late.speed_variance


@pytest.mark.parametrize("rho", [0.0, 0.9, 0.99])
def test_reported_variances_match_monte_carlo_of_correlated_noise(rho):
    """AR(1) V_p noise (as the observer's): the reported variances are the spread of
    400 runs (sampling error of a variance from 400 runs: 7 %)."""
    runs, n, sd = 400, 3000, 0.05
    rng = np.random.default_rng(5)
    vp = np.array(inflows(5.0, math.radians(12)))
    ends, reported = [], None
    for _ in range(runs):
        white = rng.normal(0.0, sd * math.sqrt(1 - rho * rho), (2, n))
        noise = np.stack([lfilter([1.0], [1.0, -rho], w, zi=[rho * sd * rng.normal()])[0]
                          for w in white])
        fusion = PaperRlsFusion(PaperRlsConfig(GEOMETRY))
        out = fusion.update_batch(tuple(inflow_arrays(vp[i] + noise[i], sd * sd,
                                                      correlation=rho) for i in range(2)))
        ends.append((out["speed"][-1], out["angle"][-1]))
        reported = (out["speed_variance"][-1], out["angle_variance"][-1])
    ends = np.array(ends)
    assert np.var(ends[:, 0]) == pytest.approx(reported[0], rel=0.2)
    assert np.var(ends[:, 1]) == pytest.approx(reported[1], rel=0.2)


@pytest.mark.parametrize("r", [0.0, 1.0])
def test_a_model_error_is_reported_as_the_bias_it_causes(r):
    """A persistent V_p offset of exactly the reported model error (1 sigma, same sign on
    both rotors): with correlation 1 the reported sigma is the bias (to first order);
    with 0 it is the root sum of squares of the rotors' parts, which do not cancel as
    equal offsets do in Y = (V_p2 - V_p1) cos(beta): more than the bias."""
    mu = (0.04, 0.04)
    vp = inflows(6.0, math.radians(8))
    fusion = PaperRlsFusion(PaperRlsConfig(GEOMETRY, model_correlation=r))
    est = inflow_estimates([x + m for x, m in zip(vp, mu, strict=True)], (0.0016, 0.0016),
                           noise_variance=0.0, model_error=0.04)
    for _ in range(3000):
        out = fusion.update(est)
    bias = abs(out.angle - math.radians(8))
    assert bias > 1e-4
    if r == 1.0:
        assert math.sqrt(out.angle_variance) == pytest.approx(bias, rel=0.02)
    else:
        assert math.sqrt(out.angle_variance) > 2.0 * bias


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
    ref = [fuse(scalar, (a, b), (c, d), (e, f)) for a, b, c, d, e, f in
           zip(vp1.tolist(), vp2.tolist(), var.tolist(), var.tolist(), st1, st2, strict=True)]
    batch = PaperRlsFusion(PaperRlsConfig(GEOMETRY))
    parts = [batch.update_batch((inflow_arrays(vp1[s], var[s], st1[s]),
                                 inflow_arrays(vp2[s], var[s], st2[s])))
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
