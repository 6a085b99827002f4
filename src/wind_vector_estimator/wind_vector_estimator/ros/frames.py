"""nav_msgs/Odometry and the world-frame wind <-> the core's numbers (thin layer)."""

from __future__ import annotations

import numpy as np
from nav_msgs.msg import Odometry as OdometryMsg

from wind_vector_estimator.core.frames.odometry import Odometry, make_odometry
from wind_vector_estimator.ros.conversions import stamp_ns


def odometry(msg: OdometryMsg) -> Odometry:
    """The core's odometry of a message (REP-105: pose in header.frame_id, twist in
    child_frame_id); ValueError if it is not a valid sample."""
    o = msg.pose.pose.orientation
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    twist_cov = np.asarray(msg.twist.covariance, dtype=float).reshape(6, 6)
    pose_cov = np.asarray(msg.pose.covariance, dtype=float).reshape(6, 6)
    return make_odometry(stamp_ns(msg.header), (o.x, o.y, o.z, o.w), (lin.x, lin.y, lin.z),
                         twist_cov[:3, :3], (ang.x, ang.y, ang.z), pose_cov[3:, 3:])
