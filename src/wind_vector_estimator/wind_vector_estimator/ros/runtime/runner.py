"""Run one node as a process: init, spin, clean shutdown, configuration errors reported once.

Every executable of the stack uses :func:`run`: SIGINT (Ctrl-C) ends it with exit
code 0; an invalid configuration (:class:`ConfigError`) is printed as one line
naming the parameter and what is allowed, with exit code 2; the node may end by
itself by setting ``node.finished`` (exit code 0).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

from wind_vector_estimator.ros.runtime.executor import BatchExecutor
from wind_vector_estimator.ros.runtime.gc_tuning import enter_steady_state
from wind_vector_estimator.core.validation import ConfigError

#: Exit code of a node refused at start-up for an invalid configuration.
EXIT_CONFIG_ERROR = 2


def run(factory: Callable[[], Node], argv: list[str] | None = None) -> int:
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    rclpy.init(args=argv if argv is not None else sys.argv)
    node = None
    code = 0
    try:
        node = factory()
        enter_steady_state()
        executor = BatchExecutor()
        executor.add_node(node)
        while rclpy.ok() and not getattr(node, "finished", False):
            executor.spin_once(timeout_sec=0.1)
        finish = getattr(node, "on_finished", None)
        if finish is not None and rclpy.ok():
            finish()
    except ConfigError as exc:
        print(f"[ERROR] invalid configuration: {exc}", file=sys.stderr, flush=True)
        code = EXIT_CONFIG_ERROR
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code
