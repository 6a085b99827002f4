"""Faults through the running nodes, and invalid params files refused at start-up."""

from __future__ import annotations

import math
import re
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import TwistWithCovarianceStamped

from propeller_sim.params import sim_config
from propeller_sim.simulator import Simulator
from wind_msgs.msg import MotorState, RotorAirflow, WindEstimate
from wind_vector_estimator.config.loading import load_params_file

OBSERVER_MODULE = "wind_vector_estimator.ros.nodes.observer"
FUSION_MODULE = "wind_vector_estimator.ros.nodes.fusion"

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "config" / "paper.yaml"
ROTORS = ("rotor1", "rotor2")


def samples(duration=3.0):
    values = {**load_params_file(PAPER, "/propeller_sim"), "duration": duration,
              "wind.speed.times": [0.0, 0.5], "wind.speed.values": [0.0, 5.0],
              "wind.angle.times": [0.0], "wind.angle.values": [math.radians(10)]}
    return Simulator(sim_config(values)[0]).run()


def motor_state(rotor, k, x, current=None):
    msg = MotorState(sequence=k, current=x.current if current is None else current,
                     angular_velocity=x.angular_velocity, angle=x.angle)
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(k * 1_000_000, 1_000_000_000)
    msg.header.frame_id = rotor
    return msg


def start_estimator(graph):
    nodes = [graph.start(f"observer_{r}", sys.executable, "-m", OBSERVER_MODULE, params_file=PAPER,
                         ros_args=("-r", f"__ns:=/{r}")) for r in ROTORS]
    nodes.append(graph.start("fusion", sys.executable, "-m", FUSION_MODULE,
                             params_file=PAPER))
    return nodes


def test_faults_through_the_nodes_are_flagged_reported_and_recovered(graph, probe):
    data = samples()
    probe.subscribe("wind", WindEstimate)
    probe.subscribe("wind/twist", TwistWithCovarianceStamped)
    for r in ROTORS:
        probe.subscribe(f"{r}/airflow", RotorAirflow)
    probe.subscribe("/diagnostics", DiagnosticArray)
    pubs = {r: probe.publisher(f"{r}/motor_state", MotorState) for r in ROTORS}
    nodes = start_estimator(graph)
    for r in ROTORS:
        probe.wait_for_subscribers(f"{r}/motor_state", timeout=30)
        probe.wait_for_publishers(f"{r}/airflow", timeout=30)
    probe.wait_for_publishers("wind", timeout=30)
    time.sleep(1.0)  # let the fusion's subscriptions match the observers
    start = time.monotonic()
    for k, s in enumerate(data):
        for i, r in enumerate(ROTORS):
            if r == "rotor2" and 1400 <= k < 1900:
                continue                                             # rotor 2 silent 0.5 s
            current = math.nan if (r == "rotor1" and 1200 <= k < 1210) else None  # NaN
            pubs[r].publish(motor_state(r, k, s.rotors[i], current))
            if r == "rotor2" and k == 1300:
                pubs[r].publish(motor_state(r, k, s.rotors[i]))       # duplicate
            if r == "rotor1" and k == 2000:
                pubs[r].publish(motor_state(r, 1995, data[1995].rotors[i]))  # out of order
        lag = (k + 1) * 1e-3 - (time.monotonic() - start)
        if lag > 0:
            time.sleep(lag)                                          # real time, 1 kHz
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline and probe.count("wind") < len(data) - 300:
        time.sleep(0.1)
    time.sleep(1.5)  # the last diagnostics round
    wind = probe.messages("wind")
    t = np.array([m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in wind])
    status = np.array([m.status for m in wind])
    numbers = np.array([[m.speed, m.angle, m.speed_variance, m.angle_variance, m.velocity.x,
                         m.velocity.y, m.velocity.z, *m.velocity_covariance] for m in wind])
    assert np.all(np.isfinite(numbers)), "a non-finite number was published"
    assert np.all(np.diff(t) > 0), "not in stamp order"
    # rotor 2 silent 0.5 s: every stamp of rotor 1 from the silence on is published STALE
    # (none lost), in stamp order, when rotor 2 is back (its next stamp shows the gap)
    silent = (t >= 1.4 - 1e-6) & (t < 1.9 - 1e-6)
    assert silent.sum() == 500 and np.all(status[silent] == WindEstimate.STATUS_STALE)
    nan_rows = [m for m in probe.messages("rotor1/airflow")
                if 1200 <= m.sequence < 1210]
    assert nan_rows and all(m.status == RotorAirflow.STATUS_INVALID_INPUT for m in nan_rows)
    for topic in ("rotor1/airflow", "rotor2/airflow"):
        for m in probe.messages(topic):
            assert all(math.isfinite(x) for x in (m.counter_torque, m.inflow_velocity,
                                                  m.inflow_velocity_variance))
    end = t > 2.6  # recovered: 0.7 s after rotor 2 came back
    assert np.all(np.isin(status[end], [WindEstimate.STATUS_OK, WindEstimate.STATUS_DEGRADED]))
    assert abs(np.mean([m.speed for m, e in zip(wind, end, strict=True) if e]) - 5.0) < 0.25
    fusion_diag = [s for a in probe.messages("/diagnostics") for s in a.status
                   if s.name == "/fusion"]
    assert fusion_diag, "the fusion node published no diagnostics"
    last = {kv.key: kv.value for kv in fusion_diag[-1].values}
    assert int(last["unpaired rotor1"]) >= 500 and int(last["late rotor2"]) >= 1
    assert int(last["estimates STALE"]) >= 500 and int(last["published"]) == len(data)
    assert int(last["late rotor1"]) >= 1 and int(last["estimates STALE"]) > 0
    assert "rotor2" in last["last error"]
    twists = {(m.header.stamp.sec, m.header.stamp.nanosec): m
               for m in probe.messages("wind/twist")}
    assert len(twists) >= 0.9 * len(wind)  # the standard-message copy, while subscribed
    for m in wind[::97]:
        tw = twists.get((m.header.stamp.sec, m.header.stamp.nanosec))
        if tw is not None:
            assert tw.twist.twist.linear.x == m.velocity.x and tw.header.frame_id == "base_link"
            assert list(tw.twist.covariance)[:3] == list(m.velocity_covariance)[:3]
    observer_diag = [s for a in probe.messages("/diagnostics") for s in a.status
                     if s.name == "/rotor1/observer"]
    assert int({kv.key: kv.value for kv in observer_diag[-1].values}
               ["samples INVALID_INPUT"]) >= 10
    graph.shutdown()
    for node in nodes:
        node.assert_clean_exit()


BAD_PARAMS = {
    "missing key": ({"/**": {"ros__parameters": {"rotor2": {"inertia": None}}}},
                    r"parameter 'rotor2.inertia' is missing"),
    "wrong type": ({"/**": {"ros__parameters": {"rotor1": {"inertia": 1}}}},
                   r"parameter 'rotor1.inertia' has the wrong type: expected double"),
    "out of range": ({"/**": {"ros__parameters": {"rotor1": {"diameter": -0.2}}}},
                     r"parameter 'rotor1.diameter': out of range, .* in \(0, 10\]"),
    "observer range": ({"/**/observer": {"ros__parameters": {"poles": [12.0, -5.0]}}},
                       r"parameter 'poles\[1\]' = -5: allowed range \(0, 1570.8\) \[rad/s\]"),
    "unknown key": ({"/**/observer": {"ros__parameters": {"pols": [12.0, 105.0]}}},
                    r"unknown parameter 'pols' in block '/\*\*/observer' \(node observer\) "
                    r"\(did you mean 'poles'\?\)"),
    "missing csv": ({"/**": {"ros__parameters": {"rotor1": {
        "torque_coefficient_table": "/nonexistent/cq.csv"}}}},
        r"'rotor1.torque_coefficient_table' = '/nonexistent/cq.csv': file not found"),
}


@pytest.mark.parametrize("case", sorted(BAD_PARAMS))
def test_an_invalid_params_file_stops_the_observer_with_one_clear_message(graph, tmp_path, case):
    overlay, expected = BAD_PARAMS[case]
    if case == "missing key":  # a params file that lacks the key entirely
        text = PAPER.read_text().replace("      inertia: 1.0e-4\n", "")
        base = tmp_path / "paper_without_key.yaml"
        base.write_text(text)
        files = ("--params-file", str(base))
    else:
        path = tmp_path / "bad.yaml"
        path.write_text(yaml.safe_dump(overlay))
        files = ("--params-file", str(PAPER), "--params-file", str(path))
    rotor = "rotor2" if case == "missing key" else "rotor1"
    node = graph.start("observer", sys.executable, "-m", OBSERVER_MODULE,
                       ros_args=("-r", f"__ns:=/{rotor}", *files))
    assert node.wait(timeout=30) == 2
    errors = node.error_lines()
    assert len(errors) == 1, node.stderr()
    assert re.search(expected, errors[0]), errors[0]
    assert "Traceback" not in node.stderr()


def test_a_non_invertible_table_and_an_inconsistent_rotor_count_are_refused(graph, tmp_path):
    table = tmp_path / "cq.csv"
    table.write_text("advance_ratio,torque_coefficient\n" + "".join(
        f"{0.1 * k:.1f},{0.010 + 0.0005 * k:.4f}\n" for k in range(8)))  # never decreases
    flat = tmp_path / "flat.yaml"
    flat.write_text(yaml.safe_dump({"/**": {"ros__parameters": {"rotor1": {
        "torque_coefficient_table": str(table)}}}}))
    three = tmp_path / "three.yaml"
    three.write_text(yaml.safe_dump({"/**": {"ros__parameters": {
        "rotor_names": ["rotor1", "rotor2", "rotor3"]}},
        "/**/fusion": {"ros__parameters": {"rotors": ["rotor1", "rotor3"]}}}))
    observer = graph.start("observer", sys.executable, "-m", OBSERVER_MODULE, ros_args=(
                               "-r", "__ns:=/rotor1", "--params-file", str(PAPER),
                               "--params-file", str(flat)))
    fusion = graph.start("fusion", sys.executable, "-m", FUSION_MODULE,
                         ros_args=("--params-file", str(PAPER), "--params-file", str(three)))
    assert observer.wait(timeout=30) == 2 and fusion.wait(timeout=30) == 2
    assert "no invertible branch" in observer.error_lines()[0]
    assert "parameter 'rotor3.axis' is missing" in fusion.error_lines()[0]
