"""The whole vehicle: the 3D air velocity from every rotor of the hexarotor and the
octorotor (config/vehicles) in simulated wind (config/scenarios), offline and through
the node graph.

Offline, the simulator runs in this process (the vehicle files' sensors: encoder angle
measured, 4096 counts, 5 mA current noise), its log is written as wind_stack writes it,
and the same core as wind_replay estimates from it. Accuracy is asserted from 2 s after
the wind step (at 1 s) to the end (4 s: 1000 samples). The graph tests run wind_stack
and compare its recorded estimate with wind_replay on the simulator's log.
"""

from __future__ import annotations

import math
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml

from propeller_sim.params import sim_config
from propeller_sim.sample_log import simulate_log
from propeller_sim.simulator import Simulator
from propeller_sim.truth import TruthDefinitions
from wind_vector_estimator.cli.stack import check_configuration
from wind_vector_estimator.config.build import pipeline_config, rig_values, rotor_setup
from wind_vector_estimator.config.loading import merged, read_params_files
from wind_vector_estimator.core.fusion.pipeline import WindPipeline
from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE, WindStatus
from wind_vector_estimator.core.timebase import NS_PER_S
from wind_vector_estimator.io.motor_log import read_motor_log
from wind_vector_estimator.io.tables import read_table
from wind_vector_estimator.ros.runtime.processes import ProcessGraph, isolated_ros_env

ROOT = Path(__file__).resolve().parents[1]
VEHICLES = ROOT / "config" / "vehicles"
SCENARIOS = ROOT / "config" / "scenarios"
DURATION = 4.0   # [s]
SETTLED = 3.0    # [s]: 2 s after the wind step at 1 s
ACCURACY = 0.03  # |v_hat - v| / |v|


def params(vehicle: str, scenario: str, tmp_path: Path, sim: dict | None = None,
           **fusion) -> list[str]:
    short = tmp_path / "short.yaml"
    short.write_text(yaml.safe_dump({"/**/propeller_sim": {"ros__parameters": {
        "duration": DURATION, **(sim or {})}}, "/**/fusion": {"ros__parameters": fusion}}))
    return [str(VEHICLES / f"{vehicle}.yaml"), str(SCENARIOS / f"{vehicle}_{scenario}.yaml"),
            str(short)]


def simulate(files: list[str], path: Path) -> dict[str, np.ndarray]:
    """Run the scenario in this process; write its log (as wind_stack does) to ``path``."""
    blocks = read_params_files(files)
    config, _ = sim_config(merged(blocks, "/propeller_sim"))
    fused = pipeline_config(merged(blocks, "/fusion")).rotors
    log = simulate_log(Simulator(config), TruthDefinitions(
        {r.name: r.axis for r in config.rotors}, fused))
    log.write(path)
    return {name: np.array(col) for name, col in zip(log.names, log.columns, strict=True)}


def estimate(files: list[str], log_path: Path) -> dict[str, np.ndarray]:
    """The wind estimate of a log with wind_replay's core (cli/replay.py), with the full
    velocity covariance wind_replay does not write."""
    blocks = read_params_files(files)
    fusion_values = merged(blocks, "/fusion")
    names = rig_values(fusion_values)["rotor_names"]
    setups = [rotor_setup(merged(blocks, f"/{n}/observer"), n) for n in names]
    config = pipeline_config(fusion_values)
    columns, bad = read_motor_log(log_path, len(names), True)
    assert bad == 0
    t = columns["time"]
    rotors = {s.name: s.estimator().process_batch(t, columns[f"current_{i}"],
                                                  columns[f"omega_{i}"], columns[f"angle_{i}"])
              for i, s in enumerate(setups, start=1)}
    wind = WindPipeline(config).run_batch(np.rint(t * NS_PER_S).astype(np.int64),
                                          [rotors[r] for r in config.rotors])
    wind["time"] = t
    return wind


def axes(vehicle: str) -> np.ndarray:
    blocks = read_params_files(VEHICLES / f"{vehicle}.yaml")
    values = merged(blocks, "/fusion")
    return np.array([values[f"{n}.axis"] for n in values["rotor_names"]])


def mask(rotors) -> int:
    return sum(1 << (i - 1) for i in rotors)


# (vehicle, scenario, rotors the observability map calls usable)
FULL = [("hexarotor", "f1", (1, 2, 4, 5)), ("hexarotor", "per_rotor", (1, 2, 4, 5)),
        ("octorotor", "f3", (1, 2, 8)), ("octorotor", "per_rotor", (1, 2, 3, 8))]


@pytest.mark.parametrize("vehicle,scenario,usable", FULL, ids=[f"{v}_{s}" for v, s, _ in FULL])
def test_fully_observable_vector_within_3_percent(vehicle, scenario, usable, tmp_path):
    files = params(vehicle, scenario, tmp_path)
    log = simulate(files, tmp_path / "motor_log.csv")
    wind = estimate(files, tmp_path / "motor_log.csv")
    k = wind["time"] >= SETTLED
    assert k.sum() == 1000
    truth = np.column_stack([log[f"true_velocity_{c}"] for c in "xyz"])[k]
    error = wind["velocity"][k] - truth
    speed = np.linalg.norm(truth, axis=1)
    assert np.all(wind["status"][k] == WindStatus.OK)
    assert np.max(np.linalg.norm(error, axis=1) / speed) < ACCURACY
    # the rotors the map calls usable are used (the estimator may use more: see the note)
    used = wind["rotors_used"][k].astype(int)
    assert np.mean(used & mask(usable) == mask(usable)) > 0.99
    # the reported covariance is not overconfident: the error lies within its 2 sigma
    # along each principal axis in at least 95 % of the samples
    lam, U = np.linalg.eigh(wind["velocity_covariance"][k].reshape(-1, 3, 3))
    z = np.abs(np.einsum("nji,nj->ni", U, error)) / np.sqrt(lam)
    assert np.mean(np.all(z <= 2.0, axis=1)) > 0.95
    # direction as the truth defines it
    assert np.max(np.abs(np.angle(np.exp(1j * (wind["azimuth"][k] - log["true_azimuth"][k])))
                      )) < 0.03
    assert np.max(np.abs(wind["elevation"][k] - log["true_elevation"][k])) < 0.03


PARTIAL = ["hexarotor", "octorotor"]


@pytest.mark.parametrize("vehicle", PARTIAL)
def test_partial_is_reported_with_the_unseen_direction_unobserved(vehicle, tmp_path):
    """Only rotors 1 and 2 are usable: the normal of their axes' plane is not seen. The
    estimate says PARTIAL with the variance 1e6 there, its observed components are
    right, and no component is wrong beyond 3 sigma of the reported covariance."""
    files = params(vehicle, "partial", tmp_path)
    log = simulate(files, tmp_path / "motor_log.csv")
    wind = estimate(files, tmp_path / "motor_log.csv")
    k = wind["time"] >= SETTLED
    assert np.all(wind["status"][k] == WindStatus.PARTIAL)
    assert np.all(wind["rotors_used"][k] == 0b11)
    a = axes(vehicle)
    normal = np.cross(a[0], a[1])
    normal /= np.linalg.norm(normal)
    C = wind["velocity_covariance"][k].reshape(-1, 3, 3)
    np.testing.assert_allclose(np.einsum("i,nij,j->n", normal, C, normal),
                               UNOBSERVED_VARIANCE, rtol=1e-6)
    truth = np.column_stack([log[f"true_velocity_{c}"] for c in "xyz"])[k]
    error = wind["velocity"][k] - truth
    in_plane = error - np.outer(error @ normal, normal)
    assert np.max(np.linalg.norm(in_plane, axis=1) / np.linalg.norm(truth, axis=1)) < ACCURACY
    lam, U = np.linalg.eigh(C)
    z = np.abs(np.einsum("nji,nj->ni", U, error)) / np.sqrt(lam)
    assert np.max(z) < 3.0


def run_stack(domain: int, files: list[str], out: Path, *args: str):
    graph = ProcessGraph(isolated_ros_env(domain), out / "proc")
    try:
        args = [a for f in files for a in ("--params-file", f)] + list(args)
        stack = graph.start("wind_stack", "wind_stack", *args, "--output", str(out))
        code = stack.wait(timeout=180)
    finally:
        graph.shutdown()
    return code, stack


COMPARED = ("wind_speed", "airflow_angle", "wind_speed_variance", "airflow_angle_variance",
            "velocity_x", "velocity_y", "velocity_z", "azimuth", "elevation",
            "azimuth_variance", "elevation_variance")
COVARIANCE = {"xx": 0, "xy": 1, "xz": 2, "yy": 4, "yz": 5, "zz": 8}
GRAPH = [("hexarotor", "f1", "multi", "10.00, 30.0, 45.0", 1),
         ("octorotor", "f3", "single", "10.00, 0.0, 0.0", 1),
         ("octorotor", "f3", "grouped", "10.00, 0.0, 0.0", 10)]


@pytest.mark.parametrize("vehicle,scenario,mode,truth,batch", GRAPH,
                         ids=[f"{g[0]}_{g[2]}_batch{g[4]}" for g in GRAPH])
def test_graph_wind_equals_wind_replay(vehicle, scenario, mode, truth, batch, ros_domain_id,
                                       tmp_path):
    """wind_stack (every rotor fused; one process per node for the hexarotor, composed
    in one process for the octorotor, and the octorotor's observers in one process with
    the motor samples in 10 ms batches) gives wind_replay's numbers on the simulator's
    log, its truth's angle is the estimate's, and its report has the 3D figure."""
    # One process per node is ten processes at 1 kHz, more than a shared two-core
    # machine keeps up with in real time: at half of it, and with a fusion that waits
    # for a late rotor for 5 s (instead of 0.25 s) before it reports STALE and buffers
    # 10 s of samples (instead of 1 s) meanwhile.
    files = params(vehicle, scenario, tmp_path, {"batch_size": batch}, stale_timeout=5.0,
                   max_pending=10000)
    out = tmp_path / "run"
    code, stack = run_stack(ros_domain_id, files, out, "--mode", mode, "--rate-factor",
                            "0.5" if mode == "multi" else "1.0")
    assert code == 0, stack.stdout()[-3000:] + stack.stderr()[-3000:]
    wind = read_table(out / "wind.csv")
    n = round(DURATION * 1000)
    assert np.rint(wind["time"] * 1000).astype(int).tolist() == list(range(n))
    replayed = tmp_path / "replay.csv"
    result = subprocess.run(["wind_replay", *[a for f in files for a in ("--params-file", f)],
                             "--input", str(out / "motor_log.csv"), "--output", str(replayed)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    replay = read_table(replayed)
    assert np.array_equal(replay["time"], wind["time"])
    # Numbers to 1e-9; variances to 1e-3 relative: while a direction is barely observed
    # (its information near the prior's 0.01) the covariance is R^-1 V R^-1 with R
    # conditioned 1e7, and the nodes' and replay's rounding (per sample, and as linear
    # filters) differ by up to 1.3e-4 relative in a variance (measured).
    for name in COMPARED:
        rtol = 1e-3 if name.endswith("variance") else 1e-9
        np.testing.assert_allclose(wind[name], replay[name], rtol=rtol, atol=1e-9, err_msg=name)
    for name in ("status", "rotors_used"):
        assert np.array_equal(wind[name], replay[name]), name
    core = estimate(files, out / "motor_log.csv")
    for suffix, j in COVARIANCE.items():
        name = f"velocity_covariance_{suffix}"
        # the nodes per sample, the replay and the core over the log: rounding as above
        np.testing.assert_allclose(wind[name], core["velocity_covariance"][:, j], rtol=1e-3,
                                   atol=1e-12)
        np.testing.assert_allclose(replay[name], core["velocity_covariance"][:, j], rtol=1e-9,
                                   atol=1e-12)
    # the simulator's truth angle is in the plane of the first two fused rotors, as the
    # estimate's (wind_stack passes every fused rotor)
    log = read_table(out / "motor_log.csv")
    k = wind["time"] >= SETTLED
    assert np.max(np.abs(wind["airflow_angle"][k] - log["true_airflow_angle"][k])) < \
        math.radians(0.5)
    assert (out / "wind3d.png").stat().st_size > 20000
    results = (out / "results.md").read_text()
    assert re.search(rf"\| 3\.000-3\.999 \| {re.escape(truth)} \| OK 100\.0 % \| 0\.\d\d / ",
                     results), results


@pytest.mark.parametrize("overlay", sorted(SCENARIOS.glob("*rotor_*.yaml")),
                         ids=lambda p: p.stem)
def test_scenario_overlays_validate_on_their_vehicle(overlay):
    vehicle = overlay.stem.split("_", 1)[0]
    rotors, fused, samples, _ = check_configuration(
        [str(VEHICLES / f"{vehicle}.yaml"), str(overlay)], "", True)
    assert fused == tuple(rotors) and samples > 0
    header = " ".join(line.lstrip("#").strip() for line in overlay.read_text().splitlines()
                      if line.startswith("#"))
    assert re.search(r"The map predicts (FULL|PARTIAL)", header), header
