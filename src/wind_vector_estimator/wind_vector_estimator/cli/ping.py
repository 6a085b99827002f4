"""windvec_ping: check that messages cross between two processes on this machine.

There is no ``ros2 topic`` here, so this is the stack's smoke check for DDS:

``windvec_ping``
    starts a second process (``windvec_ping --echo``), publishes ``--count``
    MotorState messages to it, receives them back and prints the round-trip times.
``windvec_ping --echo --type wind_msgs/msg/RotorAirflow --in A --out B``
    republishes every message of the given type from topic A on topic B unchanged.
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import statistics
import subprocess
import sys
import time

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy


def message_type(name: str):
    """The Python class of a ROS interface name like ``wind_msgs/msg/MotorState``."""
    pkg, kind, cls = name.split("/")
    return getattr(importlib.import_module(f"{pkg}.{kind}"), cls)


def qos() -> QoSProfile:
    return QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)


def run_echo(type_name: str, topic_in: str, topic_out: str) -> int:
    rclpy.init()
    node = rclpy.create_node("windvec_echo")
    msg_type = message_type(type_name)
    pub = node.create_publisher(msg_type, topic_out, qos())
    node.create_subscription(msg_type, topic_in, pub.publish, qos())
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


def run_ping(count: int, timeout: float) -> int:
    from wind_msgs.msg import MotorState

    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    echo = subprocess.Popen(
        [sys.executable, "-m", "wind_vector_estimator.cli.ping", "--echo",
         "--type", "wind_msgs/msg/MotorState", "--in", "windvec_ping/request",
         "--out", "windvec_ping/reply"])
    rclpy.init()
    node = rclpy.create_node("windvec_ping")
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    sent: dict[int, float] = {}
    rtt: list[float] = []

    def on_reply(msg: MotorState) -> None:
        if msg.sequence in sent:
            rtt.append(time.monotonic() - sent.pop(msg.sequence))

    pub = node.create_publisher(MotorState, "windvec_ping/request", qos())
    node.create_subscription(MotorState, "windvec_ping/reply", on_reply, qos())
    code = 1
    try:
        deadline = time.monotonic() + timeout
        while (pub.get_subscription_count() == 0 or node.count_publishers(
                "windvec_ping/reply") == 0) and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        for seq in range(count):
            msg = MotorState(sequence=seq, current=1.0, angular_velocity=261.8, angle=0.0)
            msg.header.stamp = node.get_clock().now().to_msg()
            msg.header.frame_id = "rotor1"
            sent[seq] = time.monotonic()
            pub.publish(msg)
            executor.spin_once(timeout_sec=0.01)
        while len(rtt) < count and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        if rtt:
            print(f"windvec_ping: {len(rtt)}/{count} MotorState messages came back from "
                  f"process {echo.pid}; round trip median "
                  f"{1e3 * statistics.median(rtt):.2f} ms, max {1e3 * max(rtt):.2f} ms")
        else:
            print("windvec_ping: no message came back", file=sys.stderr)
        code = 0 if len(rtt) == count else 1
    finally:
        echo.send_signal(signal.SIGINT)
        try:
            echo.wait(timeout=10)
        except subprocess.TimeoutExpired:
            echo.kill()
            echo.wait()
        node.destroy_node()
        rclpy.try_shutdown()
    return code


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--echo", action="store_true", help="run as the echoing process")
    parser.add_argument("--type", default="wind_msgs/msg/MotorState", help="echo: message type")
    parser.add_argument("--in", dest="topic_in", default="windvec_ping/request")
    parser.add_argument("--out", dest="topic_out", default="windvec_ping/reply")
    parser.add_argument("--count", type=int, default=100, help="ping: messages to send")
    parser.add_argument("--timeout", type=float, default=20.0, help="ping: give up after [s]")
    # remove_ros_args keeps the program name: it is argv[0] of sys.argv, not of ``argv``.
    args = parser.parse_args(rclpy.utilities.remove_ros_args(["windvec_ping", *argv])[1:]
                             if argv is not None else
                             rclpy.utilities.remove_ros_args(sys.argv)[1:])
    if args.echo:
        return run_echo(args.type, args.topic_in, args.topic_out)
    return run_ping(args.count, args.timeout)


if __name__ == "__main__":
    sys.exit(main())
