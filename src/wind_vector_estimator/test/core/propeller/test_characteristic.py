import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wind_vector_estimator.core.propeller.characteristic import (
    CoefficientMap,
    Inversion,
    TableError,
)

J_1D = [0.0, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8]
CQ_1D = [0.0130, 0.0125, 0.0121, 0.0115, 0.0104, 0.0090, 0.0075, 0.0058]


def one_d():
    return CoefficientMap.from_arrays("torque_coefficient", J_1D, CQ_1D)


def test_one_d_table_evaluates_through_its_points_and_ignores_speed():
    cq = one_d()
    assert not cq.speed_dependent
    for J, c in zip(J_1D, CQ_1D, strict=True):
        assert cq.evaluate_scalar(J, 1234.0)[0] == pytest.approx(c, abs=1e-15)
    assert cq.domain() == (0.0, 0.8) and cq.branch() == (0.0, 0.8)


@given(st.floats(0.0, 0.8), st.floats(5.0, 120.0))
@settings(max_examples=300, deadline=None)
def test_round_trip_inflow_to_torque_to_inflow_1d(J, n):
    """V_p -> Q (eq. 3) -> V_p (eqs. 16-17) over the invertible branch, to 1e-9."""
    cq, D, rho = one_d(), 0.2, 1.2
    V_p = J * n * D
    Q = cq.evaluate_scalar(J)[0] * rho * n**2 * D**5
    J_hat, outcome = cq.invert_scalar(Q / (rho * n**2 * D**5))
    assert outcome == Inversion.SOLVED
    assert abs(n * D * J_hat - V_p) < 1e-9


@given(st.floats(0.0, 1.0), st.floats(1500.0, 7000.0))
@settings(max_examples=300, deadline=None)
def test_round_trip_on_the_measured_rpm_map(apce_9x75, frac, rpm):
    """Round trip to 1e-9 m/s wherever C_Q is not flat; where dC_Q/dJ -> 0 the inverse
    is ill-conditioned by nature, so there the residual in C_Q is what must vanish."""
    cq = apce_9x75[0]
    lo, hi = cq.branch(rpm)
    J = lo + frac * (hi - lo)
    c, slope = cq.evaluate_scalar(J, rpm)
    J_hat, outcome = cq.invert_scalar(c, rpm)
    assert outcome == Inversion.SOLVED
    assert abs(cq.evaluate_scalar(J_hat, rpm)[0] - c) <= 1e-14  # 1e-12 relative
    n, D = rpm / 60.0, 0.2
    if abs(slope) >= 1e-4:
        assert abs(n * D * (J_hat - J)) < 1e-9


def test_scalar_and_vector_inverse_are_identical(apce_9x75):
    cq = apce_9x75[0]
    rng = np.random.default_rng(1)
    rpm = rng.uniform(1500.0, 7000.0, 2000)
    c = rng.uniform(0.0005, 0.0140, 2000)
    J, outcome = cq.invert(c, rpm)
    for k in range(len(c)):
        assert cq.invert_scalar(float(c[k]), float(rpm[k])) == (J[k], outcome[k])
    v, s = cq.evaluate(J, rpm)
    for k in range(0, len(c), 7):
        assert cq.evaluate_scalar(float(J[k]), float(rpm[k])) == (v[k], s[k])


def test_outcomes_outside_the_branch_are_clamped_and_flagged():
    # Flat then rising start (not invertible), then a decreasing branch from J = 0.3.
    cq = CoefficientMap.from_arrays("torque_coefficient", [0.0, 0.1, 0.2, 0.3, 0.6, 0.9],
                                    [0.0120, 0.0121, 0.0125, 0.0124, 0.0100, 0.0050])
    assert cq.branch() == (0.2, 0.9)
    assert cq.invert_scalar(0.0200) == (0.0, Inversion.ABOVE)
    assert cq.invert_scalar(0.0010) == (0.9, Inversion.BELOW)
    J, out = cq.invert(np.array([0.0200, 0.0010, 0.0110]))
    assert list(out) == [Inversion.ABOVE, Inversion.BELOW, Inversion.SOLVED]
    assert cq.evaluate_scalar(J[2])[0] == pytest.approx(0.0110, abs=1e-15)


def test_flat_outcome_between_branch_top_and_table_top():
    cq = CoefficientMap.from_arrays("torque_coefficient", [0.0, 0.1, 0.2, 0.5],
                                    [0.0126, 0.0124, 0.0124, 0.0100])
    assert cq.branch() == (0.2, 0.5)
    J, outcome = cq.invert_scalar(0.0125)
    assert (J, outcome) == (0.2, Inversion.FLAT)


def test_rpm_map_blends_linearly_between_speeds():
    cq = CoefficientMap.from_arrays(
        "torque_coefficient", [0.0, 0.5, 1.0] * 2, [0.012, 0.010, 0.004, 0.014, 0.012, 0.006],
        rpm=[3000.0] * 3 + [5000.0] * 3)
    assert cq.speed_dependent
    assert cq.evaluate_scalar(0.5, 3000.0)[0] == pytest.approx(0.010)
    assert cq.evaluate_scalar(0.5, 4500.0)[0] == pytest.approx(0.0115)
    assert cq.evaluate_scalar(0.5, 9000.0)[0] == pytest.approx(0.012)  # clamped speed
    assert cq.evaluate_scalar(0.5, 100.0)[0] == pytest.approx(0.010)


def test_csv_1d_and_2d(tmp_path):
    one = tmp_path / "cq1.csv"
    one.write_text("advance_ratio,torque_coefficient\n" + "\n".join(
        f"{J},{c}" for J, c in zip(J_1D, CQ_1D, strict=True)))
    assert not CoefficientMap.from_csv(one).speed_dependent
    two = tmp_path / "cq2.csv"
    two.write_text("rpm,advance_ratio,torque_coefficient\n" + "\n".join(
        f"{r},{J},{c * f}" for r, f in ((3000, 1.0), (6000, 1.05))
        for J, c in zip(J_1D, CQ_1D, strict=True)))
    cq = CoefficientMap.from_csv(two)
    assert list(cq.rpm_levels) == [3000.0, 6000.0]
    assert cq.evaluate_scalar(0.5, 6000.0)[0] == pytest.approx(0.0104 * 1.05)


@pytest.mark.parametrize("J,C,expected", [
    ([0.0, 0.2, 0.4], [0.012, math.nan, 0.010], r"index 1: torque_coefficient is nan"),
    ([0.0, 0.4, 0.2], [0.012, 0.011, 0.010], r"index 2: advance_ratio 0.2 after 0.4"),
    ([0.0, 0.2, 0.2], [0.012, 0.011, 0.010], r"index 1 and parameters index 2: duplicate"),
    ([0.0, 0.2, 0.4], [0.010, 0.011, 0.012], r"no invertible branch"),
    ([0.0], [0.010], r"only one point"),
    ([0.0, 0.2], [0.010], r"same length"),
    ([], [], r"empty"),
])
def test_bad_tables_are_refused_with_what_and_where(J, C, expected):
    with pytest.raises(TableError, match=expected):
        CoefficientMap.from_arrays("torque_coefficient", J, C)


def test_bad_csv_files_are_refused(tmp_path):
    with pytest.raises(TableError, match="not found"):
        CoefficientMap.from_csv(tmp_path / "missing.csv")
    bad = tmp_path / "bad.csv"
    bad.write_text("J,cq\n0,0.01\n")
    with pytest.raises(TableError, match="missing column"):
        CoefficientMap.from_csv(bad)
    bad.write_text("advance_ratio,torque_coefficient\n0,0.012\n0.5,abc\n")
    with pytest.raises(TableError, match="bad.csv line 3: not a number"):
        CoefficientMap.from_csv(bad)


def test_thrust_maps_need_no_invertible_branch():
    cf = CoefficientMap.from_arrays("thrust_coefficient", [0.0, 0.5], [0.10, 0.12],
                                    invertible=False)
    assert cf.evaluate_scalar(0.25)[0] == pytest.approx(0.11)
    with pytest.raises(TypeError):
        cf.invert_scalar(0.11)


def test_below_the_lowest_speed_the_lowest_curve_alone_sets_the_branch():
    """Regression: at blend weight 0 the second curve's later branch start must not
    clamp J (it made V_p jump to 2.27 m/s at zero wind at 2500 rpm)."""
    cq = CoefficientMap.from_arrays(
        "torque_coefficient", [0.0, 0.2, 0.3, 0.6, 0.0, 0.2, 0.3, 0.6],
        [0.0130, 0.0120, 0.0115, 0.0090, 0.0130, 0.0125, 0.0125, 0.0100],
        rpm=[3000.0] * 4 + [4000.0] * 4)
    assert cq.branch(2500.0) == (0.0, 0.6)      # the 3000 rpm curve alone
    assert cq.branch(3500.0) == (0.3, 0.6)      # blended: both branches
    J, outcome = cq.invert_scalar(0.0129, 2500.0)
    assert outcome == Inversion.SOLVED and 0.0 < J < 0.05
    Jv, outv = cq.invert(np.array([0.0129, 0.0129]), np.array([2500.0, 3500.0]))
    assert (Jv[0], outv[0]) == (J, outcome)
    assert outv[1] == Inversion.FLAT and Jv[1] == 0.3


def test_newton_that_jumps_across_the_root_falls_back_to_bisection(apce_9x75):
    """Defect (found by the round-trip property test): at 5592 rpm, between the 5012 and
    6012 rpm curves, Newton from the table's guess jumped from side to side of the root
    at J = 0.333 with the bracket shrinking a few percent per step, ran out of
    iterations at J = 0.348 and reported it solved (V_p 0.33 m/s off, status OK).
    About 1 in 40 000 random points of the map did this."""
    cq = apce_9x75[0]
    rpm = 5592.0
    lo, hi = cq.branch(rpm)
    J = lo + 0.33531738490677815 * (hi - lo)
    c = cq.evaluate_scalar(J, rpm)[0]
    J_hat, outcome = cq.invert_scalar(c, rpm)
    assert outcome == Inversion.SOLVED and abs(J_hat - J) < 1e-12
    J_vec, outcomes = cq.invert(np.array([c, c]), np.array([rpm, rpm]))
    assert np.all(outcomes == Inversion.SOLVED) and np.all(np.abs(J_vec - J) < 1e-12)


@given(st.floats(0.0, 1.0), st.floats(1000.0, 8000.0))
@settings(max_examples=200, deadline=None)
def test_value_slope_and_rpm_slope_at_once_are_the_single_calls_numbers(apce_9x75, frac, rpm):
    """evaluate_rpm_slope_scalar evaluates the two curves once for what evaluate_scalar
    and rpm_slope_scalar give (inside and outside the table's speeds): bit for bit."""
    cq = apce_9x75[0]
    lo, hi = cq.domain(rpm)
    J = lo + frac * (hi - lo)
    assert cq.evaluate_rpm_slope_scalar(J, rpm) == (*cq.evaluate_scalar(J, rpm),
                                                    cq.rpm_slope_scalar(J, rpm))
