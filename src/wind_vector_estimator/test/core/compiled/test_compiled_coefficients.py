"""The compiled C_Q inversion and inflow give the numpy paths' numbers (bit for bit; the
brief asks 1e-12 relative in J), on the shipped APC 9x7.5E map, random points, points on
the branches, and non-finite input."""

import numpy as np
import pytest

from wind_vector_estimator.core.compiled.coefficients import _segment, pack
from wind_vector_estimator.core.propeller.characteristic import CoefficientMap, Inversion
from wind_vector_estimator.core.rotor.inflow import InflowConfig, InflowModel
from wind_vector_estimator.core.rotor.observer import ErrorStatistics
from wind_vector_estimator.core.status import RotorStatus

NON_FINITE = [np.nan, np.inf, -np.inf]


def hand_written_two_speed():
    """A 2-speed table used as given (smoothing none, flatness from the cubic)."""
    J = [0.0, 0.1, 0.2, 0.3, 0.6, 0.9]
    return CoefficientMap.from_arrays(
        "torque_coefficient", J * 2,
        [0.0120, 0.0121, 0.0125, 0.0124, 0.0100, 0.0050,
         0.0118, 0.0120, 0.0123, 0.0121, 0.0098, 0.0049], rpm=[3000.0] * 6 + [6000.0] * 6)


def one_d():
    return CoefficientMap.from_arrays("torque_coefficient", [0.0, 0.2, 0.4, 0.6, 0.8],
                                      [0.0130, 0.0125, 0.0115, 0.0090, 0.0058])


def points(cq, n, seed):
    """Random (c, rpm) over and beyond the table, values on the branches (round trips),
    and non-finite ones."""
    rng = np.random.default_rng(seed)
    rpm = rng.uniform(500.0, 9000.0, n)
    c = rng.uniform(-0.002, 0.02, n)
    on = rpm[: n // 4]
    lo, hi = np.array([cq.branch(float(r)) for r in on]).T
    c_on = cq.evaluate(lo + rng.uniform(0.0, 1.0, len(on)) * (hi - lo), on)[0]
    c_bad = np.array(NON_FINITE + [0.012, 0.012, 0.012])
    rpm_bad = np.array([3000.0] * 3 + NON_FINITE)
    return np.concatenate([c, c_on, c_bad]), np.concatenate([rpm, on, rpm_bad])


def compiled_and_numpy_inflow(model, w, q):
    """(numpy inflow, compiled inflow) of the samples, asserted equal bit for bit."""
    got = model.inflow_batch(w, q)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        want = model.inflow_numpy(w, q)
    for name, a, b in zip(want._fields, want, got, strict=True):
        assert np.array_equal(np.asarray(a, dtype=float), np.asarray(b, dtype=float),
                              equal_nan=True), name
    return want, got


@pytest.mark.parametrize("which", ["apce", "hand_written", "one_d"])
def test_compiled_inverse_is_the_numpy_inverse(apce_9x75, which):
    cq = {"apce": apce_9x75[0], "hand_written": hand_written_two_speed(),
          "one_d": one_d()}[which]
    c, rpm = points(cq, 40000, 3)
    J, outcome = cq.invert(c, rpm)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        J_ref, outcome_ref = cq.invert_numpy(c, rpm)
    assert np.array_equal(outcome, outcome_ref)
    assert np.array_equal(J, J_ref, equal_nan=True)
    # every outcome occurs, so every branch of the kernel was compared
    assert set(outcome.tolist()) >= {Inversion.SOLVED, Inversion.ABOVE, Inversion.BELOW}
    assert outcome.dtype == outcome_ref.dtype and J.shape == c.shape


def test_compiled_inverse_keeps_the_input_shape_and_broadcasts(apce_9x75):
    cq = apce_9x75[0]
    c = np.linspace(0.004, 0.012, 12).reshape(3, 4)
    J, outcome = cq.invert(c, 4000.0)
    J_ref, outcome_ref = cq.invert_numpy(c, 4000.0)
    assert J.shape == (3, 4) and np.array_equal(J, J_ref)
    assert np.array_equal(outcome, outcome_ref)
    assert cq.invert(0.008, 4000.0)[0].shape == ()


def test_compiled_inverse_on_read_only_and_strided_input(apce_9x75):
    cq = apce_9x75[0]
    c = np.linspace(0.004, 0.012, 40)[::2]
    frozen = c.copy()
    frozen.flags.writeable = False
    assert np.array_equal(cq.invert(c, 4000.0)[0], cq.invert(frozen, 4000.0)[0])
    assert np.array_equal(cq.invert(c, 4000.0)[0], cq.invert_numpy(c, 4000.0)[0])


@pytest.mark.parametrize("which", ["apce", "hand_written", "one_d"])
def test_compiled_inflow_is_the_numpy_inflow(apce_9x75, which):
    cq = {"apce": apce_9x75[0], "hand_written": hand_written_two_speed(),
          "one_d": one_d()}[which]
    cov = np.array([[4e-2, 1e-5], [1e-5, 3e-9]])
    model = InflowModel(InflowConfig(cq, observer_error=ErrorStatistics(cov, 0.5 * cov, 0.995)))
    rng = np.random.default_rng(11)
    n = 30000
    w = rng.uniform(-50.0, 1200.0, n)
    q = rng.uniform(-0.01, 0.08, n)
    w[:6] = [np.nan, np.inf, 30.0, 29.999, 0.0, -1.0]
    q[6:9] = NON_FINITE
    want, got = compiled_and_numpy_inflow(model, w, q)
    assert len(set(got.status.tolist())) >= 3


def test_a_segment_hint_never_changes_the_segment():
    """Whatever the hint (right, a neighbour, far, out of range, none), the segment is
    the search's, clip(searchsorted(x, v, "right") - 1, 0, n - 2), also for values on
    the knots, beyond the ends and non-finite; the hint is left at the answer."""
    x = np.array([-5.0, -1.0, 0.0, 0.5, 1.0, 2.0, 4.0])  # curve 1 is x[2:7]
    table = np.vstack([np.concatenate(([9.0, 10.0], x[2:])), np.zeros(7)])
    values = np.concatenate((x, 0.5 * (x[1:] + x[:-1]), [-1e9, 1e9, 0.25, 0.75],
                             NON_FINITE))
    for lo, hi in ((0, 2), (2, 7)):
        knots = table[0, lo:hi]
        for v in values:
            want = lo + int(np.clip(np.searchsorted(knots, v, side="right") - 1, 0,
                                    len(knots) - 2))
            for hint in range(-1, 9):
                hints = np.array([7, hint, 7], dtype=np.int64)
                assert _segment(table, lo, hi, v, hints, 1) == want, (lo, v, hint)
                assert hints[1] == want and hints[0] == hints[2] == 7


def test_compiled_inflow_on_a_slowly_varying_odd_length_input(apce_9x75):
    """A log-like input (consecutive samples close, so the hints are right or one
    segment off), of odd length (the last sample is not one of a pair), stalled and
    non-finite samples next to usable ones: the numpy inflow's numbers bit for bit."""
    cq = apce_9x75[0]
    cov = np.array([[4e-2, 1e-5], [1e-5, 3e-9]])
    model = InflowModel(InflowConfig(cq, observer_error=ErrorStatistics(cov, 0.5 * cov, 0.995)))
    n = 20001
    phase = np.linspace(0.0, 6.0 * np.pi, n)
    w = 500.0 + 300.0 * np.sin(phase)
    q = 0.02 + 0.012 * np.sin(0.7 * phase) + 1e-5 * np.random.default_rng(5).normal(size=n)
    w[100:103] = [10.0, np.nan, 400.0]
    q[200] = np.nan
    want, got = compiled_and_numpy_inflow(model, w, q)
    assert got.status.dtype == want.status.dtype
    assert {RotorStatus.OK, RotorStatus.STALLED} <= set(got.status.tolist())


def test_inflow_batch_agrees_with_the_per_sample_inflow(apce_9x75):
    model = InflowModel(InflowConfig(apce_9x75[0]))
    rng = np.random.default_rng(2)
    w, q = rng.uniform(20.0, 1100.0, 500), rng.uniform(0.0, 0.06, 500)
    got = model.inflow_batch(w, q)
    for k in range(len(w)):
        one = model.inflow(float(w[k]), float(q[k]))
        assert one.status == got.status[k]
        np.testing.assert_allclose([got[m][k] for m in range(1, 9)], list(one[1:]),
                                   rtol=1e-13, atol=1e-15)


def test_packed_map_holds_every_curve(apce_9x75):
    cq = apce_9x75[0]
    p = pack(cq)
    assert len(p.levels) == len(cq.curves) and len(p.cubic_off) == len(cq.curves) + 1
    for k, curve in enumerate(cq.curves):
        assert np.array_equal(p.cubic[0, p.cubic_off[k]:p.cubic_off[k + 1]], curve.cubic.x)
        assert np.array_equal(p.smooth[0, p.smooth_off[k]:p.smooth_off[k + 1]],
                              curve.smooth.x)
    assert p.smoothed and not pack(hand_written_two_speed()).smoothed


def test_compiled_thrust_is_the_numpy_thrust(apce_9x75):
    from wind_vector_estimator.core.rotor.thrust import ThrustConfig, ThrustModel

    model = ThrustModel(ThrustConfig(apce_9x75[1], thrust_coefficient_std=2e-3))
    rng = np.random.default_rng(5)
    n = 20000
    w = rng.uniform(-100.0, 1200.0, n)
    J = rng.uniform(-0.2, 1.2, n)
    var = rng.uniform(0.0, 4.0, n)
    status = rng.integers(0, 7, n).astype(np.uint8)
    w[:4] = NON_FINITE + [30.0]
    for with_status in (status, None):
        got = model.loads_batch(w, J, var, with_status)
        want = model.loads_numpy(w, J, var, with_status)
        assert list(got) == list(want)
        for name in want:
            assert np.array_equal(got[name], want[name]), name
