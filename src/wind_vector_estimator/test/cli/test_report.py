import math

import numpy as np
import pytest

from wind_vector_estimator.cli.report import evaluate, running_mean, settling_time


def synthetic(n=10000, bias=0.01, lag=0.3):
    t = np.arange(n) * 1e-3
    tv = np.where(t < 2, 0.0, 5.0)
    ta = np.where(t < 6, math.radians(10), math.radians(15))
    v = np.where(t < 2, 0.0, 5.0 * (1 + bias) * (1 - np.exp(-(t - 2) / lag)))
    a = ta + math.radians(0.2)
    return {"time": t, "wind_speed": v, "airflow_angle": a, "true_wind_speed": tv,
            "true_airflow_angle": ta, "status": np.zeros(n)}


def test_segments_errors_and_settling():
    res = evaluate(synthetic(lag=0.1))
    assert [(r.start, round(r.end, 3)) for r in res] == [(2.0, 5.999), (6.0, 9.999)]
    first = res[0]
    assert first.speed_error_percent == pytest.approx(1.0, abs=0.01)
    assert first.angle_error_deg == pytest.approx(0.2, abs=1e-9)
    assert first.angle_mape == pytest.approx(100 * 0.2 / 10, rel=1e-6)
    # 0.2 s running mean within 2 %: 1.01 exp(-x/0.1) < 0.03 at x = 0.35 s, plus the window
    assert 0.35 < first.speed_settling < 0.6
    assert res[1].speed_settling == 0.0  # the angle step does not disturb the speed


def test_running_mean_and_settling_time_helpers():
    np.testing.assert_allclose(running_mean(np.array([1.0, 2.0, 3.0, 4.0]), 2),
                               [1.0, 1.5, 2.5, 3.5])
    t = np.arange(5.0)
    assert settling_time(t, np.array([1, 1, 0, 0, 0.0]), 0.5, 0.0) == 2.0
    assert settling_time(t, np.array([0, 0, 0, 0, 1.0]), 0.5, 0.0) == math.inf
    assert settling_time(t, np.zeros(5), 0.5, 0.0) == 0.0


def test_a_run_shorter_than_the_settling_allowance_has_no_segments():
    data = synthetic(n=800)
    data["true_wind_speed"][:] = 5.0
    assert evaluate(data) == []
