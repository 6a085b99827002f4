"""ROS 2 bags end to end: wind_stack records a bag of a simulated run (``--bag``), and
wind_replay on that bag gives the numbers wind_replay gives on the simulator's CSV log
(same samples, by another path: CDR messages instead of decimal text), and writes its
estimates as a bag the way the nodes publish them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml
from rosbags.rosbag2 import Reader

from wind_vector_estimator.io.bag import typestore
from wind_vector_estimator.io.tables import read_table
from wind_vector_estimator.ros.runtime.processes import ProcessGraph, isolated_ros_env

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "config" / "paper.yaml"
DURATION = 1.5  # [s] of simulated time: the paper's stand, 1500 samples per rotor


def replay(files, source: Path, target: Path, *extra: str) -> str:
    import subprocess

    result = subprocess.run(["wind_replay", *[a for f in files for a in ("--params-file", f)],
                             "--input", str(source), "--output", str(target), *extra],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    return result.stdout


def test_a_recorded_bag_replays_as_the_csv_log(ros_domain_id, tmp_path):
    short = tmp_path / "short.yaml"
    short.write_text(yaml.safe_dump({"/**/propeller_sim": {"ros__parameters": {
        "duration": DURATION}}}))
    files = [str(PAPER), str(short)]
    out, bag = tmp_path / "run", tmp_path / "run.mcap"
    graph = ProcessGraph(isolated_ros_env(ros_domain_id), tmp_path / "proc")
    try:
        stack = graph.start("wind_stack", "wind_stack",
                            *[a for f in files for a in ("--params-file", f)],
                            "--mode", "single", "--namespace", "uav1", "--output", str(out),
                            "--bag", str(bag))
        code = stack.wait(timeout=120)
    finally:
        graph.shutdown()
    assert code == 0, stack.stdout()[-3000:] + stack.stderr()[-3000:]
    n = round(DURATION * 1000)
    with Reader(bag) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts == {"/uav1/rotor1/motor_state": n, "/uav1/rotor2/motor_state": n,
                      "/uav1/wind": n}

    from_csv, from_bag = tmp_path / "csv.csv", tmp_path / "bag.csv"
    replay(files, out / "motor_log.csv", from_csv)
    assert f"{n} samples" in replay(files, bag, from_bag, "--namespace", "uav1")
    a, b = read_table(from_csv), read_table(from_bag)
    assert list(a) == list(b) and len(a["time"]) == n
    for name in a:
        np.testing.assert_allclose(b[name], a[name], rtol=1e-9, atol=1e-9, err_msg=name)
    # and the graph's own estimates, recorded in the bag, are the replay's
    store = typestore()
    with Reader(bag) as reader:
        conn = [c for c in reader.connections if c.topic == "/uav1/wind"]
        speed = [store.deserialize_cdr(raw, c.msgtype).speed
                 for c, _, raw in reader.messages(connections=conn)]
    np.testing.assert_allclose(speed, b["wind_speed"], rtol=1e-9, atol=1e-9)

    # estimates out as a bag: the nodes' topics and types, the CSV's numbers
    estimates = tmp_path / "est.mcap"
    replay(files, bag, estimates, "--namespace", "uav1")
    with Reader(estimates) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        wind = [store.deserialize_cdr(raw, c.msgtype) for c, _, raw in reader.messages()
                if c.topic == "/uav1/wind"]
    assert types == {"/uav1/rotor1/airflow": "wind_msgs/msg/RotorAirflow",
                     "/uav1/rotor2/airflow": "wind_msgs/msg/RotorAirflow",
                     "/uav1/wind": "wind_msgs/msg/WindEstimate",
                     "/uav1/wind/twist": "geometry_msgs/msg/TwistWithCovarianceStamped"}
    assert [m.speed for m in wind] == b["wind_speed"].tolist()
    assert [m.header.frame_id for m in wind[:1]] == ["base_link"]
