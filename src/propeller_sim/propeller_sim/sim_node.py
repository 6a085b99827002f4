"""propeller_sim_node: the test stand as a ROS 2 node.

Publishes, at the sample period (paced by ``rate_factor``; samples are never
dropped or reordered, a late timer publishes the backlog):

* ``<rotor>/motor_state`` (wind_msgs/MotorState): current, encoder speed and angle;
* ``<rotor>/airflow_truth`` (wind_msgs/RotorAirflow): true counter-torque, V_p, J, C_Q;
* ``wind_truth`` (wind_msgs/WindEstimate): true airflow speed, angle (defined as the
  estimate's, see ``truth_angle_rotors``), velocity in the body frame; zero covariance;
  (both every ``truth_period`` of simulated time, 10 ms by default: each message
  costs CPU in every process, and the full-rate truth is in ``log_file``)
* ``/clock`` (rosgraph_msgs/Clock) every ``clock_period`` of simulated time.

With ``log_file`` set it writes, at the end, every published sample with its truth
(``time, current_i, omega_i, angle_i, true_counter_torque_i, true_inflow_velocity_i,
true_thrust_i, true_wind_speed, true_airflow_angle, publish_wall_time``), the input
format of wind_replay (which ignores the other columns). The true airflow angle is
measured as the estimate's (WindEstimate.angle): in the plane of the two rotors
``truth_angle_rotors``.

Stamps are the simulated sample times (k T from 0). With ``wait_for_subscribers``
> 0 it waits (up to ``wait_timeout`` s) until every motor_state topic has that many
subscribers before the first sample. After the last sample of the scenario it waits
until subscribers acknowledged everything (reliable QoS), then exits with code 0.
"""

from __future__ import annotations

import csv
import math
import sys
import time
from array import array
from pathlib import Path

from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from propeller_sim.params import sim_config, sim_parameters
from propeller_sim.simulator import Sample, Simulator
from wind_msgs.msg import MotorState, RotorAirflow, WindEstimate
from wind_vector_estimator.config.schema import RIG
from wind_vector_estimator.core.fusion.paper_rls import TwoRotorGeometry
from wind_vector_estimator.core.timebase import seconds_from_ns
from wind_vector_estimator.core.validation import ConfigError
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
        self.names = [r.name for r in self.config.rotors]
        self.truth_plane = self._truth_plane(self.settings["truth_angle_rotors"])
        self.total = self.config.samples
        self.period_ns = int(round(self.config.period * 1e9))
        self.clock_every = max(1, int(round(self.settings["clock_period"] / self.config.period)))
        self.truth_every = max(1, int(round(self.settings["truth_period"] / self.config.period)))
        self.log = SampleLog(len(self.names)) if self.settings["log_file"] else None
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=self.settings["qos_depth"],
                         reliability=ReliabilityPolicy.RELIABLE)
        self.motor_pubs = [self.create_publisher(MotorState, f"{n}/motor_state", qos)
                           for n in self.names]
        # In composed mode the stack connects these to the observers (see wiring.Outlet).
        self.motor_outlets = {n: Outlet(p) for n, p in zip(self.names, self.motor_pubs,
                                                           strict=True)}
        self.truth = self.settings["publish_truth"]
        if self.truth:
            self.truth_pubs = [self.create_publisher(RotorAirflow, f"{n}/airflow_truth", qos)
                               for n in self.names]
            self.wind_pub = self.create_publisher(WindEstimate, "wind_truth", qos)
        self.clock_pub = self.create_publisher(Clock, "/clock", 10)
        self.published = 0
        self.start_wall: float | None = None
        self.wait_started = time.monotonic()
        self.finished = False
        rate = self.settings["rate_factor"]
        self.pacer = Pacer(rate, period=self.config.period,
                           max_burst=self.node_settings["max_burst"])
        self.timer = self.create_timer(min(self.config.period / rate, 0.001), self.tick)
        self.get_logger().info(
            f"{len(self.names)} rotors, {self.total} samples of {self.config.period * 1e3:g} ms "
            f"({self.settings['duration']:g} s) at {rate:g}x real time")

    def _truth_plane(self, rotors: list[str]) -> TwoRotorGeometry | None:
        """The plane the truth's angle is measured in (that of the estimate)."""
        rotors = rotors or self.names[:2]
        if len(rotors) != 2 or any(r not in self.names for r in rotors):
            raise ConfigError(f"parameter 'truth_angle_rotors' = {rotors}: give two names of "
                              f"rotor_names {self.names}")
        axes = {r.name: r.axis for r in self.config.rotors}
        try:
            return TwoRotorGeometry(axes[rotors[0]], axes[rotors[1]], tuple(rotors))
        except ConfigError:
            return None  # parallel axes: no plane, the truth's angle is the body azimuth

    def true_angle(self, sample: Sample) -> float:
        """The true airflow angle in the estimate's definition [rad]."""
        if self.truth_plane is None:
            return sample.wind_azimuth
        return self.truth_plane.angle_of(sample.wind_velocity)

    def _ready(self) -> bool:
        need = self.node_settings["wait_for_subscribers"]
        if need == 0 or all(p.get_subscription_count() >= need for p in self.motor_pubs):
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
        for _ in range(due):
            self.publish(self.sim.step())
            self.published += 1
        if self.published >= self.total:
            self.timer.cancel()
            self.finished = True

    def publish(self, sample: Sample) -> None:
        ns = sample.index * self.period_ns
        if self.log is not None:  # the wall time the sample goes out (before any delivery)
            self.log.append(seconds_from_ns(ns), sample, self.true_angle(sample), time.time())
        for name, r in zip(self.names, sample.rotors, strict=True):
            msg = MotorState(sequence=sample.index, current=r.current,
                             angular_velocity=r.angular_velocity, angle=r.angle)
            set_stamp(msg.header, ns)
            msg.header.frame_id = name
            self.motor_outlets[name].emit(msg)
        if self.truth and sample.index % self.truth_every == 0:
            for name, pub, r in zip(self.names, self.truth_pubs, sample.rotors, strict=True):
                n = r.true_angular_velocity / (2 * math.pi)
                p = self.config.rotors[self.names.index(name)].propeller
                coef = r.true_torque / (p.air_density * n * n * p.diameter ** 5) if n else 0.0
                msg = RotorAirflow(sequence=sample.index, status=RotorAirflow.STATUS_OK,
                                   counter_torque=r.true_torque,
                                   angular_velocity=r.true_angular_velocity,
                                   inflow_velocity=r.true_inflow,
                                   advance_ratio=r.true_advance_ratio,
                                   torque_coefficient=coef)
                set_stamp(msg.header, ns)
                msg.header.frame_id = name
                pub.publish(msg)
            wind = WindEstimate(status=WindEstimate.STATUS_OK, speed=sample.wind_speed,
                                angle=self.true_angle(sample))
            wind.velocity.x, wind.velocity.y, wind.velocity.z = sample.wind_velocity
            set_stamp(wind.header, ns)
            wind.header.frame_id = self.node_settings["body_frame"]
            self.wind_pub.publish(wind)
        if sample.index % self.clock_every == 0:
            clock = Clock()
            clock.clock.sec, clock.clock.nanosec = divmod(ns, 1_000_000_000)
            self.clock_pub.publish(clock)

    def on_finished(self) -> None:
        """After the last sample: wait until the subscribers have everything."""
        pubs = list(self.motor_pubs) + (list(self.truth_pubs) + [self.wind_pub]
                                        if self.truth else [])
        if self.log is not None:
            self.log.write(self.settings["log_file"])
        for pub in pubs:
            if not pub.wait_for_all_acked(Duration(seconds=10.0)):
                self.get_logger().warning(f"{pub.topic_name}: not acknowledged within 10 s")
        self.get_logger().info(f"scenario done: {self.published} samples published")


class SampleLog:
    """Every published sample, its truth and its publication wall time, in untracked
    ``array.array`` columns (a long run must not slow down garbage collections)."""

    def __init__(self, rotors: int):
        names = ["time"] + [f"{c}_{i}" for i in range(1, rotors + 1)
                            for c in ("current", "omega", "angle")]
        names += [f"{c}_{i}" for i in range(1, rotors + 1)
                  for c in ("true_counter_torque", "true_inflow_velocity", "true_thrust")]
        names += ["true_wind_speed", "true_airflow_angle", "publish_wall_time"]
        self.names = names
        self.columns = [array("d") for _ in names]

    def append(self, t: float, sample: Sample, true_angle: float, wall: float) -> None:
        values = [t]
        values += [x for r in sample.rotors for x in (r.current, r.angular_velocity, r.angle)]
        values += [x for r in sample.rotors for x in (r.true_torque, r.true_inflow,
                                                       r.true_thrust)]
        values += [sample.wind_speed, true_angle, wall]
        for column, value in zip(self.columns, values, strict=True):
            column.append(value)

    def write(self, path: str) -> None:
        """As CSV (wind_replay's input columns first), complete or not at all."""
        target = Path(path)
        target.parent.mkdir(parents=True, exist_ok=True)
        partial = target.with_name(target.name + ".partial")
        with open(partial, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(self.names)
            for row in zip(*self.columns, strict=True):
                w.writerow([repr(x) for x in row])
        partial.replace(target)


def main(argv: list[str] | None = None) -> int:
    return run(PropellerSimNode, argv)


if __name__ == "__main__":
    sys.exit(main())
