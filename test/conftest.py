"""Cross-package node-graph tests: fixtures from the installed testing library."""

import os
import tempfile

# Discovery stays on loopback even for code that runs before the session fixture.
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
