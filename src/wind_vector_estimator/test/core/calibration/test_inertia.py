import numpy as np
import pytest

from wind_vector_estimator.core.calibration.inertia import step_inertia
from wind_vector_estimator.core.calibration.segments import SelectionConfig, find_segments

T = 0.002
INERTIA = 2.2e-5


def steps(torques, hold=4.0, noise=2.0, seed=0):
    """Drive torque steps into J dw/dt = u - Q(w), Q = 1e-7 w^2 + 2e-3, by Euler at T/10."""
    rng = np.random.default_rng(seed)
    n = int(hold / T)
    u = np.repeat(torques, n)
    w = np.empty(len(u))
    x = np.sqrt((torques[0] - 2e-3) / 1e-7)
    for k, uk in enumerate(u):
        w[k] = x
        for _ in range(10):
            x += T / 10 * (uk - 1e-7 * x * x - 2e-3) / INERTIA
    return T * np.arange(len(u)), u, w + rng.normal(0.0, noise, len(u))


def test_the_inertia_of_spin_up_steps_is_recovered():
    t, u, w = steps([0.05, 0.07, 0.09, 0.11, 0.07])
    label = np.full(len(t), 10.0)
    segments, in_step = find_segments(t, w, u * w, label, 0.2, T, SelectionConfig())
    est = step_inertia(t, u, w, in_step, segments, T)
    assert len(est.steps) == 3  # the spin-down is not used
    assert all(s.speed_after > s.speed_before for s in est.steps)
    # the local load line misses the load's curvature (Q ~ w^2): a few % low here
    assert est.inertia == pytest.approx(INERTIA, rel=0.06)
    assert est.spread < 0.05 * INERTIA


def test_too_few_steps_or_steps_across_labels_give_no_estimate():
    t, u, w = steps([0.05, 0.07, 0.09, 0.11])
    label = np.full(len(t), 10.0)
    label[int(4.0 / T):] = 12.0  # the first step changes the label too
    segments, in_step = find_segments(t, w, u * w, label, 0.2, T, SelectionConfig())
    est = step_inertia(t, u, w, in_step, segments, T)
    assert len(est.steps) == 2 and est.inertia is None and est.spread is None
