import math
import os
import tempfile

import pytest

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
# The propeller fits' cache (core.propeller.fit_cache) in a directory of this test run,
# never the user's ~/.cache/windvec (WINDVEC_CACHE_DIR=off: no cache); the processes the
# tests start inherit it.
_cache = os.environ.get("WINDVEC_CACHE_DIR", "")
if _cache.strip().lower() != "off" and "windvec-test-cache-" not in _cache:
    _FIT_CACHE = tempfile.TemporaryDirectory(prefix="windvec-test-cache-")
    os.environ["WINDVEC_CACHE_DIR"] = _FIT_CACHE.name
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
