import numpy as np

from wind_vector_estimator.core.fusion import symmetric as sym


def stack(n=500, seed=2, spread=1e6):
    """Positive definite 3x3 matrices, some as badly conditioned as the fusion's R of two
    rotors (one direction seen only by the prior: eigenvalues 1e-2 and 1e4)."""
    rng = np.random.default_rng(seed)
    Q = np.linalg.qr(rng.normal(size=(n, 3, 3)))[0]
    ev = 10.0 ** rng.uniform(-2, 4, (n, 3))
    ev[::3, 0] = ev[::3, 1] / spread
    M = Q @ (ev[:, :, None] * np.swapaxes(Q, 1, 2))
    return 0.5 * (M + np.swapaxes(M, 1, 2))


def test_components_round_trip_and_products_are_numpys():
    M = stack()
    m6 = M[:, sym.UPPER[0], sym.UPPER[1]]
    assert np.array_equal(sym.full(m6), M)
    rng = np.random.default_rng(3)
    g = rng.normal(size=(len(M), 3))
    np.testing.assert_allclose(sym.times_vector(m6, g), (M @ g[:, :, None])[:, :, 0],
                               rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(sym.quadratic(m6, g), np.einsum("ni,nij,nj->n", g, M, g),
                               rtol=1e-10, atol=1e-8)
    A = stack(seed=5)
    a6 = A[:, sym.UPPER[0], sym.UPPER[1]]
    want = A @ M @ A
    scale = np.abs(want).max(axis=(1, 2))[:, None, None]
    np.testing.assert_allclose(sym.full(sym.sandwich(a6, m6)) / scale, want / scale,
                               rtol=0, atol=1e-13)


def test_cholesky_solve_and_inverse_are_as_accurate_as_lapack():
    M = stack()
    m6 = M[:, sym.UPPER[0], sym.UPPER[1]]
    b = np.random.default_rng(6).normal(size=(len(M), 3))
    factor = sym.cholesky(m6)
    # the factor is LAPACK's to rounding of its largest entry (the smallest pivot of a
    # badly conditioned matrix is a difference of nearly equal numbers in both)
    ours = np.stack(factor, axis=1)[:, [0, 1, 3, 2, 4, 5]]
    lapack = np.linalg.cholesky(M)[:, [0, 1, 1, 2, 2, 2], [0, 0, 1, 0, 1, 2]]
    scale = np.abs(lapack).max(axis=1)[:, None]
    np.testing.assert_allclose(ours / scale, lapack / scale, rtol=0, atol=1e-10)
    x = sym.solve(factor, b)
    ref = np.linalg.solve(M, b[:, :, None])[:, :, 0]
    # the residual is at rounding level (backward stable), as LAPACK's
    scale = np.abs(M).max(axis=(1, 2)) * np.abs(x).max(axis=1)
    assert np.all(np.abs((M @ x[:, :, None])[:, :, 0] - b).max(axis=1) <= 1e-13 * scale)
    cond = np.linalg.cond(M)
    assert np.all(np.abs(x - ref).max(axis=1) <= 1e-14 * cond * np.abs(ref).max(axis=1))
    # the inverse: LAPACK's to its own accuracy, rounding times the condition number
    inv, lapack = sym.full(sym.inverse(factor)), np.linalg.inv(M)
    size = np.abs(lapack).max(axis=(1, 2))
    assert np.all(np.abs(inv - lapack).max(axis=(1, 2)) <= 1e-14 * cond * size)
    by_cofactors = sym.full(sym.cofactor_inverse(m6))
    assert np.all(np.abs(by_cofactors - lapack).max(axis=(1, 2)) <= 1e-14 * cond**2 * size)
