"""The compiled drag force (core.compiled.drag) gives the numpy reference's numbers
(core.vehicle.drag._force_numpy), and its Jacobi root of S the eigh-based symmetric root.

Tolerances: the force (eq. D1) to 1e-15 relative (the same few operations; measured:
bit for bit). The covariance entry (i, j):

* to 1e-11 sqrt(C_ii C_jj) where the two roots are the same to rounding (S well
  conditioned, diagonal, zero): eq. D3's pairwise sums cancel (by up to
  (|v|^2 / tr S)^2 ~ 600 across the noise's direction), so the order of the sums over the
  512 pairs (numpy's pairwise, the kernel's in sequence) shows; measured at most 3.3e-12
  (a rank-1 diagonal S), 1.5e-13 for a well-conditioned one;
* else to 1e-12 sqrt(kappa) sqrt(C_ii C_jj), kappa = lambda_max / max(lambda_min,
  eps lambda_max): the symmetric root is itself that ill-conditioned (an eigenvalue lambda
  known to eps lambda_max has a root known to eps lambda_max / (2 sqrt(lambda)); a
  singular S's zero eigenvalues come out of any eigen-solver as +-eps lambda_max, roots
  up to sqrt(eps lambda_max)), so two correct solvers (the kernel's Jacobi rotations,
  LAPACK's eigh) differ by that much (measured: at most 9e-14 sqrt(kappa); 3.6e-6
  sqrt(C_ii C_jj) for a generic rank-1 S, 4e-11 for S with a 1e6 direction beside 1e-2).
"""

import numpy as np
import pytest

from wind_vector_estimator.core.compiled.drag import WORK_SHAPE, symmetric_root
from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE
from wind_vector_estimator.core.vehicle.drag import (
    ANALYTIC_RATIO,
    DragConfig,
    DragModel,
    _force_numpy,
    _symmetric_root,
)

EPS = np.finfo(float).eps
AREAS = (0.02, 0.03, 0.05)


def kernel_root(S):
    work = np.empty(WORK_SHAPE)
    work[6] = S
    symmetric_root(work)
    return work[2].copy()


def root_conditioning(S):
    """sqrt(kappa) of each S (m, 3, 3), kappa as in the module docstring."""
    lam = np.linalg.eigvalsh(0.5 * (S + np.swapaxes(S, 1, 2)))
    top = np.maximum(lam[:, 2], 0.0)
    low = np.maximum(lam[:, 0], EPS * top)
    return np.sqrt(np.divide(top, low, out=np.ones_like(top), where=top > 0.0))


def rotations(rng, m):
    return np.linalg.qr(rng.normal(size=(m, 3, 3)))[0]


def covariances(kind, rng, m):
    """m covariances of a kind: random (Wishart), well conditioned, isotropic (a triple
    eigenvalue), a double eigenvalue, rank 2, rank 1, zero, diagonal with zeros, an
    unobserved direction (1e6 beside 1e-2), huge (the cap)."""
    Q = rotations(rng, m)
    if kind == "random":
        A = rng.normal(size=(m, 3, 3))
        S = A @ np.swapaxes(A, 1, 2)
    elif kind == "well_conditioned":
        S = Q @ (rng.uniform(0.2, 1.0, (m, 3))[:, :, None] * np.swapaxes(Q, 1, 2))
    elif kind == "isotropic":
        S = np.eye(3) * np.ones((m, 1, 1))
    elif kind == "double":
        S = Q @ (np.array([1.0, 1.0, 0.0])[None, :, None] * np.swapaxes(Q, 1, 2))
        S = S + np.eye(3) * rng.uniform(0.1, 3.0, (m, 1, 1))
    elif kind == "rank2":
        B = rng.normal(size=(m, 3, 2))
        S = B @ np.swapaxes(B, 1, 2)
    elif kind == "rank1":
        u = rng.normal(size=(m, 3, 1))
        S = u @ np.swapaxes(u, 1, 2)
    elif kind == "zero":
        S = np.zeros((m, 3, 3))
    elif kind == "diagonal_zeros":
        S = rng.uniform(0.1, 1.0, (m, 3))[:, :, None] * np.eye(3)
        rows = np.arange(m)
        S[rows, rows % 3, rows % 3] = 0.0            # rank 2
        rows = rows[::2]
        S[rows, (rows + 1) % 3, (rows + 1) % 3] = 0.0  # rank 1
    elif kind == "unobserved":
        S = Q @ (np.array([1e-2, 3e-2, 1e6])[None, :, None] * np.swapaxes(Q, 1, 2))
        return S
    elif kind == "huge":
        S = Q @ (rng.uniform(1e3, 1e8, (m, 3))[:, :, None] * np.swapaxes(Q, 1, 2))
        return S
    return S * 10.0 ** rng.uniform(-3.0, 1.0, (m, 1, 1))


KINDS = ["random", "well_conditioned", "isotropic", "double", "rank2", "rank1", "zero",
         "diagonal_zeros", "unobserved", "huge"]


def velocities(S, rng):
    """Velocities of |v|^2 / (ANALYTIC_RATIO tr S) spread over [0, 4] (both branches),
    a tenth at the switch (ratio 1 +- 1e-9, both sides), v = 0 in some rows."""
    m = len(S)
    d = rng.normal(size=(m, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    ratio = rng.uniform(0.0, 4.0, m)
    ratio[::10] = 1.0 + 1e-9 * rng.choice([-1.0, 1.0], len(ratio[::10]))
    ratio[5::25] = 0.0
    tr = np.trace(S, axis1=1, axis2=2)
    speed = np.sqrt(ratio * ANALYTIC_RATIO * np.where(tr > 0.0, tr, 1.0))
    return d * speed[:, None]


def assert_same(model, v, S, conditioning=False):
    """The kernel's (force, covariance) are the reference's (tolerances: the module
    docstring; ``conditioning``: with the root's sqrt(kappa))."""
    f, cov = model.force(v, S)
    f_ref, cov_ref = _force_numpy(model.k, v, S)
    np.testing.assert_allclose(f, f_ref, rtol=1e-15, atol=0.0)
    sd = np.sqrt(np.einsum("mii->mi", cov_ref))
    rtol = np.full(len(v), 1e-11)
    if conditioning:
        rtol = np.maximum(rtol, 1e-12 * root_conditioning(S))
    assert np.all(np.abs(cov - cov_ref) <= rtol[:, None, None] * sd[:, :, None] * sd[:, None, :])
    return f, cov


@pytest.mark.parametrize("kind", KINDS)
def test_the_jacobi_root_is_the_eigh_symmetric_root(kind):
    rng = np.random.default_rng(KINDS.index(kind))
    S = covariances(kind, rng, 300)
    want = _symmetric_root(S)
    got = np.array([kernel_root(s) for s in S])
    size = np.linalg.norm(want, axis=(1, 2))
    err = np.linalg.norm(got - want, axis=(1, 2))
    assert np.all(err <= 1e-12 * root_conditioning(S) * size)
    # it is a root (R R = S), symmetric
    assert np.all(np.linalg.norm(got @ got - S, axis=(1, 2))
                  <= 1e-13 * np.linalg.norm(S, axis=(1, 2)) * root_conditioning(S))
    assert np.array_equal(got, np.swapaxes(got, 1, 2))
    if kind in ("well_conditioned", "isotropic", "double", "zero", "diagonal_zeros"):
        assert np.all(err <= 1e-12 * size)


def test_the_root_of_a_diagonal_or_isotropic_s_is_exact():
    """No rotation: the root is the entries' square roots, whatever the repeated
    eigenvalue (the eigenvectors' basis of sigma^2 I is arbitrary, the root is not)."""
    for d in ([0.04, 0.04, 0.04], [0.0, 2.0, 0.0], [0.0, 0.0, 0.0], [1e6, 1e-2, 1e-2]):
        np.testing.assert_array_equal(kernel_root(np.diag(d)), np.diag(np.sqrt(d)))
    # a rotated sigma^2 I is sigma I to rounding, for the kernel and the reference
    Q = rotations(np.random.default_rng(1), 1)[0]
    S = Q @ (0.09 * np.eye(3)) @ Q.T
    np.testing.assert_allclose(kernel_root(S), 0.3 * np.eye(3), atol=1e-15)
    np.testing.assert_allclose(_symmetric_root(S[None])[0], 0.3 * np.eye(3), atol=1e-15)


@pytest.mark.parametrize("kind", KINDS)
def test_the_kernel_gives_the_numpy_force_and_covariance(kind):
    rng = np.random.default_rng(100 + KINDS.index(kind))
    S = covariances(kind, rng, 400)
    v = velocities(S, rng)
    model = DragModel(DragConfig(AREAS, 1.2))
    speed2 = np.sum(v * v, axis=1)
    analytic = (speed2 >= ANALYTIC_RATIO * np.trace(S, axis1=1, axis2=2)) & (speed2 > 0.0)
    if kind != "zero":   # both branches are compared (S = 0: eq. D2 but at v = 0)
        assert 0.2 < analytic.mean() < 0.8
    exact_root = kind in ("well_conditioned", "isotropic", "double", "zero",
                          "diagonal_zeros", "huge")
    _, cov = assert_same(model, v, S, conditioning=not exact_root)
    if kind == "huge":   # the cap: at most 1e6 per component, in kernel and reference
        assert np.any(np.einsum("mii->mi", cov) == UNOBSERVED_VARIANCE)
        assert np.all(np.einsum("mii->mi", cov) <= UNOBSERVED_VARIANCE)
    if kind == "zero":   # no noise: no error (eq. D2 with S = 0, eq. D3 at v = 0)
        assert np.all(cov == 0.0)


def test_equal_and_zero_drag_areas():
    rng = np.random.default_rng(7)
    S = covariances("random", rng, 300)
    v = velocities(S, rng)
    for areas in ((0.04, 0.04, 0.04), (0.0, 0.03, 0.0), (0.0, 0.0, 0.0)):
        model = DragModel(DragConfig(areas, 1.2))
        f, cov = assert_same(model, v, S, conditioning=True)
        zero = np.array(areas) == 0.0
        assert np.all(f[:, zero] == 0.0)
        assert np.all(cov[:, zero, :] == 0.0) and np.all(cov[:, :, zero] == 0.0)


def test_the_switch_between_the_branches_is_the_references():
    """Rows at |v|^2 = ANALYTIC_RATIO tr S exactly and one rounding either side take the
    reference's branch (the force covariance jumps there by up to a few %)."""
    S = np.diag([0.04, 0.02, 0.01])
    v0 = np.array([-1.0, 0.5, 0.3]) / np.linalg.norm([-1.0, 0.5, 0.3])
    speed = np.sqrt(ANALYTIC_RATIO * np.trace(S))
    v = np.array([v0 * s for s in (np.nextafter(speed, 0.0), speed,
                                   np.nextafter(speed, 2.0))])
    assert_same(DragModel(DragConfig(AREAS, 1.2)), v, np.repeat(S[None], 3, axis=0))


def test_force_one_is_the_batch_row_bit_for_bit():
    rng = np.random.default_rng(11)
    S = covariances("random", rng, 60)
    v = velocities(S, rng)
    model = DragModel(DragConfig(AREAS, 1.2))
    f, cov = model.force(v, S.reshape(-1, 9))
    for k in range(len(v)):
        f1, c1 = model.force_one(tuple(v[k]), tuple(S[k].ravel()))
        assert np.array_equal(f1, f[k]) and np.array_equal(c1, cov[k])
        assert f1.shape == (3,) and c1.shape == (3, 3)


def test_non_finite_input_gives_an_unobserved_force_not_a_nan_or_an_exception():
    """A non-finite velocity or covariance (numpy's eigh raised LinAlgError on a
    non-finite S): no NaN out; the force of a finite v stays, its covariance unobserved;
    a non-finite v gives 0 N, unobserved; the other rows are untouched."""
    model = DragModel(DragConfig(AREAS, 1.2))
    unobserved = 1e6 * np.eye(3)
    f, cov = model.force_one([1.0, 0.0, 0.0], np.full(9, np.nan))
    assert np.array_equal(f, model.force_one([1.0, 0.0, 0.0], 0.01 * np.eye(3))[0])
    assert np.array_equal(cov, unobserved)
    f, cov = model.force_one([np.nan, 0.0, 0.0], 0.01 * np.eye(3))
    assert np.array_equal(f, np.zeros(3)) and np.array_equal(cov, unobserved)
    v = np.array([[1.0, 2.0, 0.0], [np.inf, 0.0, 0.0], [0.5, 0.0, 0.1]])
    S = np.stack([0.01 * np.eye(3)] * 3)
    f, cov = model.force(v, S)
    f0, cov0 = model.force(v[[0, 2]], S[[0, 2]])
    assert np.array_equal(f[[0, 2]], f0) and np.array_equal(cov[[0, 2]], cov0)
    assert np.array_equal(f[1], np.zeros(3)) and np.array_equal(cov[1], unobserved)


def test_any_layout_is_taken_and_a_wrong_shape_refused():
    rng = np.random.default_rng(13)
    S = covariances("well_conditioned", rng, 20)
    v = velocities(S, rng)
    model = DragModel(DragConfig(AREAS, 1.2))
    f, cov = model.force(v, S)
    f_t, cov_t = model.force(np.asfortranarray(v), np.asfortranarray(S.reshape(-1, 9)))
    assert np.array_equal(f, f_t) and np.array_equal(cov, cov_t)
    wide = np.zeros((len(v), 6))
    wide[:, ::2] = v
    f_s, cov_s = model.force(wide[:, ::2], S)   # a strided view
    assert np.array_equal(f, f_s) and np.array_equal(cov, cov_s)
    with pytest.raises(ValueError, match=r"\(M, 3\)"):
        model.force(v[:, :2], S)
    with pytest.raises(ValueError):
        model.force(v, S[:, :2])
