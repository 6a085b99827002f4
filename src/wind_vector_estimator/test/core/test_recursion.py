import numpy as np
import pytest

from wind_vector_estimator.core.recursion import BLOCK, recursion


def loop(a, x, start):
    """The per-sample recursion y = a y + x, in plain floats."""
    y, out = start, []
    for v in x.tolist():
        y = a * y + v
        out.append(y)
    return np.array(out)


@pytest.mark.parametrize("a", [0.995, 0.990025, 0.9, 0.3, 0.0, 1.0, -0.6])
@pytest.mark.parametrize("n", [1, 5, BLOCK, BLOCK + 1, 3 * BLOCK + 7, 20000])
def test_the_blocked_recursion_is_the_loop_to_rounding(a, n):
    rng = np.random.default_rng(n)
    x = rng.normal(2.0, 1.0, n)
    want = loop(a, x, 1.5)
    got = recursion(a, x, 1.5)
    if n <= BLOCK:  # the plain loop: bit for bit
        assert np.array_equal(got, want)
    scale = np.abs(want).max()
    np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-14 * scale)


def test_columns_are_their_own_recursions_and_chunks_continue():
    rng = np.random.default_rng(4)
    x = rng.normal(size=(5000, 7))
    start = rng.normal(size=7)
    together = recursion(0.99, x, start)
    for k in range(7):
        assert np.array_equal(together[:, k], recursion(0.99, x[:, k], start[k]))
        np.testing.assert_allclose(together[:, k], loop(0.99, x[:, k], start[k]),
                                   rtol=1e-13, atol=1e-13)
    # consecutive calls, each from the last value of the one before, make one recursion
    parts, y = [], start
    for a, b in ((0, 10), (10, 1234), (1234, 1240), (1240, 5000)):
        parts.append(recursion(0.99, x[a:b], y))
        y = parts[-1][-1]
    np.testing.assert_allclose(np.concatenate(parts), together, rtol=1e-13, atol=1e-13)
    assert recursion(0.99, np.zeros((0, 7)), start).shape == (0, 7)
