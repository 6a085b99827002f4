"""Cross-package node-graph tests: fixtures from the installed testing library."""

import os

# Discovery stays on loopback even for code that runs before the session fixture.
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"

# Import, not pytest_plugins: works from the repo root and from colcon test.
from wind_vector_estimator.testing.fixtures import graph, probe, ros_domain_id  # noqa: E402,F401
