"""pytest fixtures for node-graph tests (launch_testing style, without launch).

Load with ``from wind_vector_estimator.testing.fixtures import graph, probe,
ros_domain_id`` in a conftest.py, or ``pytest_plugins = [...]`` in a top-level one.

* ``ros_domain_id`` (session): a ROS_DOMAIN_ID reserved for this test session with
  domain_coordinator; it and ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` are set in
  ``os.environ`` for the whole session, so every process inherits them.
* ``graph``: a :class:`ProcessGraph` whose processes are stopped after the test
  (SIGINT, then SIGKILL), even when the test fails. Logs go to the test's tmp_path.
* ``probe``: a :class:`Probe` node in the test process on the session's domain.
"""

from __future__ import annotations

import os

import pytest
from domain_coordinator import domain_id

from wind_vector_estimator.ros.runtime.processes import ProcessGraph, isolated_ros_env


@pytest.fixture(scope="session")
def ros_domain_id():
    saved = {k: os.environ.get(k) for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")}
    with domain_id() as reserved:
        os.environ.update(isolated_ros_env(reserved, base={}))
        yield reserved
    for key, value in saved.items():
        if value is None:
            os.environ.pop(key, None)
        else:
            os.environ[key] = value


@pytest.fixture
def graph(ros_domain_id, tmp_path):
    processes = ProcessGraph(isolated_ros_env(ros_domain_id), log_dir=tmp_path / "logs")
    try:
        yield processes
    finally:
        processes.shutdown()


@pytest.fixture
def probe(ros_domain_id):
    from wind_vector_estimator.testing.probe import Probe

    node = Probe(ros_domain_id)
    try:
        yield node
    finally:
        node.close()
