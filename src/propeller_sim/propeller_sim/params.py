"""Parameters of the simulator node (key ``/**/propeller_sim`` in a params file).

The rig (``sample_period``, ``air_density``, ``rotor_names``, each rotor's axis,
motor, propeller table, encoder and current noise) comes from the same
:data:`wind_vector_estimator.params.RIG` / ``ROTOR`` parameters the estimator reads,
so the two cannot disagree by accident. What only the simulator has is below; the
plant's true angular sensitivity (``plant.sensitivity_gain/phase``) and C_Q table
(``plant.torque_coefficient_table``) may differ from what the estimator is told.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from propeller_sim.plant import PropellerModel
from propeller_sim.scenario import Gust, Scenario, Schedule
from propeller_sim.simulator import SimConfig, SimRotor
from wind_vector_estimator.core.rotor.observer import MotorParameters
from wind_vector_estimator.config.schema import (
    ROTOR,
    ParamSpec,
    load_torque_coefficient,
    resolve_path,
    rig_values,
    spec_table,
    with_defaults,
)
from wind_vector_estimator.core.validation import ConfigError

SIMULATOR = spec_table(
    ParamSpec("duration", 10.0, "scenario length; the node exits after the last sample", "s",
              0.001, 1e6),
    ParamSpec("rate_factor", 1.0, "simulated seconds per wall-clock second (1 = real time)",
              "-", 0.01, 1000.0),
    ParamSpec("seed", 0, "random seed of the sensor noise", "-", 0, 2**31 - 1),
    ParamSpec("substeps", 2, "Runge-Kutta steps per sample period (the rotor's time "
              "constant is about 1 s, so 0.5 ms steps are far finer than needed)", "-", 1, 1000),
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
    ParamSpec("wind.gust.amplitude", 0.0, "sinusoid amplitude, or Dryden intensity sigma",
              "m/s", 0.0, 100.0),
    ParamSpec("wind.gust.frequency", 0.5, "sinusoid frequency", "Hz", 0.0, 500.0),
    ParamSpec("wind.gust.length_scale", 50.0, "Dryden length scale L", "m", 0.01, 1e5),
    ParamSpec("wind.gust.seed", 0, "Dryden random seed", "-", 0, 2**31 - 1),
    ParamSpec("speed_command.times", [0.0], "breakpoints of every rotor's speed command", "s"),
    ParamSpec("speed_command.values", [2500.0], "commanded rotor speed", "rpm"),
    ParamSpec("speed_command.interpolation", "step", "between breakpoints: hold or ramp",
              choices=("step", "linear")),
    ParamSpec("speed_loop_bandwidth", 20.0, "PI speed loop bandwidth", "rad/s", 0.1, 1e4),
    ParamSpec("current_limit", 10.0, "motor driver current limit", "A", 0.01, 1e3),
    ParamSpec("plant.sensitivity_gain", 1.0, "the plant's true w of eq. 18", "-", 0.0, 10.0),
    ParamSpec("plant.sensitivity_phase", 0.0, "the plant's true psi of eq. 18", "rad",
              -math.pi / 2, math.pi / 2),
    ParamSpec("plant.torque_coefficient_table", "", "the plant's true C_Q table (empty: "
              "each rotor's torque_coefficient_table)"),
    ParamSpec("clock_period", 0.01, "period of /clock messages in simulated time", "s",
              0.0001, 10.0),
    ParamSpec("publish_truth", True, "publish the ground truth topics"),
    ParamSpec("truth_period", 0.01, "period of the ground truth topics in simulated time "
              "(a multiple of sample_period)", "s", 0.0, 10.0),
    ParamSpec("log_file", "", "write every published sample and its truth to this CSV at "
              "the end (wind_replay's input format plus true_* columns); empty: no log"),
    ParamSpec("qos_depth", 2000, "history depth of the reliable sample topics", "messages",
              10, 1_000_000),
)


def _schedule(values: Mapping[str, Any], name: str) -> Schedule:
    return Schedule(tuple(values[f"{name}.times"]), tuple(values[f"{name}.values"]),
                    values[f"{name}.interpolation"], name)


def sim_config(overrides: Mapping[str, Any]) -> tuple[SimConfig, dict[str, Any]]:
    """The simulator's configuration and its node-level values from parameter values."""
    rig = rig_values(overrides)
    s = with_defaults(SIMULATOR, overrides)
    speed_command = _schedule(s, "speed_command")
    scenario = Scenario(s["duration"], _schedule(s, "wind.speed"), _schedule(s, "wind.angle"),
                        _schedule(s, "wind.elevation"),
                        tuple(speed_command for _ in rig["rotor_names"]),
                        Gust(s["wind.gust.type"], s["wind.gust.amplitude"],
                             s["wind.gust.frequency"], 0.0, s["wind.gust.length_scale"],
                             s["wind.gust.seed"]))
    rotors = []
    for name in rig["rotor_names"]:
        r = with_defaults(ROTOR, overrides, prefix=f"{name}.")
        table_param = "plant.torque_coefficient_table" if s["plant.torque_coefficient_table"] \
            else f"{name}.torque_coefficient_table"
        table_value = s["plant.torque_coefficient_table"] or r["torque_coefficient_table"]
        cq = load_torque_coefficient(table_value, table_param)
        cf = _thrust_table(table_value, table_param)
        try:
            motor = MotorParameters(r["inertia"], r["viscous_friction"], r["coulomb_friction"],
                                    r["torque_constant"])
        except ConfigError as exc:
            raise ConfigError(f"rotor {name}: {exc}") from None
        rotors.append(SimRotor(name, tuple(r["axis"]), motor,
                               PropellerModel(r["diameter"], rig["air_density"], cq, cf),
                               r["encoder_counts_per_revolution"], r["current_noise_std"],
                               s["speed_loop_bandwidth"], s["current_limit"]))
    config = SimConfig(tuple(rotors), scenario, rig["sample_period"],
                       s["plant.sensitivity_gain"], s["plant.sensitivity_phase"],
                       s["substeps"], s["seed"])
    return config, s


def _thrust_table(value: str, parameter: str):
    """C_F map of a UIUC table (None for a C_Q-only table: thrust is then reported as 0)."""
    path = resolve_path(value, parameter)
    with path.open() as f:
        header = f.readline()
    if "thrust_coefficient" not in header:
        return None
    if "power_coefficient" in header:
        from wind_vector_estimator.core.propeller.uiuc import load_uiuc
        return load_uiuc(path)[1]
    from wind_vector_estimator.core.propeller.characteristic import CoefficientMap
    return CoefficientMap.from_csv(path, "thrust_coefficient", invertible=False)
