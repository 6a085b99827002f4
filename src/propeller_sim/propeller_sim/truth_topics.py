"""The simulator's truth for a force controller: the truth of the fusion's vehicle outputs.

Published by the simulator node with its other truth topics (``publish_truth``, at the
sample stamps that are multiples of ``truth_period``, 10 ms by default), frame_id the
body frame unless said otherwise:

* ``wind/world_truth`` (geometry_msgs/TwistWithCovarianceStamped, as ``wind/world``):
  the wind over the ground [m/s] (where the air goes; linear part, angular 0, covariance
  0). In the vehicle motion mode in the odometry's frame (``odometry.frame_id``); at rest
  and in the wall mode the vehicle is still and level, the world is the body frame and
  this is the air velocity relative to the body (``wind_truth``'s velocity);
* ``propulsion_wrench_truth`` (geometry_msgs/WrenchStamped), with every rotor's
  ``position`` and ``spin`` given: the plant's rotors' force [N] and torque [N m] on the
  body about its origin, the fusion's ``propulsion_wrench`` definition (eqs. W1-W2 of
  :mod:`wind_vector_estimator.core.vehicle.wrench`: F = sum F_i a_i, tau = sum (r_i x
  a_i) F_i - s_i Q_i a_i) of the true thrusts F_i and counter-torques Q_i;
* ``wind/force_truth`` (geometry_msgs/WrenchStamped, torque 0), with ``plant.drag_areas``
  given: the air's drag force on the body [N], eq. D1 of
  :mod:`wind_vector_estimator.core.vehicle.drag` at the true air velocity;
* ``contact_force_truth`` (geometry_msgs/WrenchStamped), in the wall mode: the force of
  the wall on the vehicle C = -(F_prop + D + m g) [N] (eq. S1, :mod:`propeller_sim.wall`)
  and the torque that holds the vehicle still, -tau_prop [N m] (the weight and the drag
  act at the body origin).

Each rotor's true thrust is in ``<rotor>/airflow_truth`` (RotorAirflow.thrust, with its
thrust_coefficient), published by the node itself.
"""

from __future__ import annotations

import numpy as np
from geometry_msgs.msg import TwistWithCovarianceStamped, WrenchStamped

from propeller_sim.simulator import Sample, SimConfig
from propeller_sim.wall import contact_force
from wind_vector_estimator.config.build import rig_values, rotor_geometry
from wind_vector_estimator.core.vehicle.drag import DragModel
from wind_vector_estimator.core.vehicle.wrench import PropulsionWrench
from wind_vector_estimator.ros.conversions import set_stamp

_NO_COVARIANCE = np.zeros((1, 9))


def wrench_stamped(force, torque, ns: int, frame_id: str) -> WrenchStamped:
    msg = WrenchStamped()
    set_stamp(msg.header, ns)
    msg.header.frame_id = frame_id
    f, t = msg.wrench.force, msg.wrench.torque
    f.x, f.y, f.z = (float(x) for x in force)
    t.x, t.y, t.z = (float(x) for x in torque)
    return msg


class TruthTopics:
    """The topics of the module docstring for the simulator node ``node``.

    ``values``: the node's parameter values; ``settings``: the simulator's (from
    :func:`propeller_sim.params.sim_config`).
    """

    def __init__(self, node, values, config: SimConfig, settings, qos):
        self.frame = values["body_frame"]
        self.world_frame = settings["odometry.frame_id"] if config.motion is not None \
            else self.frame
        geometry = rotor_geometry(values, [r.name for r in config.rotors])
        self.wrench = PropulsionWrench(geometry) if geometry is not None else None
        self.drag = DragModel(settings["drag"]) if settings["drag"] is not None else None
        self.mass = rig_values(values)["mass"]
        self.wall = bool(settings["wall.enabled"])
        self.zeros = np.zeros(len(config.rotors))
        self.world_pub = node.create_publisher(TwistWithCovarianceStamped, "wind/world_truth",
                                               qos)
        self.wrench_pub = node.create_publisher(WrenchStamped, "propulsion_wrench_truth", qos) \
            if self.wrench is not None else None
        self.force_pub = node.create_publisher(WrenchStamped, "wind/force_truth", qos) \
            if self.drag is not None else None
        self.contact_pub = node.create_publisher(WrenchStamped, "contact_force_truth", qos) \
            if self.wall else None
        self.publishers = [p for p in (self.world_pub, self.wrench_pub, self.force_pub,
                                       self.contact_pub) if p is not None]
        self.published = 0

    def loads(self, sample: Sample) -> tuple[np.ndarray | None, np.ndarray | None]:
        """(propulsion wrench (6,) or None, drag force (3,) or None) of a sample."""
        w = d = None
        if self.wrench is not None:
            w, _ = self.wrench.compute_one([r.true_thrust for r in sample.rotors], self.zeros,
                                           [r.true_torque for r in sample.rotors], self.zeros)
        if self.drag is not None:
            d, _ = self.drag.force(np.asarray(sample.wind_velocity)[None], _NO_COVARIANCE)
            d = d[0]
        return w, d

    def publish(self, sample: Sample, ns: int) -> None:
        """The truth topics of ``sample`` (stamp ``ns``)."""
        world = TwistWithCovarianceStamped()
        set_stamp(world.header, ns)
        world.header.frame_id = self.world_frame
        wind = sample.vehicle.wind_world if sample.vehicle is not None else sample.wind_velocity
        lin = world.twist.twist.linear
        lin.x, lin.y, lin.z = (float(x) for x in wind)
        self.world_pub.publish(world)
        w, d = self.loads(sample)
        if w is not None:
            self.wrench_pub.publish(wrench_stamped(w[:3], w[3:], ns, self.frame))
        if d is not None:
            self.force_pub.publish(wrench_stamped(d, (0.0, 0.0, 0.0), ns, self.frame))
        if self.wall:
            self.contact_pub.publish(wrench_stamped(contact_force(w[:3], d, self.mass),
                                                    -w[3:], ns, self.frame))
        self.published += 1
