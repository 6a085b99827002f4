"""The fusion's input check over every rotor's arrays at once (core.fusion.base)."""

import math

import numpy as np
import pytest

from wind_vector_estimator.core.fusion.base import (
    COMPILED_CHECK_ROWS,
    checked_batch,
    checked_batches,
)
from wind_vector_estimator.core.status import RotorStatus
from wind_vector_estimator.testing.fusion_streams import rotor_streams


def test_usable_numbers_pass_unchanged_as_the_same_arrays():
    streams = rotor_streams(50)
    out = checked_batches(streams)
    assert all(o is s for o, s in zip(out, streams, strict=True))


def test_one_bad_number_gives_each_rotor_its_own_check():
    streams = rotor_streams(50)
    streams[1]["inflow_velocity_variance"][7] = math.nan
    streams[0]["inflow_velocity_correlation"][3] = 1.0
    out = checked_batches(streams)
    expected = [checked_batch(s) for s in streams]
    for o, e in zip(out, expected, strict=True):
        assert o.keys() == e.keys()
        for k in o:
            np.testing.assert_array_equal(o[k], e[k])
    assert out[1]["status"][7] == RotorStatus.INVALID_INPUT
    assert out[0]["status"][3] == RotorStatus.INVALID_INPUT
    assert out[1]["status"][6] == streams[1]["status"][6]


def test_arrays_of_different_lengths_are_checked_one_by_one():
    a, b = rotor_streams(50)[:2]
    b = {k: v[:40] for k, v in b.items()}
    b["inflow_velocity_variance"][5] = -1.0
    out = checked_batches([a, b])
    assert out[0] is a
    assert out[1]["status"][5] == RotorStatus.INVALID_INPUT


@pytest.mark.parametrize("rows", [3, COMPILED_CHECK_ROWS])
def test_each_bound_of_the_batch_check_is_the_per_sample_rule(rows):
    """checked_batches (short arrays: stacked array operations; long ones: one compiled
    pass per rotor) refuses a row exactly where checked() does: every bound at, and just
    beyond, its limit, NaN and inf, read-only arrays too."""
    from wind_vector_estimator.core.fusion.base import checked
    from wind_vector_estimator.core.rotor.estimator import RotorEstimate

    cases = {"inflow_velocity": (1e3, np.nextafter(1e3, 2e3), -1e3, math.inf),
             "inflow_velocity_variance": (0.0, -1e-300, 1e6, np.nextafter(1e6, 2e6)),
             "inflow_velocity_noise_variance": (0.0, -0.0, 1e6, math.nan),
             "inflow_velocity_model_error": (-1e3, np.nextafter(-1e3, -2e3), 0.0, -math.inf),
             "inflow_velocity_correlation": (np.nextafter(1.0, 0.0), 1.0, -1.0, 0.5),
             "angular_velocity": (1e5, np.nextafter(1e5, 2e5), -1e5, math.nan)}
    base = rotor_streams(rows)
    for field, values in cases.items():
        for x in values:
            streams = [{k: v.copy() for k, v in s.items()} for s in base]
            streams[1][field][rows - 2] = x
            for v in streams[1].values():
                v.flags.writeable = False
            out = checked_batches(streams)
            one = checked(RotorEstimate(*(streams[1][k][rows - 2].item()
                                          for k in RotorEstimate._fields)))
            usable = one.status == streams[1]["status"][rows - 2]
            assert all(o is s for o, s in zip(out, streams, strict=True)) == usable, (field, x)
            assert int(out[1]["status"][rows - 2]) == one.status
