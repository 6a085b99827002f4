"""Drag force of the air on the body (eqs. D1-D2): value, signs, covariance."""

import numpy as np
import pytest

from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE
from wind_vector_estimator.core.validation import ConfigError
from wind_vector_estimator.core.vehicle.drag import DragConfig, DragModel

AREAS = (0.02, 0.03, 0.05)


def test_force_is_quadratic_along_the_air_motion():
    model = DragModel(DragConfig(AREAS, 1.2))
    # head wind: the air moves towards -x relative to the body, pushing it backwards
    f, _ = model.force_one([-5.0, 0.0, 0.0], np.zeros(9))
    np.testing.assert_allclose(f, [-0.5 * 1.2 * 0.02 * 25.0, 0.0, 0.0], rtol=1e-15)
    f2, _ = model.force_one([-10.0, 0.0, 0.0], np.zeros(9))
    assert f2[0] == pytest.approx(4.0 * f[0], rel=1e-15)
    v = np.array([3.0, -4.0, 1.0])
    f, _ = model.force_one(v, np.zeros(9))
    np.testing.assert_allclose(f, 0.6 * np.array(AREAS) * np.linalg.norm(v) * v, rtol=1e-15)


@pytest.mark.parametrize("v, sigma", [([-6.0, 2.0, -1.0], 0.3), ([0.0, 0.0, 0.0], 0.5),
                                      ([-1.0, 0.5, 0.0], 0.8)])

def test_covariance_matches_monte_carlo(v, sigma):
    model = DragModel(DragConfig(AREAS, 1.2))
    A = np.array([[1.0, 0.3, 0.0], [0.3, 0.8, 0.1], [0.0, 0.1, 0.5]])
    S = sigma ** 2 * A
    _, cov = model.force_one(v, S.ravel())
    rng = np.random.default_rng(4)
    samples = rng.multivariate_normal(v, S, 100000)
    f = model.k * np.linalg.norm(samples, axis=1)[:, None] * samples
    f0 = model.k * np.linalg.norm(v) * np.array(v)
    mse = (f - f0).T @ (f - f0) / len(f)   # about the reported value (bias included)
    for k in range(3):  # 512 points against 1e5 samples
        assert cov[k, k] == pytest.approx(mse[k, k], rel=0.1)
    assert np.all(np.linalg.eigvalsh(cov) > -1e-12)


def test_unobserved_velocity_gives_a_capped_unobserved_force():
    model = DragModel(DragConfig(AREAS, 1.2))
    S = np.diag([0.01, 0.01, UNOBSERVED_VARIANCE])
    f, cov = model.force_one([-5.0, 0.0, 0.0], S.ravel())
    assert np.all(np.isfinite(f)) and np.all(np.isfinite(cov))
    assert cov[2, 2] == UNOBSERVED_VARIANCE and np.all(np.diag(cov) <= UNOBSERVED_VARIANCE)


def test_batch_rows_equal_single_samples():
    model = DragModel(DragConfig(AREAS, 1.2))
    rng = np.random.default_rng(5)
    v = rng.normal(0.0, 5.0, (50, 3))
    S = np.array([np.diag(rng.uniform(0.0, 0.2, 3)).ravel() for _ in range(50)])
    f, cov = model.force(v, S)
    for k in range(50):
        f1, c1 = model.force_one(v[k], S[k])
        np.testing.assert_allclose(f1, f[k], rtol=1e-14, atol=0)
        np.testing.assert_allclose(c1, cov[k], rtol=1e-13, atol=1e-18)


@pytest.mark.parametrize("areas, match", [((0.1, 0.1), "three"), ((0.1, -0.1, 0.1),
                                                                   r"drag_areas\[1\]")])
def test_bad_drag_areas_are_refused(areas, match):
    with pytest.raises(ConfigError, match=match):
        DragConfig(areas)


def test_the_two_branches_agree_at_the_switch():
    """Eq. D2 (analytic, |v|^2 >= 25 tr S) and eq. D3 (points) meet within 5 %."""
    from wind_vector_estimator.core.vehicle import drag

    S = np.diag([0.04, 0.02, 0.01])
    v = np.array([-1.0, 0.5, 0.3])
    v = v / np.linalg.norm(v) * np.sqrt(drag.ANALYTIC_RATIO * np.trace(S)) * 1.0001
    a = drag._second_order(v[None], S[None])[0]
    g0 = (np.linalg.norm(v) * v)[None]
    p = drag._over_points(v[None], S[None], g0)[0]
    np.testing.assert_allclose(np.diag(a), np.diag(p), rtol=0.05)


def test_the_pairwise_sum_over_the_points_is_the_plain_mean():
    """Eq. D3 is summed over the antithetic pairs (drag._over_points): the plain mean over
    all the points v + S^(1/2) z_s (the symmetric root), to rounding (relative to
    sqrt(C_ii C_jj)), also with an unobserved direction."""
    from wind_vector_estimator.core.vehicle.drag import _Z, _over_points

    rng = np.random.default_rng(9)
    m = 300
    vel = rng.normal(size=(m, 3)) * 3.0
    root = rng.normal(size=(m, 3, 3))
    S = root @ np.swapaxes(root, 1, 2) * 10.0 ** rng.uniform(-2, 2, (m, 1, 1))
    S[::3] += 1e6 * np.diag([0.0, 0.0, 1.0])
    g0 = np.linalg.norm(vel, axis=1)[:, None] * vel
    vals, vecs = np.linalg.eigh(S)
    root = (vecs * np.sqrt(np.maximum(vals, 0.0))[:, None, :]) @ np.swapaxes(vecs, 1, 2)
    pts = vel[:, None, :] + _Z @ root
    d = np.linalg.norm(pts, axis=2)[:, :, None] * pts - g0[:, None, :]
    want = np.swapaxes(d, 1, 2) @ d / len(_Z)
    got = _over_points(vel, S, g0)
    sd = np.sqrt(np.einsum("mii->mi", want))
    assert np.all(np.abs(got - want) <= 1e-10 * sd[:, :, None] * sd[:, None, :])


def test_numbers_that_are_not_finite_give_no_nan():
    """A non-finite velocity gives 0 N with the unobserved variance; a non-finite
    covariance the unobserved variance; the other rows their own numbers."""
    model = DragModel(DragConfig(AREAS, 1.2))
    vel = np.array([[5.0, 0.0, 0.0], [np.nan, 0.0, 0.0], [5.0, 0.0, 0.0], [np.inf, 1.0, 0.0]])
    S = np.tile(0.01 * np.eye(3).ravel(), (4, 1))
    S[2, 4] = np.nan
    f, cov = model.force(vel, S)
    good_f, good_cov = model.force_one(vel[0], S[0])
    assert np.array_equal(f[0], good_f) and np.array_equal(cov[0], good_cov)
    assert np.array_equal(f[[1, 3]], np.zeros((2, 3)))
    assert np.array_equal(f[2], good_f)
    for k in (1, 2, 3):
        assert np.array_equal(cov[k], UNOBSERVED_VARIANCE * np.eye(3))


def test_read_only_and_strided_inputs_give_the_same_numbers():
    """Read-only or non-contiguous arrays (e.g. a table's columns) go to the kernel as its
    one array type, copied: the numbers of C arrays."""
    model = DragModel(DragConfig(AREAS, 1.2))
    rng = np.random.default_rng(4)
    vel = rng.normal(0.0, 2.0, (20, 3))
    S = np.array([np.diag(d).ravel() for d in rng.uniform(0.01, 1.0, (20, 3))])
    f, cov = model.force(vel, S)
    ro_vel, ro_S = vel.copy(), S.copy()
    ro_vel.flags.writeable = ro_S.flags.writeable = False
    f2, cov2 = model.force(ro_vel, ro_S)
    wide = np.zeros((20, 6))
    wide[:, ::2] = vel
    f3, cov3 = model.force(wide[:, ::2], S)
    assert np.array_equal(f, f2) and np.array_equal(cov, cov2)
    assert np.array_equal(f, f3) and np.array_equal(cov, cov3)
