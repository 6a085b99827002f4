import math

import pytest

from wind_vector_estimator.core.propeller.uiuc import read_uiuc, uiuc_curves


def test_shipped_apce_9x75_converts_to_four_speed_curves(apce_9x75):
    cq, cf = apce_9x75
    assert cq.speed_dependent
    assert [round(r, -2) for r in cq.rpm_levels] == [3000.0, 4000.0, 5000.0, 6000.0]
    # C_Q = C_P / 2 pi at a measured point (3013 rpm, J = 0.593: C_P = 0.0578, C_T = 0.0637).
    assert cq.evaluate_scalar(0.593, 3013.0)[0] == pytest.approx(0.0578 / (2 * math.pi))
    assert cf.evaluate_scalar(0.593, 3013.0)[0] == pytest.approx(0.0637)
    # The curve is flat at low J and steep beyond the knee (the paper's "saturation").
    assert abs(cq.evaluate_scalar(0.40, 2500.0)[1]) < 0.002
    assert cq.evaluate_scalar(0.55, 2500.0)[1] < -0.015


def test_overlapping_sweeps_merge_and_static_point_is_interpolated(tmp_path):
    path = tmp_path / "uiuc.csv"
    path.write_text(
        "rpm,advance_ratio,thrust_coefficient,power_coefficient\n"
        "2000,0.000,0.110,0.080\n4000,0.000,0.120,0.090\n"
        "3000,0.30,0.100,0.070\n3000,0.60,0.060,0.050\n"
        "3050,0.302,0.098,0.072\n3050,0.80,0.020,0.030\n")
    (rpm, table), = uiuc_curves(read_uiuc(path))
    assert rpm == pytest.approx(3025.0)
    assert table[:, 0].tolist() == pytest.approx([0.0, 0.301, 0.60, 0.80])
    assert table[0, 1] == pytest.approx(0.085125 / (2 * math.pi))  # static C_P at 3025 rpm
    assert table[1, 1] == pytest.approx(0.071 / (2 * math.pi))      # merged pair
