"""wind_calibrate: a propeller's C_Q table (and the rotor's inertia) from a wind-tunnel log.

    wind_calibrate --params-file P.yaml [--params-file MORE.yaml] --input LOG.csv[.gz] \\
                   --output-dir DIR

LOG has wind_replay's input columns (``time``, ``current_i``, ``omega_i``, and
``voltage_i`` for the electrical power input; ``angle_i`` optional) and the truth:
``airspeed`` [m/s], the tunnel's airspeed, axial to the rotor unless
``airflow_angle`` [rad] gives the angle between the rotor's axis and the flow (then
V_p = V cos(w a + psi), eq. 18). NaN labels mark rows without a truth (not used).

What it does, with the same core as the estimator (settings: the ``/**/wind_calibrate``
block of the params, README "Parameters"):

1. runs the rotor's estimator over the log (the rotor of parameter ``rotor``, the
   first by default): its counter-torque Q_hat and speed omega_hat, exactly what the
   estimator will invert;
2. finds the steady segments and selects the usable ones
   (:mod:`~wind_vector_estimator.core.calibration.segments`);
3. with ``fit_inertia``, estimates J_w from the spin-up steps
   (:mod:`~wind_vector_estimator.core.calibration.inertia`) and reruns the estimator
   with it;
4. fits ln C_Q(J [, rpm]) for airspeed accuracy
   (:mod:`~wind_vector_estimator.core.calibration.torque_map`), with the speed term
   where the data support it; with an ``airflow_angle`` column that varies, the map is
   fitted on the axial segments and (w, psi) of eq. 18 on the others;
5. writes ``DIR/torque_coefficient.csv``, ``DIR/calibrated.yaml`` (a params overlay
   that points at the table and sets every fitted parameter: pass it after P.yaml to
   wind_replay, wind_stack or the nodes), ``DIR/report.md`` (selection, fit, residuals
   per operating point) and the figures ``DIR/torque_coefficient.png``,
   ``DIR/residuals.png``.

It refuses, with a message and exit code 2, a log it cannot calibrate from: missing
columns, no steady segment that passes the selection, one airspeed only.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from wind_vector_estimator.config.build import fused_rotors, rig_values, rotor_setup
from wind_vector_estimator.config.loading import check_keys, merged, read_params_files
from wind_vector_estimator.config.schema import CALIBRATE, FUSION, with_defaults
from wind_vector_estimator.core.calibration.fits import fit_angular_sensitivity
from wind_vector_estimator.core.calibration.inertia import (
    SPEED_FILTER,
    InertiaEstimate,
    step_inertia,
)
from wind_vector_estimator.core.calibration.segments import (
    Segment,
    SelectionConfig,
    find_segments,
    lowpass,
    segment_mask,
)
from wind_vector_estimator.core.calibration.torque_map import (
    CalibrationError,
    TorqueMapFit,
    choose_rpm_dependence,
    fit_torque_map,
)
from wind_vector_estimator.core.propeller.characteristic import CoefficientMap
from wind_vector_estimator.core.rotor.drive import DriveTorque
from wind_vector_estimator.core.status import RotorStatus
from wind_vector_estimator.core.validation import ConfigError
from wind_vector_estimator.io.motor_log import LogError, read_motor_log
from wind_vector_estimator.io.tables import write_table
from wind_vector_estimator.ros.runtime.components import stack_nodes

#: The node name of the calibration settings' block (``/**/wind_calibrate``).
NODE = "/wind_calibrate"
#: An airflow angle of at most this magnitude counts as axial [rad].
AXIAL_ANGLE = 0.02
#: Observer statuses whose Q_hat and omega_hat are estimates (not held or converging).
_NOT_ESTIMATES = (RotorStatus.INVALID_INPUT, RotorStatus.CONVERGING, RotorStatus.STALLED)


@dataclass(frozen=True)
class OperatingPoint:
    """A used segment's means and the calibrated map's residuals there."""

    segment: Segment
    airflow_angle: float          # [rad]
    inflow_velocity: float        # V_p label [m/s]
    advance_ratio: float          # [-]
    rpm: float                    # [rpm]
    torque_coefficient: float     # mean c of the samples [-]
    fitted: float                 # the map's C_Q at (J, rpm) [-]
    estimated_inflow: float       # V_p from inverting the written table at c [m/s]
    elasticity: float             # E = -d ln C_Q / d ln J [-]
    axial: bool                   # used for the C_Q fit


@dataclass(frozen=True)
class Calibration:
    """Everything wind_calibrate found (the report's content)."""

    rotor: str
    input: str
    settings: dict
    segments: list[Segment]
    points: list[OperatingPoint]
    fit: TorqueMapFit
    rpm_choice: tuple[bool, dict]
    inertia: InertiaEstimate | None
    inertia_used: float
    sensitivity: tuple[float, float] | None
    torque_coefficient_std: float
    table_path: Path
    samples: dict[str, np.ndarray]   # the fitted samples: J, c, rpm, label (for figures)
    diameter: float


def _estimate(setup, t, current, omega, angle, voltage) -> dict[str, np.ndarray]:
    return setup.estimator().process_batch(t, current, omega, angle, voltage)


def _sensitivity(blocks, rotor: str) -> tuple[float, float]:
    """(w, psi) of eq. 18 the params give the rotor."""
    values = merged(blocks, "/fusion")
    f = with_defaults(FUSION, values)
    rotors = fused_rotors(values)
    if rotor in rotors and f["rotor_sensitivity_gains"]:
        w = f["rotor_sensitivity_gains"][rotors.index(rotor)]
    else:
        w = f["sensitivity_gain"]
    if rotor in rotors and f["rotor_sensitivity_phases"]:
        psi = f["rotor_sensitivity_phases"][rotors.index(rotor)]
    else:
        psi = f["sensitivity_phase"]
    return w, psi


def calibrate(params_files: list[str], input_path: str, output_dir: str) -> Calibration:
    """Run the calibration (module docstring); ConfigError/LogError/CalibrationError."""
    blocks = read_params_files(params_files)
    names = rig_values(merged(blocks, "/fusion"))["rotor_names"]
    nodes = stack_nodes("", names)
    nodes[NODE] = set(CALIBRATE)
    check_keys(blocks, nodes)
    settings = with_defaults(CALIBRATE, merged(blocks, NODE))
    rotor = settings["rotor"] or names[0]
    if rotor not in names:
        raise ConfigError(f"parameter 'rotor' = {rotor!r}: not in 'rotor_names' {names}")
    index = names.index(rotor) + 1
    values = dict(merged(blocks, f"/{rotor}/observer"))
    setup = rotor_setup(values, rotor)
    rig = rig_values(values)
    period, rho, diameter = rig["sample_period"], rig["air_density"], setup.inflow.diameter
    selection = SelectionConfig(**{f.name: settings[f.name] for f in fields(SelectionConfig)})
    drive = setup.observer.drive
    columns, _ = read_motor_log(Path(input_path), len(names), setup.measurement == "angle",
                                [index] if drive.needs_voltage else [],
                                extra=["airflow_angle"], need_extra=["airspeed"])
    t, current, omega = columns["time"], columns[f"current_{index}"], columns[f"omega_{index}"]
    voltage, angle = columns.get(f"voltage_{index}"), columns.get(f"angle_{index}")
    airspeed = columns["airspeed"]
    flow_angle = columns.get("airflow_angle", np.zeros_like(t))
    gain, phase = _sensitivity(blocks, rotor)
    inflow_label = airspeed * np.cos(gain * np.abs(flow_angle) + phase)
    motor = setup.observer.motor
    torque = DriveTorque(drive, motor.torque_constant, motor.coulomb_friction)
    shaft_power = torque.torque_batch(current, omega, voltage) * omega

    est = _estimate(setup, t, current, omega, angle, voltage)
    valid = ~np.isin(est["status"], _NOT_ESTIMATES)
    segments, in_step = find_segments(t, omega, shaft_power, inflow_label, diameter, period,
                                      selection, valid)
    used = [s for s in segments if s.used]
    if not used:
        reasons = {}
        for s in segments:
            for r in s.rejected:
                reasons[r] = reasons.get(r, 0) + 1
        raise CalibrationError(
            f"no steady segment passes the selection ({len(segments)} steady segments found"
            + (", refused for " + ", ".join(f"{k}: {v}" for k, v in reasons.items())
               if reasons else "") + "): nothing to calibrate from")
    speeds = sorted({round(float(np.mean(airspeed[s.start:s.stop])), 6) for s in used})
    if len(speeds) < 2:
        raise CalibrationError(
            f"the used segments have one airspeed only ({speeds[0]:g} m/s): C_Q(J) from one "
            "tunnel speed cannot tell the advance ratio from the rotor speed; give two or "
            "more airspeeds")

    inertia = None
    inertia_used = motor.inertia
    if settings["fit_inertia"]:
        u_f = torque.torque_batch(current, lowpass(omega, period, SPEED_FILTER),
                                  None if voltage is None else
                                  lowpass(voltage, period, SPEED_FILTER))
        inertia = step_inertia(t, u_f, omega, in_step, segments, period)
        if inertia.inertia is not None:
            inertia_used = inertia.inertia
            values[f"{rotor}.inertia"] = inertia_used
            setup = rotor_setup(values, rotor)
            est = _estimate(setup, t, current, omega, angle, voltage)
            valid = ~np.isin(est["status"], _NOT_ESTIMATES)

    mask = segment_mask(segments, len(t)) & valid
    n_hat = est["angular_velocity"] / (2.0 * math.pi)
    with np.errstate(divide="ignore", invalid="ignore"):
        c = est["counter_torque"] / (rho * n_hat ** 2 * diameter ** 5)
        J = inflow_label / (n_hat * diameter)
    rpm = 60.0 * n_hat
    angles = np.array([float(np.mean(np.abs(flow_angle[s.start:s.stop]))) for s in used])
    axial_segments = [s for s, a in zip(used, angles, strict=True) if a <= AXIAL_ANGLE]
    oblique = len(axial_segments) < len(used)
    axial_speeds = {round(float(np.mean(airspeed[s.start:s.stop])), 6) for s in axial_segments}
    fit_on = axial_segments if oblique and len(axial_speeds) >= 2 else used
    fit_mask = segment_mask(fit_on, len(t)) & mask
    margin = settings["extrapolation"]
    args = (J[fit_mask], c[fit_mask], rpm[fit_mask])
    if settings["rpm_dependence"] == "auto":
        rpm_choice = choose_rpm_dependence(*args, airspeed[fit_mask], diameter,
                                           settings["degree"], margin)
    else:
        rpm_choice = (settings["rpm_dependence"] == "linear", {})
    fit = fit_torque_map(*args, diameter, settings["degree"], rpm_choice[0], margin)

    out = Path(output_dir)
    out.mkdir(parents=True, exist_ok=True)
    table_path = (out / "torque_coefficient.csv").resolve()
    rows = fit.table(margin)
    header = (["rpm"] if "rpm" in rows else []) + ["advance_ratio", "torque_coefficient"]
    write_table(table_path, header, [rows[h] for h in header])
    table = CoefficientMap.from_csv(table_path, smoothing="none")

    points = []
    for s in used:
        sel = slice(s.start, s.stop)
        ok = mask[sel]
        if not ok.any():
            continue
        Jm, cm, rm = (float(np.mean(x[sel][ok])) for x in (J, c, rpm))
        nm = rm / 60.0
        J_est = float(table.invert_scalar(cm, rm)[0])
        points.append(OperatingPoint(
            s, float(np.mean(flow_angle[sel])), float(np.mean(inflow_label[sel])), Jm, rm, cm,
            float(fit.torque_coefficient(Jm, rm)), nm * diameter * J_est,
            float(fit.elasticity(Jm)), s in fit_on))
    fitted = [p for p in points if p.axial]
    cq_std = float(np.sqrt(np.mean([(p.torque_coefficient - p.fitted) ** 2 for p in fitted])))

    sensitivity = None
    if oblique and fit_on is not used:  # eq. 18 from every operating point's V_p / V
        a = np.array([abs(p.airflow_angle) for p in points])
        speed = np.array([float(np.mean(airspeed[p.segment.start:p.segment.stop]))
                          for p in points])
        try:
            s = fit_angular_sensitivity(a, np.array([p.estimated_inflow for p in points]) / speed)
            sensitivity = (s.gain, s.phase)
        except ValueError:
            sensitivity = None
    samples = {"advance_ratio": J[fit_mask], "torque_coefficient": c[fit_mask],
               "rpm": rpm[fit_mask], "airspeed": airspeed[fit_mask]}
    result = Calibration(rotor, str(input_path), settings, segments, points, fit, rpm_choice,
                         inertia, inertia_used, sensitivity, cq_std, table_path, samples,
                         diameter)
    _write_overlay(out / "calibrated.yaml", result, len(fused_rotors(merged(blocks,
                                                                           "/fusion"))))
    from wind_vector_estimator.cli.calibration_report import write_figures, write_report

    write_report(out / "report.md", result)
    write_figures(out, result)
    return result


def _write_overlay(path: Path, cal: Calibration, n_fused: int) -> None:
    lines = [
        f"# Written by wind_calibrate from {cal.input}: the calibration of {cal.rotor}.",
        "# Use it after the rig's params file:",
        "#   wind_replay --params-file RIG.yaml --params-file calibrated.yaml ...",
        f"# What was selected and fitted: {path.parent.resolve() / 'report.md'}",
        "",
        "/**:",
        "  ros__parameters:",
        f"    {cal.rotor}:",
        f'      torque_coefficient_table: "{cal.table_path}"',
        '      torque_coefficient_smoothing: "none"   # a fitted curve: used as given',
    ]
    if cal.inertia is not None and cal.inertia.inertia is not None:
        lines.append(f"      inertia: {cal.inertia_used!r}   # J_w [kg m^2], median of "
                     f"{len(cal.inertia.steps)} spin-up steps")
    lines += [
        "",
        "/**/observer:",
        "  ros__parameters:",
        f"    torque_coefficient_std: {cal.torque_coefficient_std!r}   # rms C_Q residual of "
        "the operating points [-]",
    ]
    if cal.sensitivity is not None:
        gain, phase = cal.sensitivity
        lines += ["", "/**/fusion:", "  ros__parameters:"]
        if n_fused == 1:
            lines += [f"    sensitivity_gain: {gain!r}   # w of eq. 18",
                      f"    sensitivity_phase: {phase!r}   # psi of eq. 18 [rad]"]
        else:
            lines += [f"    # {cal.rotor}: w = {gain!r}, psi = {phase!r} [rad] (eq. 18); set "
                      "rotor_sensitivity_gains/_phases for every fused rotor"]
    path.write_text("\n".join(lines) + "\n")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="wind_calibrate", description="Calibrate a propeller's C_Q table (and the rotor's "
        "inertia) from a wind-tunnel log with the estimator's own observer.")
    parser.add_argument("--params-file", action="append", required=True,
                        help="ROS 2 params YAML of the rig (repeatable; later files override)")
    parser.add_argument("--input", required=True, help="log CSV (or .csv.gz): wind_replay's "
                        "columns plus airspeed [m/s] (and optionally airflow_angle [rad])")
    parser.add_argument("--output-dir", required=True, help="directory for the table, the "
                        "params overlay calibrated.yaml, report.md and figures")
    args = parser.parse_args(argv)
    try:
        cal = calibrate(args.params_file, args.input, args.output_dir)
    except (ConfigError, LogError, CalibrationError, OSError) as exc:
        print(f"wind_calibrate: error: {exc}", file=sys.stderr)
        return 2
    used = [s for s in cal.segments if s.used]
    lo, hi = cal.fit.advance_ratio_range
    print(f"wind_calibrate: {cal.rotor}: {len(used)} of {len(cal.segments)} steady segments "
          f"used, J {lo:.3f}-{hi:.3f}, C_Q rms {100 * cal.fit.residual_std:.2f} %"
          + (f", J_w {cal.inertia_used:.3g} kg m^2" if cal.inertia and cal.inertia.inertia
             else "") + f" -> {Path(args.output_dir) / 'calibrated.yaml'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
