"""Core configurations built from parameter values (validated, errors name the parameter).

The nodes, wind_replay and wind_stack all build the estimator from parameter values
with these functions, so they cannot disagree on what a parameter means.
"""

from __future__ import annotations

import csv
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from wind_vector_estimator.config.loading import resolve_path
from wind_vector_estimator.config.schema import (
    FUSION,
    OBSERVER,
    RIG,
    ROTOR,
    WIND_WORLD,
    with_defaults,
)
from wind_vector_estimator.core.frames.world import WorldWindConfig
from wind_vector_estimator.core.fusion.notch import NotchConfig
from wind_vector_estimator.core.fusion.paper_rls import PaperRlsConfig, TwoRotorGeometry
from wind_vector_estimator.core.fusion.pipeline import PipelineConfig
from wind_vector_estimator.core.fusion.vector import VectorConfig
from wind_vector_estimator.core.propeller.characteristic import CoefficientMap, TableError
from wind_vector_estimator.core.propeller.uiuc import load_uiuc
from wind_vector_estimator.core.rotor.drive import DriveConfig
from wind_vector_estimator.core.rotor.estimator import RotorEstimator
from wind_vector_estimator.core.rotor.gate import InputLimits
from wind_vector_estimator.core.rotor.inflow import InflowConfig
from wind_vector_estimator.core.rotor.observer import (
    MotorParameters,
    ObserverConfig,
    ObserverModel,
)
from wind_vector_estimator.core.rotor.thrust import ThrustConfig
from wind_vector_estimator.core.validation import ConfigError, unit_vector
from wind_vector_estimator.core.vehicle.drag import DragConfig
from wind_vector_estimator.core.vehicle.wrench import RotorGeometry


@dataclass(frozen=True)
class PropellerTables:
    """The propeller's coefficient maps: C_Q (invertible) and C_F (None if the table has
    no thrust coefficient)."""

    torque_coefficient: CoefficientMap
    thrust_coefficient: CoefficientMap | None


_TABLE_CACHE: dict[tuple[str, float, str], PropellerTables] = {}


def load_propeller_tables(value: str, parameter: str,
                          smoothing: str = "monotone") -> PropellerTables:
    """The maps of a table parameter (UIUC or stack columns, detected from the header);
    the C_Q map smoothed as ``smoothing`` says."""
    path = resolve_path(value, parameter)
    key = (str(path.resolve()), path.stat().st_mtime, smoothing)
    if key not in _TABLE_CACHE:
        with path.open(newline="") as f:
            header = [h.strip() for h in next(csv.reader(f), [])]
        try:
            if "power_coefficient" in header:
                cq, cf = load_uiuc(path, smoothing=smoothing)
            else:
                cq = CoefficientMap.from_csv(path, smoothing=smoothing)
                cf = CoefficientMap.from_csv(path, "thrust_coefficient", invertible=False) \
                    if "thrust_coefficient" in header else None
        except TableError as exc:
            raise ConfigError(f"parameter '{parameter}' = {value!r}: {exc}") from None
        _TABLE_CACHE[key] = PropellerTables(cq, cf)
    return _TABLE_CACHE[key]


def load_torque_coefficient(value: str, parameter: str,
                            smoothing: str = "monotone") -> CoefficientMap:
    """The C_Q map named by a table parameter."""
    return load_propeller_tables(value, parameter, smoothing).torque_coefficient


@dataclass(frozen=True)
class RotorSetup:
    """Everything the estimator needs for one rotor: observer and inflow configuration
    per measurement it may use (both for ``measurement: auto``), and the input limits."""

    name: str
    axis: tuple[float, float, float]
    models: dict[str, tuple[ObserverConfig, InflowConfig]]
    limits: InputLimits
    measurement: str
    thrust: ThrustConfig | None = None

    @property
    def observer(self) -> ObserverConfig:
        """The observer of the measurement used (the angle's for auto)."""
        return self.models["angle" if self.measurement == "auto" else self.measurement][0]

    @property
    def inflow(self) -> InflowConfig:
        return self.models["angle" if self.measurement == "auto" else self.measurement][1]

    def estimator(self) -> RotorEstimator:
        """A new estimator of this rotor."""
        if self.measurement == "auto":
            return RotorEstimator(*self.models["angle"], self.limits,
                                  alternative=self.models["speed"])
        return RotorEstimator(*self.models[self.measurement], self.limits)


def rig_values(values: Mapping[str, Any]) -> dict[str, Any]:
    """The rig parameters (checked), from the values a node got."""
    rig = with_defaults(RIG, values)
    names = rig["rotor_names"]
    if not names or len(set(names)) != len(names):
        raise ConfigError(f"parameter 'rotor_names' = {names!r}: give one or more distinct names")
    for name in names:
        if not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", name):
            raise ConfigError(f"parameter 'rotor_names': '{name}' is not a valid ROS name token")
    return rig


def motor_parameters(r: Mapping[str, Any]) -> MotorParameters:
    """The motor constants of one rotor's (checked) parameter values."""
    return MotorParameters(r["inertia"], r["viscous_friction"], r["coulomb_friction"],
                           r["torque_constant"])


def drive_config(r: Mapping[str, Any]) -> DriveConfig:
    """The drive torque settings of one rotor's (checked) parameter values."""
    return DriveConfig(r["torque_input"], r["efficiency"], r["winding_resistance"])


def rotor_axis(values: Mapping[str, Any], name: str) -> tuple[float, float, float]:
    """A rotor's thrust axis, normalised (ConfigError names ``<rotor>.axis``)."""
    axis = with_defaults({"axis": ROTOR["axis"]}, values, prefix=f"{name}.")["axis"]
    return unit_vector(f"parameter '{name}.axis'", axis)


def rotor_setup(values: Mapping[str, Any], name: str,
                table_override: str | None = None) -> RotorSetup:
    """One rotor's configuration from the values an observer node gets; ``table_override``
    (a path) replaces its ``torque_coefficient_table``."""
    rig = rig_values(values)
    if name not in rig["rotor_names"]:
        raise ConfigError(f"rotor '{name}' is not in parameter 'rotor_names' "
                          f"{rig['rotor_names']}")
    r = with_defaults(ROTOR, values, prefix=f"{name}.")
    o = with_defaults(OBSERVER, values)
    tables = load_propeller_tables(table_override or r["torque_coefficient_table"],
                                   "--cq-table" if table_override else
                                   f"{name}.torque_coefficient_table",
                                   r["torque_coefficient_smoothing"])
    cq = tables.torque_coefficient
    cq_std = o["torque_coefficient_std"] if o["torque_coefficient_std"] >= 0.0 else cq.scatter
    measurement = o["measurement"]
    models = {}
    for m in (("angle", "speed") if measurement == "auto" else (measurement,)):
        poles = tuple(o["poles" if m == "speed" else "angle_poles"])
        try:
            observer = ObserverConfig(motor_parameters(r), rig["sample_period"], poles, m,
                                      0.0, r["current_noise_std"],
                                      r["encoder_counts_per_revolution"], drive_config(r))
        except ConfigError as exc:  # "poles[1] = -5: ..." -> "parameter 'angle_poles[1]' = -5"
            name, _, rest = str(exc).partition(" = ")
            name = name.replace("poles", "poles" if m == "speed" else "angle_poles", 1)
            raise ConfigError(f"parameter '{name}' = {rest}") from None
        inflow = InflowConfig(cq, r["diameter"], rig["air_density"], o["min_speed"],
                              o["saturation_slope"], cq_std,
                              ObserverModel.from_config(observer).error_statistics(
                                  rig["forgetting_factor"]), o["recovery_time"])
        models[m] = (observer, inflow)
    limits = InputLimits(r["max_current"], r["max_speed"], o["max_gap"], o["max_speed_jump"],
                         rig["restart_jump"])
    used = models["angle" if measurement == "auto" else measurement][1]
    thrust = ThrustConfig(tables.thrust_coefficient, r["diameter"], rig["air_density"],
                          o["thrust_coefficient_std"],
                          float(used.observer_error.covariance[1, 1]), o["min_speed"])
    return RotorSetup(name, rotor_axis(values, name), models, limits, measurement, thrust)


def rotor_geometry(values: Mapping[str, Any], rotors) -> RotorGeometry | None:
    """The positions, axes and spins of ``rotors`` for the propulsion wrench; None when no
    rotor's ``position`` or ``spin`` is given (ConfigError for a bad or missing one)."""
    given = {name: with_defaults({k: ROTOR[k] for k in ("position", "spin")}, values,
                                 prefix=f"{name}.") for name in rotors}
    if all(not r["position"] and r["spin"] == 0 for r in given.values()):
        return None
    positions, spins = [], []
    for name, r in given.items():
        if len(r["position"]) != 3:
            raise ConfigError(f"parameter '{name}.position' = {r['position']}: give [x, y, z] "
                              "[m] for every rotor (or no rotor position and spin: no wrench)")
        if r["spin"] not in (-1, 1):
            raise ConfigError(f"parameter '{name}.spin' = {r['spin']}: must be -1 or 1 for "
                              "every rotor (or no rotor position and spin: no wrench)")
        positions.append(tuple(r["position"]))
        spins.append(r["spin"])
    try:
        return RotorGeometry(tuple(positions), tuple(rotor_axis(values, n) for n in rotors),
                             tuple(spins), tuple(rotors))
    except ConfigError as exc:
        raise _named(exc) from None


def _named(exc: ConfigError) -> ConfigError:
    """``name = value: why`` -> ``parameter 'name' = value: why``."""
    name, _, rest = str(exc).partition(" = ")
    return ConfigError(f"parameter '{name}' = {rest}")


def drag_config(values: Mapping[str, Any]) -> DragConfig | None:
    """The body's drag model (parameter ``drag_areas``); None when not given."""
    rig = rig_values(values)
    areas = with_defaults({"drag_areas": FUSION["drag_areas"]}, values)["drag_areas"]
    if not areas:
        return None
    try:
        return DragConfig(tuple(areas), rig["air_density"])
    except ConfigError as exc:
        raise _named(exc) from None


def pipeline_config(values: Mapping[str, Any]) -> PipelineConfig:
    """The fusion's configuration from the values the fusion node gets."""
    rig = rig_values(values)
    f = with_defaults(FUSION, values)
    rotors = fused_rotors(values)
    notch = NotchConfig(rig["sample_period"], tuple(f["notch_harmonics"]),
                        f["notch_bandwidth"]) if f["notch_enabled"] else None
    if f["method"] == "paper_rls":
        if len(rotors) != 2:
            raise ConfigError(f"parameter 'rotors' = {list(rotors)!r}: the two-rotor fusion "
                              "(method paper_rls) needs exactly two rotor names")
        geometry = TwoRotorGeometry(rotor_axis(values, rotors[0]),
                                    rotor_axis(values, rotors[1]), (rotors[0], rotors[1]))
        method = PaperRlsConfig(geometry, rig["forgetting_factor"], f["dead_zone"],
                                f["sensitivity_gain"], f["sensitivity_phase"],
                                f["initial_covariance"], f["min_cosine"],
                                f["torque_coefficient_correlation"])
    else:
        gains = tuple(f["rotor_sensitivity_gains"]) or (f["sensitivity_gain"],) * len(rotors)
        phases = tuple(f["rotor_sensitivity_phases"]) or \
            (f["sensitivity_phase"],) * len(rotors)
        for name, given in (("rotor_sensitivity_gains", gains),
                            ("rotor_sensitivity_phases", phases)):
            if len(given) != len(rotors):
                raise ConfigError(f"parameter '{name}' = {list(given)}: give one value per "
                                  f"fused rotor ({', '.join(rotors)}), or none")
        axes = tuple(rotor_axis(values, r) for r in rotors)
        try:
            method = VectorConfig(axes, rotors, rig["forgetting_factor"], f["dead_zone"], gains,
                                  phases, f["initial_covariance"],
                                  f["torque_coefficient_correlation"])
        except ConfigError as exc:  # "sensitivity_gain[1] = 0: ..." -> the parameter's name
            match = re.fullmatch(r"(sensitivity_gain|sensitivity_phase)\[(\d+)\] = (.*)",
                                 str(exc), re.S)
            if match is None:
                raise
            raise ConfigError(f"parameter 'rotor_{match[1]}s[{match[2]}]' = {match[3]}") \
                from None
    return PipelineConfig(rotors, method, notch, f["stale_timeout"], f["max_pending"],
                          rig["restart_jump"])


def fused_rotors(values: Mapping[str, Any]) -> tuple[str, ...]:
    """The fused rotors: parameter ``rotors``, or every rotor of ``rotor_names``."""
    names = rig_values(values)["rotor_names"]
    rotors = tuple(with_defaults({"rotors": FUSION["rotors"]}, values)["rotors"]) or \
        tuple(names)
    for name in rotors:
        if name not in names:
            raise ConfigError(f"parameter 'rotors': '{name}' is not in 'rotor_names' {names}")
    if len(set(rotors)) != len(rotors):
        raise ConfigError(f"parameter 'rotors' = {list(rotors)}: a rotor is fused once")
    return rotors


def world_wind_config(values: Mapping[str, Any]) -> WorldWindConfig:
    """The world-frame wind's configuration from the wind_world node's values."""
    w = with_defaults(WIND_WORLD, values)
    return WorldWindConfig(w["odometry_timeout"], w["max_interpolation_gap"],
                           w["max_extrapolation"], w["orientation_covariance"],
                           rig_values(values)["restart_jump"], w["max_odometry_samples"],
                           w["estimate_lag"])
