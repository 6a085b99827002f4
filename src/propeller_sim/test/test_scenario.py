import math

import numpy as np
import pytest

from propeller_sim.params import sim_config
from propeller_sim.scenario import Gust, GustProcess, Schedule
from wind_vector_estimator.core.validation import ConfigError


def test_step_and_ramp_schedules():
    step = Schedule((0.0, 2.0), (0.0, 5.0))
    assert [step(t) for t in (-1.0, 0.0, 1.99, 2.0, 50.0)] == [0.0, 0.0, 0.0, 5.0, 5.0]
    ramp = Schedule((1.0, 3.0), (2500.0, 4800.0), "linear")
    assert ramp(0.0) == 2500.0 and ramp(2.0) == pytest.approx(3650.0) and ramp(9.0) == 4800.0


def test_paper_scenario(paper_rig):
    sc = sim_config(paper_rig)[0].scenario
    assert sc.duration == 10.0
    assert sc.speed(1.999) == 0.0 and sc.speed(2.0) == 5.0
    assert sc.azimuth(5.9) == pytest.approx(math.radians(10)) and \
        sc.azimuth(6.0) == pytest.approx(math.radians(15))
    assert sc.speed_command[0](3.0) == 2500.0


def test_sinusoidal_gust():
    g = GustProcess(Gust("sinusoid", 1.5, 2.0), 1e-3)
    x = [g.sample(k * 1e-3, 5.0) for k in range(1000)]
    assert max(x) == pytest.approx(1.5, rel=1e-4) and min(x) == pytest.approx(-1.5, rel=1e-4)


def test_dryden_gust_has_the_given_intensity_and_time_scale_and_is_reproducible():
    g = GustProcess(Gust("dryden", 0.8, length_scale=10.0, seed=3), 1e-3)
    x = np.array([g.sample(k * 1e-3, 5.0) for k in range(200000)])
    assert np.std(x) == pytest.approx(0.8, rel=0.1)
    lag = int(10.0 / 5.0 / 1e-3)  # one correlation time L / V = 2 s
    corr = np.corrcoef(x[:-lag], x[lag:])[0, 1]
    assert corr == pytest.approx(math.exp(-1), abs=0.1)
    h = GustProcess(Gust("dryden", 0.8, length_scale=10.0, seed=3), 1e-3)
    assert [h.sample(k * 1e-3, 5.0) for k in range(10)] == list(x[:10])


@pytest.mark.parametrize("kwargs,match", [
    (dict(times=(0.0, 0.0), values=(1.0, 2.0)), "strictly increasing"),
    (dict(times=(0.0,), values=(1.0, 2.0)), "same length"),
    (dict(times=(0.0,), values=(1.0,), interpolation="cubic"), "must be one of"),
])
def test_bad_schedules_are_refused(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        Schedule(**kwargs)
