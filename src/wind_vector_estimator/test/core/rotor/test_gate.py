import math

import numpy as np
import pytest

from wind_vector_estimator.core.rotor.gate import NEW_RUN, InputLimits
from wind_vector_estimator.core.validation import ConfigError

T = 1e-3


def test_periods_place_samples_by_stamp():
    lim = InputLimits(max_gap=0.02, restart_jump=0.5)
    assert lim.periods(5.0, None, T) == NEW_RUN
    assert lim.periods(1.001, 1.0, T) == 1
    assert lim.periods(1.0031, 1.0, T) == 3           # two samples missing
    assert lim.periods(1.0, 1.0, T) is None           # duplicate
    assert lim.periods(0.9, 1.0, T) is None           # out of order: rejected
    assert lim.periods(0.4, 1.0, T) == NEW_RUN        # jumped back by more: a new run
    assert lim.periods(1.03, 1.0, T) == NEW_RUN       # a gap longer than max_gap
    assert lim.periods(math.nan, 1.0, T) is None


def test_batch_twins_agree_with_the_per_sample_rules():
    lim = InputLimits(max_current=10.0, max_speed=1000.0)
    current = np.array([0.5, math.nan, 11.0, -9.0, 0.1, 0.2])
    omega = np.array([100.0, 100.0, 100.0, -999.0, math.inf, 1001.0])
    angle = np.array([0.0, 1.0, 2.0, 3.0, 4.0, math.nan])
    per_sample = [lim.usable(*x) for x in zip(current, omega, angle, strict=True)]
    assert lim.usable_batch(current, omega, angle).tolist() == per_sample == \
        [True, False, False, True, False, False]
    t = np.array([0.0, 0.001, 0.002, 0.004, 0.003, 0.0031, 0.04])
    regular = lim.regular_batch(t, T)
    assert regular.tolist() == [False] + [lim.periods(b, a, T) == 1
                                          for a, b in zip(t, t[1:], strict=False)]
    assert lim.jumped(np.array([0.0, 150.0, math.nan]), np.zeros(3)).tolist() == \
        [False, True, True]
    assert lim.jumped(150.0, 0.0) and not lim.jumped(99.0, 0.0)


def test_a_needed_voltage_must_be_known():
    lim = InputLimits()
    voltage = np.array([15.0, 0.0, math.nan, -1.0, math.inf])
    ones = np.ones(5)
    per_sample = [lim.usable(1.0, 100.0, 0.0, u) for u in voltage]
    assert lim.usable_batch(ones, 100 * ones, 0 * ones, voltage).tolist() == per_sample == \
        [True, False, False, False, False]
    assert lim.usable(1.0, 100.0, 0.0) and lim.usable_batch(ones, ones, ones).all()


@pytest.mark.parametrize("field", ["max_current", "max_speed", "max_gap", "max_speed_jump",
                                   "restart_jump"])
def test_limits_must_be_positive_and_name_the_field(field):
    with pytest.raises(ConfigError, match=rf"{field} = 0: allowed range \(0, "):
        InputLimits(**{field: 0.0})
