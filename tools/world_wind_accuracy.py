#!/usr/bin/env python3
"""The wind over the ground on a moving vehicle, offline: simulator -> log -> wind_replay.

    source setup.sh && python tools/world_wind_accuracy.py [--duration 8] [--settled 2]
        [--params-file MORE.yaml ...]

Simulates config/vehicles/octorotor.yaml with config/scenarios/octorotor_moving.yaml (and
any further params files, later ones override) in-process, as the simulator node would
log it (its odometry in the log's odom_ columns), replays it with wind_replay's code,
and scores the world-frame wind where the wind estimate is OK, from ``--settled`` s:
|w_hat - w| / |w| mean, 95th percentile, worst, the share within 3 %, and the share of
each horizontal component within its 2 sigma. ``--defaults`` replays with the stack's
defaults instead of the overlay's estimator settings (lambda 0.995, observer poles
8/80/300, estimate_lag 0.34 s, their group delay); ``--no-lag`` with estimate_lag 0 as
well: the lag of the estimate on a turning vehicle.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np
import yaml

from propeller_sim.params import odometry_schedule, sim_config
from propeller_sim.sample_log import simulate_log
from propeller_sim.simulator import Simulator
from propeller_sim.truth import TruthDefinitions
from wind_vector_estimator.cli.replay import replay
from wind_vector_estimator.config.loading import merged, read_params_files
from wind_vector_estimator.io.tables import read_table

ROOT = Path(__file__).resolve().parents[1]
FILES = [ROOT / "config" / "vehicles" / "octorotor.yaml",
         ROOT / "config" / "scenarios" / "octorotor_moving.yaml"]
DEFAULTS = {"/**": {"ros__parameters": {"forgetting_factor": 0.995}},
            "/**/observer": {"ros__parameters": {"angle_poles": [8.0, 80.0, 300.0]}},
            "/**/wind_world": {"ros__parameters": {"estimate_lag": 0.34}}}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--duration", type=float, default=8.0)
    parser.add_argument("--settled", type=float, default=2.0)
    parser.add_argument("--params-file", action="append", default=[])
    parser.add_argument("--defaults", action="store_true")
    parser.add_argument("--no-lag", action="store_true", help="with --defaults: estimate_lag 0")
    args = parser.parse_args(argv)
    work = Path(tempfile.mkdtemp(prefix="world_wind-"))
    files = [str(f) for f in FILES] + args.params_file
    if args.defaults:
        defaults = yaml.safe_load(yaml.safe_dump(DEFAULTS))
        if args.no_lag:
            defaults["/**/wind_world"]["ros__parameters"]["estimate_lag"] = 0.0
        (work / "defaults.yaml").write_text(yaml.safe_dump(defaults))
        files.append(str(work / "defaults.yaml"))
    values = merged(read_params_files(files), "/propeller_sim")
    values["duration"] = args.duration
    config, settings = sim_config(values)
    truth = TruthDefinitions({r.name: r.axis for r in config.rotors})
    log = simulate_log(Simulator(config), truth,
                       odometry=odometry_schedule(settings, config.period))
    log.write(work / "log.csv")
    replay(files, str(work / "log.csv"), str(work / "est.csv"))
    est, log = read_table(work / "est.csv"), read_table(work / "log.csv")
    w = np.c_[est["world_velocity_x"], est["world_velocity_y"], est["world_velocity_z"]]
    true = np.c_[log["true_wind_world_x"], log["true_wind_world_y"], log["true_wind_world_z"]]
    after = est["time"] >= args.settled
    ok = after & (est["world_status"] == 0)
    err = np.linalg.norm(w - true, axis=1)[ok] / np.linalg.norm(true, axis=1)[ok]
    print(f"{' '.join(files[1:])}: OK {ok.sum() / after.sum():.1%} of the samples from "
          f"{args.settled:g} s; |w_hat - w| / |w| mean {err.mean():.2%}, p95 "
          f"{np.percentile(err, 95):.2%}, max {err.max():.2%}, within 3 % "
          f"{np.mean(err <= 0.03):.1%}")
    for k, c in enumerate("xy"):
        sigma = np.sqrt(est[f"world_velocity_covariance_{c * 2}"][ok])
        share = np.mean(np.abs(w[ok, k] - true[ok, k]) <= 2 * sigma)
        print(f"  {c}: within 2 sigma {share:.1%}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
