#!/usr/bin/env python3
"""windvec replay benchmark: ``wind_replay`` as a user runs it (whole process: start-up,
imports, parameters, log in, estimation, estimates out), 2 and 8 rotors at 1 kHz, with
CSV and with Arrow IPC (``.arrow``, the binary columnar format) in and out.

    source setup.sh && python tools/replay_benchmark.py [--quick]
    python tools/benchmark.py --only replay      # the same, into docs/benchmarks.md

Logs: the simulator's log of a scenario (``propeller_sim.sample_log``: every column
wind_stack writes, truth included), repeated end to end (time and encoder angle
continued): 2 rotors ``config/paper.yaml`` (10 s, x 20 = 200 s, x 60 = 600 s and
x 360 = 1 h), 8 rotors ``config/vehicles/octorotor.yaml`` +
``config/scenarios/octorotor_rotation.yaml`` (64 s, the wind turning through every
direction, x 3 = 192 s, x 9 = 576 s and x 56 = 3584 s). The long logs (about 10 min and
1 h: a flight, a day of flights) are run with Arrow in and out only (their CSV would be
0.2 to 4 GB): they show the rate once the fixed cost is spread; the target column is
issue 15's (1000x for 2 rotors, 300x for 8, whole process). The fixed cost is the same
command on the first 100 samples (start-up, imports, set-up, that every run pays). Each
figure is the best of
``--repeat`` runs; CPU is user + system time of the wind_replay process (the machine is
shared: wall time includes waiting).

Then the cost of one call of the batch paths on 10 samples, in this process (the online
nodes call them on batched messages of about 10 samples): ``RotorEstimator.process_batch``
per rotor and ``WindPipeline.run_batch`` for all rotors, mean over 500 consecutive calls.
"""

from __future__ import annotations

import argparse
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
#: LONG[rotors]: the repeats of the long logs (Arrow only): ~10 min and ~1 h.
LONG = {2: (60, 360), 8: (9, 56)}
#: TARGET[rotors]: issue 15's x real time of the whole process.
TARGET = {2: 1000, 8: 300}
#: wind_replay before this branch (commit fbaaa01: CSV only, scipy.signal imported, the
#: vector fusion and the drag points per row of arrays), ``make bench`` on 2026-12-15:
#: seconds for the 200 s (2 rotors) and 192 s (8 rotors) CSV logs, whole process wall,
#: its CPU (user + system), and the 0.1 s log's wall.
REFERENCE = {2: {"seconds": 200.0, "wall_s": 3.60, "cpu_s": 4.65, "fixed_s": 1.53},
             8: {"seconds": 192.0, "wall_s": 11.15, "cpu_s": 13.7, "fixed_s": 1.25}}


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
    base = {name: np.array(col) for name, col in zip(log.names, log.columns, strict=True)}
    period = float(np.median(np.diff(base["time"])))
    return repeated(base, repeats, period)


def write_log(path: Path, cols: dict[str, np.ndarray], rows: int | None = None) -> None:
    """As CSV with shortest exact doubles (as the simulator writes), or as Arrow IPC by
    the suffix (wind_vector_estimator.io.tables)."""
    from wind_vector_estimator.io.tables import write_table

    write_table(path, list(cols), [v[:rows] for v in cols.values()])


def timed(cmd: list[str]) -> tuple[float, float]:
    """(wall, user + system CPU) seconds of one run of ``cmd``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def replay_runs(params: list[str], log: Path, out: Path, repeat: int) -> tuple[float, float]:
    """(best wall, best CPU) of ``repeat`` wind_replay runs."""
    runs = [timed(["wind_replay", *params, "--input", str(log), "--output", str(out)])
            for _ in range(repeat)]
    return min(r[0] for r in runs), min(r[1] for r in runs)


def measure(rotors: int, work: Path, repeat: int, quick: bool) -> list[dict]:
    """The rows of one vehicle: CSV and Arrow on the standard log, Arrow on the long
    one (not with ``quick``)."""
    label, files, repeats = CASES[rotors]
    base = simulated_log(files, 1)
    period = float(np.median(np.diff(base["time"])))
    params = [a for f in files for a in ("--params-file", str(f))]
    rows = []
    plan = [(1 if quick else repeats, fmt) for fmt in ("csv", "arrow")]
    if not quick:
        plan += [(times, "arrow") for times in LONG[rotors]]
    for times, fmt in plan:
        cols = repeated(base, times, period)
        log, head = work / f"log_{rotors}.{fmt}", work / f"head_{rotors}.{fmt}"
        write_log(log, cols)
        write_log(head, cols, 100)
        n = len(cols["time"])
        seconds = n * period
        wall, cpu = replay_runs(params, log, work / f"est.{fmt}", repeat)
        fixed, _ = replay_runs(params, head, work / f"est_head.{fmt}", repeat)
        rows.append({"rotors": rotors, "label": label, "format": fmt, "samples": n,
                     "seconds": seconds, "mb": log.stat().st_size / 1e6, "wall_s": wall,
                     "cpu_s": cpu, "fixed_s": fixed, "x": seconds / wall,
                     "x_cpu": seconds / cpu, "rotor_samples_per_s": n * rotors / wall})
        log.unlink()
    rows.append(small_batches(rotors, files, repeated(base, 1, period)))
    return rows


def repeated(base: dict[str, np.ndarray], times: int, period: float
             ) -> dict[str, np.ndarray]:
    """``base`` repeated ``times`` times end to end, time and encoder angles continued."""
    cols = {}
    for name, one in base.items():
        if name.startswith("angle_"):
            step = one[-1] - one[0] + (one[-1] - one[-2])
            cols[name] = np.concatenate([one + r * step for r in range(times)])
        else:
            cols[name] = np.tile(one, times)
    cols["time"] = np.arange(len(cols["time"])) * period
    return cols


def small_batches(rotors: int, files: list[Path], cols: dict[str, np.ndarray],
                  calls: int = 500, size: int = 10) -> dict:
    """Mean cost [us] of process_batch (per rotor) and run_batch on ``size`` samples,
    over ``calls`` consecutive calls from the log's second 2 on."""
    from wind_vector_estimator.cli.replay import _stamps
    from wind_vector_estimator.config.build import pipeline_config, rotor_setup
    from wind_vector_estimator.config.loading import merged, read_params_files
    from wind_vector_estimator.core.fusion.pipeline import WindPipeline
    from wind_vector_estimator.core.rotor.thrust import ThrustModel

    blocks = read_params_files([str(f) for f in files])
    config = pipeline_config(merged(blocks, "/fusion"))
    names = list(config.rotors)
    first = 2000
    rows = slice(0, first + calls * size)
    estimators, outs = [], {}
    for i, name in enumerate(names, start=1):
        setup = rotor_setup(merged(blocks, f"/{name}/observer"), name)
        est = setup.estimator()
        est.process_batch(cols["time"][:first], cols[f"current_{i}"][:first],
                          cols[f"omega_{i}"][:first], cols.get(f"angle_{i}", np.full(
                              len(cols["time"]), np.nan))[:first])
        estimators.append(est)
        out = setup.estimator().process_batch(
            cols["time"][rows], cols[f"current_{i}"][rows], cols[f"omega_{i}"][rows],
            cols.get(f"angle_{i}", np.full(len(cols["time"]), np.nan))[rows])
        out.update(ThrustModel(setup.thrust).loads_batch(
            out["angular_velocity"], out["advance_ratio"], out["inflow_velocity_variance"],
            out["status"]))
        outs[name] = out
    start = time.perf_counter()
    for k in range(calls):
        s = slice(first + k * size, first + (k + 1) * size)
        for i, est in enumerate(estimators, start=1):
            est.process_batch(cols["time"][s], cols[f"current_{i}"][s], cols[f"omega_{i}"][s],
                              cols.get(f"angle_{i}", np.full(len(cols["time"]), np.nan))[s])
    per_rotor = (time.perf_counter() - start) / (calls * len(names)) * 1e6
    stamps = _stamps(cols["time"][rows])
    pipeline = WindPipeline(config)
    pipeline.run_batch(stamps[:first], [{k: v[:first] for k, v in outs[r].items()}
                                        for r in names])
    chunks = [(stamps[first + k * size:first + (k + 1) * size],
               [{f: v[first + k * size:first + (k + 1) * size] for f, v in outs[r].items()}
                for r in names]) for k in range(calls)]
    start = time.perf_counter()
    for st, est in chunks:
        pipeline.run_batch(st, est)
    fusion = (time.perf_counter() - start) / calls * 1e6
    return {"rotors": rotors, "format": "small", "size": size, "process_batch_us": per_rotor,
            "run_batch_us": fusion}


def table(results: list[dict]) -> list[str]:
    lines = ["| rotors | params | format (in and out) | log | wind_replay (whole process) | "
             "x real time | rotor-samples/s | CPU x real time | fixed cost (0.1 s log) | "
             "target (x real time) | "
             "before (CSV): wall, x real time (CPU), fixed cost |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        if r["format"] == "small":
            continue
        ref = REFERENCE.get(r["rotors"], {})
        if not ref or abs(r["seconds"] - ref["seconds"]) > 1.0:
            before = "not measured (another log)"
        elif r["format"] != "csv":
            before = "(CSV only)"
        else:
            before = (f"{ref['wall_s']:.2f} s, {r['seconds'] / ref['wall_s']:.0f} "
                      f"({r['seconds'] / ref['cpu_s']:.0f}), {ref['fixed_s']:.2f} s")
        lines.append(
            f"| {r['rotors']} | {r['label']} | {FORMATS[r['format']]} | {r['seconds']:.0f} s "
            f"at 1 kHz ({r['mb']:.0f} MB) | {r['wall_s']:.2f} s | {r['x']:.0f} | "
            f"{r['rotor_samples_per_s'] / 1e6:.2f} M | {r['x_cpu']:.0f} | "
            f"{r['fixed_s']:.2f} s | {TARGET[r['rotors']]}: "
            f"{'met' if r['x'] >= TARGET[r['rotors']] else 'not met'} | {before} |")
    small = [r for r in results if r["format"] == "small"]
    if small:
        lines += ["", "Batch paths on 10 samples per call (in process, the online nodes' batched "
                  "messages; mean of 500 consecutive calls):", "",
                  "| rotors | RotorEstimator.process_batch, per rotor | "
                  "WindPipeline.run_batch, all rotors |", "|---|---|---|"]
        lines += [f"| {r['rotors']} | {r['process_batch_us']:.0f} us | "
                  f"{r['run_batch_us']:.0f} us |" for r in small]
    return lines


FORMATS = {"csv": "CSV", "arrow": "Arrow IPC (.arrow)"}


def run(quick: bool = False, repeat: int = 3) -> list[dict]:
    work = Path(tempfile.mkdtemp(prefix="windvec-replay-bench-"))
    try:
        return [row for r in (2, 8) for row in measure(r, work, repeat, quick)]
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
        if r["format"] != "small":
            print(f"# {r['rotors']} rotors, {r['format']}, {r['seconds']:.0f} s: wall "
                  f"{r['wall_s']:.3f} s, cpu {r['cpu_s']:.3f} s, fixed {r['fixed_s']:.3f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
