"""The reported variances are the errors' (issue 11): Monte Carlo over seeds and plants.

Each run has its own sensor-noise seed and its own plant C_Q (each rotor's table
shifted by a constant drawn from N(0, torque_coefficient_std): the model error the
estimator claims); three instants per run after convergence are scored where the
status is OK
(tools/montecarlo.py; its 100-seed table is in docs/montecarlo.md). For a Gaussian
error with the reported sigma, 95.4 % of the samples are within 2 sigma and the
median 2 sigma is 2x the RMS error.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from propeller_sim.evaluation import two_sigma_coverage

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
from montecarlo import POINTS, claimed_std, errors  # noqa: E402

SEEDS = 16


@pytest.fixture(scope="module")
def scored():
    return {point[0]: errors(point, SEEDS) for point in POINTS[:3]}


def test_every_quantity_s_two_sigma_band_is_calibrated(scored):
    """Per point and quantity (up to 48 samples each): coverage at least 85 % and the median
    2 sigma between 1.5x and 3x the RMS error (neither hidden errors nor a band that
    throws the information away)."""
    for label, quantities in scored.items():
        for name, (e, var, ok) in quantities.items():
            assert ok > 0.8, (label, name, ok)  # the claimed estimates are most of them
            cov, two_sigma, rms = two_sigma_coverage(e, var)
            assert cov >= 0.85, (label, name, cov)
            assert 1.5 <= two_sigma / rms <= 3.0, (label, name, two_sigma / rms)


def test_pooled_coverage_is_between_90_and_99_percent(scored):
    e = np.concatenate([e for q in scored.values() for e, _, _ in q.values()])
    var = np.concatenate([v for q in scored.values() for _, v, _ in q.values()])
    cov, _, _ = two_sigma_coverage(e, var)
    assert 0.90 <= cov <= 0.99, cov


VEHICLE_POINTS = [("hexarotor", "f1"), ("octorotor", "f3")]
ROOT = Path(__file__).resolve().parents[1] / "config"


@pytest.mark.parametrize("vehicle,scenario", VEHICLE_POINTS)
def test_the_map_s_predicted_covariance_covers_the_simulated_errors(vehicle, scenario):
    """Issue 13: at a point the observability map calls fully observable, its predicted
    covariance against the simulator's errors over 12 plants (C_Q offsets drawn from
    the claimed std) and 3 instants: the squared Mahalanobis distances of the velocity
    errors (3 degrees of freedom) are within the chi-square 2-sigma equivalent (95.4 %:
    8.0) for 85 to 100 % of them, and not all tiny (the band is no wider than 3x)."""
    from propeller_sim.evaluation import simulate_and_estimate
    from wind_vector_estimator.cli.observability import scenario_prediction
    from wind_vector_estimator.core.status import WindStatus

    files = [str(ROOT / "vehicles" / f"{vehicle}.yaml"),
             str(ROOT / "scenarios" / f"{vehicle}_{scenario}.yaml")]
    _, _, prediction = scenario_prediction(files, 3.0, plant=False)
    assert prediction.status[0] == WindStatus.OK
    inverse = np.linalg.inv(prediction.covariance[0])
    std = claimed_std(files, [f"rotor{i}" for i in range(1, len(prediction.rotor_status[0])
                                                          + 1)])
    distances = []
    for seed in range(12):
        rng = np.random.default_rng(50 + seed)
        run = simulate_and_estimate(files, {"duration": 3.51, "seed": seed},
                                    torque_coefficient_offsets=[rng.normal(0, s) for s in std])
        idx = np.searchsorted(run.time, (2.5, 3.0, 3.5)) - 1
        assert np.all(run.wind["status"][idx] == WindStatus.OK)
        e = run.wind["velocity"][idx] - run.true_velocity[idx]
        distances += np.einsum("ni,ij,nj->n", e, inverse, e).tolist()
    d = np.array(distances)
    assert 0.85 <= np.mean(d <= 8.0) <= 1.0
    assert np.median(d) > 3.0 / 9.0  # median of chi2(3) is 2.37: a band 3x too wide gives 0.26
