"""wind_world: the wind over the ground, from the wind estimate and the odometry.

Subscribes ``wind`` (wind_msgs/WindEstimate: the air velocity relative to the body,
body frame) and ``odom`` (nav_msgs/Odometry, REP-105: the pose of the body in
``header.frame_id``, its twist in ``child_frame_id``); publishes, in stamp order, one
per wind sample:

* ``wind/world`` (geometry_msgs/TwistWithCovarianceStamped, in the odometry's frame, as
  mavros publishes its wind): linear = the wind over the ground w = R v_air + R v_body
  [m/s], its covariance R S_air R^T + R S_v R^T (+ the attitude's), angular 0 with the
  variance 1e6. STALE (no odometry within ``max_extrapolation`` of the stamp): the last
  world wind held with the variance 1e6 on the linear diagonal;
* ``/diagnostics`` (1 Hz wall time): counts of interpolated / extrapolated / STALE
  samples, late samples, the last error.

A separate node after the fusion (not inside it): the fusion stays the paper's
estimator of the airflow relative to the body, which needs no odometry (a test stand, a
vehicle without a state estimator); the world wind is an optional step a user adds
with ``wind_stack --world-wind``. The rules are the core's
(:mod:`wind_vector_estimator.core.frames.world`): stamp-driven, a wind sample waits
for the odometry after it at most ``odometry_timeout`` of stamp time.
"""

from __future__ import annotations

import sys

from geometry_msgs.msg import TwistWithCovarianceStamped
from nav_msgs.msg import Odometry as OdometryMsg
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from wind_msgs.msg import WindEstimate
from wind_vector_estimator.config.build import world_wind_config
from wind_vector_estimator.config.schema import wind_world_parameters
from wind_vector_estimator.core.frames.world import WorldWindTransform
from wind_vector_estimator.core.status import WindStatus
from wind_vector_estimator.ros.conversions import stamp_ns, twist_msg
from wind_vector_estimator.ros.diagnostics import MATCHED, DiagnosticsPublisher
from wind_vector_estimator.ros.frames import odometry
from wind_vector_estimator.ros.parameters import declare
from wind_vector_estimator.ros.runtime.runner import run


class WindWorldNode(Node):
    """``direct_odometry=True`` (composed mode): no odom subscription; the composer
    connects the simulator's odom outlet to :meth:`on_odometry`."""

    def __init__(self, direct_odometry: bool = False, **kwargs):
        super().__init__("wind_world", **kwargs)
        values = declare(self, wind_world_parameters(None))
        self.core = WorldWindTransform(world_wind_config(values))
        self.body_frame = values["body_frame"]
        self.frame = values["world_frame"] or "odom"
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=values["qos_depth"],
                         reliability=ReliabilityPolicy.RELIABLE)
        self.pub = self.create_publisher(TwistWithCovarianceStamped, "wind/world", qos)
        # odom first: an executor that drains its subscriptions in order (BatchExecutor)
        # then hands this node the odometry of a burst before the wind of the same stamps
        self.subs = [] if direct_odometry else [
            self.create_subscription(OdometryMsg, "odom", self.on_odometry, qos)]
        self.subs.append(self.create_subscription(WindEstimate, "wind", self.on_wind, qos))
        self.received = {"wind": 0, "odom": 0}
        self.published = 0
        self.bad_odometry = 0
        self.last_error = ""
        self.warned_child = False
        self._stale_reported = 0
        self.diagnostics = DiagnosticsPublisher(self, self.get_fully_qualified_name(),
                                                self.report)

    def on_odometry(self, msg: OdometryMsg) -> None:
        self.received["odom"] += 1
        try:
            sample = odometry(msg)
        except ValueError as exc:
            self.bad_odometry += 1
            self.last_error = f"odometry dropped: {exc}"
            return
        if msg.header.frame_id:
            self.frame = msg.header.frame_id
        if msg.child_frame_id and msg.child_frame_id != self.body_frame and \
                not self.warned_child:
            self.warned_child = True
            self.get_logger().warning(f"odometry child_frame_id '{msg.child_frame_id}' is "
                                      f"not body_frame '{self.body_frame}': its twist is "
                                      "taken as the body's")
        self.publish(self.core.on_odometry(sample))

    def on_wind(self, msg: WindEstimate) -> None:
        self.received["wind"] += 1
        v = msg.velocity
        self.publish(self.core.on_wind(stamp_ns(msg.header), msg.status, (v.x, v.y, v.z),
                                       msg.velocity_covariance))

    def publish(self, results) -> None:
        for _, ns, world in results:
            if world is None:  # a late wind sample: dropped
                continue
            self.pub.publish(twist_msg(world, ns, self.frame))
            self.published += 1

    def destroy_node(self):
        self.get_logger().info(f"received {self.received}, published {self.published} "
                               f"({self.core.counts}), late wind {self.core.late_wind}, "
                               f"late odometry {self.core.late_odometry}, bad odometry "
                               f"{self.bad_odometry}")
        return super().destroy_node()

    def report(self):
        counts = self.core.counts
        values = {f"received {k}": str(n) for k, n in self.received.items()}
        values.update({f"world {k}": str(n) for k, n in counts.items()})
        values.update({"published": str(self.published), "late wind": str(self.core.late_wind),
                       "late odometry": str(self.core.late_odometry),
                       "bad odometry": str(self.bad_odometry), "last error": self.last_error,
                       "waiting": str(len(self.core.pending)),
                       "restarts": str(self.core.restarts),
                       MATCHED: str(self.pub.get_subscription_count())})
        if self.received["wind"] == 0:
            return 1, "waiting for wind estimates", values
        if self.received["odom"] == 0:
            return 2, f"no odometry on {self.resolve_topic_name('odom')}", values
        stale_now = counts["stale"] - self._stale_reported
        self._stale_reported = counts["stale"]
        if stale_now:
            return 2, f"{WindStatus.STALE.name}: {stale_now} samples without odometry", values
        return 0, "OK", values


def main(argv: list[str] | None = None) -> int:
    return run(WindWorldNode, argv)


if __name__ == "__main__":
    sys.exit(main())
