import numpy as np
from scipy.stats import norm, qmc

from wind_vector_estimator.core.vehicle.drag_points import SOBOL_NORMAL


def test_the_written_points_are_scipys_sobol_normal_points_bit_for_bit():
    z = norm.ppf(qmc.Sobol(3, scramble=True, seed=0).random(512))
    written = np.array(SOBOL_NORMAL)
    assert written.shape == (512, 3)
    assert np.array_equal(written.view(np.int64), z.view(np.int64))
