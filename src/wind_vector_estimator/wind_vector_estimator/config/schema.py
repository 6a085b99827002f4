"""The parameters of the stack: one schema for the nodes, wind_replay and the docs.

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

A :class:`ParamSpec` per parameter gives its type (from the default), unit, default,
meaning and allowed values. Where a parameter sets a field of a core config, its
allowed range *is* that field's :class:`~wind_vector_estimator.core.validation.Interval`
(:meth:`ParamSpec.of`), so the documentation, the start-up check and the core cannot
disagree. :func:`node_specs` lists what each node declares; the nodes, the offline
tools and the generated README tables all use it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from wind_vector_estimator.core.calibration.segments import SelectionConfig
from wind_vector_estimator.core.frames.world import WorldWindConfig
from wind_vector_estimator.core.fusion.notch import NotchConfig
from wind_vector_estimator.core.fusion.paper_rls import PaperRlsConfig
from wind_vector_estimator.core.fusion.pipeline import PipelineConfig
from wind_vector_estimator.core.rotor.drive import TORQUE_INPUTS, DriveConfig
from wind_vector_estimator.core.rotor.gate import InputLimits
from wind_vector_estimator.core.rotor.inflow import InflowConfig
from wind_vector_estimator.core.rotor.observer import (
    DEFAULT_POLES,
    MotorParameters,
    ObserverConfig,
)
from wind_vector_estimator.core.rotor.thrust import ThrustConfig
from wind_vector_estimator.core.validation import ConfigError, Interval

DEFAULT_TABLE = "package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv"


@dataclass(frozen=True)
class ParamSpec:
    """One parameter: name, default (its type), description, unit, allowed values."""

    name: str
    default: Any
    description: str
    unit: str = "-"
    interval: Interval | None = None
    choices: tuple[str, ...] | None = None
    element: type | None = None  # element type of an array whose default is empty
    required: bool = False  # no default: must be given (``default`` then only sets the type)

    @classmethod
    def of(cls, config: type, field: str, default: Any, description: str,
           name: str | None = None, **kwargs) -> ParamSpec:
        """The parameter that sets ``config.field``: its range and unit are the field's."""
        interval, unit = config.RANGES[field]
        return cls(name or field, default, description, unit or "-", interval, **kwargs)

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

    def allowed(self) -> str:
        """What values are allowed, for messages and docs ("" if any of the type)."""
        if self.choices:
            return f"one of {', '.join(self.choices)}"
        if self.interval is not None:
            return f"in {self.interval}"
        return ""

    def doc(self) -> str:
        allowed = self.allowed()
        return f"{self.description} [{self.unit}]" + (f"; {allowed}" if allowed else "")


def spec_table(*specs: ParamSpec) -> dict[str, ParamSpec]:
    return {s.name: s for s in specs}


def _qos_depth() -> ParamSpec:
    return ParamSpec("qos_depth", 2000, "history depth of the reliable topics", "messages",
                     Interval(10, 1_000_000))


def batch_size_spec(what: str) -> ParamSpec:
    """``batch_size`` of a motor-sample publisher (the simulator: ``samples``; the log
    player: ``rows``)."""
    return ParamSpec("batch_size", 1, f"{what} per motor message: 1 publishes a "
                     f"wind_msgs/MotorState each on <rotor>/motor_state; N > 1 publishes N "
                     f"consecutive {what} as one wind_msgs/MotorStateBatch on "
                     "<rotor>/motor_state/batch when the N-th is due (the last may be "
                     "shorter), as a driver sending 10 ms batches does", what,
                     Interval(1, 10_000))


#: Rig-wide parameters (every node).
RIG = spec_table(
    ParamSpec.of(ObserverConfig, "sample_period", 0.001, "motor sample period T"),
    ParamSpec.of(InflowConfig, "air_density", 1.2, "air density rho (Table 1)"),
    ParamSpec("rotor_names", ["rotor1", "rotor2"], "rotors of the vehicle; each name is the "
              "namespace of its topics and the prefix of its parameters"),
    ParamSpec("body_frame", "base_link", "frame of the wind estimate (its frame_id; REP-103 "
              "body frame)"),
    ParamSpec.of(PaperRlsConfig, "forgetting_factor", 0.995, "forgetting factor lambda of "
                 "the fusion (Table 1; an estimate's memory is about 1 / (1 - lambda) "
                 "samples); the observers use it too, for the correlation of their errors "
                 "as the fusion averages them"),
    ParamSpec("mass", 0.0, "vehicle mass, for the equilibrium of forces (tools/separation.py); "
              "0: not given", "kg", Interval(0.0, 1e4)),
    ParamSpec.of(InputLimits, "restart_jump", 0.5, "stamps jumping back by more than this are "
                 "a new run (e.g. a simulator restart): the observers and the fusion restart "
                 "(wind_replay too); smaller steps back are rejected as out of order"),
)

#: Per-rotor parameters, declared as ``<rotor name>.<name>``. The rotor's physical
#: description is required (a default would be silently wrong for another vehicle);
#: the example values are Table 1's rotor 1.
ROTOR = spec_table(
    ParamSpec("axis", [1.0, 0.0, 0.0], "thrust axis of the rotor in the body frame "
              "(normalised; REP-103: x forward, y left, z up)", required=True),
    ParamSpec.of(MotorParameters, "inertia", 7.2e-5, "J_w, propeller + rotor inertia "
                 "(Table 1)", required=True),
    ParamSpec.of(MotorParameters, "viscous_friction", 6.0e-6, "B_w, viscous friction "
                 "(Table 1)", required=True),
    ParamSpec.of(MotorParameters, "coulomb_friction", 1.5e-3, "T_c, Coulomb friction "
                 "(Table 1)", required=True),
    ParamSpec.of(MotorParameters, "torque_constant", 30.2e-3, "K, motor torque constant "
                 "(Table 1); with torque_input electrical_power the torque per phase current "
                 "K_e = 60 / (2 pi Kv), which with winding_resistance sets the copper loss",
                 required=True),
    ParamSpec("torque_input", "current", "what the observer's drive torque is computed from: "
              "'current' (the paper: K I, MotorState.current the motor phase current) or "
              "'electrical_power' (ESC telemetry: MotorState.current the battery-side current "
              "and MotorState.voltage the bus voltage; the torque of a DC motor model, "
              "Q = 2 P / (omega + sqrt(omega^2 + 4 r P)), P = efficiency U I, "
              "r = winding_resistance / torque_constant^2; a sample without a voltage is "
              "invalid input)", choices=TORQUE_INPUTS),
    ParamSpec.of(DriveConfig, "efficiency", 1.0, "electrical_power: share of the electrical "
                 "input power U I that reaches the motor (the ESC's efficiency; with "
                 "winding_resistance 0, the whole drive's)"),
    ParamSpec.of(DriveConfig, "winding_resistance", 0.0, "electrical_power: resistance in "
                 "series with the motor after the voltage measurement (windings, ESC, wiring); "
                 "its copper loss grows with the torque (0: constant efficiency)"),
    ParamSpec.of(InflowConfig, "diameter", 0.2, "D_p, propeller diameter (Table 1)",
                 required=True),
    ParamSpec("torque_coefficient_table", DEFAULT_TABLE,
              "C_Q CSV: UIUC columns (rpm, advance_ratio, thrust_coefficient, "
              "power_coefficient) or [rpm,] advance_ratio, torque_coefficient; a path, or "
              "package://<package>/<path>"),
    ParamSpec("torque_coefficient_smoothing", "monotone", "how the C_Q table becomes a "
              "curve: 'monotone' (a measured table: monotone least-squares fit per speed, "
              "its scatter estimated from the data) or 'none' (through the points, exactly: "
              "a hand-written or analytic table)", choices=("monotone", "none")),
    ParamSpec("encoder_counts_per_revolution", 4096, "encoder resolution (sets the speed/"
              "angle measurement noise the observer assumes)", "counts",
              Interval(1, 10_000_000)),
    ParamSpec.of(ObserverConfig, "current_noise_std", 0.005, "standard deviation of the "
                 "current measurement"),
    ParamSpec.of(InputLimits, "max_current", 100.0, "a current of larger magnitude is invalid "
                 "input"),
    ParamSpec.of(InputLimits, "max_speed", 5000.0, "an angular velocity of larger magnitude is "
                 "invalid input"),
    ParamSpec("position", [], "hub position r_i of the rotor in the body frame, [x, y, z] "
              "(for the propulsion wrench; empty: not given, no wrench is published)", "m",
              element=float),
    ParamSpec("spin", 0, "spin direction s_i: 1 if the propeller turns counter-clockwise "
              "about +axis (angular velocity +|omega| axis), -1 clockwise; its reaction "
              "torque on the body is -s_i Q_i axis (0: not given, no wrench is published)",
              "-", Interval(-1, 1)),
)

#: Observer node parameters (also read by wind_replay).
OBSERVER = spec_table(
    ParamSpec("measurement", "auto", "observer output: 'angle' (the accumulated encoder "
              "angle), 'speed' (the paper: the driver's speed), or 'auto': the angle when "
              "the samples carry one (a finite MotorState.angle, an angle_i column in a "
              "log), else the speed, decided at the start of each run",
              choices=("auto", "angle", "speed")),
    ParamSpec("poles", list(DEFAULT_POLES["speed"]), "observer poles p_i of the speed "
              "measurement, placed at -p_i, each in (0, pi/(2 T)), repeats allowed (the "
              "paper's 12 and 105)", "rad/s"),
    ParamSpec("angle_poles", list(DEFAULT_POLES["angle"]), "observer poles of the angle "
              "measurement (three: angle, speed, torque states)", "rad/s"),
    ParamSpec.of(InflowConfig, "min_speed", 30.0, "below this the rotor counts as stalled"),
    ParamSpec.of(InflowConfig, "saturation_slope", 0.002, "a slope magnitude dC_Q/dJ below "
                 "this flags SATURATED"),
    ParamSpec("torque_coefficient_std", -1.0, "standard deviation of the C_Q model (enters "
              "the V_p variance); negative: the scatter the smoothing measured in the table "
              "(0 for a table used as given)", "-", Interval(-1.0, 1.0)),
    ParamSpec.of(InflowConfig, "recovery_time", -1.0, "after a SATURATED, OUT_OF_RANGE or "
                 "REVERSE_FLOW sample, OK samples keep that status this long (noise pushes "
                 "an inversion in the flat part of C_Q onto the steep part for a few "
                 "samples, biased); negative: three correlation times of the V_p noise "
                 "(74 ms with the default observer)"),
    ParamSpec.of(ThrustConfig, "thrust_coefficient_std", 5e-4, "standard deviation of the "
                 "C_F model (enters the thrust variance; the UIUC C_F points of the APC "
                 "9x7.5E scatter by 4-5e-4 about a monotone fit)"),
    ParamSpec.of(InputLimits, "max_gap", 0.02, "a stamp gap longer than this, or no usable "
                 "sample for this long, restarts the observer (CONVERGING) instead of "
                 "predicting across it"),
    ParamSpec.of(InputLimits, "max_speed_jump", 100.0, "a measured speed (or angle increment "
                 "per time) this far from the observer's prediction is invalid input (an "
                 "encoder glitch)"),
)

#: What only the observer node has.
OBSERVER_NODE = spec_table(
    ParamSpec("rotor", "", "rotor this observer estimates (empty: the namespace's last "
              "token)"),
    _qos_depth(),
)

#: Fusion node parameters (also read by wind_replay).
FUSION = spec_table(
    ParamSpec("method", "vector", "fusion method: 'vector' (the air velocity vector from any "
              "number of rotors in any directions, weighted by their V_p variances) or "
              "'paper_rls' (the paper's RLS on the angle of two rotors, eqs. 18-29)",
              choices=("vector", "paper_rls")),
    ParamSpec("rotors", [], "the rotors fused (names from rotor_names; empty: all of them)",
              element=str),
    ParamSpec.of(PaperRlsConfig, "dead_zone", 0.5, "paper_rls: the RLS threshold delta, "
                 "samples with eta of magnitude at most this are skipped (Table 1); vector: "
                 "at most this speed the direction is undefined (NO_AIRFLOW)"),
    ParamSpec.of(PaperRlsConfig, "sensitivity_gain", 1.0, "w of eq. 18, "
                 "V_p/V = cos(w a + psi), of every fused rotor"),
    ParamSpec.of(PaperRlsConfig, "sensitivity_phase", 0.0, "psi of eq. 18, of every fused "
                 "rotor"),
    ParamSpec("rotor_sensitivity_gains", [], "vector: w of eq. 18 per fused rotor (empty: "
              "sensitivity_gain for all)", element=float),
    ParamSpec("rotor_sensitivity_phases", [], "vector: psi of eq. 18 per fused rotor "
              "(empty: sensitivity_phase for all)", "rad", element=float),
    ParamSpec.of(PaperRlsConfig, "model_correlation", 0.0, "correlation of the fused rotors' "
                 "C_Q model errors (0: independent propellers, 1: one error common to all, "
                 "e.g. that of a shared table)", name="torque_coefficient_correlation"),
    ParamSpec.of(PaperRlsConfig, "initial_covariance", 100.0, "paper_rls: P[0] of the RLS; "
                 "vector: the prior variance of each air velocity component [m^2/s^2]"),
    ParamSpec.of(PaperRlsConfig, "min_cosine", 0.1, "paper_rls: a rotor whose cos(w a + psi) "
                 "is below this is left out of eq. 29"),
    ParamSpec("notch_enabled", False, "band-stop the speed at the rotation harmonics"),
    ParamSpec("notch_harmonics", [1.0, 2.0], "harmonics of the rotation frequency removed "
              "(2 = blade passage of a two-blade propeller)"),
    ParamSpec.of(NotchConfig, "bandwidth", 4.0, "-3 dB width of each notch",
                 name="notch_bandwidth"),
    ParamSpec.of(PipelineConfig, "stale_timeout", 1.0, "a rotor whose samples lag the newest "
                 "sample by more than this, and that sent nothing for this long, is reported "
                 "missing (STALE; a lost sample is STALE as soon as a later one came); "
                 "shorter timeouts mistake a busy process for a dead rotor (the multi-process "
                 "graph at 1 kHz lags by up to 0.55 s at times on an idle 2-core machine)"),
    ParamSpec("max_pending", 2000, "unpaired samples buffered per rotor (more than "
              "stale_timeout of samples); beyond it the "
              "oldest stamp is published STALE (its partners count as late)", "samples",
              PipelineConfig.RANGES["max_pending"][0]),
    ParamSpec("drag_areas", [], "drag model of the body for wind/force: (C_d A) along body x, "
              "y, z, each in [0, 100] (empty: no wind/force published)", "m^2", element=float),
)

#: What only the fusion node has.
FUSION_NODE = spec_table(
    ParamSpec("publish_twist", True, "also publish wind/twist "
              "(geometry_msgs/TwistWithCovarianceStamped)"),
    ParamSpec("output_period", 0.0, "publish one estimate per this period of stamp time (the "
              "first stamp at or after each multiple of it) on wind, wind/twist, "
              "propulsion_wrench and wind/force; every stamp is still fused; 0: every "
              "estimate", "s", Interval(0.0, 10.0)),
    _qos_depth(),
)

#: The log player (wind_player).
PLAYER_NODE = spec_table(
    ParamSpec("input", "", "log CSV to play (wind_replay's input format)"),
    ParamSpec("rate_factor", 1.0, "logged seconds per wall-clock second", "-",
              Interval(0.01, 1000.0)),
    ParamSpec("wait_for_subscribers", 0, "subscribers each motor_state topic needs before "
              "the first row", "-", Interval(0, 1000)),
    ParamSpec("max_burst", 200, "most rows published per timer callback when behind",
              "rows", Interval(1, 100_000)),
    batch_size_spec("rows"),
    _qos_depth(),
)

#: The world-frame wind node (wind_world; also read by wind_replay --odometry).
WIND_WORLD = spec_table(
    ParamSpec.of(WorldWindConfig, "timeout", 0.25, "a wind sample waits this long in stamp "
                 "time (until a wind sample this much newer arrives) for an odometry sample "
                 "at or after its stamp (minus estimate_lag), then is decided with the one "
                 "before it alone; must exceed the odometry period plus how much later the "
                 "odometry can arrive than the wind of the same stamp (with 50-200 Hz "
                 "odometry: 20 ms, plus stalls of 100 ms or more on a loaded machine), else "
                 "the output depends on arrival order; costs nothing while odometry comes "
                 "(a wind sample is decided when the odometry after it arrives: a delay of "
                 "up to one odometry period), only delays STALE when it stops",
                 name="odometry_timeout"),
    ParamSpec.of(WorldWindConfig, "max_gap", 0.1, "odometry samples further apart than this "
                 "are not interpolated between (a dropout)", name="max_interpolation_gap"),
    ParamSpec.of(WorldWindConfig, "max_extrapolation", 0.02, "how far from the nearest "
                 "odometry sample a wind sample may be when it cannot be interpolated (the "
                 "attitude turned at the odometry's angular velocity, the velocity over the "
                 "ground held); beyond, the world wind is STALE"),
    ParamSpec("orientation_covariance", True, "add the odometry's attitude covariance (pose "
              "covariance, rotation block) to the world wind's, to first order"),
    ParamSpec("world_frame", "", "frame_id of wind/world when no odometry sample gave one "
              "(the output is in the odometry's header.frame_id); empty: odom"),
    ParamSpec.of(WorldWindConfig, "estimate_lag", 0.34, "group delay d of the body-frame "
                 "wind estimate (the observers' about sum 1/p_i of their slowest poles, the "
                 "fusion's lambda / (1 - lambda) T): the odometry is taken at the wind "
                 "stamp minus d, so that a turning vehicle's estimate is rotated with the "
                 "attitude it was made in; the default is d of the default estimator "
                 "(1/8 + 1/80 + 1/300 + 0.995/0.005 x 1 ms): set it with your settings' "
                 "(config/paper_method.yaml: 0.29); 0: at the stamp"),
    ParamSpec.of(WorldWindConfig, "max_odometry", 10000, "odometry samples buffered while no "
                 "wind sample needs them", name="max_odometry_samples"),
    _qos_depth(),
)

#: The calibration tool (wind_calibrate; not a node: its block is ignored by the stack).
CALIBRATE = spec_table(
    ParamSpec("rotor", "", "rotor calibrated (empty: the first of rotor_names); the log's "
              "columns of its index i (current_i, omega_i, voltage_i) are used"),
    ParamSpec.of(SelectionConfig, "min_shaft_power", 20.0, "a steady segment is used when its "
                 "mean shaft power (drive torque x speed) is at least this: no windmilling, "
                 "current well above the telemetry's floor"),
    ParamSpec.of(SelectionConfig, "max_speed", 1.0e4, "... and its mean speed at most this "
                 "(e.g. 1047.2 = 10 000 rpm, for a motor whose resistance drifts as it heats "
                 "at high load)"),
    ParamSpec.of(SelectionConfig, "settle_time", 0.5, "a segment starts this long after a speed "
                 "step, a label change or a gap"),
    ParamSpec.of(SelectionConfig, "min_duration", 1.0, "shortest segment"),
    ParamSpec.of(SelectionConfig, "max_speed_span", 0.02, "largest (max - min) / mean of the "
                 "2 Hz low-passed speed over a used segment"),
    ParamSpec.of(SelectionConfig, "step_rate", 150.0, "the 2 Hz low-passed speed changing "
                 "faster than this is a speed step (segments lie between steps)"),
    ParamSpec.of(SelectionConfig, "max_advance_ratio", 1.5, "a segment whose label gives a "
                 "larger advance ratio is refused (a label that makes no sense)"),
    ParamSpec("degree", 3, "degree of the polynomial ln C_Q(J) (lowered until C_Q falls "
              "strictly over the table)", "-", Interval(1, 6)),
    ParamSpec("rpm_dependence", "auto", "C_Q's speed term ln C_Q = p(J) + k (rpm - rpm_0): "
              "'none', 'linear', or 'auto' (linear when it lowers the airspeed error of a "
              "left-out tunnel speed by 10 %; needs three or more speeds)",
              choices=("auto", "none", "linear")),
    ParamSpec("extrapolation", 0.1, "the table extends this far in J beyond the calibrated "
              "range, ln C_Q continued linearly (beyond it: OUT_OF_RANGE)", "-",
              Interval(0.0, 2.0)),
    ParamSpec("fit_inertia", True, "estimate J_w from the log's spin-up steps and set it "
              "(else the rotor's inertia is kept)"),
)

#: Parameters every rclpy node declares by itself.
RCLPY_PARAMETERS = frozenset({"use_sim_time", "start_type_description_service"})


def rotor_specs(rotor: str, names: tuple[str, ...] = tuple(ROTOR)) -> dict[str, ParamSpec]:
    """The rotor parameters ``names`` of ``rotor``, keyed by full name."""
    return {f"{rotor}.{n}": ROTOR[n] for n in names}


def observer_parameters(rotor_names, rotor: str) -> dict[str, ParamSpec]:
    """What an observer node declares: the rig, the observer's and its rotor's."""
    return {**RIG, **OBSERVER, **OBSERVER_NODE, **rotor_specs(rotor)}


def fusion_parameters(rotor_names, fused=None) -> dict[str, ParamSpec]:
    """What the fusion node declares: the rig, the fusion's and the fused rotors' axes,
    positions and spins (every rotor's if ``fused`` is None)."""
    specs = {**RIG, **FUSION, **FUSION_NODE}
    for name in rotor_names if fused is None else fused:
        specs.update(rotor_specs(name, ("axis", "position", "spin")))
    return specs


def player_parameters(rotor_names, rotor=None) -> dict[str, ParamSpec]:
    """What the log player declares: the rig and the player's."""
    return {**RIG, **PLAYER_NODE}


def wind_world_parameters(rotor_names, rotor=None) -> dict[str, ParamSpec]:
    """What the world-frame wind node declares: the rig and its own."""
    return {**RIG, **WIND_WORLD}


# ----------------------------------------------------------------------- values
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
    if kind in ("int", "double") and spec.interval is not None and (
            math.isnan(value) or value not in spec.interval):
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
