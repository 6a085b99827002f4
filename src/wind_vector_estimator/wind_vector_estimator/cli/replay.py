"""wind_replay: offline estimation of a logged run with the same core, no ROS graph.

    wind_replay --params-file P.yaml [--params-file MORE.yaml] --input LOG.csv \\
                --output EST.csv [--cq-table CQ.csv]

Input CSV: ``time`` [s] and, for each rotor i = 1..N (the order of ``rotor_names``),
``current_i`` [A] and ``omega_i`` [rad/s], optionally ``angle_i`` [rad] (needed for
``measurement: angle``). Output CSV: ``time``, per rotor ``counter_torque_i`` [N m],
``inflow_velocity_i`` [m/s], ``status_i``, then ``wind_speed`` [m/s],
``airflow_angle`` [rad], ``wind_speed_variance`` [m^2/s^2],
``airflow_angle_variance`` [rad^2], ``status``, and the airflow velocity in the body
frame ``velocity_x``, ``velocity_y``, ``velocity_z`` [m/s].

Parameters are read from the params files as the nodes would read them (node
``/<rotor>/observer`` for each rotor, ``/fusion`` for the fusion). ``--cq-table``
replaces every rotor's C_Q with a CSV (``[rpm,] advance_ratio, torque_coefficient``,
or UIUC columns). Rows with non-numeric or empty cells are kept and flagged
(status INVALID_INPUT); rows whose time goes backwards are flagged the same way (the
estimator rejects them); a missing column or file is an error (exit code 2).
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import warnings
from pathlib import Path

import numpy as np

from wind_vector_estimator.config.schema import (
    fusion_setup,
    load_params_file,
    load_torque_coefficient,
    rig_values,
    rotor_setup,
)
from wind_vector_estimator.core.rotor.estimator import RotorEstimator
from wind_vector_estimator.core.validation import ConfigError
from wind_vector_estimator.core.fusion.pipeline import WindEstimator


class ReplayError(Exception):
    """A problem with the replay's input; the message says what and where."""


def read_log(path: Path, n_rotors: int, need_angle: bool) -> tuple[dict[str, np.ndarray], int]:
    """Columns as float arrays (bad cells as NaN) and the number of bad cells."""
    if not path.is_file():
        raise ReplayError(f"input file not found: {path}")
    with path.open(newline="") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if not header:
            raise ReplayError(f"{path}: empty file (a header row is required)")
        header = [h.strip() for h in header]
        required = ["time"] + [f"{c}_{i}" for i in range(1, n_rotors + 1)
                               for c in ("current", "omega")]
        if need_angle:
            required += [f"angle_{i}" for i in range(1, n_rotors + 1)]
        missing = [c for c in required if c not in header]
        if missing:
            raise ReplayError(f"{path}: missing column(s) {', '.join(missing)} "
                              f"(the params give {n_rotors} rotors; found: {', '.join(header)})")
        wanted = [c for c in header if c in required or c.startswith("angle_")]
        index = {c: header.index(c) for c in wanted}
    try:  # fast path: numpy's C parser, for a clean file
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # an empty file body is not a clean file
            data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2,
                              usecols=[index[c] for c in wanted])
        if data.shape[1] == len(wanted):
            return {c: data[:, k] for k, c in enumerate(wanted)}, 0
    except (ValueError, UserWarning):
        pass
    with path.open(newline="") as f:  # slow path: cell by cell, bad cells become NaN
        reader = csv.reader(f)
        next(reader)
        rows: list[list[float]] = []
        bad = 0
        for row in reader:
            if not row or all(not cell.strip() for cell in row):
                continue
            values = []
            for c in wanted:
                cell = row[index[c]] if index[c] < len(row) else ""
                try:
                    values.append(float(cell))
                except ValueError:
                    values.append(math.nan)
                    bad += 1
            rows.append(values)
    data = np.array(rows, dtype=float).reshape(len(rows), len(wanted))
    return {c: data[:, k] for k, c in enumerate(wanted)}, bad


def replay(params_files: list[str], input_path: str, output_path: str,
           cq_table: str | None = None) -> dict[str, float]:
    """Run the estimator over a log; returns a summary (rows, bad cells, status counts)."""
    fusion_params = load_params_file(params_files, "/fusion")
    rig = rig_values(fusion_params)
    names = rig["rotor_names"]
    cq = load_torque_coefficient(cq_table, "--cq-table") if cq_table else None
    setups = [rotor_setup(load_params_file(params_files, f"/{n}/observer"), n, cq_override=cq)
              for n in names]
    fusion = fusion_setup(fusion_params)
    need_angle = any(s.observer.measurement == "angle" for s in setups)
    columns, bad = read_log(Path(input_path), len(names), need_angle)
    t = columns["time"]
    rotor_out = {}
    for i, setup in enumerate(setups, start=1):
        est = RotorEstimator(setup.observer, setup.inflow, setup.limits)
        rotor_out[setup.name] = est.process_batch(
            t, columns[f"current_{i}"], columns[f"omega_{i}"], columns.get(f"angle_{i}"))
    wind = WindEstimator(fusion).update_batch(rotor_out[fusion.rotors[0]],
                                              rotor_out[fusion.rotors[1]])
    header = ["time"]
    cols = [t]
    for i, name in enumerate(names, start=1):
        r = rotor_out[name]
        header += [f"counter_torque_{i}", f"inflow_velocity_{i}", f"status_{i}"]
        cols += [r["counter_torque"], r["inflow_velocity"], r["status"]]
    header += ["wind_speed", "airflow_angle", "wind_speed_variance", "airflow_angle_variance",
               "status", "velocity_x", "velocity_y", "velocity_z"]
    cols += [wind["speed"], wind["angle"], wind["speed_variance"], wind["angle_variance"],
             wind["status"], *wind["velocity"].T]
    # %.17g round-trips every double exactly; statuses are integers.
    fmt = ",".join("%d" if h.startswith("status") else "%.17g" for h in header) + "\n"
    table = np.column_stack([np.asarray(c, dtype=float) for c in cols])
    with Path(output_path).open("w") as f:
        f.write(",".join(header) + "\n")
        f.writelines(fmt % tuple(row) for row in table.tolist())
    statuses = np.bincount(wind["status"].astype(int), minlength=5)
    return {"rows": len(t), "bad_cells": bad, **{f"wind_status_{k}": int(c)
                                                 for k, c in enumerate(statuses)}}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="wind_replay", description="Offline wind estimation of a logged run "
        "(same core as the nodes, no ROS graph).")
    parser.add_argument("--params-file", action="append", required=True,
                        help="ROS 2 params YAML (repeatable; later files override)")
    parser.add_argument("--input", required=True, help="log CSV: time, current_i, omega_i "
                        "[, angle_i]")
    parser.add_argument("--output", required=True, help="estimate CSV to write")
    parser.add_argument("--cq-table", help="C_Q CSV replacing every rotor's table")
    args = parser.parse_args(argv)
    try:
        summary = replay(args.params_file, args.input, args.output, args.cq_table)
    except (ConfigError, ReplayError) as exc:
        print(f"wind_replay: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"wind_replay: error: {exc}", file=sys.stderr)
        return 2
    note = f", {summary['bad_cells']} non-numeric cells flagged" if summary["bad_cells"] else ""
    print(f"wind_replay: {summary['rows']} samples -> {args.output}{note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
