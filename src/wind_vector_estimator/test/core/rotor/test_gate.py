import math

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


def test_usable_samples_and_speed_jumps():
    lim = InputLimits(max_current=10.0, max_speed=1000.0)
    current = [0.5, math.nan, 11.0, -9.0, 0.1, 0.2]
    omega = [100.0, 100.0, 100.0, -999.0, math.inf, 1001.0]
    angle = [0.0, 1.0, 2.0, 3.0, 4.0, math.nan]
    assert [lim.usable(*x) for x in zip(current, omega, angle, strict=True)] == \
        [True, False, False, True, False, False]
    assert lim.jumped(150.0, 0.0) and not lim.jumped(99.0, 0.0)
    assert lim.jumped(math.nan, 0.0)


def test_a_needed_voltage_must_be_known():
    lim = InputLimits()
    voltage = [15.0, 0.0, math.nan, -1.0, math.inf]
    assert [lim.usable(1.0, 100.0, 0.0, u) for u in voltage] == \
        [True, False, False, False, False]
    assert lim.usable(1.0, 100.0, 0.0)


@pytest.mark.parametrize("field", ["max_current", "max_speed", "max_gap", "max_speed_jump",
                                   "restart_jump"])
def test_limits_must_be_positive_and_name_the_field(field):
    with pytest.raises(ConfigError, match=rf"{field} = 0: allowed range \(0, "):
        InputLimits(**{field: 0.0})
