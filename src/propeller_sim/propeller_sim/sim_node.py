"""propeller_sim_node: the test stand as a ROS 2 node.

Publishes, at the sample period (paced by ``rate_factor``; samples are never
dropped or reordered, a late timer publishes the backlog):

* ``<rotor>/motor_state`` (wind_msgs/MotorState): current, encoder speed and angle; with
  ``batch_size`` N > 1 instead ``<rotor>/motor_state/batch`` (wind_msgs/MotorStateBatch),
  N consecutive samples per message, published when the N-th is due (the node then
  wakes once per batch and steps its N samples at once);
* ``<rotor>/airflow_truth`` (wind_msgs/RotorAirflow): true counter-torque, V_p, J, C_Q;
* ``wind_truth`` (wind_msgs/WindEstimate): the truth in the estimate's definitions
  (:mod:`propeller_sim.truth`): speed, angle (in the plane of the first two rotors of
  ``truth_angle_rotors``, as the fusion's), velocity (air velocity relative to the
  body, body frame), azimuth and elevation (the direction the air comes from); zero
  variances, rotors_used 0;
  (both every ``truth_period`` of simulated time, 10 ms by default: each message
  costs CPU in every process, and the full-rate truth is in ``log_file``)
* with them, the truth of the fusion's vehicle outputs (:mod:`propeller_sim.truth_topics`):
  ``wind/world_truth``, ``propulsion_wrench_truth``, ``wind/force_truth`` and, in the
  wall-contact mode (``wall.enabled``, :mod:`propeller_sim.wall`), ``contact_force_truth``;
  ``<rotor>/airflow_truth`` carries the rotor's true thrust;
* ``/clock`` (rosgraph_msgs/Clock) every ``clock_period`` of simulated time;
* in the vehicle motion mode (``vehicle.motion``), ``odom`` (nav_msgs/Odometry, REP-105:
  pose in ``odometry.frame_id``, twist in ``body_frame``) every 1 / ``odometry.rate`` of
  simulated time until ``odometry.end_time``, the true state with noise
  (:mod:`propeller_sim.odometry`) and its covariances.

With ``log_file`` set it writes, at the end, every published sample with its truth
(columns: :mod:`propeller_sim.sample_log`), the input format of wind_replay (which
ignores the other columns).

Stamps are the simulated sample times (k T from 0). With ``wait_for_subscribers``
> 0 it waits (up to ``wait_timeout`` s) until every motor_state topic has that many
subscribers before the first sample. After the last sample of the scenario it waits
until subscribers acknowledged everything (reliable QoS), then exits with code 0.
"""

from __future__ import annotations

import math
import sys
import time

from nav_msgs.msg import Odometry
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from propeller_sim.odometry import OdometryReading
from propeller_sim.params import odometry_schedule, sim_config, sim_parameters
from propeller_sim.sample_log import SampleLog, sample_stamp_ns
from propeller_sim.simulator import Sample, Simulator
from propeller_sim.truth import TruthDefinitions
from propeller_sim.truth_topics import TruthTopics
from propeller_sim.warmup import warm
from wind_msgs.msg import MotorState, MotorStateBatch, RotorAirflow, WindEstimate
from wind_vector_estimator.config.schema import RIG
from wind_vector_estimator.core.timebase import seconds_from_ns
from wind_vector_estimator.ros.batching import MotorBatcher
from wind_vector_estimator.ros.conversions import set_stamp
from wind_vector_estimator.ros.parameters import declare
from wind_vector_estimator.ros.runtime.outlet import Outlet
from wind_vector_estimator.ros.runtime.pacing import Pacer
from wind_vector_estimator.ros.runtime.runner import run


class PropellerSimNode(Node):
    def __init__(self, **kwargs):
        super().__init__("propeller_sim", **kwargs)
        values = declare(self, RIG)
        values.update(declare(self, sim_parameters(values["rotor_names"])))
        self.config, self.settings = sim_config(values)
        self.node_settings = values
        self.sim = Simulator(self.config)
        warm()  # the plant's compiled step loaded now, not with the first sample
        self.names = [r.name for r in self.config.rotors]
        self.truth_of = TruthDefinitions({r.name: r.axis for r in self.config.rotors},
                                         self.settings["truth_angle_rotors"])
        self.total = self.config.samples
        self.clock_every = max(1, int(round(self.settings["clock_period"] / self.config.period)))
        self.truth_every = max(1, int(round(self.settings["truth_period"] / self.config.period)))
        self.moving = self.config.motion is not None
        self.log = SampleLog(len(self.names), self.moving) if self.settings["log_file"] \
            else None
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=self.settings["qos_depth"],
                         reliability=ReliabilityPolicy.RELIABLE)
        batch = values["batch_size"]
        self.batcher = MotorBatcher(self.names, batch) if batch > 1 else None
        self.motor_pubs = [self.create_publisher(MotorState, f"{n}/motor_state", qos)
                           if batch == 1 else
                           self.create_publisher(MotorStateBatch, f"{n}/motor_state/batch", qos)
                           for n in self.names]
        # In composed mode the stack connects these to the observers (see wiring.Outlet).
        self.motor_outlets = {n: Outlet(p) for n, p in zip(self.names, self.motor_pubs,
                                                           strict=True)}
        self.truth = self.settings["publish_truth"]
        if self.truth:
            self.truth_pubs = [self.create_publisher(RotorAirflow, f"{n}/airflow_truth", qos)
                               for n in self.names]
            self.wind_pub = self.create_publisher(WindEstimate, "wind_truth", qos)
            self.truth_topics = TruthTopics(self, values, self.config, self.settings, qos)
        self.clock_pub = self.create_publisher(Clock, "/clock", 10)
        if self.moving:
            self.odometry = odometry_schedule(self.settings, self.config.period)
            self.odom_pub = self.create_publisher(Odometry, "odom", qos)
            # in composed mode the stack connects this to wind_world (see Outlet)
            self.odom_outlet = Outlet(self.odom_pub)
        self.published = 0
        self.start_wall: float | None = None
        self.wait_started = time.monotonic()
        self.finished = False
        rate = self.settings["rate_factor"]
        self.pacer = Pacer(rate, period=self.config.period,
                           max_burst=self.node_settings["max_burst"])
        # batched, one wake per batch (it steps the batch's samples when its last is
        # due): a wake of the executor costs 0.1-0.2 ms, 10-20 % of a core at 1 kHz
        self.timer = self.create_timer(min(self.config.period / rate, 0.001) * batch,
                                       self.tick)
        self.get_logger().info(
            f"{len(self.names)} rotors, {self.total} samples of {self.config.period * 1e3:g} ms "
            f"({self.settings['duration']:g} s) at {rate:g}x real time")

    def _ready(self) -> bool:
        need = self.node_settings["wait_for_subscribers"]
        need_odom = self.node_settings["odometry.wait_for_subscribers"] if self.moving else 0
        if all(p.get_subscription_count() >= need for p in self.motor_pubs) and \
                (need_odom == 0 or self.odom_pub.get_subscription_count() >= need_odom):
            return True
        if time.monotonic() - self.wait_started > self.node_settings["wait_timeout"]:
            self.get_logger().warning("starting without all subscribers")
            return True
        return False

    def tick(self) -> None:
        if self.start_wall is None:
            if not self._ready():
                return
            self.start_wall = time.monotonic()
        due = self.pacer.due(time.monotonic() - self.start_wall, self.published, self.total)
        for k in range(due):
            self.publish(self.sim.step())
            self.published += 1
            # batched: once a batch is out, the due samples that cannot fill another wait
            # for the next wake (the same samples; nothing after the batch delays the
            # subscribers of this process, such as the truth topics of the next sample)
            if self.batcher is not None and not len(self.batcher) and \
                    due - k - 1 < self.batcher.size:
                break
        if self.published >= self.total:
            self.timer.cancel()
            self.finished = True

    def publish(self, sample: Sample) -> None:
        ns = sample_stamp_ns(sample.index, self.config.period)
        publish_truth = self.truth and sample.index % self.truth_every == 0
        truth = self.truth_of(sample) if publish_truth or self.log is not None else None
        odom = self.read_odometry(sample)
        if self.log is not None:  # its wall time is set when its last message went out
            self.log.append(seconds_from_ns(ns), sample, truth, time.time(), odom)
        if odom is not None:
            self.odom_outlet.emit(self.odometry_msg(odom, ns))
        if self.batcher is not None:
            if self.batcher.add(ns, sample.index, [(r.current, r.angular_velocity, r.angle)
                                                   for r in sample.rotors]) or \
                    sample.index + 1 >= self.total:
                self.flush_batch()
        else:
            for name, r in zip(self.names, sample.rotors, strict=True):
                msg = MotorState(sequence=sample.index, current=r.current,
                                 angular_velocity=r.angular_velocity, angle=r.angle)
                set_stamp(msg.header, ns)
                msg.header.frame_id = name
                self.motor_outlets[name].emit(msg)
            if self.log is not None:  # every rotor's sample is out (none delivered yet)
                self.log.set_wall_time(1, time.time())
        if publish_truth:
            for name, pub, r in zip(self.names, self.truth_pubs, sample.rotors, strict=True):
                n = r.true_angular_velocity / (2 * math.pi)
                p = self.config.rotors[self.names.index(name)].propeller
                coef = r.true_torque / (p.air_density * n * n * p.diameter ** 5) if n else 0.0
                msg = RotorAirflow(sequence=sample.index, status=RotorAirflow.STATUS_OK,
                                   counter_torque=r.true_torque,
                                   angular_velocity=r.true_angular_velocity,
                                   inflow_velocity=r.true_inflow,
                                   advance_ratio=r.true_advance_ratio,
                                   thrust=r.true_thrust, thrust_available=True,
                                   thrust_coefficient=r.true_thrust / (
                                       p.air_density * n * n * p.diameter ** 4) if n else 0.0,
                                   torque_coefficient=coef)
                set_stamp(msg.header, ns)
                msg.header.frame_id = name
                pub.publish(msg)
            wind = WindEstimate(status=WindEstimate.STATUS_OK, speed=truth.speed,
                                angle=truth.angle, azimuth=truth.azimuth,
                                elevation=truth.elevation)
            wind.velocity.x, wind.velocity.y, wind.velocity.z = truth.velocity
            set_stamp(wind.header, ns)
            wind.header.frame_id = self.node_settings["body_frame"]
            self.wind_pub.publish(wind)
            self.truth_topics.publish(sample, ns)
        if sample.index % self.clock_every == 0:
            clock = Clock()
            clock.clock.sec, clock.clock.nanosec = divmod(ns, 1_000_000_000)
            self.clock_pub.publish(clock)

    def flush_batch(self) -> None:
        """Publish the pending samples, one MotorStateBatch per rotor."""
        rows = len(self.batcher)
        for name, msg in self.batcher.flush().items():
            self.motor_outlets[name].emit(msg)
        if self.log is not None:  # every rotor's batch is out
            self.log.set_wall_time(rows, time.time())

    def read_odometry(self, sample: Sample) -> OdometryReading | None:
        if not self.moving:
            return None
        return self.odometry.reading(sample.index, sample.time, sample.vehicle)

    def odometry_msg(self, o: OdometryReading, ns: int) -> Odometry:
        msg = Odometry()
        set_stamp(msg.header, ns)
        msg.header.frame_id = self.settings["odometry.frame_id"]
        msg.child_frame_id = self.node_settings["body_frame"]
        pose = msg.pose.pose
        pose.position.x, pose.position.y, pose.position.z = o.position
        q = pose.orientation
        q.x, q.y, q.z, q.w = o.orientation
        lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
        lin.x, lin.y, lin.z = o.velocity
        ang.x, ang.y, ang.z = o.angular_velocity
        pose_cov, twist_cov = [0.0] * 36, [0.0] * 36
        for i in range(3):
            pose_cov[7 * i] = o.position_variance
            pose_cov[7 * (i + 3)] = o.attitude_variance
            twist_cov[7 * i] = o.velocity_variance
        msg.pose.covariance, msg.twist.covariance = pose_cov, twist_cov
        return msg

    def on_finished(self) -> None:
        """After the last sample: wait until the subscribers have everything."""
        pubs = list(self.motor_pubs) + (list(self.truth_pubs) + [self.wind_pub]
                                        + self.truth_topics.publishers if self.truth else []) + \
            ([self.odom_pub] if self.moving else [])
        if self.log is not None:
            self.log.write(self.settings["log_file"])
        for pub in pubs:
            if not pub.wait_for_all_acked(Duration(seconds=10.0)):
                self.get_logger().warning(f"{pub.topic_name}: not acknowledged within 10 s")
        self.get_logger().info(f"scenario done: {self.published} samples published")


def main(argv: list[str] | None = None) -> int:
    return run(PropellerSimNode, argv)


if __name__ == "__main__":
    sys.exit(main())
