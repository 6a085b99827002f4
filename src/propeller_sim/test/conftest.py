import math
import os
from pathlib import Path

import pytest

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
# Import, not pytest_plugins: works from the repo root and from colcon test.
from wind_vector_estimator.testing.fixtures import graph, probe, ros_domain_id  # noqa: E402,F401

SIGMA = math.radians(51.3)


PAPER = Path(__file__).resolve().parents[3] / "config" / "paper.yaml"


@pytest.fixture(scope="session")
def paper_yaml():
    return PAPER


@pytest.fixture(scope="session")
def paper_rig():
    """The simulator's parameter values from config/paper.yaml (Table 1 stand, Fig. 7)."""
    from wind_vector_estimator.config.schema import load_params_file

    values = load_params_file(PAPER, "/propeller_sim")
    assert values["rotor1.axis"][1] == pytest.approx(-math.sin(SIGMA / 2))
    return values
