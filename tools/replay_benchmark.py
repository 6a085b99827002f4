#!/usr/bin/env python3
"""windvec replay benchmark: ``wind_replay`` as a user runs it (whole process: start-up,
imports, parameters, CSV in, estimation, CSV out), 2 and 8 rotors at 1 kHz.

    source setup.sh && python tools/replay_benchmark.py [--quick]
    python tools/benchmark.py --only replay      # the same, into docs/benchmarks.md

Logs: the simulator's log of a scenario (``propeller_sim.sample_log``: every column
wind_stack writes, truth included), repeated end to end to about 200 s (time and
encoder angle continued): 2 rotors ``config/paper.yaml`` (10 s, x 20), 8 rotors
``config/vehicles/octorotor.yaml`` + ``config/scenarios/octorotor_rotation.yaml``
(64 s, the wind turning through every direction, x 3). The 0.1 s row is the same
command on the first 100 samples: the fixed cost (start-up, imports, set-up) that
every run pays. Each figure is the best of ``--repeat`` runs; CPU is user + system
time of the wind_replay process (the machine is shared: wall time includes waiting).
"""

from __future__ import annotations

import argparse
import math
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CASES = {
    2: ("config/paper.yaml", [ROOT / "config" / "paper.yaml"], 20),
    8: ("config/vehicles/octorotor.yaml + config/scenarios/octorotor_rotation.yaml",
        [ROOT / "config" / "vehicles" / "octorotor.yaml",
         ROOT / "config" / "scenarios" / "octorotor_rotation.yaml"], 3),
}
#: wind_replay before pyarrow I/O (commit 4c596df: csv/np.loadtxt in, ``%.17g`` out),
#: measured on the same logs and machine with this script on 2026-12-15.
#: Seconds for the 200 s (2 rotors) and 192 s (8 rotors) logs: whole process wall, its CPU
#: (user + system), and the 0.1 s log's wall.
REFERENCE = {2: {"wall_s": 8.994, "cpu_s": 5.346, "fixed_s": 2.137},
             8: {"wall_s": 18.796, "cpu_s": 14.402, "fixed_s": 1.701}}


def simulated_log(files: list[Path], repeats: int) -> dict[str, np.ndarray]:
    """The scenario's simulator log (as wind_stack writes it), repeated ``repeats``
    times with time and encoder angles continued."""
    from propeller_sim.params import sim_config
    from propeller_sim.sample_log import simulate_log
    from propeller_sim.simulator import Simulator
    from propeller_sim.truth import TruthDefinitions
    from wind_vector_estimator.config.build import pipeline_config
    from wind_vector_estimator.config.loading import merged, read_params_files

    blocks = read_params_files([str(f) for f in files])
    config, _ = sim_config(merged(blocks, "/propeller_sim"))
    fused = pipeline_config(merged(blocks, "/fusion")).rotors
    log = simulate_log(Simulator(config), TruthDefinitions(
        {r.name: r.axis for r in config.rotors}, fused))
    cols = {}
    for name, col in zip(log.names, log.columns, strict=True):
        one = np.array(col)
        if name.startswith("angle_"):
            step = one[-1] - one[0] + (one[-1] - one[-2])
            cols[name] = np.concatenate([one + r * step for r in range(repeats)])
        else:
            cols[name] = np.tile(one, repeats)
    n = len(cols["time"])
    period = float(np.median(np.diff(np.array(log.columns[0]))))
    cols["time"] = np.arange(n) * period
    return cols


def write_log(path: Path, cols: dict[str, np.ndarray], rows: int | None = None) -> None:
    """As CSV with shortest exact doubles (Python's repr, as the simulator writes)."""
    import pyarrow as pa
    import pyarrow.csv as pacsv

    table = pa.table({k: v[:rows] for k, v in cols.items()})
    with path.open("wb") as f:
        f.write((",".join(cols) + "\n").encode())
        pacsv.write_csv(table, f, pacsv.WriteOptions(include_header=False,
                                                      quoting_style="none"))


def timed(cmd: list[str]) -> tuple[float, float]:
    """(wall, user + system CPU) seconds of one run of ``cmd``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def measure(rotors: int, work: Path, repeat: int, quick: bool) -> dict:
    label, files, repeats = CASES[rotors]
    cols = simulated_log(files, 1 if quick else repeats)
    log, head = work / f"log_{rotors}.csv", work / f"head_{rotors}.csv"
    write_log(log, cols)
    write_log(head, cols, 100)
    n = len(cols["time"])
    seconds = n * float(cols["time"][1] - cols["time"][0])
    params = [a for f in files for a in ("--params-file", str(f))]
    runs = [timed(["wind_replay", *params, "--input", str(log), "--output",
                   str(work / "est.csv")]) for _ in range(repeat)]
    fixed = [timed(["wind_replay", *params, "--input", str(head), "--output",
                    str(work / "est_head.csv")]) for _ in range(repeat)]
    wall, cpu = min(r[0] for r in runs), min(r[1] for r in runs)
    return {"rotors": rotors, "label": label, "samples": n, "seconds": seconds,
            "mb": log.stat().st_size / 1e6, "wall_s": wall, "cpu_s": cpu,
            "fixed_s": min(f[0] for f in fixed), "x": seconds / wall,
            "x_cpu": seconds / cpu, "rotor_samples_per_s": n * rotors / wall}


def table(results: list[dict]) -> list[str]:
    lines = ["| rotors | params | log | wind_replay (whole process) | x real time | "
             "rotor-samples/s | CPU x real time | fixed cost (0.1 s log) | before: x real "
             "time (CPU), fixed cost |", "|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        ref = REFERENCE.get(r["rotors"], {})
        before = "not measured" if not ref or math.isnan(ref["wall_s"]) else (
            f"{r['seconds'] / ref['wall_s']:.0f} ({r['seconds'] / ref['cpu_s']:.0f}), "
            f"{ref['fixed_s']:.2f} s")
        lines.append(
            f"| {r['rotors']} | {r['label']} | {r['seconds']:.0f} s at 1 kHz "
            f"({r['mb']:.0f} MB) | {r['wall_s']:.2f} s | {r['x']:.0f} | "
            f"{r['rotor_samples_per_s'] / 1e6:.2f} M | {r['x_cpu']:.0f} | "
            f"{r['fixed_s']:.2f} s | {before} |")
    return lines


def run(quick: bool = False, repeat: int = 3) -> list[dict]:
    work = Path(tempfile.mkdtemp(prefix="windvec-replay-bench-"))
    try:
        return [measure(r, work, repeat, quick) for r in (2, 8)]
    finally:
        shutil.rmtree(work, ignore_errors=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="one scenario length only")
    parser.add_argument("--repeat", type=int, default=3, help="runs per figure (best)")
    args = parser.parse_args()
    if shutil.which("wind_replay") is None:
        print("run inside the workspace: source setup.sh", file=sys.stderr)
        return 2
    results = run(args.quick, args.repeat)
    print("\n".join(table(results)))
    for r in results:
        print(f"# {r['rotors']} rotors: wall {r['wall_s']:.3f} s, cpu {r['cpu_s']:.3f} s, "
              f"fixed {r['fixed_s']:.3f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
