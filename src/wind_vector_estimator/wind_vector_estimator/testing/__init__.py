"""Node-graph testing without launch: processes, a probe node and pytest fixtures.

Use from a ``conftest.py``::

    from wind_vector_estimator.testing.fixtures import graph, probe, ros_domain_id  # noqa

(or ``pytest_plugins = ["wind_vector_estimator.testing.fixtures"]`` in a top-level
conftest), then request the ``graph`` and ``probe`` fixtures in a test. See
:mod:`wind_vector_estimator.testing.fixtures`.
"""

from wind_vector_estimator.ros.runtime.processes import NodeProcess, ProcessGraph, isolated_ros_env
from wind_vector_estimator.testing.probe import Probe

__all__ = ["NodeProcess", "ProcessGraph", "Probe", "isolated_ros_env"]
