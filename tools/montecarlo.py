"""Monte Carlo check of the reported variances (issue 11): do the 2-sigma bands cover?

    source setup.sh && python tools/montecarlo.py [--seeds 100] [--output docs/montecarlo.md]

For each operating point of the paper's rig (config/paper.yaml, APC 9x7.5E, encoder
angle measurement, 4096 counts, 5 mA current noise), ``--seeds`` runs with different
sensor-noise seeds and a different *plant* C_Q per run: each rotor's table shifted by
a constant drawn from N(0, torque_coefficient_std), the model error the estimator
claims. From each run three instants after convergence (1.5, 2.0, 2.5 s: further apart
than the fusion's memory of 0.2 s) are scored where the estimate claims to be one
(status OK; a perturbed plant may move a rotor onto the flat part of C_Q, and a
flagged sample is honest whatever its number): the share of |error| <= 2 sigma and the
median 2 sigma against the RMS error, for each rotor's V_p, the speed V and the angle
alpha, and the share of samples that were OK. Target (issue 11): coverage in
[90, 99] %, median 2 sigma <= 3x RMS.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from propeller_sim.evaluation import simulate_and_estimate, two_sigma_coverage
from wind_vector_estimator.config.build import rotor_setup
from wind_vector_estimator.config.loading import load_params_file
from wind_vector_estimator.core.status import RotorStatus, WindStatus

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "config" / "paper.yaml"
#: (label, V [m/s], alpha [deg], rpm)
POINTS = [("paper 10 deg", 5.0, 10.0, 2500.0), ("paper 15 deg (knee)", 5.0, 15.0, 2500.0),
          ("8 m/s, -5 deg, 3500 rpm", 8.0, -5.0, 3500.0),
          ("3 m/s, 0 deg, 1500 rpm", 3.0, 0.0, 1500.0)]
INSTANTS = (1.5, 2.0, 2.5)


def claimed_std(files, rotors) -> list[float]:
    """Each rotor's torque_coefficient_std as the estimator configures it."""
    out = []
    for name in rotors:
        setup = rotor_setup(load_params_file(files, f"/{name}/observer"), name)
        out.append(next(iter(setup.models.values()))[1].torque_coefficient_std)
    return out


def errors(point, seeds: int, files=(PAPER,)):
    """Errors and variances at the scored instants of every seed where the status is OK:
    dict name -> (e, var, share of the instants that were OK)."""
    _, V, alpha_deg, rpm = point
    names = load_params_file(list(files), "/fusion")["rotor_names"]
    std = claimed_std(list(files), names)
    acc: dict[str, list] = {}
    for seed in range(seeds):
        rng = np.random.default_rng(1000 + seed)
        offsets = [rng.normal(0.0, s) for s in std]
        run = simulate_and_estimate(files, {
            "duration": INSTANTS[-1] + 0.01, "seed": seed,
            "wind.speed.times": [0.0], "wind.speed.values": [V],
            "wind.angle.times": [0.0], "wind.angle.values": [math.radians(alpha_deg)],
            "speed_command.times": [0.0], "speed_command.values": [rpm]},
            torque_coefficient_offsets=offsets)
        idx = np.searchsorted(run.time, INSTANTS) - 1
        for i, name in enumerate(names):
            r = run.rotors[name]
            acc.setdefault(f"V_p {name}", []).append(
                (r["inflow_velocity"][idx] - run.true_inflow[idx, i],
                 r["inflow_velocity_variance"][idx], r["status"][idx] == RotorStatus.OK))
        w = run.wind
        ok = w["status"][idx] == WindStatus.OK
        acc.setdefault("V", []).append((w["speed"][idx] - run.true_speed[idx],
                                        w["speed_variance"][idx], ok))
        acc.setdefault("alpha", []).append((w["angle"][idx] - run.true_angle[idx],
                                            w["angle_variance"][idx], ok))
    out = {}
    for k, v in acc.items():
        e, var, ok = (np.concatenate([x[j] for x in v]) for j in range(3))
        out[k] = (e[ok], var[ok], float(np.mean(ok)))
    return out


def table(seeds: int) -> str:
    rows = ["| operating point | quantity | OK | 2-sigma coverage | median 2 sigma | RMS error "
            "| ratio |", "|---|---|---|---|---|---|---|"]
    for point in POINTS:
        for name, (e, var, ok) in errors(point, seeds).items():
            cov, two_sigma, rms = two_sigma_coverage(e, var)
            scale, unit = (math.degrees(1.0), "deg") if name == "alpha" else (1.0, "m/s")
            rows.append(f"| {point[0]} | {name} | {100 * ok:.0f} % | {100 * cov:.1f} % | "
                        f"{scale * two_sigma:.4f} {unit} | {scale * rms:.4f} {unit} | "
                        f"{two_sigma / rms:.2f} |")
    return "\n".join(rows)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=100)
    parser.add_argument("--output", type=Path)
    args = parser.parse_args(argv)
    text = (f"Monte Carlo of the reported variances: {args.seeds} runs per point, "
            f"{len(INSTANTS)} instants each (`python tools/montecarlo.py --seeds "
            f"{args.seeds}`).\n\n{table(args.seeds)}\n")
    print(text)
    if args.output:
        args.output.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
