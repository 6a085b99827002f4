"""The paper's scenario through the real node graph (launch_testing style, without launch).

One run of ``wind_stack --params-file config/paper.yaml`` (the default mode: the two
observers in one process, the fusion and the simulator in their own; real time, 1 kHz)
is shared by the tests of this module; its outputs are checked against
the simulator's truth, against ``wind_replay`` on the same samples, and for losses.
"""

from __future__ import annotations

import csv
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from wind_msgs.msg import RotorAirflow, WindEstimate
from wind_vector_estimator.cli.report import evaluate, join_truth
from wind_vector_estimator.io.tables import read_table as read_csv
from wind_vector_estimator.ros.runtime.processes import ProcessGraph, isolated_ros_env

OBSERVER_MODULE = "wind_vector_estimator.ros.nodes.observer"
FUSION_MODULE = "wind_vector_estimator.ros.nodes.fusion"

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "config" / "paper.yaml"
SAMPLES = 10000


def run_stack(domain: int, out: Path, *args: str, timeout: float = 150.0):
    graph = ProcessGraph(isolated_ros_env(domain), out / "proc")
    try:
        stack = graph.start("wind_stack", "wind_stack", "--params-file", str(PAPER),
                            "--output", str(out), *args)
        code = stack.wait(timeout=timeout)
    finally:
        graph.shutdown()
    return code, stack


@pytest.fixture(scope="module")
def paper_run(ros_domain_id, tmp_path_factory):
    out = tmp_path_factory.mktemp("paper_grouped")
    code, stack = run_stack(ros_domain_id, out, "--mode", "grouped")
    return out, code, stack


@pytest.fixture(scope="module")
def wind(paper_run):
    out, code, stack = paper_run
    assert code == 0, stack.stdout() + stack.stderr()
    data = read_csv(out / "wind.csv")
    join_truth(data, read_csv(out / "motor_log.csv"))
    return data


def test_stack_and_every_node_exit_0_without_errors(paper_run):
    out, code, stack = paper_run
    assert code == 0, stack.stdout()[-3000:] + stack.stderr()[-3000:]
    stack.assert_clean_exit()
    logs = sorted((out / "logs").glob("*.stderr"))
    # grouped: the observers in one process, the fusion, the simulator
    assert {p.stem for p in logs} == {"observers", "fusion", "propeller_sim"}
    for log in logs:
        text = log.read_text()
        assert "Traceback" not in text and "[ERROR]" not in text, f"{log.name}:\n{text[-2000:]}"


def test_no_sample_is_lost_at_1_khz_in_real_time(paper_run, wind):
    out, _, _ = paper_run
    stamps = np.rint(wind["time"] * 1000).astype(int)
    assert stamps.tolist() == list(range(SAMPLES))      # every sample fused, in order
    with (out / "motor_log.csv").open() as f:
        assert sum(1 for _ in f) - 1 == SAMPLES           # the simulator published them all
    summary = (out / "logs" / "fusion.stderr").read_text()
    assert "received {'rotor1': 10000, 'rotor2': 10000}" in summary
    assert "unpaired {'rotor1': 0, 'rotor2': 0}, late {'rotor1': 0, 'rotor2': 0}" in summary
    assert not np.any(wind["status"] == WindEstimate.STATUS_STALE)


def test_paper_scenario_accuracy(wind):
    """Steady state (mean from 1 s after each change) within 2 % of V = 5 m/s and 0.5 deg of
    alpha = 10 and 15 deg; the 0.2 s running mean of V within 2 % by 1 s after the wind
    starts and of alpha within 0.5 deg by 1.5 s after it. At 15 deg rotor 1 works at the
    knee of C_Q, where 5 mA of current noise makes alpha wander by about +-1 deg (this is
    reported, not hidden: the worst samples are bounded loosely below)."""
    results = evaluate(wind)
    assert [(round(r.start, 3), round(math.degrees(r.true_angle))) for r in results] == \
        [(2.0, 10), (6.0, 15)]
    for r in results:
        assert abs(r.speed_error_percent) < 2.0
        assert abs(r.angle_error_deg) < 0.5
        assert r.speed_worst_percent < 15.0 and r.angle_worst_deg < 1.5
    assert results[0].speed_settling < 1.0
    assert results[0].angle_settling < 1.5
    before = wind["time"] < 2.0
    statuses = set(wind["status"][before].astype(int).tolist())
    # in calm air never a confident estimate: converging, no airflow, or the rotors' torque
    # noise crossing the static torque (no measurement: held, DEGRADED)
    assert statuses <= {WindEstimate.STATUS_INVALID, WindEstimate.STATUS_NO_AIRFLOW,
                        WindEstimate.STATUS_DEGRADED}
    assert np.all(np.isfinite(wind["wind_speed"])) and np.all(np.isfinite(wind["airflow_angle"]))


def test_graph_output_equals_wind_replay_on_the_same_samples(paper_run, wind, tmp_path):
    out, _, _ = paper_run
    est = tmp_path / "replay.csv"
    result = subprocess.run(["wind_replay", "--params-file", str(PAPER), "--input",
                             str(out / "motor_log.csv"), "--output", str(est)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    replay = read_csv(est)
    assert np.array_equal(replay["time"], wind["time"])
    # Numbers to 1e-9; variances to 1e-6 relative: the nodes update per sample, the replay
    # as linear filters over the whole log, and where the information is small (a rotor back
    # from a hold) the rounding of R^-1 V R^-1 differs by up to 5e-8 relative (measured).
    for name in ("wind_speed", "airflow_angle", "wind_speed_variance", "airflow_angle_variance",
                 "velocity_x", "velocity_y", "velocity_z", "azimuth", "elevation"):
        rtol = 1e-6 if name.endswith("variance") else 1e-9
        np.testing.assert_allclose(replay[name], wind[name], rtol=rtol, atol=1e-9, err_msg=name)
    assert np.array_equal(replay["status"], wind["status"])


def test_single_process_mode_gives_the_same_numbers(ros_domain_id, tmp_path, wind):
    code, stack = run_stack(ros_domain_id, tmp_path, "--mode", "single")
    assert code == 0, stack.stdout()[-2000:] + stack.stderr()[-2000:]
    single = read_csv(tmp_path / "wind.csv")
    assert np.array_equal(single["time"], wind["time"])
    for name in ("wind_speed", "airflow_angle", "status"):
        np.testing.assert_allclose(single[name], wind[name], rtol=1e-12, atol=1e-12)


def test_two_vehicles_side_by_side_in_their_namespaces(ros_domain_id, tmp_path):
    short = tmp_path / "short.yaml"
    short.write_text(yaml.safe_dump({"/**/propeller_sim": {"ros__parameters": {
        "duration": 1.0, "wind": {"speed": {"times": [0.0], "values": [5.0]}}}}}))
    # (shorter than the report's 1 s settling allowance: the table is empty, no error)
    graph = ProcessGraph(isolated_ros_env(ros_domain_id), tmp_path / "proc")
    try:
        stacks = [graph.start(ns, "wind_stack", "--params-file", str(PAPER), "--params-file",
                              str(short), "--mode", "single", "--namespace", ns,
                              "--rate-factor", "0.5", "--output", str(tmp_path / ns))
                  for ns in ("uav1", "uav2")]
        codes = [s.wait(timeout=90) for s in stacks]
    finally:
        graph.shutdown()
    assert codes == [0, 0], [s.stdout()[-1500:] for s in stacks]
    for ns in ("uav1", "uav2"):
        assert len(read_csv(tmp_path / ns / "wind.csv")["time"]) == 1000  # its own, not both


def test_nodes_exit_0_on_sigint(graph, probe, tmp_path):
    probe.subscribe("rotor1/airflow", RotorAirflow)
    nodes = [graph.start("observer", sys.executable, "-m", OBSERVER_MODULE,
                         params_file=PAPER, ros_args=("-r", "__ns:=/rotor1")),
             graph.start("fusion", sys.executable, "-m", FUSION_MODULE,
                         params_file=PAPER)]
    probe.wait_for_publishers("rotor1/airflow", timeout=30)
    probe.wait_for_publishers("wind", timeout=30)
    graph.shutdown()
    for node in nodes:
        node.assert_clean_exit()


def test_invalid_configuration_is_refused_before_anything_starts(ros_domain_id, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({"/**/observer": {"ros__parameters": {"poles": [12.0]}}}))
    result = subprocess.run(["wind_stack", "--params-file", str(PAPER), "--params-file",
                             str(bad)], capture_output=True, text=True, timeout=60,
                            env=isolated_ros_env(ros_domain_id))
    assert result.returncode == 2
    assert re.search(r"invalid configuration: parameter 'poles' = \[12.0\]: measurement "
                     r"'speed' needs 2 poles \[rad/s\]", result.stderr)
    assert "Traceback" not in result.stderr


def test_recorded_files_have_the_documented_columns(paper_run):
    out, _, _ = paper_run
    with (out / "motor_log.csv").open() as f:
        header = next(csv.reader(f))
    assert header[:7] == ["time", "current_1", "omega_1", "angle_1", "current_2", "omega_2",
                          "angle_2"]
    assert (out / "fig7.png").stat().st_size > 10000
    assert "| 2.000-5.999 |" in (out / "results.md").read_text()
