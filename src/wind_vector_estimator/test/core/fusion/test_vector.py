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
from wind_vector_estimator.core.fusion.vector import VectorConfig, VectorFusion
from wind_vector_estimator.core.rotor.estimator import RotorEstimate
from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE, RotorStatus, WindStatus
from wind_vector_estimator.core.validation import ConfigError
from wind_vector_estimator.testing.estimates import (
    inflow_arrays,
    inflow_estimate,
    inflow_estimates,
)

#: A canted hexarotor: tilted +-30 deg about the arm, canted 20 deg, alternating.
HEX = tuple(
    (math.sin(t) * math.cos(a + math.pi / 2) + math.sin(c) * math.cos(a),
     math.sin(t) * math.sin(a + math.pi / 2) + math.sin(c) * math.sin(a),
     math.cos(t) * math.cos(c))
    for a, t, c in ((k * math.pi / 3, (-1) ** k * math.radians(30), math.radians(20))
                    for k in range(6)))
NAMES6 = tuple(f"r{k}" for k in range(6))
OK6 = (RotorStatus.OK,) * 6


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def seen(axes, q, w=None, psi=None):
    """Eq. 18 per rotor: V_p,i = |q| cos(w_i theta_i + psi_i)."""
    n = len(axes)
    w = w or (1.0,) * n
    psi = psi or (0.0,) * n
    V = np.linalg.norm(q)
    return [V * math.cos(wi * math.acos(np.clip(unit(a) @ q / V, -1, 1)) + pi)
            for a, wi, pi in zip(axes, w, psi, strict=True)]


def run(fusion, vp, var=1e-4, status=None, n=3000, **kwargs):
    est = inflow_estimates(vp, (var,) * len(vp), status, **kwargs)
    for _ in range(n):
        out = fusion.update(est)
    return out


axis_strategy = st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).filter(
    lambda a: np.linalg.norm(a) > 0.3)


@given(st.lists(axis_strategy, min_size=3, max_size=8),
       st.tuples(st.floats(-12, 12), st.floats(-12, 12), st.floats(-12, 12)))
@settings(max_examples=80, deadline=None)
def test_noiseless_inflows_give_the_air_velocity_for_any_geometry(axes, q):
    q = np.array(q)
    assume(np.linalg.norm(q) > 1.0)
    s = np.linalg.svd(np.array([unit(a) for a in axes]), compute_uv=False)
    assume(s[-1] > 0.2 * s[0])  # the axes span 3D, not nearly a plane
    names = tuple(f"r{i}" for i in range(len(axes)))
    fusion = VectorFusion(VectorConfig(tuple(axes), names, initial_covariance=1e6))
    fusion.update_batch([inflow_arrays(np.full(3000, unit(a) @ q), 1e-4) for a in axes])
    out = fusion.last
    assert out.status == WindStatus.OK and out.rotors_used == 2 ** len(axes) - 1
    np.testing.assert_allclose(out.velocity, -q, atol=1e-4)
    assert out.speed == pytest.approx(np.linalg.norm(q), abs=1e-4)
    u = q / np.linalg.norm(q)
    assert out.elevation == pytest.approx(math.asin(u[2]), abs=1e-4)
    if math.hypot(u[0], u[1]) > 0.1:  # else the azimuth is ill-defined
        wrapped = math.remainder(out.azimuth - math.atan2(u[1], u[0]), 2 * math.pi)
        assert abs(wrapped) < 1e-3


@given(st.floats(0.85, 1.15), st.floats(-0.15, 0.15), st.floats(-40, 40), st.floats(-30, 30))
@settings(max_examples=15, deadline=None)
def test_the_angular_sensitivity_of_eq_18_is_inverted(w, psi, az_deg, el_deg):
    """w != 1: V_p is no longer linear in q; one Gauss-Newton step per sample converges."""
    az, el = math.radians(az_deg), math.radians(el_deg)
    q = 8.0 * np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az),
                        math.sin(el)])
    axes = ((1, 0, 0.3), (0.5, 0.8, 0.2), (0.5, -0.8, 0.2), (0.7, 0, 0.7), (0.7, 0, -0.7))
    gains, phases = (w,) * 5, (psi,) * 5
    vp = seen(axes, q, gains, phases)
    assume(min(vp) > 0.5)
    fusion = VectorFusion(VectorConfig(axes, tuple("abcde"), sensitivity_gain=gains,
                                       sensitivity_phase=phases))
    out = run(fusion, vp, n=2500)
    assert out.status == WindStatus.OK
    np.testing.assert_allclose(out.velocity, -q, atol=1e-3)


def test_two_rotors_give_the_paper_s_answer_and_say_the_normal_is_unobserved():
    sigma = math.radians(51.3)
    g = TwoRotorGeometry((math.cos(sigma / 2), -math.sin(sigma / 2), 0.0),
                         (math.cos(sigma / 2), math.sin(sigma / 2), 0.0))
    alpha, V = math.radians(12), 6.0
    vp = [V * math.cos(sigma / 2 + alpha), V * math.cos(sigma / 2 - alpha)]
    vector = run(VectorFusion(VectorConfig((g.axis_1, g.axis_2), ("a", "b"))), vp)
    paper = run(PaperRlsFusion(PaperRlsConfig(g)), vp)
    # OK: everything two rotors can observe is observed; the plane normal never is.
    assert vector.status == paper.status == WindStatus.OK
    assert vector.angle == pytest.approx(alpha, abs=1e-6) == paper.angle
    assert vector.speed == pytest.approx(V, abs=1e-6)
    np.testing.assert_allclose(vector.velocity, paper.velocity, atol=1e-5)
    cov = np.reshape(vector.velocity_covariance, (3, 3))
    assert cov[2, 2] == UNOBSERVED_VARIANCE and cov[0, 0] < 1e-3 and cov[1, 1] < 1e-3


def test_a_rotor_without_a_measurement_leaves_the_estimate_as_the_others_make_it():
    q = np.array([6.0, -2.0, 1.5])
    vp = [float(unit(a) @ q) for a in HEX]
    flagged = list(vp)
    flagged[2] = 40.0  # a wrong number with its flag: it must not count
    status = list(OK6)
    status[2] = RotorStatus.SATURATED
    a = run(VectorFusion(VectorConfig(HEX, NAMES6)), flagged, status=status)
    b = run(VectorFusion(VectorConfig(HEX, NAMES6)), vp, status=status)
    assert a == b
    assert a.status == WindStatus.OK and a.rotors_used == 0b111011  # five rotors span 3D
    np.testing.assert_allclose(a.velocity, -q, atol=1e-4)


def test_rotors_that_span_only_a_plane_give_partial_with_the_normal_unobserved():
    q = np.array([6.0, -2.0, 1.5])
    axes = ((1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0))
    vp = [float(unit(a) @ q) for a in axes]
    fusion = VectorFusion(VectorConfig(axes, tuple("abcd")))
    run(fusion, vp)
    out = run(fusion, vp, status=(RotorStatus.OK, RotorStatus.OK, RotorStatus.REVERSE_FLOW,
                                  RotorStatus.OK), n=1)
    assert out.status == WindStatus.PARTIAL and out.rotors_used == 0b1011
    assert out.speed_variance == UNOBSERVED_VARIANCE  # |q| hangs on the unseen z
    cov = np.reshape(out.velocity_covariance, (3, 3))
    assert cov[2, 2] == UNOBSERVED_VARIANCE and cov[0, 2] == cov[1, 2] == 0.0
    assert cov[0, 0] < 1e-3
    np.testing.assert_allclose(out.velocity[:2], -q[:2], atol=1e-4)


def test_no_usable_rotor_holds_the_numbers_and_no_airflow_has_no_direction():
    fusion = VectorFusion(VectorConfig(HEX, NAMES6))
    good = run(fusion, seen(HEX, np.array([5.0, 1.0, 0.0])))
    held = run(fusion, [0.0] * 6, status=(RotorStatus.SATURATED,) * 6, n=10)
    assert held.status == WindStatus.DEGRADED and held.velocity == good.velocity
    assert held.speed_variance == UNOBSERVED_VARIANCE and held.rotors_used == 0
    invalid = run(fusion, [0.0] * 6, status=(RotorStatus.STALLED,) * 6, n=1)
    assert invalid.status == WindStatus.INVALID
    calm = run(VectorFusion(VectorConfig(HEX, NAMES6)), seen(HEX, np.array([0.2, 0.1, 0.0])))
    assert calm.status == WindStatus.NO_AIRFLOW
    assert calm.azimuth_variance == calm.elevation_variance == UNOBSERVED_VARIANCE
    assert calm.speed == pytest.approx(math.hypot(0.2, 0.1), abs=1e-6)


def ar1(rng, rho, sd, shape):
    white = rng.normal(0.0, sd * math.sqrt(1 - rho * rho), shape)
    start = rho * sd * rng.normal(size=shape[:-1])
    return np.stack([lfilter([1.0], [1.0, -rho], w, zi=[s])[0]
                     for w, s in zip(white.reshape(-1, shape[-1]), start.ravel(), strict=True)]
                    ).reshape(shape)


@pytest.mark.parametrize("rho", [0.0, 0.95])
def test_reported_covariance_matches_monte_carlo_of_correlated_noise(rho):
    """Six rotors with AR(1) V_p noise of different sizes: the reported velocity
    covariance is the spread of 300 runs (sampling error of a variance: 8 %)."""
    runs, n = 300, 2000
    sds = np.array([0.02, 0.05, 0.03, 0.08, 0.04, 0.06])
    q = np.array([7.0, 2.0, -1.0])
    vp = np.array([unit(a) @ q for a in HEX])
    rng = np.random.default_rng(3)
    noise = ar1(rng, rho, 1.0, (runs, 6, n)) * sds[None, :, None]
    ends, reported = [], None
    for k in range(runs):
        fusion = VectorFusion(VectorConfig(HEX, NAMES6))
        out = fusion.update_batch([inflow_arrays(vp[i] + noise[k, i], sds[i] ** 2,
                                                 correlation=rho) for i in range(6)])
        ends.append(out["velocity"][-1])
        reported = out["velocity_covariance"][-1].reshape(3, 3)
    empirical = np.cov(np.array(ends).T)
    # every direction: the principal axes of the reported covariance
    evals, evecs = np.linalg.eigh(reported)
    measured = np.einsum("ij,jk,ki->i", evecs.T, empirical, evecs)
    np.testing.assert_allclose(measured, evals, rtol=0.25)


def test_a_common_model_error_is_reported_as_the_bias_it_causes():
    """Offsets of exactly the reported model error on every rotor, correlation 1: the
    reported variance along the bias is the squared bias."""
    q = np.array([6.0, 1.0, 0.5])
    mu = 0.05
    vp = [float(unit(a) @ q) + mu for a in HEX]
    fusion = VectorFusion(VectorConfig(HEX, NAMES6, model_correlation=1.0))
    out = run(fusion, vp, var=mu * mu, noise_variance=0.0, model_error=mu)
    bias = -np.array(out.velocity) - q
    assert np.linalg.norm(bias) > 0.01
    u = bias / np.linalg.norm(bias)
    cov = np.reshape(out.velocity_covariance, (3, 3))
    assert math.sqrt(u @ cov @ u) == pytest.approx(np.linalg.norm(bias), rel=1e-3)


@pytest.mark.parametrize("linear", [True, False])
def test_batch_and_per_sample_paths_agree(linear, twins):
    rng = np.random.default_rng(8)
    n = 6000
    q = np.where(np.arange(n)[:, None] < 3000, [[6.0, 1.0, 0.5]], [[4.0, -2.0, 1.0]])
    q[:500] *= 0.02  # starts calm
    vp = q @ np.array([unit(a) for a in HEX]).T + rng.normal(0, 0.03, (n, 6))
    status = np.full((n, 6), RotorStatus.OK)
    status[1000:1100, 2] = RotorStatus.SATURATED
    status[1000:1100, 3:] = RotorStatus.OUT_OF_RANGE      # 3 rotors left: PARTIAL
    status[2000:2050, :] = RotorStatus.REVERSE_FLOW       # none: DEGRADED
    status[2500:2510, :] = RotorStatus.STALLED            # INVALID
    kwargs = {} if linear else {"sensitivity_gain": (1.05,) * 6,
                                "sensitivity_phase": (0.02,) * 6}
    config = VectorConfig(HEX, NAMES6, **kwargs)
    arrays = [inflow_arrays(vp[:, i], 9e-4, status[:, i], noise_variance=5e-4,
                            model_error=0.02, correlation=0.9) for i in range(6)]
    scalar = VectorFusion(config)
    ref = [scalar.update(tuple(inflow_estimates(vp[k], (9e-4,) * 6, tuple(status[k]),
                                                noise_variance=5e-4, model_error=0.02,
                                                correlation=0.9)))
           for k in range(n)]
    batch = VectorFusion(config)
    parts = [batch.update_batch([{f: a[f][s] for f in a} for a in arrays])
             for s in (slice(0, 2600), slice(2600, n))]
    out = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    twins(ref, out, ("status", "speed", "angle", "speed_variance", "angle_variance",
                     "velocity", "velocity_covariance", "azimuth", "elevation",
                     "azimuth_variance", "elevation_variance", "rotors_used"),
          rtol=1e-9, atol=1e-9)
    assert {WindStatus.NO_AIRFLOW, WindStatus.PARTIAL, WindStatus.DEGRADED,
            WindStatus.INVALID, WindStatus.OK} <= set(out["status"].tolist())


@pytest.mark.parametrize("kwargs,match", [
    ({"axes": ()}, r"give one or more rotors"),
    ({"axes": ((1, 0, 0), (0, 0, 0))}, r"b.axis = \[0.0, 0.0, 0.0\]: must be a non-zero"),
    ({"sensitivity_gain": (1.0,)}, r"sensitivity_gain = \[1.0\]: give one value per fused"),
    ({"sensitivity_phase": (0.0, 2.0)}, r"sensitivity_phase\[1\] = 2: allowed range"),
    ({"forgetting_factor": 1.0}, r"forgetting_factor = 1: allowed range \(0, 1\)"),
    ({"model_correlation": 1.5}, r"model_correlation = 1.5"),
])
def test_bad_settings_are_refused(kwargs, match):
    base = {"axes": ((1, 0, 0), (0, 1, 0)), "names": ("a", "b")}
    with pytest.raises(ConfigError, match=match):
        VectorConfig(**{**base, **kwargs})


def test_a_lagging_estimate_reports_its_lag_in_the_covariance():
    """The air turning at 0.1 rad/s (8 m/s): the forgetting-factor average lags by about
    |q| 0.1 rad/s x 0.2 s = 0.16 m/s, far beyond the noise's sigma of a few mm/s. The lag
    enters the covariance: the error is within 2 sigma along itself."""
    n, T = 6000, 1e-3
    t = np.arange(n) * T
    q = 8.0 * np.column_stack((np.cos(0.1 * t), np.sin(0.1 * t), np.full(n, 0.2)))
    rng = np.random.default_rng(2)
    vp = q @ np.array([unit(a) for a in HEX]).T + rng.normal(0, 0.02, (n, 6))
    fusion = VectorFusion(VectorConfig(HEX, NAMES6))
    out = fusion.update_batch([inflow_arrays(vp[:, i], 4e-4) for i in range(6)])
    k = slice(3000, n)
    err = out["velocity"][k] + q[k]
    lag = np.linalg.norm(err, axis=1)
    assert np.median(lag) > 0.1
    cov = out["velocity_covariance"][k].reshape(-1, 3, 3)
    u = err / lag[:, None]
    sigma = np.sqrt(np.einsum("ni,nij,nj->n", u, cov, u))
    assert np.mean(lag <= 2.0 * sigma) > 0.9
    steady = run(VectorFusion(VectorConfig(HEX, NAMES6)), [float(unit(a) @ q[0]) for a in HEX],
                 var=4e-4)
    assert np.sqrt(np.max(np.linalg.eigvalsh(np.reshape(steady.velocity_covariance,
                                                        (3, 3))))) < 0.02


@pytest.mark.parametrize("correlation", [0.0, 0.4])
def test_batches_of_ten_rows_with_unequal_rotors_are_the_per_sample_path(correlation, twins):
    """The lead's nodes call update_batch on ~10 rows at a time: every chunking gives the
    per-sample numbers; rotors with their own noise correlation and model errors, a
    correlated model error (R_m not the identity), PARTIAL and DEGRADED rows."""
    rng = np.random.default_rng(11)
    n = 1500
    q = np.array([5.0, -1.0, 2.0])
    vp = q @ np.array([unit(a) for a in HEX]).T + rng.normal(0, 0.03, (n, 6))
    status = np.full((n, 6), RotorStatus.OK)
    status[400:470, 2:] = RotorStatus.OUT_OF_RANGE        # two left: PARTIAL
    status[900:930, :] = RotorStatus.REVERSE_FLOW
    rho = (0.9, 0.9, 0.8, 0.9, 0.5, 0.0)
    mu = (0.02, 0.01, 0.03, 0.0, 0.02, 0.05)
    config = VectorConfig(HEX, NAMES6, model_correlation=correlation)
    arrays = [inflow_arrays(vp[:, i], 9e-4 + 1e-4 * i, status[:, i], noise_variance=5e-4,
                            model_error=mu[i], correlation=rho[i]) for i in range(6)]
    scalar = VectorFusion(config)
    ref = [scalar.update(tuple(
        inflow_estimate(vp[k, i], 9e-4 + 1e-4 * i, status[k, i], noise_variance=5e-4,
                        model_error=mu[i], correlation=rho[i]) for i in range(6)))
        for k in range(n)]
    fields = ("status", "speed", "angle", "speed_variance", "angle_variance", "velocity",
              "velocity_covariance", "azimuth", "elevation", "azimuth_variance",
              "elevation_variance", "rotors_used")
    for step in (10, 7, n):
        batch = VectorFusion(config)
        parts = [batch.update_batch([{f: a[f][s:s + step] for f in a} for a in arrays])
                 for s in range(0, n, step)]
        out = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
        twins(ref, out, fields, rtol=1e-9, atol=1e-9)
    assert {WindStatus.PARTIAL, WindStatus.DEGRADED, WindStatus.OK} <= set(
        out["status"].tolist())


@pytest.mark.parametrize("model_correlation", [0.0, 0.4])
def test_the_compiled_linear_recursion_equals_the_numpy_one(model_correlation):
    """The linear case runs compiled (core/compiled/vector.py); the general numpy path of
    update() (the Gauss-Newton step, exact for w = 1, psi = 0) is its reference: the same
    numbers to rounding over a wind that turns, the rotors' statuses changing (a plane
    only: PARTIAL; none usable: DEGRADED, INVALID), the lag gate (a step) and correlated
    noise and model errors; update_batch equals update bit for bit."""
    config = VectorConfig(HEX, NAMES6, model_correlation=model_correlation)
    compiled, reference, batch = VectorFusion(config), VectorFusion(config), VectorFusion(config)
    reference._linear = False  # noqa: SLF001 - the numpy per-sample path
    A = np.array(HEX)
    rng = np.random.default_rng(11)
    rows = []
    for k in range(1500):
        q = np.array([8.0 * math.cos(k * 2e-3), 8.0 * math.sin(k * 2e-3),
                      2.0 if k < 900 else 6.0])  # turning, then a step
        status = [RotorStatus.OK] * 6
        if 300 <= k < 400:
            status[2] = status[3] = status[4] = status[5] = RotorStatus.SATURATED  # a plane
        if 600 <= k < 620:
            status = [RotorStatus.SATURATED] * 6                                   # none used
        if 700 <= k < 710:
            status = [RotorStatus.INVALID_INPUT] * 6
        vp = A @ q + rng.normal(0, 0.05, 6)
        ests = tuple(inflow_estimate(v, 4e-3, s, noise_variance=2.5e-3, model_error=0.05,
                                     correlation=0.8) for v, s in zip(vp, status, strict=True))
        rows.append(ests)
        a, b = compiled.update(ests), reference.update(ests)
        assert a.status == b.status and a.rotors_used == b.rotors_used, k
        np.testing.assert_allclose(np.r_[a.speed, a.angle, a.velocity, a.azimuth, a.elevation],
                                   np.r_[b.speed, b.angle, b.velocity, b.azimuth, b.elevation],
                                   rtol=1e-9, atol=1e-9, err_msg=str(k))
        np.testing.assert_allclose(
            np.r_[a.velocity_covariance, a.speed_variance, a.angle_variance,
                  a.azimuth_variance, a.elevation_variance],
            np.r_[b.velocity_covariance, b.speed_variance, b.angle_variance,
                  b.azimuth_variance, b.elevation_variance], rtol=1e-7, atol=1e-12,
            err_msg=str(k))
    out = batch.update_batch([{name: np.array([getattr(r[i], name) for r in rows])
                               for name in RotorEstimate._fields} for i in range(6)])
    assert set(out["status"].tolist()) >= {WindStatus.OK, WindStatus.PARTIAL,
                                           WindStatus.DEGRADED, WindStatus.INVALID}
    again = VectorFusion(config)
    per_sample = [again.update(r) for r in rows]
    assert out["speed"].tolist() == [s.speed for s in per_sample]
    assert out["velocity_covariance"].tolist() == [list(s.velocity_covariance)
                                                   for s in per_sample]
