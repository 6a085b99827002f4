"""A probe node living in the test process: collects messages, waits for topics."""

from __future__ import annotations

import threading
import time
from collections import defaultdict

import rclpy
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from wind_vector_estimator.ros.runtime.executor import make_executor


def reliable_qos(depth: int = 1000) -> QoSProfile:
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE)


class Probe:
    """A node in its own rclpy context, spinning in a background thread.

    ``probe.subscribe(topic, MsgType)`` starts collecting; ``probe.messages(topic)``
    returns what arrived so far; ``probe.wait_for(topic, count, timeout)`` blocks until
    ``count`` messages arrived. ``close()`` stops the thread and the context.
    """

    def __init__(self, domain_id: int, name: str = "test_probe"):
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node(name, context=self.context)
        # the nodes' executor where it runs (it drains every subscription per wake-up:
        # the probe takes several 1 kHz topics in the process that also publishes the
        # test's samples, and rclpy's executor lost messages there on a busy machine)
        self.executor = make_executor(context=self.context)
        self.executor.add_node(self.node)
        self._lock = threading.Lock()
        self._messages: dict[str, list] = defaultdict(list)
        self._arrival: dict[str, list[float]] = defaultdict(list)
        self._subscriptions = {}
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        while not self._stop.is_set() and self.context.ok():
            self.executor.spin_once(timeout_sec=0.05)

    def subscribe(self, topic: str, msg_type, qos: QoSProfile | None = None) -> None:
        def on_message(msg, _topic=topic):
            now = time.time()
            with self._lock:
                self._messages[_topic].append(msg)
                self._arrival[_topic].append(now)

        self._subscriptions[topic] = self.node.create_subscription(
            msg_type, topic, on_message, qos or reliable_qos())

    def publisher(self, topic: str, msg_type, qos: QoSProfile | None = None):
        return self.node.create_publisher(msg_type, topic, qos or reliable_qos())

    def messages(self, topic: str) -> list:
        with self._lock:
            return list(self._messages[topic])

    def arrival_times(self, topic: str) -> list[float]:
        """Wall-clock arrival time [s since epoch] of each message of ``topic``."""
        with self._lock:
            return list(self._arrival[topic])

    def count(self, topic: str) -> int:
        with self._lock:
            return len(self._messages[topic])

    def wait_for(self, topic: str, count: int = 1, timeout: float = 10.0) -> list:
        """Block until ``count`` messages of ``topic`` arrived; AssertionError on timeout."""
        deadline = time.monotonic() + timeout
        while self.count(topic) < count:
            if time.monotonic() > deadline:
                raise AssertionError(
                    f"{self.count(topic)} of {count} messages on {topic} within {timeout} s")
            time.sleep(0.01)
        return self.messages(topic)

    def wait_for_publishers(self, topic: str, count: int = 1, timeout: float = 10.0) -> None:
        deadline = time.monotonic() + timeout
        while self.node.count_publishers(topic) < count:
            if time.monotonic() > deadline:
                raise AssertionError(f"no publisher of {topic} within {timeout} s")
            time.sleep(0.02)

    def wait_for_subscribers(self, topic: str, count: int = 1, timeout: float = 10.0) -> None:
        deadline = time.monotonic() + timeout
        while self.node.count_subscribers(topic) < count:
            if time.monotonic() > deadline:
                raise AssertionError(f"no subscriber of {topic} within {timeout} s")
            time.sleep(0.02)

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5.0)
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
