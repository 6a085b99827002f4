"""The simulator node publishes exactly the scenario's samples, in order, then exits 0."""

from pathlib import Path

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
