"""Parameters of the stack: one schema for the nodes, the replay and the docs.

A params file is a ROS 2 params YAML, node-keyed::

    /**:                      # every node: the rig (shared by simulator and estimator)
      ros__parameters:
        sample_period: 0.001
        rotor_names: [rotor1, rotor2]
        rotor1: {axis: [...], inertia: 7.2e-5, ...}
    /**/observer:             # every observer node (one per rotor, namespace rotor<i>)
      ros__parameters: {poles: [12.0, 105.0], measurement: speed, ...}
    /**/fusion:
      ros__parameters: {forgetting_factor: 0.995, ...}

Nodes declare the parameters of :data:`RIG`, :data:`ROTOR` (per rotor, prefixed by
the rotor's name), :data:`OBSERVER` and :data:`FUSION` with descriptors built from
these specs; :func:`load_params_file` resolves the same YAML without ROS for
``wind_replay`` with rcl's rules (wildcard keys ``/**`` and ``*``, later blocks
override earlier ones, no integer where a double is declared).
"""

from __future__ import annotations

import csv
import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from wind_vector_estimator.core import validation as v
from wind_vector_estimator.core.propeller.characteristic import CoefficientMap, TableError
from wind_vector_estimator.core.fusion.paper_rls import FusionConfig, TwoRotorGeometry
from wind_vector_estimator.core.rotor.inflow import InflowConfig
from wind_vector_estimator.core.fusion.notch import NotchConfig
from wind_vector_estimator.core.rotor.observer import (
    MotorParameters,
    ObserverConfig,
    ObserverModel,
    encoder_noise_std,
)
from wind_vector_estimator.core.rotor.estimator import InputLimits
from wind_vector_estimator.core.validation import ConfigError

DEFAULT_TABLE = "package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv"


@dataclass(frozen=True)
class ParamSpec:
    """One parameter: name, default (its type), description, unit, allowed values."""

    name: str
    default: Any
    description: str
    unit: str = "-"
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] | None = None
    element: type | None = None  # element type of an array whose default is empty
    required: bool = False  # no default: must be given (``default`` then only sets the type)

    @property
    def kind(self) -> str:
        d = self.default
        if isinstance(d, bool):
            return "bool"
        if isinstance(d, int):
            return "int"
        if isinstance(d, float):
            return "double"
        if isinstance(d, str):
            return "string"
        element = self.element or type(d[0])
        return {float: "double[]", str: "string[]", int: "int[]"}[element]

    def missing(self, name: str) -> ConfigError:
        return ConfigError(f"parameter '{name}' is missing (required, no default): "
                           f"{self.doc()}")

    def doc(self) -> str:
        allowed = ""
        if self.choices:
            allowed = f"; one of {', '.join(self.choices)}"
        elif self.low is not None or self.high is not None:
            allowed = f"; in [{'-inf' if self.low is None else f'{self.low:g}'}, " \
                      f"{'inf' if self.high is None else f'{self.high:g}'}]"
        return f"{self.description} [{self.unit}]{allowed}"


def spec_table(*specs: ParamSpec) -> dict[str, ParamSpec]:
    return {s.name: s for s in specs}


#: Rig-wide parameters (every node).
RIG = spec_table(
    ParamSpec("sample_period", 0.001, "motor sample period T", "s", 1e-5, 1.0),
    ParamSpec("air_density", 1.2, "air density rho (Table 1)", "kg/m^3", 0.01, 10.0),
    ParamSpec("rotor_names", ["rotor1", "rotor2"], "rotors of the vehicle; each name is the "
              "namespace of its topics and the prefix of its parameters"),
    ParamSpec("body_frame", "base_link", "frame of the wind estimate (its frame_id; REP-103 "
              "body frame)"),
)

#: Per-rotor parameters, declared as ``<rotor name>.<name>``. The rotor's physical
#: description is required (a default would be silently wrong for another vehicle);
#: the example values are Table 1's rotor 1.
ROTOR = spec_table(
    ParamSpec("axis", [1.0, 0.0, 0.0], "thrust axis of the rotor in the body frame "
              "(normalised; REP-103: x forward, y left, z up)", required=True),
    ParamSpec("inertia", 7.2e-5, "J_w, propeller + rotor inertia (Table 1)", "kg m^2", 1e-9, 1.0,
              required=True),
    ParamSpec("viscous_friction", 6.0e-6, "B_w, viscous friction (Table 1)", "N m s/rad",
              0.0, 1.0, required=True),
    ParamSpec("coulomb_friction", 1.5e-3, "T_c, Coulomb friction (Table 1)", "N m", 0.0, 10.0,
              required=True),
    ParamSpec("torque_constant", 30.2e-3, "K, motor torque constant (Table 1)", "N m/A",
              1e-6, 10.0, required=True),
    ParamSpec("diameter", 0.2, "D_p, propeller diameter (Table 1)", "m", 0.01, 10.0,
              required=True),
    ParamSpec("torque_coefficient_table", DEFAULT_TABLE,
              "C_Q CSV: UIUC columns (rpm, advance_ratio, thrust_coefficient, "
              "power_coefficient) or [rpm,] advance_ratio, torque_coefficient; a path, or "
              "package://<package>/<path>"),
    ParamSpec("encoder_counts_per_revolution", 4096, "encoder resolution (sets the speed/"
              "angle measurement noise the observer assumes)", "counts", 1, 10_000_000),
    ParamSpec("current_noise_std", 0.005, "standard deviation of the current measurement", "A",
              0.0, 100.0),
    ParamSpec("max_current", 100.0, "a current of larger magnitude is invalid input", "A",
              0.0, 1e4),
    ParamSpec("max_speed", 5000.0, "an angular velocity of larger magnitude is invalid input",
              "rad/s", 0.0, 1e5),
)

#: Observer node parameters (also read by wind_replay).
OBSERVER = spec_table(
    ParamSpec("poles", [], "observer poles p_i, placed at -p_i; empty: 12, 105 (speed) or "
              "12, 105, 400 (angle)", "rad/s", element=float),
    ParamSpec("measurement", "speed", "observer output: 'speed' (the paper: driver speed) or "
              "'angle' (accumulated encoder angle)", choices=("speed", "angle")),
    ParamSpec("min_speed", 30.0, "below this the rotor counts as stalled", "rad/s", 0.0, 1e4),
    ParamSpec("saturation_slope", 0.002, "a slope magnitude dC_Q/dJ below this flags "
              "SATURATED", "-", 0.0, 1.0),
    ParamSpec("torque_coefficient_std", 1e-4, "standard deviation of the C_Q model "
              "(enters the V_p variance)", "-", 0.0, 1.0),
    ParamSpec("max_gap", 0.02, "a stamp gap longer than this, or no usable sample for this "
              "long, restarts the observer (CONVERGING) instead of predicting across it", "s",
              1e-4, 1e4),
    ParamSpec("restart_jump", 0.5, "stamps jumping back by more than this are a new run "
              "(e.g. a simulator restart): the observer, and the fusion, restart; smaller "
              "steps back are rejected as out of order", "s", 1e-4, 1e4),
    ParamSpec("max_speed_jump", 100.0, "a measured speed (or angle increment per time) this "
              "far from the observer's prediction is invalid input (an encoder glitch)",
              "rad/s", 0.1, 1e5),
)

#: Fusion node parameters (also read by wind_replay).
FUSION = spec_table(
    ParamSpec("rotors", ["rotor1", "rotor2"], "the two rotors fused (names from rotor_names)"),
    ParamSpec("forgetting_factor", 0.995, "RLS forgetting factor lambda (Table 1)", "-",
              0.0, 1.0),
    ParamSpec("dead_zone", 0.5, "RLS threshold delta: samples with eta of magnitude at most "
              "this are skipped (Table 1)", "m/s", 0.0, 1e3),
    ParamSpec("sensitivity_gain", 1.0, "w of eq. 18, V_p/V = cos(w a + psi)", "-", 0.0, 10.0),
    ParamSpec("sensitivity_phase", 0.0, "psi of eq. 18", "rad", -math.pi / 2, math.pi / 2),
    ParamSpec("initial_covariance", 100.0, "RLS P[0]", "-", 0.0, 1e12),
    ParamSpec("min_cosine", 0.1, "a rotor whose cos(w a + psi) is below this is left out of "
              "eq. 29", "-", 0.0, 1.0),
    ParamSpec("notch_enabled", False, "band-stop the speed at the rotation harmonics"),
    ParamSpec("notch_harmonics", [1.0, 2.0], "harmonics of the rotation frequency removed "
              "(2 = blade passage of a two-blade propeller)"),
    ParamSpec("notch_bandwidth", 4.0, "-3 dB width of each notch", "Hz", 0.0, 1e3),
    ParamSpec("stale_timeout", 0.25, "a rotor whose samples lag the newest sample by more "
              "than this, and that sent nothing for this long, is reported missing (STALE); "
              "shorter timeouts mistake a busy process (stalls of 100 ms happen on a loaded "
              "2-core machine) for a dead rotor", "s", 1e-4, 1e3),
    ParamSpec("max_pending", 1000, "unpaired samples buffered per rotor before the oldest "
              "are dropped", "samples", 1, 1_000_000),
)


# ----------------------------------------------------------------- YAML resolution
def _key_regex(key: str) -> re.Pattern:
    key = key if key.startswith("/") else "/" + key
    parts = []
    for token in key.strip("/").split("/"):
        if token == "**":
            parts.append(r"(?:/[^/]+)*")
        else:
            parts.append("/" + re.escape(token).replace(r"\*", "[^/]*"))
    return re.compile("^" + "".join(parts) + "$")


def _flatten(tree: Mapping, prefix: str = "") -> dict[str, Any]:
    flat = {}
    for key, value in tree.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(_flatten(value, name + "."))
        else:
            flat[name] = value
    return flat


def load_params_file(paths: str | Path | Iterable[str | Path], node: str) -> dict[str, Any]:
    """Parameter overrides for the node ``node`` (fully qualified, e.g. "/rotor1/observer").

    Blocks apply in order (files in order, blocks in file order); later values win.
    """
    if isinstance(paths, (str, Path)):
        paths = [paths]
    values: dict[str, Any] = {}
    for path in paths:
        path = Path(path)
        if not path.is_file():
            raise ConfigError(f"params file not found: {path}")
        try:
            doc = yaml.safe_load(path.read_text()) or {}
        except yaml.YAMLError as exc:
            raise ConfigError(f"{path}: not valid YAML: {exc}") from None
        if not isinstance(doc, Mapping):
            raise ConfigError(f"{path}: the top level must map node names to ros__parameters")
        for key, block in doc.items():
            if not isinstance(block, Mapping) or "ros__parameters" not in block:
                raise ConfigError(f"{path}: '{key}' has no ros__parameters")
            if _key_regex(str(key)).match(node):
                values.update(_flatten(block["ros__parameters"] or {}))
    return values


def check_value(spec: ParamSpec, name: str, value: Any) -> Any:
    """``value`` checked against ``spec`` as ROS would at declaration, plus the range."""
    kind = spec.kind
    ok = {
        "bool": isinstance(value, bool),
        "int": isinstance(value, int) and not isinstance(value, bool),
        "double": isinstance(value, float),
        "string": isinstance(value, str),
    }.get(kind)
    if kind.endswith("[]"):
        element = {"double[]": float, "string[]": str, "int[]": int}[kind]
        ok = isinstance(value, list) and all(isinstance(x, element) and not isinstance(x, bool)
                                             for x in value)
    if not ok:
        raise ConfigError(f"parameter '{name}' = {value!r} has the wrong type: expected "
                          f"{kind} ({spec.doc()}); note that 1 is an integer, write 1.0")
    if kind in ("int", "double") and (
            (spec.low is not None and value < spec.low)
            or (spec.high is not None and value > spec.high)):
        raise ConfigError(f"parameter '{name}' = {value!r}: {spec.doc()}")
    if spec.choices and value not in spec.choices:
        raise ConfigError(f"parameter '{name}' = {value!r}: must be one of "
                          f"{', '.join(spec.choices)}")
    return value


def with_defaults(specs: Mapping[str, ParamSpec], overrides: Mapping[str, Any],
                  prefix: str = "") -> dict[str, Any]:
    """Values of ``specs`` (names without ``prefix``): override if given, else default."""
    out = {}
    for name, spec in specs.items():
        full = prefix + name
        if full in overrides:
            out[name] = check_value(spec, full, overrides[full])
        elif spec.required:
            raise spec.missing(full)
        else:
            out[name] = spec.default
    return out


# --------------------------------------------------------------- files and tables
def resolve_path(value: str, parameter: str) -> Path:
    """A path parameter: absolute, relative to the working directory, or package://."""
    if value.startswith("package://"):
        package, _, rel = value[len("package://"):].partition("/")
        try:
            from ament_index_python.packages import (
                PackageNotFoundError,
                get_package_share_directory,
            )
            share = Path(get_package_share_directory(package))
        except (ImportError, LookupError, PackageNotFoundError):
            raise ConfigError(f"parameter '{parameter}' = {value!r}: package '{package}' not "
                              "found (is the workspace sourced?)") from None
        path = share / rel
    else:
        path = Path(value).expanduser()
    if not path.is_file():
        raise ConfigError(f"parameter '{parameter}' = {value!r}: file not found ({path})")
    return path


_TABLE_CACHE: dict[tuple[str, float], CoefficientMap] = {}


def load_torque_coefficient(value: str, parameter: str) -> CoefficientMap:
    """The C_Q map named by a parameter (UIUC or stack columns, detected from the header)."""
    path = resolve_path(value, parameter)
    key = (str(path.resolve()), path.stat().st_mtime)
    if key not in _TABLE_CACHE:
        with path.open(newline="") as f:
            header = next(csv.reader(f), [])
        try:
            if "power_coefficient" in header:
                from wind_vector_estimator.core.propeller.uiuc import load_uiuc
                table = load_uiuc(path)[0]
            else:
                table = CoefficientMap.from_csv(path)
        except TableError as exc:
            raise ConfigError(f"parameter '{parameter}' = {value!r}: {exc}") from None
        _TABLE_CACHE[key] = table
    return _TABLE_CACHE[key]


# -------------------------------------------------------------------- the configs
@dataclass(frozen=True)
class RotorSetup:
    """Everything the estimator needs for one rotor."""

    name: str
    axis: tuple[float, float, float]
    observer: ObserverConfig
    inflow: InflowConfig
    limits: InputLimits


def rig_values(overrides: Mapping[str, Any]) -> dict[str, Any]:
    rig = with_defaults(RIG, overrides)
    names = rig["rotor_names"]
    if not names or len(set(names)) != len(names):
        raise ConfigError(f"parameter 'rotor_names' = {names!r}: give one or more distinct names")
    for name in names:
        if not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", name):
            raise ConfigError(f"parameter 'rotor_names': '{name}' is not a valid ROS name token")
    return rig


def rotor_setup(overrides: Mapping[str, Any], name: str,
                observer_overrides: Mapping[str, Any] | None = None,
                cq_override: CoefficientMap | None = None) -> RotorSetup:
    """Build one rotor's configuration from parameter values (ConfigError names the bad one)."""
    rig = rig_values(overrides)
    if name not in rig["rotor_names"]:
        raise ConfigError(f"rotor '{name}' is not in parameter 'rotor_names' "
                          f"{rig['rotor_names']}")
    r = with_defaults(ROTOR, overrides, prefix=f"{name}.")
    o = with_defaults(OBSERVER, observer_overrides if observer_overrides is not None
                      else overrides)
    try:
        motor = MotorParameters(r["inertia"], r["viscous_friction"], r["coulomb_friction"],
                                r["torque_constant"])
        measurement = o["measurement"]
        noise = encoder_noise_std(r["encoder_counts_per_revolution"], rig["sample_period"],
                                  measurement)
        observer = ObserverConfig(motor, rig["sample_period"], tuple(o["poles"]) or None,
                                  measurement, noise, r["current_noise_std"])
        cq = cq_override or load_torque_coefficient(r["torque_coefficient_table"],
                                                    f"{name}.torque_coefficient_table")
        inflow = InflowConfig(cq, r["diameter"], rig["air_density"], o["min_speed"],
                              o["saturation_slope"], o["torque_coefficient_std"],
                              ObserverModel.from_config(observer).counter_torque_variance())
        limits = InputLimits(r["max_current"], r["max_speed"], o["max_gap"],
                             o["max_speed_jump"], o["restart_jump"])
        axis = v.vector(f"{name}.axis", r["axis"], 3)
    except ConfigError as exc:
        raise ConfigError(_qualify(exc, name)) from None
    return RotorSetup(name, axis, observer, inflow, limits)


def _qualify(exc: ConfigError, rotor: str) -> str:
    """Prefix a rotor parameter named bare in a core message with the rotor's name."""
    msg = str(exc)
    for spec in ROTOR:
        if msg.startswith(spec + " "):
            return f"parameter '{rotor}.{spec}'{msg[len(spec):]}"
    return msg


@dataclass(frozen=True)
class FusionSetup:
    rotors: tuple[str, str]
    config: FusionConfig
    notch: NotchConfig | None
    stale_timeout: float
    max_pending: int


def fusion_setup(overrides: Mapping[str, Any],
                 fusion_overrides: Mapping[str, Any] | None = None) -> FusionSetup:
    rig = rig_values(overrides)
    f = with_defaults(FUSION, fusion_overrides if fusion_overrides is not None else overrides)
    rotors = f["rotors"]
    if len(rotors) != 2:
        raise ConfigError(f"parameter 'rotors' = {rotors!r}: the two-rotor fusion needs "
                          "exactly two rotor names")
    for name in rotors:
        if name not in rig["rotor_names"]:
            raise ConfigError(f"parameter 'rotors': '{name}' is not in 'rotor_names' "
                              f"{rig['rotor_names']}")
    axes = [with_defaults({"axis": ROTOR["axis"]}, overrides, prefix=f"{n}.")["axis"]
            for n in rotors]  # the fusion needs (and its node declares) only the axes
    geometry = TwoRotorGeometry(tuple(axes[0]), tuple(axes[1]))
    config = FusionConfig(geometry, f["forgetting_factor"], f["dead_zone"],
                          f["sensitivity_gain"], f["sensitivity_phase"],
                          f["initial_covariance"], f["min_cosine"])
    notch = NotchConfig(rig["sample_period"], tuple(f["notch_harmonics"]),
                        f["notch_bandwidth"]) if f["notch_enabled"] else None
    return FusionSetup((rotors[0], rotors[1]), config, notch, f["stale_timeout"],
                       f["max_pending"])

