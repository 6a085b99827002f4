"""The separation test (issue: contact force with windvec's outputs at most a fifth of the
hover model's error), at a stated operating point of tools/separation.py: the hexarotor
of config/vehicles/hexarotor.yaml pushing 2 N on a wall on its left, 8 m/s of wind from
along the wall (azimuth 180 deg: from behind) and 45 deg above."""

import math
from pathlib import Path

import numpy as np
import pytest

from propeller_sim.separation import OperatingPoint, Vehicle, run_point
from wind_vector_estimator.core.validation import ConfigError

ROOT = Path(__file__).resolve().parents[1]
HEXAROTOR = ROOT / "config" / "vehicles" / "hexarotor.yaml"


@pytest.fixture(scope="module")
def result():
    point = OperatingPoint(8.0, math.radians(180.0), math.radians(45.0), 2.0, (0.0, 1.0, 0.0))
    return run_point(Vehicle([HEXAROTOR]), point)


def test_windvec_contact_force_error_is_at_most_a_fifth_of_the_hover_models(result):
    contact = np.linalg.norm(result.true_contact)
    assert 2.0 < contact < 4.0                       # a few newtons
    assert result.true_contact[1] < -1.5             # the wall (on the left) pushes back
    assert result.naive_error > 1.0                  # the hover model is off by > 1 N
    assert result.windvec_error <= 0.2 * result.naive_error   # measured 0.07
    assert result.wind_ok > 0.9


def test_windvec_reports_its_contact_force_uncertainty_honestly(result):
    error = np.abs(result.windvec_contact - result.true_contact)
    assert np.all(error <= 2.0 * result.contact_sigma)
    assert np.all(result.contact_sigma < 0.5)


def test_the_thrust_and_drag_terms_are_what_the_hover_model_misses(result):
    # C_F falls with J: the rotors give less than k n^2 in the airflow ...
    assert np.sum(result.true_thrust) < 0.95 * np.sum(result.naive_thrust)
    np.testing.assert_allclose(result.windvec_thrust, result.true_thrust, atol=0.15)
    # ... and the air pushes the body along its motion (from behind and above: +x, -z)
    assert result.true_drag[0] > 0.3 and result.true_drag[2] < -0.6
    np.testing.assert_allclose(result.windvec_drag, result.true_drag, atol=0.05)


def test_a_vehicle_without_mass_or_drag_is_refused(tmp_path):
    bare = tmp_path / "bare.yaml"
    bare.write_text("/**:\n  ros__parameters:\n    mass: 0.0\n")
    with pytest.raises(ConfigError, match="mass"):
        Vehicle([HEXAROTOR, bare])
