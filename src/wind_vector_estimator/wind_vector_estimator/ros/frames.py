"""nav_msgs/Odometry and the world-frame wind <-> the core's numbers (thin layer)."""

from __future__ import annotations

import numpy as np
from geometry_msgs.msg import TwistWithCovarianceStamped
from nav_msgs.msg import Odometry as OdometryMsg

from wind_vector_estimator.core.frames.odometry import Odometry, make_odometry
from wind_vector_estimator.core.frames.world import WorldWind
from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE
from wind_vector_estimator.ros.conversions import set_stamp, stamp_ns


def odometry(msg: OdometryMsg) -> Odometry:
    """The core's odometry of a message (REP-105: pose in header.frame_id, twist in
    child_frame_id); ValueError if it is not a valid sample."""
    o = msg.pose.pose.orientation
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    twist_cov = np.asarray(msg.twist.covariance, dtype=float).reshape(6, 6)
    pose_cov = np.asarray(msg.pose.covariance, dtype=float).reshape(6, 6)
    return make_odometry(stamp_ns(msg.header), (o.x, o.y, o.z, o.w), (lin.x, lin.y, lin.z),
                         twist_cov[:3, :3], (ang.x, ang.y, ang.z), pose_cov[3:, 3:])


def world_twist_msg(w: WorldWind, ns: int, frame_id: str) -> TwistWithCovarianceStamped:
    """The wind over the ground as a TwistWithCovarianceStamped (linear part; the angular
    part is unknown: 0 with the variance 1e6)."""
    msg = TwistWithCovarianceStamped()
    set_stamp(msg.header, ns)
    msg.header.frame_id = frame_id
    lin = msg.twist.twist.linear
    lin.x, lin.y, lin.z = w.velocity
    cov = [0.0] * 36
    for i in range(3):
        for j in range(3):
            cov[6 * i + j] = w.velocity_covariance[3 * i + j]
        cov[6 * (i + 3) + i + 3] = UNOBSERVED_VARIANCE
    msg.twist.covariance = cov
    return msg
