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
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path

import numpy as np

from wind_vector_estimator.cli.replay_world import log_has_odometry, world_columns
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
from wind_vector_estimator.io.tables import (
    COVARIANCE_COLUMNS,
    COVARIANCE_INDEX,
    TableWriter,
    write_table,
)
from wind_vector_estimator.ros.runtime.components import stack_nodes


def _stamps(t: np.ndarray) -> np.ndarray:
    """Integer-nanosecond stamps as the nodes see them. A row whose time is not a
    number (flagged by the rotor estimators already) takes the previous row's stamp,
    so the fusion treats it as late and holds the last numbers."""
    good = np.isfinite(t)
    if good.all():  # the usual log: no fill
        return np.rint(t * NS_PER_S).astype(np.int64)
    idx = np.maximum.accumulate(np.where(good, np.arange(len(t)), -1))
    filled = np.where(idx >= 0, t[np.maximum(idx, 0)], 0.0)
    return np.rint(filled * NS_PER_S).astype(np.int64)


def namespaced(ns: str, name: str) -> str:
    """The node ``name`` in the vehicle namespace ``ns`` (as wind_stack names it)."""
    ns = ns.strip("/")
    return f"/{ns}/{name}" if ns else f"/{name}"


def read_input(path: str, names: list[str], need_angle: bool, need_voltage: list[int],
               namespace: str):
    """(columns, stamps [ns], per-rotor sequence (None: the row) and frame, bad count,
    note) of a CSV log or a bag."""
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
    # read-only views of an Arrow log's map: the estimators copy what they use, a chunk
    # at a time
    columns, bad = read_motor_log(Path(path), len(names), need_angle, need_voltage,
                                  writable=False)
    # as the simulator publishes them: sequence = row (None: made for a bag output only,
    # in replay()), frame = the rotor's name
    note = [f"{bad} non-numeric cells flagged"] if bad else []
    return columns, _stamps(columns["time"]), None, {r: r for r in names}, bad, note


#: Rows per chunk: the log is estimated and its estimates written chunk after chunk (the
#: estimators carry their state from one chunk to the next: any chunk size gives the same
#: numbers, tested), so memory stays bounded and the arrays stay in the CPU's caches.
CHUNK_ROWS = 32_768


def replay(params_files: list[str], input_path: str, output_path: str,
           cq_table: str | None = None, namespace: str = "", odometry: str | None = None,
           chunk_rows: int | None = None) -> dict[str, float]:
    """Run the estimator over a log; returns a summary (rows, bad cells, status counts).
    ``chunk_rows``: rows per chunk (default :data:`CHUNK_ROWS`; the numbers do not depend
    on it)."""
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
    bag_out = is_bag(output_path)
    if odometry is not None and bag_out:
        raise LogError(f"--odometry: the wind over the ground is written to a CSV output "
                       f"only, not to {output_path}")
    columns, stamps, sequence, frames, bad, note = read_input(
        input_path, names, need_angle, need_voltage, ns)
    # the wind over the ground, into a CSV output: from --odometry, or a CSV log's odom_
    # columns (a bag output carries the nodes' topics without it)
    world = not bag_out and (odometry is not None or (
        not is_bag(input_path) and log_has_odometry(input_path)))
    # (a bag carries no wrench or wind force columns)
    run = _Run(names, setups, config, None if bag_out else _Vehicle(fusion_values, config,
                                                                     names), columns, stamps)
    # Chunks are written as they come; a bag or the world wind (the odometry's merge
    # over the whole log) needs the whole log's estimates first.
    whole = bag_out or world
    parts, bad_odometry = [], 0
    writer, written = None, None
    # the table is written on a thread of its own (pyarrow releases the GIL), one chunk
    # at a time, while the next chunk is estimated (the first chunk's header opens it)
    with ThreadPoolExecutor(1) as writing:
        try:
            for rows, rotor_out, wind, vehicle in run.chunks(
                    max(1, int(chunk_rows or CHUNK_ROWS))):
                if whole:
                    parts.append((rotor_out, wind, vehicle.result()))
                    continue
                if written is not None:
                    written.result()
                if writer is None:
                    head, tail = _table_columns(columns["time"][rows], names, rotor_out,
                                                wind, vehicle.result())
                    writer = TableWriter(output_path, [h for h, _ in head + tail],
                                         integer=_integer_columns(head + tail))
                written = writing.submit(_write_chunk, writer, columns["time"][rows], names,
                                         rotor_out, wind, vehicle)
            if written is not None:
                written.result()
        finally:
            if written is not None:
                written.exception()  # waits for a write in flight (its error: result())
            if writer is not None:
                writer.close()
    if whole:
        rotor_out = {r: _joined([p[0][r] for p in parts]) for r in names}
        wind = _joined([p[1] for p in parts])
        vehicle = [np.concatenate(c) for c in zip(*(p[2][1] for p in parts), strict=True)]
        vehicle = (parts[0][2][0], vehicle)
        if bag_out:
            twist = fusion_values.get("publish_twist", FUSION_NODE["publish_twist"].default)
            write_estimate_bag(output_path, stamps, {
                r: {**rotor_out[r], "frame_id": frames[r], "sequence": sequence[r]
                    if sequence is not None else np.arange(len(stamps), dtype=np.int64)}
                for r in names}, wind, rig_values(fusion_values)["body_frame"], ns,
                bool(twist))
        else:
            ground = world_columns(blocks, stamps, wind, input_path, odometry)
            bad_odometry = ground[2]
            if bad_odometry:
                note.append(f"{bad_odometry} bad odometry rows skipped")
            write_csv(output_path, columns["time"], names, rotor_out, wind, ground, vehicle)
    return {"rows": len(stamps), "bad_cells": bad, "note": ", ".join(note),
            **{f"wind_status_{k}": int(c) for k, c in enumerate(run.wind_statuses)},
            "bad_odometry_rows": bad_odometry}


class _Run:
    """The estimators over a log's columns, chunk after chunk (:meth:`chunks`)."""

    def __init__(self, names, setups, config, vehicle, columns, stamps):
        self.names = names
        self.estimators = [s.estimator() for s in setups]
        self.thrusts = [ThrustModel(s.thrust) for s in setups]
        self.pipeline = WindPipeline(config)
        self.fused = config.rotors
        self.vehicle = vehicle
        self.columns, self.stamps = columns, stamps
        self.wind_statuses = np.zeros(len(WindStatus), dtype=np.int64)

    def rotor(self, i: int, rows: slice) -> dict[str, np.ndarray]:
        """Rotor i's (0-based) estimates and loads of the log's ``rows``."""
        c = self.columns
        angle, voltage = c.get(f"angle_{i + 1}"), c.get(f"voltage_{i + 1}")
        # No angle column: no encoder angle (NaN), so "auto" uses the speed measurement.
        out = self.estimators[i].process_batch(
            c["time"][rows], c[f"current_{i + 1}"][rows], c[f"omega_{i + 1}"][rows],
            None if angle is None else angle[rows], None if voltage is None else voltage[rows])
        out.update(self.thrusts[i].loads_batch(
            out["angular_velocity"], out["advance_ratio"], out["inflow_velocity_variance"],
            out["status"]))
        return out

    def chunks(self, size: int):
        """(rows (a slice), rotor estimates by name, wind, vehicle (a future of
        (header, columns))) of each chunk of ``size`` rows in order (one empty chunk for an
        empty log). The rotors are independent: they run on a thread per core (the
        kernels release the GIL), the next chunk's while this one's wind is fused; the
        vehicle outputs of a chunk (row by row; none without ``vehicle``) go to the same
        threads."""
        n = len(self.stamps)
        starts = list(range(0, n, size)) or [0]
        rotors = range(len(self.estimators))
        with ThreadPoolExecutor(max(1, min(len(rotors), os.cpu_count() or 1))) as pool:
            def submit(a: int) -> list:
                return [pool.submit(self.rotor, i, slice(a, a + size)) for i in rotors]

            pending = submit(starts[0])
            for k, a in enumerate(starts):
                outs = [f.result() for f in pending]
                if k + 1 < len(starts):
                    pending = submit(starts[k + 1])
                by_name = dict(zip(self.names, outs, strict=True))
                rows = slice(a, a + size)
                wind = self.pipeline.run_batch(self.stamps[rows],
                                               [by_name[r] for r in self.fused])
                self.wind_statuses += np.bincount(wind["status"].astype(np.int64),
                                                  minlength=len(WindStatus))
                if self.vehicle is None:
                    vehicle = Future()
                    vehicle.set_result(([], []))
                else:
                    vehicle = pool.submit(self.vehicle.columns, by_name, wind)
                yield rows, by_name, wind, vehicle


def _write_chunk(writer: TableWriter, t: np.ndarray, names: list[str], rotor_out: dict,
                 wind: dict, vehicle) -> None:
    """A chunk's table columns into ``writer``, once its vehicle outputs (a future) are
    done."""
    head, tail = _table_columns(t, names, rotor_out, wind, vehicle.result())
    writer.write([c for _, c in head + tail])


def _joined(parts: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """Dicts of arrays (the chunks of one stream) joined key by key."""
    return parts[0] if len(parts) == 1 else {
        k: np.concatenate([p[k] for p in parts]) for k in parts[0]}


def _table_columns(t: np.ndarray, names: list[str], rotor_out: dict, wind: dict,
                   vehicle=([], [])) -> tuple[list, list]:
    """The estimate table's columns (name, array) before the world wind's place (time, the
    rotors, the wind) and after it (the thrusts and ``vehicle`` (header, columns))."""
    head = [("time", t)]
    for i, name in enumerate(names, start=1):
        r = rotor_out[name]
        head += [(f"counter_torque_{i}", r["counter_torque"]),
                 (f"inflow_velocity_{i}", r["inflow_velocity"]), (f"status_{i}", r["status"])]
    cov = wind["velocity_covariance"]
    velocity = wind["velocity"]
    head += [("wind_speed", wind["speed"]), ("airflow_angle", wind["angle"]),
             ("wind_speed_variance", wind["speed_variance"]),
             ("airflow_angle_variance", wind["angle_variance"]), ("status", wind["status"]),
             ("velocity_x", velocity[:, 0]), ("velocity_y", velocity[:, 1]),
             ("velocity_z", velocity[:, 2]), ("azimuth", wind["azimuth"]),
             ("elevation", wind["elevation"]), ("azimuth_variance", wind["azimuth_variance"]),
             ("elevation_variance", wind["elevation_variance"]),
             ("rotors_used", wind["rotors_used"]),
             *((f"velocity_covariance_{c}", cov[:, k])
               for c, k in zip(COVARIANCE_COLUMNS, COVARIANCE_INDEX, strict=True))]
    tail = []
    for i, name in enumerate(names, start=1):
        tail += [(f"thrust_{i}", rotor_out[name]["thrust"]),
                 (f"thrust_variance_{i}", rotor_out[name]["thrust_variance"])]
    tail += list(zip(vehicle[0], vehicle[1], strict=True))
    return head, tail


def _integer_columns(columns: list) -> list[str]:
    return [h for h, _ in columns if h.startswith("status") or h in (
        "rotors_used", "world_status", "world_extrapolated", "propulsion_status")]


def write_csv(path: str, t: np.ndarray, names: list[str], rotor_out: dict, wind: dict,
              world=None, vehicle=([], [])) -> None:
    """The estimate table, CSV or binary by ``path``'s suffix (columns: the module
    docstring), with ``world`` (header, columns)
    appended when there is odometry, then the thrusts and ``vehicle`` (header, columns)."""
    head, tail = _table_columns(t, names, rotor_out, wind, vehicle)
    if world is not None:
        head += list(zip(world[0], world[1], strict=True))
    write_table(path, [h for h, _ in head + tail], [c for _, c in head + tail],
                integer=_integer_columns(head + tail))


class _Vehicle:
    """The propulsion wrench and wind force columns of a chunk (none of what is not
    configured)."""

    def __init__(self, fusion_values, config, names):
        geometry = rotor_geometry(fusion_values, config.rotors) \
            if set(config.rotors) == set(names) else None
        self.outputs = VehicleOutputs(geometry, drag_config(fusion_values))
        self.wrench = geometry is not None

    def columns(self, rotor_out, wind) -> tuple[list[str], list[np.ndarray]]:
        vehicle = self.outputs
        header, cols = [], []
        if self.wrench:
            status, w, var = vehicle.wrench_of_rotors(rotor_out, variances_only=True)
            header += [f"propulsion_{q}_{c}" for q in ("force", "torque") for c in "xyz"]
            header += ["propulsion_status"]
            header += [f"propulsion_{q}_variance_{c}" for q in ("force", "torque")
                       for c in "xyz"]
            cols += [*w.T, status, *var.T]
        if vehicle.drag is not None:
            _, f, fcov = vehicle.force_batch(wind)
            flat = fcov.reshape(len(f), 9)
            header += [f"wind_force_{c}" for c in "xyz"]
            header += [f"wind_force_covariance_{c}" for c in COVARIANCE_COLUMNS]
            cols += [*f.T, *(flat[:, k] for k in COVARIANCE_INDEX)]
        return header, cols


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


def entry() -> None:
    """The ``wind_replay`` executable: :func:`main`, then the process ends without the
    interpreter's teardown (0.1-0.2 s freeing numba's and LLVM's objects at every run);
    by then the output is closed and the streams are flushed. An exception main does not
    handle ends the process as usual (traceback, exit code 1)."""
    code = main()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


if __name__ == "__main__":
    entry()
