import math
import os

import pytest

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
# Import, not pytest_plugins: works from the repo root and from colcon test.
from wind_vector_estimator.testing.fixtures import graph, probe, ros_domain_id  # noqa: E402,F401

SIGMA = math.radians(51.3)


@pytest.fixture(scope="session")
def paper_rig():
    """Parameter values of the paper's two-rotor stand (Table 1)."""
    return {
        "rotor1.axis": [math.cos(SIGMA / 2), -math.sin(SIGMA / 2), 0.0],
        "rotor2.axis": [math.cos(SIGMA / 2), math.sin(SIGMA / 2), 0.0],
        "rotor2.inertia": 1.0e-4, "rotor2.viscous_friction": 1.7e-6,
        "rotor2.coulomb_friction": 3.8e-3,
    }
