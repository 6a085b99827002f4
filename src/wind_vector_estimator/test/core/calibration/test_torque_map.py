import numpy as np
import pytest

from wind_vector_estimator.core.calibration.torque_map import (
    CalibrationError,
    choose_rpm_dependence,
    fit_torque_map,
)
from wind_vector_estimator.core.propeller.characteristic import CoefficientMap

D = 0.2


def samples(airspeeds=(10.0, 15.0, 18.0), rpms=(6000.0, 7500.0, 9000.0, 10500.0),
            noise=0.01, rpm_effect=0.0, seed=0, per_point=400):
    """Operating points of a known curve ln C_Q = ln 0.0117 - 1.2 J^2 (+ k (rpm - 8000)),
    each with ``noise`` relative scatter."""
    rng = np.random.default_rng(seed)
    J, c, rpm, V = [], [], [], []
    for v in airspeeds:
        for r in rpms:
            j = v / (r / 60.0 * D)
            truth = 0.0117 * np.exp(-1.2 * j ** 2 + rpm_effect * (r - 8000.0))
            J.append(np.full(per_point, j))
            c.append(truth * (1.0 + noise * rng.standard_normal(per_point)))
            rpm.append(np.full(per_point, r))
            V.append(np.full(per_point, v))
    return [np.concatenate(x) for x in (J, c, rpm, V)]


def test_a_known_curve_is_recovered_and_tabulated_invertibly(tmp_path):
    J, c, rpm, V = samples()
    fit = fit_torque_map(J, c, rpm, D, degree=3)
    grid = np.linspace(J.min(), J.max(), 50)
    truth = 0.0117 * np.exp(-1.2 * grid ** 2)
    assert np.max(np.abs(fit.torque_coefficient(grid) / truth - 1.0)) < 2e-3
    assert fit.residual_std == pytest.approx(0.01, rel=0.1)
    assert not fit.rpm_dependent and fit.degree == 3
    rows = fit.table(margin=0.1, step=0.01)
    assert rows["advance_ratio"][0] == pytest.approx(J.min() - 0.1)
    assert rows["advance_ratio"][-1] == pytest.approx(J.max() + 0.1)
    table = CoefficientMap.from_arrays("torque_coefficient", rows["advance_ratio"],
                                       rows["torque_coefficient"], smoothing="none")
    assert table.invertible and table.branch() == pytest.approx(
        (rows["advance_ratio"][0], rows["advance_ratio"][-1]))


def test_beyond_the_data_ln_cq_continues_linearly():
    J, c, rpm, _ = samples()
    fit = fit_torque_map(J, c, rpm, D)
    lo, hi = fit.advance_ratio_range
    slope = fit.log_slope(hi)
    for dj in (0.05, 0.1):
        assert np.log(fit.torque_coefficient(hi + dj)) == pytest.approx(
            np.log(fit.torque_coefficient(hi)) + slope * dj, rel=1e-12)
    assert fit.log_slope(lo - 0.2) == fit.log_slope(lo)
    assert fit.elasticity(0.5) == pytest.approx(-0.5 * fit.log_slope(0.5))


def test_the_fit_weights_samples_by_their_airspeed_error():
    """Two groups disagree by 4 % in C_Q at the same J: the one at the flat part of the
    curve (where a C_Q error costs more airspeed) pulls the fit towards itself."""
    J = np.concatenate([np.linspace(0.1, 0.7, 300)] * 2)
    base = 0.0117 * np.exp(-1.2 * J ** 2)
    c = np.where(np.arange(600) < 300, base, base * 1.04)
    rpm = np.full(600, 8000.0)
    fit = fit_torque_map(J, c, rpm, D, degree=3)
    err = fit.airspeed_error(J, c, rpm, rpm / 60.0, D)
    assert abs(np.mean(err[:300])) == pytest.approx(abs(np.mean(err[300:])), rel=0.5)
    plain = np.polyfit(J, np.log(c), 3)  # unweighted: splits the difference in C_Q
    flat = J < 0.25
    assert np.mean(np.abs(err[flat])) < np.mean(np.abs(
        (np.log(c) - np.polyval(plain, J))[flat] * rpm[flat] / 60.0 * D
        / np.maximum(np.abs(np.polyval(np.polyder(plain), J[flat])), 0.3)))


def test_a_curve_that_rises_somewhere_is_refitted_with_a_lower_degree():
    J = np.linspace(0.3, 0.7, 200)
    c = 0.01 - 0.01 * (J - 0.3) + 0.002 * np.sin(40.0 * J)  # wiggles up and down
    fit = fit_torque_map(J, c, np.full(200, 8000.0), D, degree=5, margin=0.0)
    assert fit.degree < 5 and fit.monotone(0.0)
    with pytest.raises(CalibrationError, match="does not fall"):
        fit_torque_map(J, 0.005 + 0.01 * J, np.full(200, 8000.0), D)
    with pytest.raises(CalibrationError, match="one advance ratio"):
        fit_torque_map(np.full(50, 0.4), np.full(50, 0.01), np.full(50, 8000.0), D)


def test_the_speed_term_is_kept_only_where_a_left_out_airspeed_confirms_it():
    J, c, rpm, V = samples(rpm_effect=3e-5)  # +3 % per 1000 rpm
    keep, rms = choose_rpm_dependence(J, c, rpm, V, D)
    assert keep and rms["linear"] < 0.9 * rms["none"]
    fit = fit_torque_map(J, c, rpm, D, rpm_term=True)
    assert fit.rpm_coefficient == pytest.approx(3e-5, rel=0.05)
    rows = fit.table(0.1)
    assert len(np.unique(rows["rpm"])) == 4
    J0, c0, rpm0, V0 = samples(seed=1)
    assert choose_rpm_dependence(J0, c0, rpm0, V0, D)[0] is False
    two = V < 16.0
    assert choose_rpm_dependence(J[two], c[two], rpm[two], V[two], D) == (False, {})
