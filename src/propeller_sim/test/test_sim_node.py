"""The simulator node publishes exactly the scenario's samples, in order, then exits 0."""

from pathlib import Path

import pytest
import yaml

from wind_msgs.msg import MotorState, WindEstimate


def test_publishes_the_configured_samples_in_order_and_exits(graph, probe, paper_yaml, tmp_path):
    params = {"/**/propeller_sim": {"ros__parameters": {
        "duration": 1.5, "rate_factor": 2.0, "wait_for_subscribers": 1}}}
    path = Path(tmp_path) / "sim.yaml"
    path.write_text(yaml.safe_dump(params))
    for topic in ("rotor1/motor_state", "rotor2/motor_state"):
        probe.subscribe(topic, MotorState)
    probe.subscribe("wind_truth", WindEstimate)
    sim = graph.start("propeller_sim", "propeller_sim_node",
                      ros_args=("--params-file", str(paper_yaml), "--params-file", str(path)))
    assert sim.wait(timeout=30) == 0, sim.stderr()
    for topic in ("rotor1/motor_state", "rotor2/motor_state"):
        msgs = probe.wait_for(topic, 1500, timeout=10)
        assert len(msgs) == 1500
        assert [m.sequence for m in msgs] == list(range(1500))
        stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in msgs]
        assert stamps == [k * 1_000_000 for k in range(1500)]
        assert msgs[0].header.frame_id == topic.split("/")[0]
    assert probe.messages("wind_truth")[-1].speed == 0.0  # before the 2 s wind step
    assert len(probe.messages("wind_truth")) == 150       # every truth_period = 10 ms
    sim.assert_clean_exit()


def test_the_truth_angle_is_measured_as_the_estimate_is(graph, paper_yaml, tmp_path):
    """Defect: the truth's angle was the body azimuth, the estimate's the angle in the
    fused rotors' plane; they agreed only for the paper's geometry. Here the two rotors'
    axes span the body x-z plane and the air comes from 10 deg above body x."""
    import csv
    import math

    s = math.sin(math.radians(51.3) / 2)
    c = math.cos(math.radians(51.3) / 2)
    params = {"/**": {"ros__parameters": {"rotor1": {"axis": [c, 0.0, -s]},
                                          "rotor2": {"axis": [c, 0.0, s]}}},
              "/**/propeller_sim": {"ros__parameters": {
                  "duration": 0.05, "rate_factor": 5.0, "log_file": str(tmp_path / "log.csv"),
                  "wind": {"speed": {"times": [0.0], "values": [5.0]},
                           "angle": {"times": [0.0], "values": [0.0]},
                           "elevation": {"times": [0.0], "values": [math.radians(10.0)]}}}}}
    path = Path(tmp_path) / "xz.yaml"
    path.write_text(yaml.safe_dump(params))
    sim = graph.start("propeller_sim", "propeller_sim_node",
                      ros_args=("--params-file", str(paper_yaml), "--params-file", str(path)))
    assert sim.wait(timeout=30) == 0, sim.stderr()
    with (tmp_path / "log.csv").open() as f:
        rows = list(csv.DictReader(f))
    # in the plane of a1, a2 (normal a1 x a2 = -y), from the bisector (x) towards a2 (+z)
    assert float(rows[-1]["true_airflow_angle"]) == pytest.approx(math.radians(10.0), abs=1e-9)
