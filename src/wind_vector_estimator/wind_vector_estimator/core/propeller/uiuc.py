"""Convert UIUC Propeller Data Site tables into the stack's coefficient maps.

UIUC columns: ``rpm, advance_ratio, thrust_coefficient, power_coefficient`` with
C_T = T / (rho n^2 D^4) and C_P = P / (rho n^3 D^5), n in rev/s. Since P = 2 pi n Q,
the torque coefficient of method eq. 3 is C_Q = C_P / (2 pi); the thrust
coefficient of eq. 2 is C_F = C_T.

Data source of the shipped table (keep this citation beside the data): UIUC
Propeller Data Site, Volume 1 (J. B. Brandt, R. W. Deters, G. K. Ananda,
O. D. Dantsker, M. S. Selig, University of Illinois at Urbana-Champaign), as
compiled in the public repository Piotrek2133/Drone-Propellers-Optimizer
(``volume1_exp.csv``).

The tables hold static tests (J = 0) at many speeds and advance-ratio sweeps, often
two overlapping sweeps per nominal speed. The conversion groups sweeps whose speeds
are within ``speed_tolerance`` of each other into one curve at their mean speed,
averages points closer than ``merge_distance`` in J, and puts the static test
(interpolated to the curve's speed) at J = 0.

Command line: ``python -m wind_vector_estimator.core.propeller.uiuc IN.csv OUT.csv`` writes
``rpm, advance_ratio, torque_coefficient, thrust_coefficient``.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from wind_vector_estimator.core.propeller.characteristic import CoefficientMap, Point, TableError

UIUC_COLUMNS = ("rpm", "advance_ratio", "thrust_coefficient", "power_coefficient")


def read_uiuc(path: str | Path) -> np.ndarray:
    """Rows of (rpm, J, C_T, C_P) in file order; TableError names a bad line."""
    path = Path(path)
    if not path.is_file():
        raise TableError(f"UIUC table file not found: {path}")
    rows = []
    with path.open(newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in UIUC_COLUMNS if c not in (reader.fieldnames or [])]
        if missing:
            raise TableError(f"{path}: missing UIUC column(s) {', '.join(missing)}")
        for line, row in enumerate(reader, start=2):
            try:
                values = [float(row[c]) for c in UIUC_COLUMNS]
            except (TypeError, ValueError) as exc:
                raise TableError(f"{path.name} line {line}: not a number ({exc})") from None
            if not all(math.isfinite(v) for v in values):
                raise TableError(f"{path.name} line {line}: non-finite value")
            rows.append(values)
    if not rows:
        raise TableError(f"{path}: no data rows")
    return np.array(rows)


def uiuc_curves(rows: np.ndarray, speed_tolerance: float = 0.05,
                merge_distance: float = 0.01) -> list[tuple[float, np.ndarray]]:
    """Curves [(rpm, array of (J, C_Q, C_F))] from UIUC rows, sorted by speed."""
    static = rows[rows[:, 1] == 0.0]
    sweeps = rows[rows[:, 1] > 0.0]
    groups: list[list[np.ndarray]] = []
    for rpm in np.unique(sweeps[:, 0]):
        sweep = sweeps[sweeps[:, 0] == rpm]
        for group in groups:
            if abs(rpm - np.mean(np.concatenate(group)[:, 0])) <= speed_tolerance * rpm:
                group.append(sweep)
                break
        else:
            groups.append([sweep])
    curves = []
    for group in groups:
        pts = np.concatenate(group)
        pts = pts[np.argsort(pts[:, 1], kind="stable")]
        speed = float(np.mean(pts[:, 0]))
        merged = []
        cluster = [pts[0]]
        for p in pts[1:]:
            if p[1] - cluster[0][1] < merge_distance:
                cluster.append(p)
            else:
                merged.append(np.mean(cluster, axis=0))
                cluster = [p]
        merged.append(np.mean(cluster, axis=0))
        merged = np.array(merged)
        table = [(J, cp / (2.0 * math.pi), ct) for _, J, ct, cp in merged]
        if len(static):
            order = np.argsort(static[:, 0])
            s_rpm = static[order, 0]
            table.insert(0, (0.0,
                             float(np.interp(speed, s_rpm, static[order, 3])) / (2.0 * math.pi),
                             float(np.interp(speed, s_rpm, static[order, 2]))))
        curves.append((speed, np.array(table)))
    curves.sort(key=lambda c: c[0])
    return curves


def load_uiuc(path: str | Path, smoothing: str = "monotone", **kwargs
              ) -> tuple[CoefficientMap, CoefficientMap]:
    """(C_Q map, C_F map) over (J, rpm) from a UIUC-style CSV file; the C_Q map is the
    monotone smoothing of the measured points unless ``smoothing="none"``."""
    curves = uiuc_curves(read_uiuc(path), **kwargs)
    name = Path(path).name
    cq, cf = [], []
    for rpm, table in curves:
        for k, (J, q, f) in enumerate(table):
            where = f"{name}, curve at {rpm:.0f} rpm, point {k}"
            cq.append(Point(rpm, float(J), float(q), where))
            cf.append(Point(rpm, float(J), float(f), where))
    return (CoefficientMap("torque_coefficient", cq, smoothing=smoothing),
            CoefficientMap("thrust_coefficient", cf, invertible=False))


def write_maps_csv(path: str | Path, curves: list[tuple[float, np.ndarray]]) -> None:
    with Path(path).open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["rpm", "advance_ratio", "torque_coefficient", "thrust_coefficient"])
        for rpm, table in curves:
            for J, q, c in table:
                writer.writerow([f"{rpm:.1f}", f"{J:.4f}", f"{q:.6g}", f"{c:.6g}"])
