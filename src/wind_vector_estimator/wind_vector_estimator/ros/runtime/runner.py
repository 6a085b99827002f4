"""Run one node as a process: init, spin, clean shutdown, configuration errors reported once.

Every executable of the stack uses :func:`run`: SIGINT (Ctrl-C) ends it with exit
code 0; an invalid configuration (:class:`ConfigError`), including a parameter in a
params file that no node of the stack has (a misspelling), is printed as one line
naming the parameter and what is allowed, with exit code 2; the node may end by
itself by setting ``node.finished`` (exit code 0).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable

import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

from wind_vector_estimator.config.build import rig_values
from wind_vector_estimator.config.loading import check_keys, merged, read_params_files
from wind_vector_estimator.core.validation import ConfigError
from wind_vector_estimator.ros.runtime.components import stack_nodes
from wind_vector_estimator.ros.runtime.executor import make_executor
from wind_vector_estimator.ros.runtime.gc_tuning import enter_steady_state

#: Exit code of a node refused at start-up for an invalid configuration.
EXIT_CONFIG_ERROR = 2


def shutdown() -> None:
    """Shut the default context down unless it is already (SIGINT's handler may shut it
    down between ``try_shutdown``'s check and its call: that race is not an error)."""
    try:
        rclpy.try_shutdown()
    except RCLError:
        if rclpy.ok():
            raise


def params_files(argv: list[str]) -> list[str]:
    """The ``--params-file`` arguments of the ``--ros-args`` sections of ``argv``."""
    files, in_ros, i = [], False, 0
    while i < len(argv):
        token = argv[i]
        if token == "--ros-args":
            in_ros = True
        elif token == "--":
            in_ros = False
        elif in_ros and token == "--params-file" and i + 1 < len(argv):
            files.append(argv[i + 1])
            i += 1
        i += 1
    return files


def check_params_files(argv: list[str], node: Node) -> None:
    """Refuse parameters of the node's params files that no addressed node declares."""
    files = params_files(argv)
    if not files:
        return
    blocks = read_params_files(files)
    rotors = rig_values(merged(blocks, node.get_fully_qualified_name()))["rotor_names"]
    vehicle = getattr(node, "vehicle_namespace", node.get_namespace()).rstrip("/")
    check_keys(blocks, stack_nodes(vehicle, rotors))


def run(factory: Callable[[], Node | list[Node]], argv: list[str] | None = None) -> int:
    """Run the node ``factory`` makes (or the nodes: several in one process, one
    executor, e.g. the observers of a vehicle) until SIGINT or until every node is
    ``finished``."""
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    argv = list(argv if argv is not None else sys.argv)
    rclpy.init(args=argv)
    nodes: list[Node] = []
    code = 0
    try:
        made = factory()
        nodes = list(made) if isinstance(made, list | tuple) else [made]
        for node in nodes:
            check_params_files(argv, node)
        enter_steady_state()
        executor = make_executor(nodes[0].get_logger())
        for node in nodes:
            executor.add_node(node)
        while rclpy.ok() and not all(getattr(n, "finished", False) for n in nodes):
            executor.spin_once(timeout_sec=0.1)
        for node in nodes:
            finish = getattr(node, "on_finished", None)
            if finish is not None and rclpy.ok():
                finish()
    except ConfigError as exc:
        print(f"[ERROR] invalid configuration: {exc}", file=sys.stderr, flush=True)
        code = EXIT_CONFIG_ERROR
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        for node in nodes:
            node.destroy_node()
        shutdown()
    return code
