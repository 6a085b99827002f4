#!/usr/bin/env python3
"""The TU Delft log through the node graph: wind_player -> observer_node -> fusion_node.

    source setup.sh && python tools/graph_tudelft.py --calibration CAL/calibrated.yaml \\
        [--data LOG.csv.gz] [--rate-factor 2]

Plays the log (500 Hz) into ``rotor1/motor_state`` (current, bus voltage, speed), runs
the observer and the fusion as separate processes with config/tudelft.yaml and the
calibration overlay, records ``rotor1/airflow`` and ``wind`` in this process, and
compares every sample with wind_replay on the same log and params (matched by stamp).
Runs on its own ROS domain with LOCALHOST discovery; every process it starts is stopped.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import rclpy
from domain_coordinator import domain_id
from rclpy.executors import SingleThreadedExecutor

from wind_msgs.msg import RotorAirflow, WindEstimate
from wind_vector_estimator.cli.replay import replay
from wind_vector_estimator.io.tables import read_table
from wind_vector_estimator.ros.runtime.processes import ProcessGraph, isolated_ros_env
from wind_vector_estimator.testing.probe import reliable_qos
from wind_vector_estimator.testing.shared import shared_data

ROOT = Path(__file__).resolve().parents[1]
DATA = shared_data(ROOT, "tudelft", "wind_tunnel.csv.gz")
RIG = ROOT / "config" / "tudelft.yaml"


class Recorder:
    """Numbers only (stamp [ns], value, status) of the two topics, spun in a thread."""

    def __init__(self, domain: int):
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node("graph_tudelft_recorder", context=self.context)
        self.rows = {"airflow": [], "wind": []}
        qos = reliable_qos(5000)
        self.node.create_subscription(RotorAirflow, "rotor1/airflow", self._airflow, qos)
        self.node.create_subscription(WindEstimate, "wind", self._wind, qos)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self):
        while not self._stop.is_set() and self.context.ok():
            self.executor.spin_once(timeout_sec=0.05)

    @staticmethod
    def _ns(msg) -> int:
        return msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec

    def _airflow(self, msg):
        self.rows["airflow"].append((self._ns(msg), msg.inflow_velocity, msg.status))

    def _wind(self, msg):
        self.rows["wind"].append((self._ns(msg), msg.speed, msg.status))

    def close(self):
        self._stop.set()
        self.thread.join()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--calibration", required=True)
    parser.add_argument("--data", default=str(DATA))
    parser.add_argument("--rate-factor", type=float, default=1.0)
    parser.add_argument("--logs", help="keep the nodes' logs in this directory")
    args = parser.parse_args()
    params = [str(RIG), str(Path(args.calibration).resolve())]
    ros_params = []
    for p in params:
        ros_params += ["--params-file", p]
    with tempfile.TemporaryDirectory() as tmp, domain_id() as domain:
        reference = Path(tmp) / "replay.csv"
        replay(params, args.data, str(reference))
        ref = read_table(reference)
        rows = len(ref["time"])
        env = isolated_ros_env(domain)
        graph = ProcessGraph(env, log_dir=Path(args.logs or Path(tmp) / "logs"))
        recorder = Recorder(domain)
        try:
            graph.start("observer", "observer_node",
                        ros_args=("-r", "__ns:=/rotor1", *ros_params))
            graph.start("fusion", "fusion_node", ros_args=tuple(ros_params))
            time.sleep(3.0)
            player = graph.start("player", "wind_player", ros_args=(
                *ros_params, "-p", f"input:={args.data}", "-p",
                f"rate_factor:={args.rate_factor}", "-p", "wait_for_subscribers:=1"))
            start = time.monotonic()
            deadline = start + 3 * rows / 500.0 / args.rate_factor + 60.0
            while time.monotonic() < deadline and len(recorder.rows["wind"]) < rows:
                time.sleep(1.0)
            print(f"graph: {time.monotonic() - start:.0f} s, player exit {player.wait(30)}, "
                  f"airflow {len(recorder.rows['airflow'])}, wind {len(recorder.rows['wind'])}"
                  f" of {rows}")
        finally:
            codes = graph.shutdown()
            recorder.close()
        print("exit codes", codes)
        for proc in graph.processes:  # the nodes' counters at shutdown
            for line in proc.stderr().splitlines():
                if "received" in line or "played" in line or "rotor rotor1" in line:
                    print(f"  {proc.name}: {line.strip()}")
        stamps = np.rint(ref["time"] * 1e9).astype(np.int64)
        for topic, (value, status) in {"airflow": ("inflow_velocity_1", "status_1"),
                                       "wind": ("wind_speed", "status")}.items():
            got = np.array(recorder.rows[topic], dtype=float)
            if len(got) == 0:
                print(f"{topic}: nothing received")
                continue
            index = {s: k for k, s in enumerate(stamps.tolist())}
            k = np.array([index.get(int(s), -1) for s in got[:, 0]])
            ok = k >= 0
            dv = np.abs(got[ok, 1] - ref[value][k[ok]])
            same_status = np.mean(got[ok, 2] == ref[status][k[ok]])
            print(f"{topic}: {ok.sum()} matched by stamp, max |difference| {dv.max():.3g}, "
                  f"equal status {100 * same_status:.2f} %")
            seen = np.zeros(rows, bool)
            seen[k[ok]] = True
            if not seen.all():
                gaps = np.flatnonzero(np.diff(np.concatenate(([1], seen.astype(int)))) == -1)
                print(f"  not received: {rows - seen.sum()} samples, first at "
                      + ", ".join(f"{ref['time'][g]:.3f} s" for g in gaps[:5]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
