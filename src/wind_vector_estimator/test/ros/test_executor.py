"""The batch executor uses rclpy internals: guarded by version, with a fallback."""

import logging

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import Int32

from wind_vector_estimator.ros.runtime import executor as ex
from wind_vector_estimator.ros.runtime.deferred import Deferred


class Logger:
    def __init__(self):
        self.warnings = []

    def warning(self, msg):
        self.warnings.append(msg)


def test_the_installed_rclpy_gets_the_batch_executor(ros_domain_id):
    rclpy.init(domain_id=ros_domain_id)
    try:
        assert ex.unsupported_reason() is None, ex.unsupported_reason()
        assert isinstance(ex.make_executor(Logger()), ex.BatchExecutor)
    finally:
        rclpy.try_shutdown()


def test_an_untested_rclpy_falls_back_to_the_standard_executor_with_a_warning(ros_domain_id):
    """Defect: the executor used private rclpy internals unguarded."""
    rclpy.init(domain_id=ros_domain_id)
    try:
        log = Logger()
        executor = ex.make_executor(log, version="9.0.1")
        assert type(executor) is SingleThreadedExecutor
        assert "rclpy 9.0.1 is not a release the batch executor was tested with" in \
            log.warnings[0]
    finally:
        rclpy.try_shutdown()


def test_missing_internals_fall_back_too(ros_domain_id, monkeypatch):
    rclpy.init(domain_id=ros_domain_id)
    try:
        monkeypatch.setattr(ex, "_EXECUTOR_INTERNALS", ("_no_such_attribute",))
        log = Logger()
        assert type(ex.make_executor(log)) is SingleThreadedExecutor
        assert "_no_such_attribute" in log.warnings[0]
    finally:
        rclpy.try_shutdown()


def test_batch_executor_delivers_every_message_in_order(ros_domain_id):
    rclpy.init(domain_id=ros_domain_id)
    try:
        node = rclpy.create_node("exec_probe")
        got = []
        node.create_subscription(Int32, "exec_probe", lambda m: got.append(m.data), 100)
        pub = node.create_publisher(Int32, "exec_probe", 100)
        executor = ex.make_executor(logging.getLogger())
        executor.add_node(node)
        for _ in range(50):
            executor.spin_once(timeout_sec=0.02)
            if pub.get_subscription_count():
                break
        for k in range(50):
            pub.publish(Int32(data=k))
        for _ in range(100):
            executor.spin_once(timeout_sec=0.02)
            if len(got) == 50:
                break
        assert got == list(range(50))
        node.destroy_node()
    finally:
        rclpy.try_shutdown()


@pytest.mark.parametrize("listener_first", [False, True])
def test_deferred_work_runs_after_the_pass_that_delivered_the_message(ros_domain_id,
                                                                      listener_first):
    """The fusion's vehicle outputs wait until a subscriber in the process took the wind
    (ros.runtime.deferred): the message published in a callback is taken in that pass or
    the next (the subscriptions' order is the executor's node set's), then the deferred
    work runs, before the next wait. Defect: with the listener's subscription first, the
    deferred work ran before the listener took the message (1 run in the suite)."""
    rclpy.init(domain_id=ros_domain_id)
    try:
        events = []
        talker = rclpy.create_node("deferral_talker")
        talker.deferred = Deferred()
        out = talker.create_publisher(Int32, "deferral_out", 10)

        def on_in(msg):
            talker.deferred.run()
            out.publish(Int32(data=msg.data))
            events.append(("published", msg.data))
            talker.deferred.later(lambda: events.append(("deferred", msg.data)))

        talker.create_subscription(Int32, "deferral_in", on_in, 10)
        listener = rclpy.create_node("deferral_listener")
        listener.create_subscription(Int32, "deferral_out",
                                     lambda m: events.append(("taken", m.data)), 10)
        source = listener.create_publisher(Int32, "deferral_in", 10)
        executor = ex.make_executor(logging.getLogger())
        executor.add_node(talker)
        executor.add_node(listener)
        order = [listener, talker] if listener_first else [talker, listener]
        executor.get_nodes = lambda: list(order)  # the subscriptions' order in a pass
        for _ in range(100):
            executor.spin_once(timeout_sec=0.02)
            if source.get_subscription_count() and out.get_subscription_count():
                break
        assert talker.deferred.drained
        source.publish(Int32(data=7))
        for _ in range(100):
            executor.spin_once(timeout_sec=0.02)
            if ("deferred", 7) in events:
                break
        assert events == [("published", 7), ("taken", 7), ("deferred", 7)]
        order.remove(talker)
        executor.remove_node(talker)  # lets go of the queue: work runs at once again
        assert not talker.deferred.drained
        talker.deferred.later(lambda: events.append(("now", 0)))
        assert events[-1] == ("now", 0)
        executor.shutdown()
        talker.destroy_node()
        listener.destroy_node()
    finally:
        rclpy.try_shutdown()
