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
from montecarlo import POINTS, errors  # noqa: E402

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
