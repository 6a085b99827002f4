#!/usr/bin/env python3
"""windvec benchmark: offline throughput and the online graph at 1 kHz (not a test).

    make bench                      # or: source setup.sh && python tools/benchmark.py
    python tools/benchmark.py --quick   # shorter runs, same tables
    python tools/benchmark.py --only replay  # the wind_replay rows (tools/replay_benchmark.py)

Writes docs/benchmarks.md (machine, date, command, every figure) and prints it.

Offline: the batch core (RotorEstimator.process_batch + WindPipeline.run_batch),
the per-sample core (what the nodes run per message), and wind_replay end to end
(CSV in and out), for 2 and 8 rotors; then wind_replay as a user runs it on the
simulator's logs of the paper and the octorotor (tools/replay_benchmark.py, with the
reference of the code before pyarrow I/O). Online: wind_stack with the simulator at
1 kHz in real time (RUNS: modes, batch sizes, output periods), 2 rotors (the paper)
and 8 (the octorotor vehicle): estimates the fusion publishes against those expected
from its output_period (drops), STALE estimates,
latency from the last sample to its wind estimate: from the wall time the simulator
had published the last of that stamp's messages (every rotor's MotorState, or the
batches the sample is in) to the arrival of the wind estimate of that stamp at the
recorder (one hop more than the publication: conservative), over the steady part (as the
CPU: from 1 s after the first sample to 0.5 s before the last) and over the whole run
(its start includes the DDS matching's retransmissions), CPU per process, peak
resident memory; then the highest sample rate (rate_factor x 1 kHz) each configuration
holds with no drop and no STALE estimate.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "config" / "paper.yaml"
EIGHT = ROOT / "config" / "bench" / "eight_rotors.yaml"
#: The 8-rotor vehicle of the online rows: every rotor fused, the wrench and the wind force.
OCTOROTOR = [str(ROOT / "config" / "vehicles" / "octorotor.yaml"),
             str(ROOT / "config" / "scenarios" / "octorotor_f4.yaml")]
#: Issue 15's targets for 8 rotors at 1 kHz: (estimator CPU [% of one core], p99 [ms]).
TARGETS = {"composed": (50.0, 5.0), "grouped": (100.0, 20.0)}
TICKS = os.sysconf("SC_CLK_TCK")
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")


# ------------------------------------------------------------------- offline
def simulated_log(path: Path, seconds: float, rotors: int) -> dict[str, np.ndarray]:
    """A motor log of ``seconds`` at 1 kHz: the paper's 10 s scenario repeated; with 8
    rotors the extra rotors repeat rotors 1 and 2 (the core's cost does not depend on
    the physics)."""
    from propeller_sim.params import sim_config
    from propeller_sim.simulator import Simulator
    from wind_vector_estimator.config.loading import load_params_file

    samples = Simulator(sim_config(load_params_file(PAPER, "/propeller_sim"))[0]).run()
    base = len(samples)
    reps = int(math.ceil(seconds * 1000 / base))
    n = reps * base
    cols = {"time": np.arange(n) * 1e-3}
    for i in range(1, rotors + 1):
        src = (i - 1) % 2
        for name, field in (("current", "current"), ("omega", "angular_velocity"),
                            ("angle", "angle")):
            one = np.array([getattr(s.rotors[src], field) for s in samples])
            if name == "angle":  # keep the accumulated angle continuous across repeats
                step = one[-1] - one[0] + (one[-1] - one[-2])
                cols[f"angle_{i}"] = np.concatenate([one + r * step for r in range(reps)])
            else:
                cols[f"{name}_{i}"] = np.tile(one, reps)
    with path.open("w") as f:
        f.write(",".join(cols) + "\n")
        np.savetxt(f, np.column_stack(list(cols.values())), delimiter=",", fmt="%.17g")
    return cols


def params_files(rotors: int) -> list[str]:
    return [str(PAPER)] + ([str(EIGHT)] if rotors == 8 else [])


def offline(rotors: int, seconds: float, work: Path) -> dict[str, float]:
    from wind_vector_estimator.config.build import pipeline_config, rotor_setup
    from wind_vector_estimator.config.loading import load_params_file
    from wind_vector_estimator.core.fusion.pipeline import WindPipeline
    from wind_vector_estimator.core.rotor.estimator import RotorEstimate

    files = params_files(rotors)
    log = work / f"log_{rotors}.csv"
    cols = simulated_log(log, seconds, rotors)
    names = [f"rotor{i}" for i in range(1, rotors + 1)]
    setups = [rotor_setup(load_params_file(files, f"/{n}/observer"), n) for n in names]
    fusion = pipeline_config(load_params_file(files, "/fusion"))
    fused = [names.index(r) for r in fusion.rotors]
    stamps = np.rint(cols["time"] * 1e9).astype(np.int64)
    n = len(cols["time"])
    best = math.inf
    for _ in range(3):
        start = time.perf_counter()
        outs = [s.estimator().process_batch(
            cols["time"], cols[f"current_{i}"], cols[f"omega_{i}"], cols[f"angle_{i}"])
            for i, s in enumerate(setups, start=1)]
        WindPipeline(fusion).run_batch(stamps, [outs[k] for k in fused])
        best = min(best, time.perf_counter() - start)
    # per-sample path, as the nodes run it (observers, then the fusion), on 20 s
    m = min(n, 20000)
    ests = [s.estimator() for s in setups]
    wind = WindPipeline(fusion)
    rows = [list(zip(cols["time"][:m].tolist(), cols[f"current_{i}"][:m].tolist(),
                     cols[f"omega_{i}"][:m].tolist(), cols[f"angle_{i}"][:m].tolist(),
                     strict=True)) for i in range(1, rotors + 1)]
    start = time.perf_counter()
    for k in range(m):
        results = [e.process(*r[k]) for e, r in zip(ests, rows, strict=True)]
        for name, index in zip(fusion.rotors, fused, strict=True):
            wind.on_estimate(name, int(stamps[k]), results[index], 0.0)
    per_sample = (time.perf_counter() - start) / m
    assert isinstance(results[0], RotorEstimate)
    start = time.perf_counter()
    subprocess.run(["wind_replay", *sum((["--params-file", f] for f in files), []), "--input",
                    str(log), "--output", str(work / f"est_{rotors}.csv")], check=True,
                   capture_output=True)
    replay = time.perf_counter() - start
    return {"samples": n, "batch_s": best, "rotor_samples_per_s": n * rotors / best,
            "batch_x_real_time": (n * 1e-3) / best, "per_sample_us": per_sample * 1e6,
            "per_sample_x_real_time": 1e-3 / per_sample, "replay_s": replay,
            "replay_x_real_time": (n * 1e-3) / replay}


# -------------------------------------------------------------------- online
def descendants(pid: int) -> list[int]:
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        try:
            children = Path(f"/proc/{p}/task/{p}/children").read_text().split()
        except OSError:
            continue
        for c in map(int, children):
            out.append(c)
            todo.append(c)
    return out


def role(pid: int) -> str | None:
    try:
        cmd = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
        if Path(f"/proc/{pid}/comm").read_text().strip() not in ("python", "wind_stack"):
            return None
    except OSError:
        return None
    if "components observer" in cmd and "--rotors" in cmd:
        return "observers"
    if "components observer" in cmd or "observer_node" in cmd:
        return "observer " + cmd.split("__ns:=/")[1].split()[0].split("/")[-1]
    for key, name in (("components fusion", "fusion"), ("components propeller_sim",
                                                         "simulator")):
        if key in cmd:
            return name
    return "wind_stack" if "wind_stack" in cmd else None


def cpu_ticks(pid: int) -> int | None:
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return int(fields[11]) + int(fields[12])
    except OSError:
        return None


def peak_rss_mb(pid: int) -> float | None:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    except OSError:
        return None
    return None


def online_files(rotors: int) -> list[str]:
    """The params of the online runs: the paper's rig, or the octorotor vehicle."""
    return OCTOROTOR if rotors == 8 else params_files(rotors)


def online(rotors: int, mode: str, seconds: float, rate: float, work: Path,
           domain: int, batch: int = 1, output_period: float = 0.0) -> dict:
    """One wind_stack run. ``mode``: multi, grouped, single (everything in one process,
    the simulator wired directly) or composed (the estimator in one process, the
    simulator in its own: ``--mode single --sim-process``). ``batch``: the simulator's
    batch_size; ``output_period``: the fusion's."""
    from wind_vector_estimator.core.fusion.output_period import published as published_mask

    tag = f"{rotors}r_{mode}_{rate:g}x_{int(seconds)}s_b{batch}_o{output_period:g}"
    out = work / tag
    overlay = work / f"{tag}.yaml"
    overlay.write_text(yaml.safe_dump({
        "/**/propeller_sim": {"ros__parameters": {"duration": float(seconds),
                                                  "batch_size": int(batch)}},
        "/**/fusion": {"ros__parameters": {"output_period": float(output_period)}}}))
    files = online_files(rotors) + [str(overlay)]
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    flags = ["--mode", "single", "--sim-process"] if mode == "composed" else ["--mode", mode]
    cmd = ["wind_stack", *sum((["--params-file", f] for f in files), []), *flags,
           "--rate-factor", str(rate), "--output", str(out),
           "--timeout", str(seconds / rate + 20.0)]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)
    readings: dict[int, list[tuple[float, int]]] = {}
    rss: dict[int, float] = {}
    roles: dict[int, str] = {}
    while proc.poll() is None:
        now = time.time()
        for pid in [proc.pid] + descendants(proc.pid):
            name = roles.get(pid) or role(pid)
            ticks = cpu_ticks(pid)
            if name is None or ticks is None:
                continue
            roles[pid] = name
            readings.setdefault(pid, []).append((now, ticks))
            peak = peak_rss_mb(pid)
            if peak is not None:
                rss[pid] = peak
        time.sleep(0.5)
    output = proc.communicate()[0]
    result = {"tag": tag, "rotors": rotors, "mode": mode, "rate": rate, "seconds": seconds,
              "exit": proc.returncode, "batch": batch, "output_period": output_period}
    log, wind = out / "motor_log.csv", out / "wind.csv"
    if not log.exists() or not wind.exists():
        result["error"] = output[-2000:]
        return result
    pub = read_columns(log, ["time", "publish_wall_time"])
    est = read_columns(wind, ["time", "status", "arrival_wall_time"])
    published = dict(zip(pub["time"].tolist(), pub["publish_wall_time"].tolist(), strict=True))
    pairs = np.array([(published[t], a - published[t]) for t, a in zip(
        est["time"].tolist(), est["arrival_wall_time"].tolist(), strict=True)
        if t in published]).reshape(-1, 2)
    # the steady part, as for the CPU: from 1 s after the first sample to 0.5 s before the
    # last (the start has the DDS matching's retransmissions); the whole run apart
    t0 = pub["publish_wall_time"][0] + 1.0
    t1 = pub["publish_wall_time"][-1] - 0.5
    lat_all = pairs[:, 1]
    lat = lat_all[(pairs[:, 0] >= t0) & (pairs[:, 0] <= t1)]
    # the stamps the fusion publishes: the first at or after each multiple of the period
    stamps = np.round(pub["time"] * 1e9).astype(np.int64)
    expected = int(np.count_nonzero(published_mask(stamps, round(output_period * 1e9))))
    result.update(samples=len(pub["time"]), estimates=len(est["time"]), expected=expected,
                  drops=expected - len(set(est["time"].tolist())),
                  stale=int(np.sum(est["status"] == 3)),
                  latency_p50_ms=1e3 * float(np.percentile(lat, 50)) if len(lat) else math.nan,
                  latency_p99_ms=1e3 * float(np.percentile(lat, 99)) if len(lat) else math.nan,
                  latency_max_ms=1e3 * float(np.max(lat)) if len(lat) else math.nan,
                  latency_all_p99_ms=1e3 * float(np.percentile(lat_all, 99))
                  if len(lat_all) else math.nan,
                  latency_all_max_ms=1e3 * float(np.max(lat_all)) if len(lat_all) else math.nan)
    # CPU over the steady part (t0, t1 above)
    cpu = {}
    for pid, series in readings.items():
        inside = [(w, k) for w, k in series if t0 <= w <= t1]
        if len(inside) >= 2:
            (wa, ka), (wb, kb) = inside[0], inside[-1]
            cpu[roles[pid]] = 100.0 * (kb - ka) / TICKS / (wb - wa)
    result["cpu"] = cpu
    result["rss_mb"] = {roles[p]: v for p, v in rss.items()}
    shutil.rmtree(out, ignore_errors=True)
    return result


def read_columns(path: Path, names: list[str]) -> dict[str, np.ndarray]:
    with path.open(newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        idx = [header.index(n) for n in names]
        rows = [[float(r[i]) for i in idx] for r in reader]
    data = np.array(rows).reshape(len(rows), len(names))
    return {n: data[:, k] for k, n in enumerate(names)}


# -------------------------------------------------------------------- report
def machine() -> str:
    model = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    from importlib.metadata import version

    import rclpy  # noqa: F401 - version of the installed rclpy
    memory = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE") / 2**30
    return (f"{model}, {os.cpu_count()} cores, {memory:.0f} GiB; Linux {platform.release()}; "
            f"Python {platform.python_version()}; rclpy {version('ros-rclpy')} (Fast DDS)")


def estimator_cpu(o: dict) -> float | None:
    """The estimator's CPU [% of one core]: its node processes summed (multi, grouped);
    composed, the process of the estimator's nodes (with the recorder that measures the
    latency: conservative); None where the simulator shares the process (single)."""
    cpu = o["cpu"]
    if o["mode"] == "composed":
        return cpu.get("wind_stack")
    if o["mode"] == "single":
        return None
    return sum(v for k, v in cpu.items() if k.startswith("observer") or k == "fusion")


def target_text(o: dict) -> str:
    """Whether the run meets issue 15's target for its mode (8 rotors)."""
    if o["rotors"] != 8 or o["mode"] not in TARGETS or "error" in o:
        return ""
    cpu_max, p99_max = TARGETS[o["mode"]]
    est = estimator_cpu(o)
    ok = o["drops"] == 0 and o["stale"] == 0 and est is not None and est < cpu_max and \
        o["latency_p99_ms"] < p99_max
    return f"{'met' if ok else 'NOT met'} (< {cpu_max:g} %, p99 < {p99_max:g} ms)"


def report(args, offline_results, online_results, sweeps) -> str:
    lines = ["# Benchmarks", "",
             f"- Machine: {machine()}",
             f"- Date: {datetime.now(UTC).strftime('%Y-%m-%d %H:%M UTC')}",
             f"- Command: `{' '.join(['python', 'tools/benchmark.py', *sys.argv[1:]])}` "
             "(`make bench`)",
             "- What is measured: see the docstring of tools/benchmark.py.", "",
             "## Offline", "",
             "| rotors | log | batch core | rotor-samples/s | batch x real time | per-sample "
             "path per sample (all rotors) | per-sample x real time | wind_replay (CSV "
             "in/out) x real time |", "|---|---|---|---|---|---|---|---|"]
    for r, o in offline_results.items():
        lines.append(f"| {r} | {o['samples'] / 1000:.0f} s at 1 kHz | {o['batch_s']:.2f} s | "
                     f"{o['rotor_samples_per_s'] / 1e6:.2f} M | {o['batch_x_real_time']:.0f} | "
                     f"{o['per_sample_us']:.0f} us | {o['per_sample_x_real_time']:.1f} | "
                     f"{o['replay_x_real_time']:.0f} |")
    lines += ["", "## Online: the graph at 1 kHz, real time", "",
              "2 rotors: config/paper.yaml. 8 rotors: config/vehicles/octorotor.yaml + "
              "config/scenarios/octorotor_f4.yaml (every rotor fused, propulsion wrench and "
              "wind force at every published stamp). Modes: multi (one process per node), "
              "grouped (the observers in one process, the fusion in another), composed (the "
              "estimator's nodes and the recorder in one process, the simulator in its own: "
              "`wind_stack --mode single --sim-process`, as with a real driver), single "
              "(everything in one process, the simulator wired directly). batch: samples per "
              "motor message (the simulator's batch_size: 1 = MotorState per sample, 10 = "
              "one MotorStateBatch per 10 ms); output: the fusion's output_period (0: every "
              "estimate is published). Latency: from the last sample to its wind estimate (from "
              "the wall time the last of the stamp's messages, every rotor's, was published "
              "to the arrival of its wind estimate at the recorder; steady: over the samples "
              "from 1 s after the first to 0.5 s before the last, as the CPU, and over the "
              "whole run apart (its start includes the DDS matching); until 2026-12-15 the "
              "tables measured from before the first rotor's message, which added the "
              "simulator's own publishing of the 8 messages, 1-3 ms). Estimator CPU: "
              "see estimator_cpu() in tools/benchmark.py.", "",
              "| rotors | mode | batch | output | duration | samples | estimates (expected) "
              "| drops | STALE | latency p50 / p99 / max (steady) | latency p99 / max (whole "
              "run) | CPU per process (% of one core) | estimator CPU | target | peak RSS per "
              "process |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for o in online_results:
        head = (f"| {o['rotors']} | {o['mode']} | {o.get('batch', 1)} | "
                f"{1e3 * o.get('output_period', 0.0):g} ms | {o['seconds']:g} s |")
        if "error" in o:
            lines.append(f"{head} failed (exit {o['exit']}) | | | | | | | | | |")
            continue
        cpu = ", ".join(f"{k} {v:.0f}" for k, v in sorted(o["cpu"].items()))
        rss = ", ".join(f"{k} {v:.0f} MB" for k, v in sorted(o["rss_mb"].items()))
        est = estimator_cpu(o)
        lines.append(f"{head} {o['samples']} | {o['estimates']} ({o['expected']}) | "
                     f"{o['drops']} | {o['stale']} | "
                     f"{o['latency_p50_ms']:.2f} / {o['latency_p99_ms']:.2f} / "
                     f"{o['latency_max_ms']:.1f} ms | {o['latency_all_p99_ms']:.2f} / "
                     f"{o['latency_all_max_ms']:.1f} ms | {cpu} | "
                     f"{'(shares the simulator)' if est is None else f'{est:.0f} %'} | "
                     f"{target_text(o)} | {rss} |")
    lines += ["", "## Highest sample rate without drops", "",
              "Short runs at rate_factor x 1 kHz (simulated seconds per wall second); "
              "'held' means no drop and no STALE estimate.", "",
              "| rotors | mode | batch | output | rates tried (drops, STALE) | highest held |",
              "|---|---|---|---|---|---|"]
    for (rotors, mode, batch, output), runs in sweeps.items():
        tried = ", ".join(f"{o['rate']:g}x ({o.get('drops', '-')}, {o.get('stale', '-')})"
                          for o in runs)
        held = [o["rate"] for o in runs if o.get("drops") == 0 and o.get("stale") == 0]
        lines.append(f"| {rotors} | {mode} | {batch} | {1e3 * output:g} ms | {tried} | "
                     f"{f'{max(held):g} kHz' if held else 'none'} |")
    return "\n".join(lines) + "\n"


REPLAY_HEADING = "## Offline: wind_replay, whole process"


def replay_section(quick: bool) -> list[str]:
    sys.path.insert(0, str(ROOT / "tools"))
    import replay_benchmark

    load = os.getloadavg()[0]
    results = replay_benchmark.run(quick)
    return [REPLAY_HEADING, "", "`python tools/benchmark.py --only replay` regenerates this "
            "section alone; what is measured: the docstring of tools/replay_benchmark.py. "
            f"Load average when it started: {load:.1f} on {os.cpu_count()} cores (a shared "
            "machine: wall times include waiting for the CPU).", "",
            *replay_benchmark.table(results)]


def replace_section(text: str, heading: str, section: list[str]) -> str:
    """``text`` with the section under ``heading`` (to the next ``## ``) replaced by
    ``section`` (inserted before the online tables if there is none)."""
    lines = text.rstrip("\n").split("\n")
    if heading in lines:
        start = lines.index(heading)
        end = next((k for k in range(start + 1, len(lines)) if lines[k].startswith("## ")),
                   len(lines))
        lines[start:end] = section + ([""] if end < len(lines) else [])
    else:
        at = next((k for k, line in enumerate(lines) if line.startswith("## Online")),
                  len(lines))
        lines[at:at] = section + [""] if at < len(lines) else [""] + section
    return "\n".join(lines) + "\n"


#: The online runs: (rotors, mode, batch size, output period [s]). The 8-rotor rows: today's
#: per-sample form (multi), the levers one at a time (composed), and the shipped settings
#: for the targets (grouped and composed, 10-sample batches, 100 Hz output).
RUNS = [(2, "grouped", 1, 0.0), (2, "multi", 1, 0.0), (2, "single", 1, 0.0),
        (8, "multi", 1, 0.0), (8, "composed", 1, 0.0), (8, "composed", 10, 0.0),
        (8, "composed", 10, 0.01), (8, "composed", 5, 0.01), (8, "grouped", 10, 0.01),
        (8, "single", 10, 0.01)]
#: Rates (x real time) tried beyond the real-time run, per configuration.
SWEEPS = {(2, "grouped", 1, 0.0): (1.5, 2.0, 3.0), (2, "single", 1, 0.0): (1.5, 2.0, 3.0),
          (8, "composed", 10, 0.01): (1.5, 2.0), (8, "grouped", 10, 0.01): (1.5, 2.0)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="short runs (smoke test)")
    parser.add_argument("--output", default=str(ROOT / "docs" / "benchmarks.md"))
    parser.add_argument("--only", choices=("all", "replay"), default="all",
                        help="'replay': only the wind_replay section of the output file")
    args = parser.parse_args()
    if shutil.which("wind_stack") is None:
        print("run inside the workspace: source setup.sh", file=sys.stderr)
        return 2
    if args.only == "replay":
        section = replay_section(args.quick)
        out = Path(args.output)
        out.write_text(replace_section(out.read_text() if out.exists() else "# Benchmarks\n",
                                       REPLAY_HEADING, section))
        print("\n".join(section))
        return 0
    work = Path(tempfile.mkdtemp(prefix="windvec-bench-"))
    domain = 40 + os.getpid() % 50
    long_run, short_run = (10.0, 5.0) if args.quick else (60.0, 20.0)
    offline_results = {r: offline(r, 40.0 if args.quick else 200.0, work) for r in (2, 8)}
    print("offline done", flush=True)
    online_results = []
    for rotors, mode, batch, output in RUNS:
        seconds = long_run if rotors == 2 else short_run
        online_results.append(online(rotors, mode, seconds, 1.0, work, domain, batch, output))
        print(f"online {rotors} rotors {mode} batch {batch} output {output:g} done", flush=True)
    sweeps = {}
    for key, rates in SWEEPS.items():
        rotors, mode, batch, output = key
        runs = [o for o in online_results if (o["rotors"], o["mode"], o["batch"],
                                              o["output_period"]) == key]
        for rate in rates:
            runs.append(online(rotors, mode, 6.0 * rate if rate >= 1 else 3.0, rate,
                               work, domain, batch, output))
        sweeps[key] = sorted(runs, key=lambda o: o["rate"])
        print(f"sweep {key} done", flush=True)
    text = replace_section(report(args, offline_results, online_results, sweeps),
                           REPLAY_HEADING, replay_section(args.quick))
    Path(args.output).parent.mkdir(parents=True, exist_ok=True)
    Path(args.output).write_text(text)
    print(text)
    shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
