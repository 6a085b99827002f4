"""Parameters of the simulator node (key ``/**/propeller_sim`` in a params file).

The rig (``sample_period``, ``air_density``, ``rotor_names``, each rotor's axis,
motor, propeller table, encoder and current noise) comes from the same
``wind_vector_estimator.config.schema`` RIG / ROTOR parameters the estimator reads, so
the two cannot disagree by accident. What only the simulator has is below; the
plant's true angular sensitivity (``plant.sensitivity_gain/phase``) and C_Q table
(``plant.torque_coefficient_table``) may differ from what the estimator is told.

In the wall-contact mode (:data:`WALL`, :mod:`propeller_sim.wall`) the rotors' speeds
are the hover-model allocation for a push against a wall (every speed command ignored).

Each rotor may have its own speed schedule (:data:`SIM_ROTOR`, nested under the rotor's
name in the simulator's block: ``rotor3: {speed_command: {times: [...], values:
[...]}}``), as the allocation of a multi-directional vehicle makes its rotors' speeds
differ; a rotor without one follows the common ``speed_command``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from propeller_sim.motion import VehicleMotion
from propeller_sim.odometry import OdometryNoise, OdometrySchedule, OdometrySensor
from propeller_sim.plant import PropellerModel
from propeller_sim.scenario import Gust, Scenario, Schedule
from propeller_sim.simulator import SimConfig, SimRotor
from propeller_sim.truth import TruthDefinitions
from propeller_sim.wall import HoverAllocation, Wall, table_constants
from wind_vector_estimator.config.build import (
    load_propeller_tables,
    motor_parameters,
    rig_values,
    rotor_axis,
    rotor_geometry,
)
from wind_vector_estimator.config.schema import (
    RIG,
    ROTOR,
    ParamSpec,
    batch_size_spec,
    rotor_specs,
    spec_table,
    with_defaults,
)
from wind_vector_estimator.core.validation import ConfigError, Interval
from wind_vector_estimator.core.vehicle.drag import DragConfig

SIMULATOR = spec_table(
    ParamSpec.of(Scenario, "duration", 10.0, "scenario length; the node exits after the "
                 "last sample"),
    ParamSpec("rate_factor", 1.0, "simulated seconds per wall-clock second (1 = real time)",
              "-", Interval(0.01, 1000.0)),
    ParamSpec("seed", 0, "random seed of the sensor noise", "-", Interval(0, 2**31 - 1)),
    ParamSpec.of(SimConfig, "substeps", 2, "Runge-Kutta steps per sample period (the rotor's "
                 "time constant is about 1 s, so 0.5 ms steps are far finer than needed)"),
    ParamSpec("wind.speed.times", [0.0, 2.0], "breakpoints of the airflow speed", "s"),
    ParamSpec("wind.speed.values", [0.0, 5.0], "airflow speed at the breakpoints", "m/s"),
    ParamSpec("wind.speed.interpolation", "step", "between breakpoints: hold or ramp",
              choices=("step", "linear")),
    ParamSpec("wind.angle.times", [0.0, 6.0], "breakpoints of the airflow azimuth", "s"),
    ParamSpec("wind.angle.values", [math.radians(10.0), math.radians(15.0)],
              "azimuth of the direction the air comes from, about body z from body x",
              "rad"),
    ParamSpec("wind.angle.interpolation", "step", "between breakpoints: hold or ramp",
              choices=("step", "linear")),
    ParamSpec("wind.elevation.times", [0.0], "breakpoints of the airflow elevation", "s"),
    ParamSpec("wind.elevation.values", [0.0], "elevation of the direction the air comes "
              "from, towards body z", "rad"),
    ParamSpec("wind.elevation.interpolation", "step", "between breakpoints: hold or ramp",
              choices=("step", "linear")),
    ParamSpec("wind.gust.type", "none", "gust added to the speed",
              choices=("none", "sinusoid", "dryden")),
    ParamSpec.of(Gust, "amplitude", 0.0, "sinusoid amplitude, or Dryden intensity sigma",
                 name="wind.gust.amplitude"),
    ParamSpec.of(Gust, "frequency", 0.5, "sinusoid frequency", name="wind.gust.frequency"),
    ParamSpec.of(Gust, "length_scale", 50.0, "Dryden length scale L",
                 name="wind.gust.length_scale"),
    ParamSpec("wind.gust.seed", 0, "Dryden random seed", "-", Interval(0, 2**31 - 1)),
    ParamSpec("speed_command.times", [0.0], "breakpoints of every rotor's speed command", "s"),
    ParamSpec("speed_command.values", [2500.0], "commanded rotor speed", "rpm"),
    ParamSpec("speed_command.interpolation", "step", "between breakpoints: hold or ramp",
              choices=("step", "linear")),
    ParamSpec.of(SimRotor, "speed_loop_bandwidth", 20.0, "PI speed loop bandwidth"),
    ParamSpec.of(SimRotor, "current_limit", 10.0, "motor driver current limit"),
    ParamSpec.of(SimConfig, "sensitivity_gain", 1.0, "the plant's true w of eq. 18",
                 name="plant.sensitivity_gain"),
    ParamSpec.of(SimConfig, "sensitivity_phase", 0.0, "the plant's true psi of eq. 18",
                 name="plant.sensitivity_phase"),
    ParamSpec("plant.torque_coefficient_table", "", "the plant's true C_Q table (empty: "
              "each rotor's torque_coefficient_table)"),
    ParamSpec("plant.torque_coefficient_smoothing", "none", "the plant's C_Q: 'none' follows "
              "the measured points (a real propeller, as measured), 'monotone' the smoothed "
              "curve the estimator uses (a model-matched plant)",
              choices=("none", "monotone")),
    ParamSpec("plant.drag_areas", [], "the body's true drag model (C_d A) along body x, y, "
              "z, each in [0, 100], for the truth topics wind/force_truth and "
              "contact_force_truth (set it as the fusion's drag_areas: the drag model's own "
              "error is not simulated); empty: no wind force truth", "m^2", element=float),
    ParamSpec("clock_period", 0.01, "period of /clock messages in simulated time", "s",
              Interval(0.0001, 10.0)),
    ParamSpec("publish_truth", True, "publish the ground truth topics"),
    ParamSpec("truth_period", 0.01, "period of the ground truth topics in simulated time "
              "(a multiple of sample_period)", "s", Interval(0.0, 10.0)),
    ParamSpec("truth_angle_rotors", [], "the truth's airflow angle is measured in the plane "
              "of the first two of these rotors' axes, as the fusion's estimate is "
              "(wind_stack sets the fused rotors); empty: rotor_names", element=str),
    ParamSpec("log_file", "", "write every published sample and its truth to this CSV at "
              "the end (wind_replay's input format plus true_* columns: the air velocity "
              "and direction as WindEstimate's); empty: no log"),
    ParamSpec("qos_depth", 2000, "history depth of the reliable sample topics", "messages",
              Interval(10, 1_000_000)),
)

#: The vehicle motion mode and its odometry (:mod:`propeller_sim.motion`).
VEHICLE = spec_table(
    ParamSpec("vehicle.motion", False, "vehicle motion mode: the wind.* schedules are the "
              "wind over the ground in the world (odom) frame (azimuth about world z), the "
              "vehicle moves and turns as below, the rotors see the air relative to the "
              "body, and odom is published; off: the stand at rest, wind.* in the body frame"),
    ParamSpec("vehicle.velocity", [0.0, 0.0, 0.0], "the vehicle's constant velocity over the "
              "ground (each component in [-100, 100])", "m/s"),
    ParamSpec("vehicle.velocity_frame", "world", "frame of vehicle.velocity: 'world' (a "
              "straight line, the body turning under it) or 'body' (the path turns with "
              "the body)", choices=("world", "body")),
    ParamSpec("vehicle.angular_velocity", [0.0, 0.0, 0.0], "the vehicle's constant angular "
              "velocity, body frame (the yaw rate is the z component; each in [-50, 50])",
              "rad/s"),
    ParamSpec("vehicle.initial_attitude", [0.0, 0.0, 0.0], "roll, pitch, yaw at t = 0 "
              "(q = Rz(yaw) Ry(pitch) Rx(roll))", "rad"),
    ParamSpec("odometry.rate", 100.0, "rate of odom (nav_msgs/Odometry) in simulated time, "
              "rounded to a whole number of sample periods", "Hz", Interval(0.01, 1000.0)),
    ParamSpec.of(OdometryNoise, "velocity_noise_std", 0.02, "white noise on each body-frame "
                 "velocity component of odom (its twist covariance)",
                 name="odometry.velocity_noise_std"),
    ParamSpec.of(OdometryNoise, "attitude_noise_std", 0.002, "white noise of the attitude "
                 "of odom, a small rotation about each world axis (its pose covariance)",
                 name="odometry.attitude_noise_std"),
    ParamSpec.of(OdometryNoise, "position_noise_std", 0.01, "white noise on each position "
                 "component of odom", name="odometry.position_noise_std"),
    ParamSpec("odometry.seed", 1, "random seed of the odometry noise", "-",
              Interval(0, 2**31 - 1)),
    ParamSpec("odometry.end_time", -1.0, "odom stops after this simulated time (a dropout, "
              "to test what the estimator does without odometry); negative: never", "s",
              Interval(-1.0, 1e6)),
    ParamSpec("odometry.frame_id", "odom", "header.frame_id of odom (the world frame; the "
              "child_frame_id is body_frame)"),
)

#: The wall-contact mode (:mod:`propeller_sim.wall`).
WALL = spec_table(
    ParamSpec("wall.enabled", False, "wall-contact mode: the vehicle is held still and level "
              "against a wall (wind.* in the body frame, as at rest), its rotor speeds are the "
              "hover-model allocation for the push below with no torque (eq. S2; every "
              "speed_command is ignored), and contact_force_truth (eq. S1) is published; "
              "needs mass, every rotor's position and spin, a thrust coefficient in the "
              "tables, and not vehicle.motion"),
    ParamSpec.of(Wall, "push", 2.0, "the push P the controller asks for against the wall",
                 name="wall.push"),
    ParamSpec("wall.direction", [0.0, 1.0, 0.0], "body direction d of the wall (normalised; "
              "[0, 1, 0]: on the left); the controller believes the contact force is -P d",
              "-"),
)

#: Per rotor, nested under the rotor's name in the simulator's block (``<rotor>.``).
SIM_ROTOR = spec_table(
    ParamSpec("speed_command.times", [], "breakpoints of this rotor's own speed command "
              "(empty: the common speed_command)", "s", element=float),
    ParamSpec("speed_command.values", [], "this rotor's commanded speed at its breakpoints",
              "rpm", element=float),
    ParamSpec("speed_command.interpolation", "step", "between this rotor's breakpoints: hold "
              "or ramp", choices=("step", "linear")),
)

#: What only the simulator node has (not the pure simulation).
SIM_NODE = spec_table(
    ParamSpec("wait_for_subscribers", 0, "subscribers each motor_state topic needs before "
              "the first sample", "-", Interval(0, 1000)),
    ParamSpec("wait_timeout", 30.0, "give up waiting for subscribers after this (then start)",
              "s", Interval(0.0, 3600.0)),
    ParamSpec("max_burst", 200, "most samples published per timer callback when behind",
              "samples", Interval(1, 100_000)),
    batch_size_spec("samples"),
    ParamSpec("odometry.wait_for_subscribers", 0, "in the vehicle motion mode, subscribers "
              "odom needs before the first sample (wind_stack --world-wind sets 1)", "-",
              Interval(0, 1000)),
)


def sim_parameters(rotor_names, rotor=None) -> dict[str, ParamSpec]:
    """Everything the simulator node declares: the rig, every rotor's, its own."""
    specs = {**RIG, **SIMULATOR, **VEHICLE, **WALL, **SIM_NODE}
    for name in rotor_names or ():
        specs.update(rotor_specs(name))
        specs.update(sim_rotor_specs(name))
    return specs


def sim_rotor_specs(rotor: str) -> dict[str, ParamSpec]:
    """The simulator's own parameters of ``rotor`` (:data:`SIM_ROTOR`), by full name."""
    return {f"{rotor}.{n}": spec for n, spec in SIM_ROTOR.items()}


def _schedule(values: Mapping[str, Any], name: str, label: str | None = None) -> Schedule:
    return Schedule(tuple(values[f"{name}.times"]), tuple(values[f"{name}.values"]),
                    values[f"{name}.interpolation"], label or name)


def speed_commands(values: Mapping[str, Any], rotor_names,
                   common: Schedule) -> tuple[Schedule, ...]:
    """Each rotor's speed schedule [rpm]: its own ``<rotor>.speed_command`` if given (times
    or values set), else ``common``."""
    out = []
    for name in rotor_names:
        own = with_defaults(SIM_ROTOR, values, prefix=f"{name}.")
        if own["speed_command.times"] or own["speed_command.values"]:
            out.append(_schedule(own, "speed_command", f"{name}.speed_command"))
        else:
            out.append(common)
    return tuple(out)


def sim_config(values: Mapping[str, Any]) -> tuple[SimConfig, dict[str, Any]]:
    """The simulator's configuration and its node-level values from parameter values."""
    rig = rig_values(values)
    s = with_defaults(SIMULATOR, values)
    s.update(with_defaults(VEHICLE, values))
    s.update(with_defaults(WALL, values))
    s["drag"] = plant_drag(s, rig)
    speed_command = _schedule(s, "speed_command")
    commands = speed_commands(values, rig["rotor_names"], speed_command)
    if s["wall.enabled"]:
        if s["vehicle.motion"]:
            raise ConfigError("parameters 'wall.enabled' and 'vehicle.motion' are both true: "
                              "the wall mode holds the vehicle still (turn one off)")
        if s["drag"] is None:
            raise ConfigError("parameter 'plant.drag_areas' is empty: the wall mode's contact "
                              "force needs the body's drag (set it as the fusion's "
                              "drag_areas)")
        s["wall"] = wall_of(s)
        s["wall.rpm"] = hover_allocation(values).allocation(s["wall"])
        commands = tuple(Schedule((0.0,), (float(r),), "step", f"{n}.speed_command")
                         for n, r in zip(rig["rotor_names"], s["wall.rpm"], strict=True))
    scenario = Scenario(s["duration"], _schedule(s, "wind.speed"), _schedule(s, "wind.angle"),
                        _schedule(s, "wind.elevation"), commands,
                        Gust(s["wind.gust.type"], s["wind.gust.amplitude"],
                             s["wind.gust.frequency"], 0.0, s["wind.gust.length_scale"],
                             s["wind.gust.seed"]))
    rotors = []
    for name in rig["rotor_names"]:
        r = with_defaults(ROTOR, values, prefix=f"{name}.")
        table_param = "plant.torque_coefficient_table" if s["plant.torque_coefficient_table"] \
            else f"{name}.torque_coefficient_table"
        tables = load_propeller_tables(s["plant.torque_coefficient_table"]
                                       or r["torque_coefficient_table"], table_param,
                                       s["plant.torque_coefficient_smoothing"])
        rotors.append(SimRotor(name, rotor_axis(values, name), motor_parameters(r),
                               PropellerModel(r["diameter"], rig["air_density"],
                                              tables.torque_coefficient,
                                              tables.thrust_coefficient),
                               r["encoder_counts_per_revolution"], r["current_noise_std"],
                               s["speed_loop_bandwidth"], s["current_limit"]))
    config = SimConfig(tuple(rotors), scenario, rig["sample_period"],
                       s["plant.sensitivity_gain"], s["plant.sensitivity_phase"],
                       s["substeps"], s["seed"], vehicle_motion(s))
    return config, s


def plant_drag(s: Mapping[str, Any], rig: Mapping[str, Any]) -> DragConfig | None:
    """The body's true drag model (``plant.drag_areas``); None when not given."""
    if not s["plant.drag_areas"]:
        return None
    try:
        return DragConfig(tuple(s["plant.drag_areas"]), rig["air_density"])
    except ConfigError as exc:
        raise ConfigError(f"parameter 'plant.drag_areas': {exc}") from None


def wall_of(s: Mapping[str, Any]) -> Wall:
    return Wall(s["wall.push"], tuple(s["wall.direction"]))


def hover_allocation(values: Mapping[str, Any]) -> HoverAllocation:
    """The hover-model controller of the vehicle of ``values`` (mass, every rotor's
    position, spin, axis, diameter and table: the static C_F and C_Q of the table the
    estimator is given, with its smoothing)."""
    rig = rig_values(values)
    names = rig["rotor_names"]
    geometry = rotor_geometry(values, names)
    if geometry is None:
        raise ConfigError("the wall mode needs every rotor's 'position' and 'spin'")
    keys = ("diameter", "torque_coefficient_table", "torque_coefficient_smoothing")
    thrust, torque, diameters = [], [], []
    for name in names:
        r = with_defaults({k: ROTOR[k] for k in keys}, values, prefix=f"{name}.")
        param = f"{name}.torque_coefficient_table"
        tables = load_propeller_tables(r["torque_coefficient_table"], param,
                                       r["torque_coefficient_smoothing"])
        if tables.thrust_coefficient is None:
            raise ConfigError(f"parameter '{param}': the wall mode needs a table with a "
                              "thrust coefficient (the hover model's k)")
        thrust.append(tables.thrust_coefficient)
        torque.append(tables.torque_coefficient)
        diameters.append(r["diameter"])
    return HoverAllocation(geometry, rig["mass"],
                           table_constants(thrust, torque, diameters, rig["air_density"]))


def vehicle_motion(s: Mapping[str, Any]) -> VehicleMotion | None:
    """The vehicle's motion (None when the motion mode is off)."""
    if not s["vehicle.motion"]:
        return None
    return VehicleMotion(tuple(s["vehicle.velocity"]), s["vehicle.velocity_frame"],
                         tuple(s["vehicle.angular_velocity"]),
                         tuple(s["vehicle.initial_attitude"]))


def odometry_schedule(s: Mapping[str, Any], period: float) -> OdometrySchedule:
    """The simulated odometry (noise, rate, end) of the simulator's values."""
    every = max(1, int(round(1.0 / (s["odometry.rate"] * period))))
    return OdometrySchedule(OdometrySensor(odometry_noise(s)), every, s["odometry.end_time"])


def odometry_noise(s: Mapping[str, Any]) -> OdometryNoise:
    return OdometryNoise(s["odometry.position_noise_std"], s["odometry.velocity_noise_std"],
                         s["odometry.attitude_noise_std"], s["odometry.seed"])


def check(values: Mapping[str, Any]) -> dict[str, Any]:
    """Validate the simulator's parameter values without ROS (for wind_stack)."""
    config, s = sim_config(values)
    odometry_noise(s)
    TruthDefinitions({r.name: r.axis for r in config.rotors}, s["truth_angle_rotors"])
    every = max(1, int(round(s["truth_period"] / config.period)))
    return {"samples": config.samples, "period": config.period,
            "rate_factor": s["rate_factor"], "truth_every": every if s["publish_truth"] else 0,
            "wall": s["wall.enabled"]}
