"""observer_node: one rotor's counter-torque observer and inflow inversion.

Runs in the rotor's namespace (e.g. ``/rotor1``); subscribes ``motor_state``
(wind_msgs/MotorState), publishes ``airflow`` (wind_msgs/RotorAirflow), one per
sample, with the sample's stamp, frame and sequence, and the rotor's thrust
(:mod:`core.rotor.thrust`). It also subscribes ``motor_state/batch``
(wind_msgs/MotorStateBatch: several consecutive samples per message, e.g. 10 every
10 ms) and publishes the estimates of each batch as one ``airflow/batch``
(wind_msgs/RotorAirflowBatch): the core's batch path, the numbers of the samples one by
one (to rounding); a tenth of the messages. A batch whose arrays disagree in length is
dropped with an error (counted in the diagnostics). The rotor is the last token of the
namespace unless parameter ``rotor`` names it. Parameters: the rig and the
rotor's (``<rotor>.*``), and the observer's (see README / ``config.schema``).
"""

from __future__ import annotations

import sys

import numpy as np
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from wind_msgs.msg import MotorState, MotorStateBatch, RotorAirflow, RotorAirflowBatch
from wind_vector_estimator.config.build import rotor_setup
from wind_vector_estimator.config.schema import OBSERVER_NODE, observer_parameters
from wind_vector_estimator.core.compiled.warmup import warm
from wind_vector_estimator.core.rotor.thrust import ThrustModel
from wind_vector_estimator.core.status import RotorStatus
from wind_vector_estimator.core.timebase import seconds
from wind_vector_estimator.ros.conversions import (
    EstimateBatch,
    MalformedBatchError,
    airflow_batch_msg,
    airflow_msg,
    motor_batch_arrays,
    motor_sample,
)
from wind_vector_estimator.ros.diagnostics import MATCHED, DiagnosticsPublisher
from wind_vector_estimator.ros.parameters import declare
from wind_vector_estimator.ros.runtime.outlet import Outlet
from wind_vector_estimator.ros.runtime.runner import run


class ObserverNode(Node):
    """``direct=True`` (composed mode): no motor_state subscriptions; the composer calls
    :meth:`on_sample` / :meth:`on_batch` and connects :attr:`outlet` /
    :attr:`batch_outlet` to the fusion."""

    def __init__(self, direct: bool = False, **kwargs):
        super().__init__("observer", **kwargs)
        node = declare(self, OBSERVER_NODE)
        rotor = node["rotor"] or self.get_namespace().rstrip("/").split("/")[-1]
        #: The vehicle's namespace (this node's, without the rotor's token).
        self.vehicle_namespace = self.get_namespace().rstrip("/").rsplit("/", 1)[0] \
            if not node["rotor"] else self.get_namespace()
        values = declare(self, observer_parameters(None, rotor))
        setup = rotor_setup(values, rotor)
        self.rotor = rotor
        self.estimator = setup.estimator()
        warm()  # the compiled kernels loaded before the first sample, not with it
        self.thrust = ThrustModel(setup.thrust)
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=node["qos_depth"],
                         reliability=ReliabilityPolicy.RELIABLE)
        self.pub = self.create_publisher(RotorAirflow, "airflow", qos)
        self.outlet = Outlet(self.pub)
        self.batch_pub = self.create_publisher(RotorAirflowBatch, "airflow/batch", qos)
        self.batch_outlet = Outlet(self.batch_pub)
        if not direct:
            self.sub = self.create_subscription(MotorState, "motor_state", self.on_sample, qos)
            self.batch_sub = self.create_subscription(MotorStateBatch, "motor_state/batch",
                                                      self.on_batch, qos)
        self.counts = np.zeros(max(RotorStatus) + 1, dtype=np.int64)  # samples per status
        self.batches = 0
        self.malformed = 0
        self.last_error = ""
        self.diagnostics = DiagnosticsPublisher(self, f"{self.get_fully_qualified_name()}",
                                                self.report)
        self.get_logger().info(
            f"rotor {rotor}: measurement {setup.measurement}, poles " + ", ".join(
                f"{m} {list(o.poles)}" for m, (o, _) in setup.models.items())
            + f" rad/s, T = {setup.observer.sample_period * 1e3:g} ms, drive torque from "
            + setup.observer.drive.torque_input.replace("_", " "))

    def on_sample(self, msg: MotorState) -> None:
        stamp = msg.header.stamp
        est = self.estimator.process(seconds(stamp.sec, stamp.nanosec), *motor_sample(msg))
        self.counts[est.status] += 1
        loads = self.thrust.loads(est.angular_velocity, est.advance_ratio,
                                  est.inflow_velocity_variance, est.status)
        self.outlet.emit(airflow_msg(est, msg.header, msg.sequence, loads))

    def on_batch(self, msg: MotorStateBatch) -> None:
        """A batch of samples through the core's batch path (the numbers of the samples
        one by one, to rounding), the estimates out as one RotorAirflowBatch."""
        try:
            stamps, t, current, omega, angle, voltage = motor_batch_arrays(msg)
        except MalformedBatchError as exc:
            self.malformed += 1
            self.last_error = f"batch {msg.sequence} dropped: {exc}"
            self.get_logger().error(self.last_error, throttle_duration_sec=5.0)
            return
        self.batches += 1
        est = self.estimator.process_batch(t, current, omega, angle, voltage)
        self.counts += np.bincount(est["status"], minlength=len(self.counts))
        loads = self.thrust.loads_batch(est["angular_velocity"], est["advance_ratio"],
                                        est["inflow_velocity_variance"], est["status"])
        # composed, the fusion takes the numbers (payload); a message is built for the topic
        # (and message sinks) only
        batch = EstimateBatch(stamps, est, loads)
        self.batch_outlet.emit_lazy(batch, lambda: airflow_batch_msg(
            msg.header, msg.sequence, msg.stamp_offset, batch))

    def report(self):
        """(level, message, key/values) for /diagnostics."""
        last = RotorStatus(self.estimator.last.status)
        values = {f"samples {s.name}": str(self.counts[s]) for s in RotorStatus}
        values["last status"] = last.name
        values["batches"] = str(self.batches)
        values["malformed batches"] = str(self.malformed)
        values["last error"] = self.last_error
        # the readers of the output this node produces (per sample, or batches)
        values[MATCHED] = str(max(self.pub.get_subscription_count(),
                                  self.batch_pub.get_subscription_count()))
        level = 0 if last in (RotorStatus.OK, RotorStatus.CONVERGING) else 1
        if last in (RotorStatus.STALLED, RotorStatus.INVALID_INPUT):
            level = 2
        return level, f"rotor {self.rotor}: {last.name}", values


def main(argv: list[str] | None = None) -> int:
    return run(ObserverNode, argv)


if __name__ == "__main__":
    sys.exit(main())
