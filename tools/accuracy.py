"""Accuracy per operating point, with the defaults and with the paper's exact method.

    source setup.sh && python tools/accuracy.py [--shared ../shared/data] \\
        [--output docs/accuracy.md]

The paper's two-rotor rig (config/paper.yaml: sigma 51.3 deg, encoder 4096 counts, 5 mA
current noise), with each of the three measured APC propellers of ../shared/data
(UIUC tables, used by both the plant and the estimator), at rotor speeds and airflow
speeds and angles that put the rotors on and off the steep part of C_Q. The wind steps
on at 0.5 s; scored from 2.0 s to 3.5 s: the mean absolute error of V (percent of V)
and of alpha, the bias of alpha, the share of OK estimates, the share of those within
their 2-sigma bands, and each rotor's advance ratio and status. "paper" is
config/paper_method.yaml on top (speed measurement, poles 12/105, two-rotor RLS).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from propeller_sim.evaluation import simulate_and_estimate
from wind_vector_estimator.core.status import RotorStatus, WindStatus
from wind_vector_estimator.testing.shared import shared_data

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "config" / "paper.yaml"
PAPER_METHOD = ROOT / "config" / "paper_method.yaml"
PROPELLERS = ("apce_9x6_uiuc.csv", "apce_9x7.5_uiuc.csv", "apce_9x9_uiuc.csv")
#: (rpm, V [m/s])
SPEEDS = ((2500.0, 5.0), (4800.0, 5.0), (4800.0, 10.0))
ANGLES = (0.0, 15.0, 30.0)
START, SCORED = 0.5, (2.0, 3.5)


def score(table: Path, rpm: float, V: float, alpha_deg: float, paper: bool) -> dict:
    names = ("rotor1", "rotor2")
    tables = {f"{n}.torque_coefficient_table": str(table) for n in names}
    run = simulate_and_estimate(
        [PAPER, PAPER_METHOD] if paper else [PAPER],
        {**tables, "duration": SCORED[1] + 0.001, "wind.speed.times": [0.0, START],
         "wind.speed.values": [0.0, V], "wind.angle.times": [0.0],
         "wind.angle.values": [math.radians(alpha_deg)], "speed_command.times": [0.0],
         "speed_command.values": [rpm]}, tables)
    m = (run.time >= SCORED[0]) & (run.time < SCORED[1])
    w = run.wind
    ok = m & (w["status"] == WindStatus.OK)
    ev = w["speed"] - run.true_speed
    ea = w["angle"] - run.true_angle
    within = (np.abs(ev) <= 2 * np.sqrt(w["speed_variance"])) & \
        (np.abs(ea) <= 2 * np.sqrt(w["angle_variance"]))
    rotors = []
    for n in names:
        st = run.rotors[n]["status"][m]
        J = float(np.mean(run.rotors[n]["advance_ratio"][m]))
        share = float(np.mean(st == RotorStatus.OK))
        most = RotorStatus(int(np.bincount(st).argmax())).name
        if share > 0.99:
            label = "OK"
        elif most == "OK":
            label = f"OK {100 * share:.0f} %"
        else:
            label = f"{most} {100 * (1 - share):.0f} %"
        rotors.append(f"J {J:.2f} {label}")
    return {"ok": float(np.mean(ok[m])),
            "v": 100 * float(np.mean(np.abs(ev[ok]) / V)) if ok.any() else math.nan,
            "a": math.degrees(float(np.mean(np.abs(ea[ok])))) if ok.any() else math.nan,
            "bias": math.degrees(float(np.mean(ea[ok]))) if ok.any() else math.nan,
            "cover": float(np.mean(within[ok])) if ok.any() else math.nan,
            "rotors": rotors}


def fmt(x: float, digits: int) -> str:
    return "-" if not math.isfinite(x) else f"{x:.{digits}f}"


def table(shared: Path) -> str:
    rows = ["| propeller | rpm | V [m/s] | alpha [deg] | rotor 1 | rotor 2 | OK | "
            "V error [%] | alpha error [deg] | alpha bias [deg] | within 2 sigma | "
            "paper: OK | paper: V error [%] | paper: alpha error [deg] |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for prop in PROPELLERS:
        for rpm, V in SPEEDS:
            for alpha in ANGLES:
                d = score(shared / prop, rpm, V, alpha, False)
                p = score(shared / prop, rpm, V, alpha, True)
                rows.append(
                    f"| {prop.removesuffix('_uiuc.csv').replace('apce_', 'APC ')}E | "
                    f"{rpm:.0f} | {V:g} | {alpha:g} | {d['rotors'][0]} | {d['rotors'][1]} | "
                    f"{100 * d['ok']:.0f} % | {fmt(d['v'], 2)} | {fmt(d['a'], 2)} | "
                    f"{fmt(d['bias'], 2)} | "
                    f"{fmt(100 * d['cover'], 0)}{' %' if math.isfinite(d['cover']) else ''} | "
                    f"{100 * p['ok']:.0f} % | {fmt(p['v'], 2)} | {fmt(p['a'], 2)} |")
    return "\n".join(rows)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--shared", type=Path, default=shared_data(ROOT),
                        help="folder with the UIUC tables (default: ../shared/data)")
    parser.add_argument("--output", type=Path)
    args = parser.parse_args(argv)
    missing = [p for p in PROPELLERS if not (args.shared / p).exists()]
    if missing:
        print(f"accuracy: {', '.join(missing)} not found in {args.shared} (--shared)",
              file=sys.stderr)
        return 2
    text = ("Accuracy per operating point (`python tools/accuracy.py`): the paper's rig "
            "with each measured propeller; errors over the OK estimates from 2.0 to 3.5 s "
            "(the wind steps on at 0.5 s); '-' where there is no OK estimate.\n\n"
            f"{table(args.shared)}\n")
    print(text)
    if args.output:
        args.output.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
