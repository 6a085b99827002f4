"""wind_replay: offline estimation of a logged run with the same core, no ROS graph.

    wind_replay --params-file P.yaml [--params-file MORE.yaml]
                --input LOG.csv|LOG.arrow|LOG.parquet|RUN.mcap
                --output EST.csv|EST.arrow|EST.parquet|EST.mcap [--namespace NS]
                [--cq-table CQ.csv] [--odometry ODOM.csv]

Input, by its name: a CSV log (or CSV.gz), the same columns as a binary table
(``.arrow`` / ``.feather``: Arrow IPC, or ``.parquet``; :mod:`..io.tables`), or a ROS 2
bag (``.mcap``, ``.db3``, or a rosbag2 directory with metadata.yaml).

* CSV or binary table: ``time`` [s] and, for each rotor i = 1..N (the order of ``rotor_names``),
  ``current_i`` [A] and ``omega_i`` [rad/s], optionally ``angle_i`` [rad] (needed for
  ``measurement: angle``) and ``voltage_i`` [V] (the bus voltage, needed for a rotor
  whose ``torque_input`` is ``electrical_power``; ``current_i`` is then the
  battery-side current); other columns are ignored. Parsed by pyarrow.
* Bag: the wind_msgs/MotorState topics ``<NS>/<rotor>/motor_state`` of the rotors of
  ``rotor_names`` (``--namespace NS``: the vehicle's namespace, as wind_stack's), read
  with the bag's own message definitions: one row per stamp (in the order the stamps
  first appear), ``voltage`` where MotorState has it. A rotor without a sample at a
  row's stamp is flagged there (INVALID_INPUT), as a bad CSV cell.

Output, by its name: a CSV, a binary table (``.arrow``, ``.feather``, ``.parquet``: the
CSV's columns, doubles as float64, statuses as int64), or a bag (``.mcap``, ``.db3``)
of what the nodes publish:
``<NS>/<rotor>/airflow`` (wind_msgs/RotorAirflow: stamp, frame and sequence of the
input sample; a CSV row k is sequence k and frame ``<rotor>``, as the simulator
publishes), ``<NS>/wind`` (wind_msgs/WindEstimate, frame ``body_frame``) and, unless
the fusion's ``publish_twist`` is false, ``<NS>/wind/twist``
(geometry_msgs/TwistWithCovarianceStamped), logged at the samples' stamps. The CSV:
``time``, per rotor ``counter_torque_i`` [N m],
``inflow_velocity_i`` [m/s], ``status_i``, then ``wind_speed`` [m/s],
``airflow_angle`` [rad], ``wind_speed_variance`` [m^2/s^2],
``airflow_angle_variance`` [rad^2], ``status``, the airflow velocity in the body
frame ``velocity_x``, ``velocity_y``, ``velocity_z`` [m/s], the direction the air comes
from ``azimuth``, ``elevation`` [rad] with ``azimuth_variance``, ``elevation_variance``
[rad^2], ``rotors_used`` (bit i: the i-th fused rotor's V_p was used), as in
wind_msgs/WindEstimate, and the velocity covariance's upper triangle
``velocity_covariance_xx``, ``_xy``, ``_xz``, ``_yy``, ``_yz``, ``_zz`` [m^2/s^2] (the
recorder's names); with odometry the wind over the ground (below); then per rotor
``thrust_i`` [N], ``thrust_variance_i`` [N^2] (as
wind_msgs/RotorAirflow: 0 and 1e6 for a table without a thrust coefficient). With the
rotors' ``position`` and ``spin`` given, the propulsion
wrench (as wind_msgs/WrenchEstimate) ``propulsion_force_x``, ``_y``, ``_z`` [N],
``propulsion_torque_x``, ``_y``, ``_z`` [N m], ``propulsion_status``, and the
diagonal of its covariance ``propulsion_force_variance_x``.. [N^2],
``propulsion_torque_variance_x``.. [N^2 m^2]; with ``drag_areas`` given, the wind force
(as wind_msgs/ForceEstimate) ``wind_force_x``, ``_y``, ``_z`` [N] and the upper triangle
of its covariance ``wind_force_covariance_xx``, ``_xy``, ``_xz``, ``_yy``, ``_yz``,
``_zz`` [N^2]. Doubles are written in their shortest exact form
(they read back bit for bit; a binary table holds the float64 values themselves).
A bag output has the topics above (not the world wind, thrust wrench or wind force columns).

Parameters are read from the params files as the nodes would read them (node
``<NS>/<rotor>/observer`` for each rotor, ``<NS>/fusion`` for the fusion). ``--cq-table``
replaces every rotor's C_Q with a CSV (``[rpm,] advance_ratio, torque_coefficient``,
or UIUC columns), read as each rotor's ``torque_coefficient_smoothing`` says. Rows
with non-numeric or empty cells are kept and flagged (status INVALID_INPUT); rows
whose time goes backwards are flagged the same way (the estimator rejects them); a
missing column, topic or file is an error (exit code 2).

With odometry (``--odometry ODOM.csv``, or ``odom_`` columns in a CSV log, as the
simulator writes them in its vehicle motion mode; columns:
:mod:`wind_vector_estimator.io.odometry_log`) the CSV output also has the wind over the
ground in the odom frame, as the wind_world node publishes it
(:mod:`wind_vector_estimator.cli.replay_world`); a bag output does not carry it.
"""

from __future__ import annotations

import argparse
import os
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from wind_vector_estimator.cli.replay_world import world_columns
from wind_vector_estimator.config.build import (
    drag_config,
    pipeline_config,
    rig_values,
    rotor_geometry,
    rotor_setup,
)
from wind_vector_estimator.config.loading import check_keys, merged, read_params_files
from wind_vector_estimator.config.schema import FUSION_NODE
from wind_vector_estimator.core.fusion.pipeline import WindPipeline
from wind_vector_estimator.core.rotor.thrust import ThrustModel
from wind_vector_estimator.core.status import WindStatus
from wind_vector_estimator.core.timebase import NS_PER_S
from wind_vector_estimator.core.validation import ConfigError
from wind_vector_estimator.core.vehicle.outputs import VehicleOutputs
from wind_vector_estimator.io.bag import is_bag, read_motor_bag, write_estimate_bag
from wind_vector_estimator.io.motor_log import LogError, read_motor_log
from wind_vector_estimator.io.tables import COVARIANCE_COLUMNS, COVARIANCE_INDEX, write_table
from wind_vector_estimator.ros.runtime.components import stack_nodes

#: The velocity covariance's upper triangle: column suffixes and row-major indices.


def _stamps(t: np.ndarray) -> np.ndarray:
    """Integer-nanosecond stamps as the nodes see them. A row whose time is not a
    number (flagged by the rotor estimators already) takes the previous row's stamp,
    so the fusion treats it as late and holds the last numbers."""
    good = np.isfinite(t)
    idx = np.maximum.accumulate(np.where(good, np.arange(len(t)), -1)) if len(t) else \
        np.zeros(0, int)
    filled = np.where(idx >= 0, t[np.maximum(idx, 0)], 0.0)
    return np.rint(filled * NS_PER_S).astype(np.int64)


def namespaced(ns: str, name: str) -> str:
    """The node ``name`` in the vehicle namespace ``ns`` (as wind_stack names it)."""
    ns = ns.strip("/")
    return f"/{ns}/{name}" if ns else f"/{name}"


def read_input(path: str, names: list[str], need_angle: bool, need_voltage: list[int],
               namespace: str):
    """(columns, stamps [ns], per-rotor sequence and frame, bad count, note) of a CSV log
    or a bag."""
    if is_bag(path):
        bag = read_motor_bag(path, names, namespace)
        lacking = [names[i - 1] for i in need_voltage if f"voltage_{i}" not in bag.columns]
        if lacking:
            raise LogError(f"{path}: rotors {', '.join(lacking)} need the bus voltage "
                           "(torque_input electrical_power), and this bag's MotorState has "
                           "no voltage field")
        note = [f"{bag.missing} rotor samples missing (flagged)"] if bag.missing else []
        if bag.duplicates:
            note.append(f"{bag.duplicates} repeated samples dropped")
        return bag.columns, bag.stamps, bag.sequence, bag.frame_id, bag.missing, note
    columns, bad = read_motor_log(Path(path), len(names), need_angle, need_voltage)
    n = len(columns["time"])
    # as the simulator publishes them: sequence = row, frame = the rotor's name
    sequence = {r: np.arange(n, dtype=np.int64) for r in names}
    note = [f"{bad} non-numeric cells flagged"] if bad else []
    return columns, _stamps(columns["time"]), sequence, {r: r for r in names}, bad, note


def replay(params_files: list[str], input_path: str, output_path: str,
           cq_table: str | None = None, namespace: str = "", odometry: str | None = None
           ) -> dict[str, float]:
    """Run the estimator over a log; returns a summary (rows, bad cells, status counts)."""
    blocks = read_params_files(params_files)
    ns = "/" + namespace.strip("/") if namespace.strip("/") else ""
    fusion_values = merged(blocks, namespaced(ns, "fusion"))
    names = rig_values(fusion_values)["rotor_names"]
    check_keys(blocks, stack_nodes(ns, names))
    setups = [rotor_setup(merged(blocks, namespaced(ns, f"{n}/observer")), n, cq_table)
              for n in names]
    config = pipeline_config(fusion_values)
    need_angle = any(s.measurement == "angle" for s in setups)
    need_voltage = [i for i, s in enumerate(setups, start=1) if s.observer.drive.needs_voltage]
    columns, stamps, sequence, frames, bad, note = read_input(
        input_path, names, need_angle, need_voltage, ns)
    t = columns["time"]
    def rotor(i: int) -> dict[str, np.ndarray]:
        setup = setups[i - 1]
        # No angle column: no encoder angle (NaN), so "auto" uses the speed measurement.
        out = setup.estimator().process_batch(
            t, columns[f"current_{i}"], columns[f"omega_{i}"], columns.get(f"angle_{i}"),
            columns.get(f"voltage_{i}"))
        out.update(ThrustModel(setup.thrust).loads_batch(
            out["angular_velocity"], out["advance_ratio"], out["inflow_velocity_variance"],
            out["status"]))
        return out

    # The rotors are independent: one thread per core (numpy releases the GIL in the
    # long array operations), the same numbers as one after the other.
    with ThreadPoolExecutor(max(1, min(len(setups), os.cpu_count() or 1))) as pool:
        rotor_out = dict(zip(names, pool.map(rotor, range(1, len(setups) + 1)), strict=True))
    wind = WindPipeline(config).run_batch(stamps, [rotor_out[r] for r in config.rotors])
    # the wind over the ground, into a CSV output: from --odometry, or a CSV log's odom_
    # columns (a bag output carries the nodes' topics without it)
    if odometry is not None and is_bag(output_path):
        raise LogError(f"--odometry: the wind over the ground is written to a CSV output "
                       f"only, not to {output_path}")
    world = None if is_bag(output_path) or (odometry is None and is_bag(input_path)) else \
        world_columns(blocks, stamps, wind, input_path, odometry)
    if world is not None and world[2]:
        note.append(f"{world[2]} bad odometry rows skipped")
    if is_bag(output_path):
        twist = fusion_values.get("publish_twist", FUSION_NODE["publish_twist"].default)
        write_estimate_bag(output_path, stamps, {
            r: {**rotor_out[r], "sequence": sequence[r], "frame_id": frames[r]}
            for r in names}, wind, rig_values(fusion_values)["body_frame"], ns, bool(twist))
    else:
        write_csv(output_path, t, names, rotor_out, wind, world,
                  _vehicle_columns(fusion_values, config, names, rotor_out, wind))
    statuses = np.bincount(wind["status"].astype(int), minlength=len(WindStatus))
    return {"rows": len(t), "bad_cells": bad, "note": ", ".join(note),
            **{f"wind_status_{k}": int(c) for k, c in enumerate(statuses)},
            "bad_odometry_rows": world[2] if world is not None else 0}


def write_csv(path: str, t: np.ndarray, names: list[str], rotor_out: dict, wind: dict,
              world=None, vehicle=([], [])) -> None:
    """The estimate table, CSV or binary by ``path``'s suffix (columns: the module
    docstring), with ``world`` (header, columns)
    appended when there is odometry, then the thrusts and ``vehicle`` (header, columns)."""
    header = ["time"]
    cols = [t]
    for i, name in enumerate(names, start=1):
        r = rotor_out[name]
        header += [f"counter_torque_{i}", f"inflow_velocity_{i}", f"status_{i}"]
        cols += [r["counter_torque"], r["inflow_velocity"], r["status"]]
    header += ["wind_speed", "airflow_angle", "wind_speed_variance", "airflow_angle_variance",
               "status", "velocity_x", "velocity_y", "velocity_z", "azimuth", "elevation",
               "azimuth_variance", "elevation_variance", "rotors_used",
               *(f"velocity_covariance_{c}" for c in COVARIANCE_COLUMNS)]
    cov = wind["velocity_covariance"]
    cols += [wind["speed"], wind["angle"], wind["speed_variance"], wind["angle_variance"],
             wind["status"], *wind["velocity"].T, wind["azimuth"], wind["elevation"],
             wind["azimuth_variance"], wind["elevation_variance"], wind["rotors_used"],
             *(cov[:, k] for k in COVARIANCE_INDEX)]
    if world is not None:
        header += world[0]
        cols += world[1]
    for i, name in enumerate(names, start=1):
        header += [f"thrust_{i}", f"thrust_variance_{i}"]
        cols += [rotor_out[name]["thrust"], rotor_out[name]["thrust_variance"]]
    header += vehicle[0]
    cols += vehicle[1]
    write_table(path, header, cols, integer=[h for h in header if h.startswith("status")]
                + ["rotors_used", "world_status", "world_extrapolated"]
                + (["propulsion_status"] if "propulsion_status" in header else []))


def _vehicle_columns(fusion_values, config, names, rotor_out, wind):
    """The propulsion wrench and wind force columns (none of what is not configured)."""
    geometry = rotor_geometry(fusion_values, config.rotors) \
        if set(config.rotors) == set(names) else None
    vehicle = VehicleOutputs(geometry, drag_config(fusion_values))
    header, cols = [], []
    if geometry is not None:
        status, w, var = vehicle.wrench_of_rotors(rotor_out, variances_only=True)
        header += [f"propulsion_{q}_{c}" for q in ("force", "torque") for c in "xyz"]
        header += ["propulsion_status"]
        header += [f"propulsion_{q}_variance_{c}" for q in ("force", "torque") for c in "xyz"]
        cols += [*w.T, status, *var.T]
    if vehicle.drag is not None:
        _, f, fcov = _in_parts(vehicle.force_batch, wind)
        flat = fcov.reshape(len(f), 9)
        header += [f"wind_force_{c}" for c in "xyz"]
        header += [f"wind_force_covariance_{c}" for c in COVARIANCE_COLUMNS]
        cols += [*f.T, *(flat[:, k] for k in COVARIANCE_INDEX)]
    return header, cols


def _in_parts(function, wind: dict[str, np.ndarray], rows: int = 20_000):
    """``function`` (a row-by-row batch function of the wind arrays, returning a tuple of
    arrays) over parts of ``wind`` on a thread per core, the parts' results joined: the
    numbers of one call."""
    n = len(wind["status"])
    starts = list(range(0, n, rows)) or [0]
    parts = [{k: v[a:a + rows] for k, v in wind.items()} for a in starts]
    with ThreadPoolExecutor(max(1, min(len(parts), os.cpu_count() or 1))) as pool:
        results = list(pool.map(function, parts))
    return tuple(np.concatenate(r) for r in zip(*results, strict=True))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="wind_replay", description="Offline wind estimation of a logged run "
        "(same core as the nodes, no ROS graph).")
    parser.add_argument("--params-file", action="append", required=True,
                        help="ROS 2 params YAML (repeatable; later files override)")
    parser.add_argument("--input", required=True, help="log CSV (or .csv.gz, .arrow, "
                        ".feather, .parquet): time, "
                        "current_i, omega_i [, angle_i] [, voltage_i]; or a ROS 2 bag "
                        "(.mcap, .db3, or a rosbag2 directory) with <rotor>/motor_state")
    parser.add_argument("--output", required=True, help="estimates to write: CSV, "
                        ".arrow/.feather or .parquet, or a bag (.mcap, .db3) of the nodes' "
                        "topics")
    parser.add_argument("--namespace", default="", help="the vehicle's namespace: of the "
                        "bag's topics and of the nodes in the params files (as wind_stack's)")
    parser.add_argument("--cq-table", help="C_Q CSV replacing every rotor's table")
    parser.add_argument("--odometry", help="odometry CSV (time, orientation_x/y/z/w, "
                        "velocity_x/y/z in the body frame, optional covariances): also "
                        "write the wind over the ground (world_* columns)")
    args = parser.parse_args(argv)
    try:
        summary = replay(args.params_file, args.input, args.output, args.cq_table,
                         args.namespace, args.odometry)
    except (ConfigError, LogError, OSError) as exc:
        print(f"wind_replay: error: {exc}", file=sys.stderr)
        return 2
    note = f", {summary['note']}" if summary["note"] else ""
    print(f"wind_replay: {summary['rows']} samples -> {args.output}{note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
