"""A small /diagnostics publisher (there is no diagnostic_updater here)."""

from __future__ import annotations

from collections.abc import Callable

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

#: The key under which a node reports how many subscriptions its main output (an
#: observer's ``airflow``, the fusion's ``wind``) has matched (the DDS writer's count, not
#: the graph's: a sample published before the match is lost to that reader).
MATCHED = "matched subscribers"


class DiagnosticsPublisher:
    """Publishes one DiagnosticStatus on /diagnostics every ``period`` s of wall time.

    ``report()`` returns (level 0/1/2 = OK/WARN/ERROR, message, {key: value}).
    Wall time, not sample time: diagnostics must keep coming when samples stop.
    """

    def __init__(self, node: Node, name: str, report: Callable, period: float = 1.0):
        self.node = node
        self.name = name
        self.report = report
        self.pub = node.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.timer = node.create_timer(period, self.publish,
                                       clock=Clock(clock_type=ClockType.STEADY_TIME))

    def publish(self) -> None:
        level, message, values = self.report()
        status = DiagnosticStatus(level=bytes([level]), name=self.name, message=message,
                                  hardware_id=self.node.get_fully_qualified_name(),
                                  values=[KeyValue(key=k, value=v) for k, v in values.items()])
        array = DiagnosticArray(status=[status])
        array.header.stamp = self.node.get_clock().now().to_msg()
        self.pub.publish(array)
