import math

import numpy as np
import pytest

from wind_vector_estimator.core.calibration.segments import (
    SelectionConfig,
    find_segments,
    segment_mask,
)
from wind_vector_estimator.core.validation import ConfigError

T = 0.002
D = 0.2


def staircase(levels, powers, labels, hold=5.0, ramp=0.2, seed=0):
    """Speed plateaus joined by linear ramps of ``ramp`` s, with white noise."""
    rng = np.random.default_rng(seed)
    n_hold, n_ramp = int(hold / T), int(ramp / T)
    w, p, v = [], [], []
    for k, (level, power, label) in enumerate(zip(levels, powers, labels, strict=True)):
        if k:
            w.append(np.linspace(levels[k - 1], level, n_ramp))
            p.append(np.full(n_ramp, power))
            v.append(np.full(n_ramp, label))
        w.append(np.full(n_hold, level))
        p.append(np.full(n_hold, power))
        v.append(np.full(n_hold, label))
    w = np.concatenate(w) + rng.normal(0.0, 2.0, sum(len(x) for x in w))
    return T * np.arange(len(w)), w, np.concatenate(p), np.concatenate(v)


def test_segments_lie_between_the_steps_from_the_settle_time_on():
    t, w, p, v = staircase([600.0, 800.0, 1000.0], [30.0, 60.0, 100.0], [10.0] * 3)
    segments, in_step = find_segments(t, w, p, v, D, T, SelectionConfig())
    assert len(segments) == 3 and all(s.used for s in segments)
    # the ramps (200 rad/s over 0.2 s = 1000 rad/s^2) are steps; the plateaus are not
    assert in_step[int(5.1 / T)] and not in_step[int(2.5 / T)]
    assert segments[0].start == 0
    for k, s in enumerate(segments[1:], start=1):
        ramp_end = k * 5.2
        assert s.time[0] - ramp_end == pytest.approx(0.5, abs=0.15)  # settle_time after
    for s, level in zip(segments, (600.0, 800.0, 1000.0), strict=True):
        assert s.angular_velocity == pytest.approx(level, abs=0.5)
        assert s.advance_ratio == pytest.approx(10.0 / (level / (2 * math.pi) * D), rel=1e-3)
    mask = segment_mask(segments, len(t))
    assert mask.sum() == sum(s.samples for s in segments) and not mask[in_step].any()


def test_each_failed_test_is_named():
    levels = [600.0, 800.0, 1000.0, 1200.0]
    t, w, p, v = staircase(levels, [5.0, 60.0, 100.0, 150.0], [10.0, 10.0, 50.0, 10.0])
    w[int(5.3 / T):int(10.0 / T)] += np.linspace(0.0, 40.0, int(10.0 / T) - int(5.3 / T))
    config = SelectionConfig(max_speed=1100.0, max_advance_ratio=1.5)
    segments, _ = find_segments(t, w, p, v, D, T, config)
    assert [s.rejected for s in segments] == [("power",), ("steady",), ("label",),
                                              ("speed",)]
    assert segments[2].advance_ratio > 1.5 and not any(s.used for s in segments)


def test_label_changes_gaps_and_missing_labels_split_segments():
    t, w, p, v = staircase([700.0], [50.0], [10.0], hold=12.0)
    v[int(4.0 / T):] = 12.0            # the tunnel speeds up: a new segment
    v[int(7.0 / T):int(8.0 / T)] = np.nan  # no truth here
    t[int(10.0 / T):] += 0.5           # a gap in the stamps
    valid = np.ones(len(t), bool)
    valid[int(11.0 / T):] = False     # e.g. the observer converging
    segments, _ = find_segments(t, w, p, v, D, T, SelectionConfig(), valid)
    spans = [(round(s.time[0], 2), round(s.time[1], 2), s.airspeed) for s in segments]
    # a new label settles first; rows without a label are only left out; after the gap
    # the settle time runs into the invalid samples: nothing
    assert spans == [(0.0, 4.0, 10.0), (4.5, 7.0, 12.0), (8.0, 10.0, 12.0)]


def test_invalid_thresholds_name_the_field():
    with pytest.raises(ConfigError, match="max_speed_span"):
        SelectionConfig(max_speed_span=0.0)
    with pytest.raises(ConfigError, match="min_shaft_power"):
        SelectionConfig(min_shaft_power=-1.0)
