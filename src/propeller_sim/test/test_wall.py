"""The wall-contact mode: the hover-model allocation (eq. S2), the parameters that enable
it, and the simulator node's truth topics (propeller_sim.truth_topics) in that mode.

The vehicle is a tilted-rotor hexarotor (fully actuated; the geometry of the repository's
hexarotor vehicle file, written out here: package tests read no files outside their
package), with the paper's rotor 1 motors and the APC 9x7.5E table."""

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from geometry_msgs.msg import TwistWithCovarianceStamped, WrenchStamped

from propeller_sim.params import hover_allocation, sim_config
from propeller_sim.wall import GRAVITY, Wall, contact_force
from wind_msgs.msg import MotorState, RotorAirflow
from wind_vector_estimator.core.validation import ConfigError
from wind_vector_estimator.core.vehicle.wrench import PropulsionWrench, RotorGeometry

MASS = 0.45
DRAG = [0.02, 0.02, 0.04]
NAMES = [f"rotor{i}" for i in range(1, 7)]
SPINS = [-1, 1, -1, 1, -1, 1]


def hexarotor_geometry():
    """Hubs on a 0.30 m circle at 0, 60, ..., 300 deg; axes tilted +-30 deg about the
    arm, then canted 20 deg outwards (rotor1's axis (0.296, 0.5, 0.814))."""
    positions, axes = [], []
    for i in range(6):
        psi = math.radians(60.0 * i)
        arm = np.array([math.cos(psi), math.sin(psi), 0.0])
        tangent = np.array([-math.sin(psi), math.cos(psi), 0.0])
        tilt = math.radians(30.0) * (1 if i % 2 == 0 else -1)
        cant = math.radians(20.0)
        a = math.sin(tilt) * tangent + math.cos(tilt) * (
            math.cos(cant) * np.array([0.0, 0.0, 1.0]) + math.sin(cant) * arm)
        positions.append([float(x) for x in 0.3 * arm])
        axes.append([float(x) for x in a / np.linalg.norm(a)])
    return positions, axes


def hexarotor_values(**sim) -> dict:
    """Flat parameter values of the hexarotor (rig, rotors, simulator's ``sim``)."""
    positions, axes = hexarotor_geometry()
    values = {"rotor_names": NAMES, "mass": MASS, "plant.drag_areas": DRAG, **sim}
    for name, r, a, s in zip(NAMES, positions, axes, SPINS, strict=True):
        values.update({f"{name}.position": r, f"{name}.axis": a, f"{name}.spin": s,
                       f"{name}.inertia": 7.2e-5, f"{name}.viscous_friction": 6.0e-6,
                       f"{name}.coulomb_friction": 1.5e-3, f"{name}.torque_constant": 30.2e-3,
                       f"{name}.diameter": 0.2})
    return values


def nested(values: dict) -> dict:
    """Flat values as a ROS 2 params file (node key ``/**/propeller_sim``)."""
    out: dict = {}
    for key, value in values.items():
        node = out
        *parents, leaf = key.split(".")
        for p in parents:
            node = node.setdefault(p, {})
        node[leaf] = value
    return {"/**/propeller_sim": {"ros__parameters": out}}


WALL = {"wall.enabled": True, "wall.push": 2.0, "wall.direction": [0.0, 1.0, 0.0],
        "wind.speed.times": [0.0], "wind.speed.values": [5.0],
        "wind.angle.times": [0.0], "wind.angle.values": [-math.pi / 2],
        "wind.elevation.times": [0.0], "wind.elevation.values": [math.pi / 4]}


def test_the_geometry_is_the_hexarotors():
    _, axes = hexarotor_geometry()
    np.testing.assert_allclose(axes[0], [0.296198132726, 0.5, 0.813797681349], atol=1e-12)
    np.testing.assert_allclose(axes[1], [0.581111768255, 0.006515107494, 0.813797681349],
                               atol=1e-12)


def test_the_allocation_gives_the_push_with_no_torque_in_the_hover_model():
    controller = hover_allocation(hexarotor_values())
    wall = Wall(2.0, (0.0, 2.0, 0.0))                 # normalised: d = +y
    rpm = controller.allocation(wall)
    rpm_ref = controller.hover_rpm()
    k, kq = controller.constants(rpm_ref)
    u = (rpm / 60.0) ** 2
    w = controller.G @ np.concatenate([k * u, kq * u])
    np.testing.assert_allclose(w[:3], 2.0 * np.array([0.0, 1.0, 0.0]) - MASS * GRAVITY,
                               atol=1e-9)
    np.testing.assert_allclose(w[3:], 0.0, atol=1e-9)
    # the hover speed carries the weight with every rotor at it
    k0, _ = controller.constants(rpm_ref)
    lift = controller.G[2, :6] @ (k0 * (rpm_ref / 60.0) ** 2)
    assert lift == pytest.approx(MASS * 9.81, rel=1e-6)
    # pushing sideways needs an uneven allocation (rotors 1 and 4 fast)
    assert rpm[0] == pytest.approx(rpm[3]) and rpm[0] > 2.5 * rpm[1]
    np.testing.assert_array_equal(wall.believed_contact, [0.0, -2.0, 0.0])


def test_the_contact_force_is_the_equilibrium_of_the_forces():
    C = contact_force([0.1, 2.0, 4.0], [0.3, -0.1, -0.2], MASS)
    np.testing.assert_allclose(C + [0.1, 2.0, 4.0] + np.array([0.3, -0.1, -0.2])
                               + MASS * GRAVITY, 0.0, atol=1e-12)


def test_the_wall_mode_sets_every_rotors_speed_to_the_allocation():
    config, s = sim_config(hexarotor_values(**WALL, **{"rotor2.speed_command.times": [0.0],
                                                       "rotor2.speed_command.values": [900.0]}))
    rpm = hover_allocation(hexarotor_values()).allocation(Wall(2.0, (0.0, 1.0, 0.0)))
    np.testing.assert_array_equal(s["wall.rpm"], rpm)
    for schedule, r in zip(config.scenario.speed_command, rpm, strict=True):
        assert schedule(0.0) == r and schedule(10.0) == r   # its own command ignored


@pytest.mark.parametrize("change, match", [
    ({"mass": 0.0}, "mass"),
    ({"plant.drag_areas": []}, "plant.drag_areas"),
    ({"vehicle.motion": True}, "vehicle.motion"),
    ({"wall.push": 3.0}, "n\\^2 <= 0 for rotors \\[2, 3, 5, 6\\]"),
    ({"wall.push": -1.0}, "wall.push"),
    ({"wall.direction": [0.0, 0.0, 0.0]}, "wall.direction"),
    ({"rotor_names": ["rotor1", "rotor2"]}, "not fully actuated"),
])
def test_a_wall_mode_the_vehicle_cannot_do_fails_at_start_up_naming_why(change, match):
    with pytest.raises(ConfigError, match=match):
        sim_config(hexarotor_values(**{**WALL, **change}))


def test_the_node_publishes_the_truth_of_the_vehicle_outputs(graph, probe, tmp_path):
    duration = 0.2
    path = Path(tmp_path) / "wall.yaml"
    path.write_text(yaml.safe_dump(nested(hexarotor_values(
        **WALL, duration=duration, rate_factor=0.5, wait_for_subscribers=1))))
    topics = {"contact_force_truth": WrenchStamped, "propulsion_wrench_truth": WrenchStamped,
              "wind/force_truth": WrenchStamped, "wind/world_truth": TwistWithCovarianceStamped,
              **{f"{n}/airflow_truth": RotorAirflow for n in NAMES}}
    for topic, kind in topics.items():
        probe.subscribe(topic, kind)
    for n in NAMES:
        probe.subscribe(f"{n}/motor_state", MotorState)
    sim = graph.start("propeller_sim", "propeller_sim_node", ros_args=("--params-file", str(path)))
    assert sim.wait(timeout=60) == 0, sim.stderr()
    sim.assert_clean_exit()
    stamps = [k * 10_000_000 for k in range(20)]      # every truth_period (10 ms)
    got = {t: probe.wait_for(t, 20, timeout=10) for t in topics}

    def stamp(m):
        return m.header.stamp.sec * 10**9 + m.header.stamp.nanosec

    def vec(v):
        return np.array([v.x, v.y, v.z])

    for topic, msgs in got.items():
        assert [stamp(m) for m in msgs] == stamps, topic
    positions, axes = hexarotor_geometry()
    wrench = PropulsionWrench(RotorGeometry(positions, axes, SPINS, tuple(NAMES)))
    for k in range(20):
        rotors = [got[f"{n}/airflow_truth"][k] for n in NAMES]
        thrust = [m.thrust for m in rotors]
        torque = [m.counter_torque for m in rotors]
        assert all(m.thrust_available and m.thrust > 0.0 for m in rotors)
        n = rotors[0].angular_velocity / (2 * math.pi)
        assert rotors[0].thrust_coefficient == pytest.approx(
            rotors[0].thrust / (1.2 * n * n * 0.2 ** 4), rel=1e-12)
        w, _ = wrench.compute_one(thrust, np.zeros(6), torque, np.zeros(6))
        prop = got["propulsion_wrench_truth"][k].wrench
        np.testing.assert_allclose(np.concatenate([vec(prop.force), vec(prop.torque)]), w,
                                   atol=1e-12)
        # the wind over the ground of the held vehicle: 5 m/s from the right and above
        air = vec(got["wind/world_truth"][k].twist.twist.linear)
        np.testing.assert_allclose(air, 5.0 * np.array([0.0, math.cos(math.pi / 4),
                                                        -math.sin(math.pi / 4)]), atol=1e-12)
        drag = vec(got["wind/force_truth"][k].wrench.force)
        np.testing.assert_allclose(drag, 0.5 * 1.2 * np.array(DRAG) * 5.0 * air, atol=1e-12)
        contact = got["contact_force_truth"][k].wrench
        np.testing.assert_allclose(vec(contact.force),
                                   -(w[:3] + drag + MASS * GRAVITY), atol=1e-12)
        np.testing.assert_allclose(vec(contact.torque), -w[3:], atol=1e-12)
        assert got["contact_force_truth"][k].header.frame_id == "base_link"
    # the wall pushes back (on the left: -y) harder than the hover model believes (-2 N)
    assert vec(got["contact_force_truth"][-1].wrench.force)[1] < -2.2


class _Publisher:
    def __init__(self, topic):
        self.topic_name, self.messages = topic, []

    def publish(self, msg):
        self.messages.append(msg)


class _Node:
    """What TruthTopics needs of a node: publishers (kept, by topic)."""

    def __init__(self):
        self.pubs = {}

    def create_publisher(self, kind, topic, qos):
        self.pubs[topic] = _Publisher(topic)
        return self.pubs[topic]


def test_in_the_motion_mode_the_wind_over_the_ground_is_in_the_odometry_frame():
    from propeller_sim.simulator import Simulator
    from propeller_sim.truth_topics import TruthTopics

    values = hexarotor_values(**{
        "duration": 0.05, "wind.speed.times": [0.0], "wind.speed.values": [10.0],
        "wind.angle.times": [0.0], "wind.angle.values": [math.pi],    # from world -x
        "wind.elevation.times": [0.0], "wind.elevation.values": [0.0],
        "vehicle.motion": True, "vehicle.velocity": [3.0, 0.0, 0.0],
        "vehicle.angular_velocity": [0.0, 0.0, 0.35]})
    config, settings = sim_config(values)
    node = _Node()
    topics = TruthTopics(node, {"body_frame": "base_link", **values}, config, settings, None)
    assert "contact_force_truth" not in node.pubs             # not the wall mode
    sim = Simulator(config)
    for k in range(50):
        sample = sim.step()
        topics.publish(sample, k * 1_000_000)
    world = node.pubs["wind/world_truth"].messages
    assert len(world) == 50 and all(m.header.frame_id == "odom" for m in world)
    lin = world[-1].twist.twist.linear
    np.testing.assert_allclose([lin.x, lin.y, lin.z], [10.0, 0.0, 0.0], atol=1e-12)
    # the drag is that of the air relative to the turning, moving body (7 m/s)
    drag = node.pubs["wind/force_truth"].messages[-1].wrench.force
    air = np.asarray(sample.wind_velocity)
    assert np.linalg.norm(air) == pytest.approx(7.0, rel=1e-9)
    np.testing.assert_allclose([drag.x, drag.y, drag.z],
                               0.5 * 1.2 * np.array(DRAG) * 7.0 * air, rtol=1e-12)
