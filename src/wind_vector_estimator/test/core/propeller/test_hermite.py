import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import PchipInterpolator

from wind_vector_estimator.core.propeller.hermite import MonotoneCubic

knots = st.lists(st.floats(0.01, 1.0), min_size=2, max_size=12)
values = st.lists(st.floats(-1.0, 1.0), min_size=12, max_size=12)


def build(steps, ys):
    x = np.cumsum(steps)
    return x, np.asarray(ys[: len(x)])


@given(knots, values)
@settings(max_examples=200, deadline=None)
def test_matches_scipy_pchip(steps, ys):
    x, y = build(steps, ys)
    f = MonotoneCubic(x, y)
    xq = np.linspace(x[0], x[-1], 97)
    with np.errstate(all="ignore"):  # scipy's own division warnings on flat data
        ref = PchipInterpolator(x, y)
        ref_v, ref_s = ref(xq), ref.derivative()(xq)
    np.testing.assert_allclose(f(xq), ref_v, atol=1e-12, rtol=1e-12)
    np.testing.assert_allclose(f.evaluate(xq)[1], ref_s, atol=1e-9, rtol=1e-9)


@given(knots, values)
@settings(max_examples=200, deadline=None)
def test_monotone_data_give_a_monotone_interpolant(steps, ys):
    x, _ = build(steps, ys)
    y = -np.cumsum(np.abs(ys[: len(x)]))  # non-increasing data
    f = MonotoneCubic(x, y)
    v, s = f.evaluate(np.linspace(x[0], x[-1], 501))
    assert np.all(np.diff(v) <= 1e-15)
    assert np.all(s <= 1e-12)
    assert v.max() <= y.max() + 1e-15 and v.min() >= y.min() - 1e-15


@given(knots, values, st.lists(st.floats(-0.5, 2.0), min_size=1, max_size=20))
@settings(max_examples=200, deadline=None)
def test_scalar_path_is_identical_to_vector_path(steps, ys, queries):
    x, y = build(steps, ys)
    f = MonotoneCubic(x, y)
    vec_v, vec_s = f.evaluate(np.array(queries))
    for q, v, s in zip(queries, vec_v, vec_s, strict=True):
        assert f.evaluate_scalar(q) == (v, s)


def test_passes_through_knots():
    x = np.array([0.0, 0.2, 0.5, 0.9])
    y = np.array([0.013, 0.012, 0.011, 0.006])
    np.testing.assert_allclose(MonotoneCubic(x, y)(x), y, rtol=0, atol=1e-17)


@pytest.mark.parametrize("x,y", [([0.0], [1.0]), ([0.0, 0.0], [1.0, 2.0]),
                                 ([0.0, np.nan], [1.0, 2.0]), ([1.0, 0.0], [1.0, 2.0])])
def test_refuses_bad_knots(x, y):
    with pytest.raises(ValueError):
        MonotoneCubic(x, y)
