"""Cross-package node-graph tests: fixtures from the installed testing library."""

import os

# Discovery stays on loopback even for code that runs before the session fixture.
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"

pytest_plugins = ["wind_vector_estimator.testing.fixtures"]
