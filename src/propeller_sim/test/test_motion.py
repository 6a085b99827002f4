"""The vehicle motion mode: kinematics, the airflow relative to the body, the odometry
and the log that carries it (wind_replay's odom_ columns)."""

import math

import numpy as np
import pytest

from propeller_sim.motion import VehicleMotion
from propeller_sim.odometry import OdometryNoise, OdometrySchedule, OdometrySensor
from propeller_sim.params import odometry_schedule, sim_config
from propeller_sim.sample_log import simulate_log
from propeller_sim.simulator import Simulator
from propeller_sim.truth import TruthDefinitions
from wind_vector_estimator.core.frames import rotation
from wind_vector_estimator.core.validation import ConfigError
from wind_vector_estimator.io.odometry_log import odometry_samples
from wind_vector_estimator.io.tables import read_table

YAW_RATE = math.radians(20.0)


def moving(paper_rig, **extra):
    """10 m/s over the ground towards world +x, the vehicle at 3 m/s along +x, yawing."""
    values = {**paper_rig, "duration": 2.0, "wind.speed.times": [0.0],
              "wind.speed.values": [10.0], "wind.angle.times": [0.0],
              "wind.angle.values": [math.pi], "vehicle.motion": True,
              "vehicle.velocity": [3.0, 0.0, 0.0],
              "vehicle.angular_velocity": [0.0, 0.0, YAW_RATE], **extra}
    return sim_config(values)


def test_the_rotors_see_the_air_relative_to_the_turning_body(paper_rig):
    cfg, _ = moving(paper_rig)
    sim = Simulator(cfg)
    for s in sim.run(1500)[::250]:
        yaw = YAW_RATE * s.time
        # relative air 7 m/s along world +x; in the body frame it turns by -yaw
        expected = 7.0 * np.array([math.cos(yaw), -math.sin(yaw), 0.0])
        np.testing.assert_allclose(s.wind_velocity, expected, atol=1e-9)
        assert s.wind_speed == pytest.approx(7.0, abs=1e-9)
        np.testing.assert_allclose(s.vehicle.wind_world, [10.0, 0.0, 0.0], atol=1e-12)
        R = rotation.matrix(s.vehicle.orientation)
        np.testing.assert_allclose(R @ s.vehicle.velocity, [3.0, 0.0, 0.0], atol=1e-12)
        np.testing.assert_allclose(s.vehicle.position, [3.0 * s.time, 0.0, 0.0], atol=1e-9)
        # the sign convention: w = R v_air + R v_body
        np.testing.assert_allclose(R @ np.array(s.wind_velocity) + R @ s.vehicle.velocity,
                                   s.vehicle.wind_world, atol=1e-9)


def test_a_body_frame_velocity_turns_the_path(paper_rig):
    cfg, _ = moving(paper_rig, **{"vehicle.velocity_frame": "body",
                                  "vehicle.angular_velocity": [0.0, 0.0, math.pi / 2]})
    samples = Simulator(cfg).run(1001)
    s = samples[1000]   # a quarter turn at 3 m/s: the arc of radius 6 / pi
    r = 6.0 / math.pi
    np.testing.assert_allclose(s.vehicle.position, [r, r, 0.0], atol=1e-5)
    np.testing.assert_allclose(s.vehicle.velocity, [3.0, 0.0, 0.0], atol=1e-12)


def test_at_rest_the_world_is_the_body_frame(paper_rig):
    cfg, _ = sim_config({**paper_rig, "duration": 0.01})
    assert cfg.motion is None
    assert Simulator(cfg).step().vehicle is None


def test_odometry_noise_and_reported_covariance(paper_rig):
    cfg, s = moving(paper_rig, **{"odometry.velocity_noise_std": 0.05,
                                  "odometry.attitude_noise_std": 0.01})
    sensor = OdometrySensor(OdometryNoise(0.0, 0.05, 0.01, seed=3))
    state = Simulator(cfg).step().vehicle
    readings = [sensor.read(state) for _ in range(4000)]
    dv = np.array([r.velocity for r in readings]) - state.velocity
    assert np.std(dv, axis=0) == pytest.approx([0.05] * 3, rel=0.05)
    assert abs(np.mean(dv)) < 0.003
    # attitude error: a small rotation about the world axes of the given std
    R0 = rotation.matrix(state.orientation)
    angles = []
    for r in readings[:500]:
        E = rotation.matrix(r.orientation) @ R0.T
        angles.append([E[2, 1], E[0, 2], E[1, 0]])
    assert np.std(angles, axis=0) == pytest.approx([0.01] * 3, rel=0.1)
    assert readings[0].velocity_variance == pytest.approx(0.05 ** 2)
    assert readings[0].attitude_variance == pytest.approx(0.01 ** 2)


def test_odometry_rate_and_end(paper_rig):
    cfg, s = moving(paper_rig, **{"odometry.rate": 50.0, "odometry.end_time": 0.5})
    schedule = odometry_schedule(s, cfg.period)
    assert schedule.every == 20
    sim = Simulator(cfg)
    times = [x.time for x in sim.run(1000)
             if schedule.reading(x.index, x.time, x.vehicle) is not None]
    assert times == pytest.approx([0.02 * k for k in range(26)])   # until 0.5 s


def test_the_log_carries_the_odometry_and_the_world_wind(paper_rig, tmp_path):
    cfg, s = moving(paper_rig)
    sim = Simulator(cfg)
    truth = TruthDefinitions({r.name: r.axis for r in cfg.rotors})
    log = simulate_log(sim, truth, 100, odometry=odometry_schedule(s, cfg.period))
    log.write(tmp_path / "log.csv")
    table = read_table(tmp_path / "log.csv")
    np.testing.assert_allclose(table["true_wind_world_x"], 10.0, atol=1e-12)
    has = np.isfinite(table["odom_orientation_w"])
    assert np.flatnonzero(has).tolist() == [0, 10, 20, 30, 40, 50, 60, 70, 80, 90]
    samples, bad = odometry_samples(table, "odom_")
    assert bad == 0 and [o.stamp for o in samples] == [k * 10_000_000 for k in range(10)]
    assert samples[0].velocity_covariance[0, 0] == pytest.approx(0.02 ** 2)
    assert samples[0].orientation_covariance[2, 2] == pytest.approx(0.002 ** 2)


@pytest.mark.parametrize("bad,match", [
    ({"vehicle.velocity_frame": "earth"}, "velocity_frame"),
    ({"vehicle.velocity": [1.0, 2.0]}, "vehicle.velocity"),
    ({"vehicle.angular_velocity": [0.0, 0.0, 99.0]}, "angular_velocity"),
    ({"odometry.velocity_noise_std": -1.0}, "velocity_noise_std")])
def test_bad_motion_parameters_are_refused(paper_rig, bad, match):
    with pytest.raises(ConfigError, match=match):
        cfg, s = moving(paper_rig, **bad)
        odometry_schedule(s, cfg.period)


def test_motion_is_a_frozen_validated_config():
    with pytest.raises(ConfigError):
        VehicleMotion(velocity=(math.nan, 0.0, 0.0))
    m = VehicleMotion(angular_velocity=(0.0, 0.0, 1.0), initial_attitude=(0.0, 0.0, 0.5))
    R = rotation.matrix(m.orientation(0.25))
    assert math.atan2(R[1, 0], R[0, 0]) == pytest.approx(0.75)
    assert isinstance(OdometrySchedule(OdometrySensor(OdometryNoise()), 0).every, int)
