import math
import os

import pytest

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
# Import, not pytest_plugins: works from the repo root and from colcon test.
from wind_vector_estimator.testing.fixtures import graph, probe, ros_domain_id  # noqa: E402,F401

SIGMA = math.radians(51.3)


@pytest.fixture(scope="session")
def paper_yaml(tmp_path_factory):
    """The paper's rig and scenario as a params file (wind_vector_estimator.testing.rigs)."""
    from wind_vector_estimator.testing.rigs import write_paper_params

    return write_paper_params(tmp_path_factory.mktemp("paper"))


@pytest.fixture(scope="session")
def paper_rig(paper_yaml):
    """The simulator's parameter values of the paper's rig (Table 1 stand, Fig. 7)."""
    from wind_vector_estimator.config.loading import load_params_file

    values = load_params_file(paper_yaml, "/propeller_sim")
    assert values["rotor1.axis"][1] == pytest.approx(-math.sin(SIGMA / 2))
    return values
