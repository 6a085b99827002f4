"""The propulsion wrench, the wind force and the rotors' thrust through the node graph
equal wind_replay's on the same samples (the hexarotor at F1, one second).

The estimator runs as ``wind_stack --no-sim --mode single`` (observers and fusion in one
process, wired directly; the motor samples on topics); ``wind_player`` plays the
simulator's samples into it; a probe records ``propulsion_wrench``,
``propulsion_wrench/estimate``, ``wind/force/estimate`` and ``rotor1/airflow``.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
from geometry_msgs.msg import WrenchStamped

from propeller_sim.params import sim_config
from propeller_sim.simulator import Simulator
from wind_msgs.msg import ForceEstimate, RotorAirflow, WrenchEstimate
from wind_vector_estimator.cli.replay import replay
from wind_vector_estimator.config.loading import load_params_file
from wind_vector_estimator.core.vehicle.wrench import WrenchStatus
from wind_vector_estimator.io.tables import read_table

ROOT = Path(__file__).resolve().parents[1]
FILES = [ROOT / "config" / "vehicles" / "hexarotor.yaml",
         ROOT / "config" / "scenarios" / "hexarotor_f1.yaml"]
SAMPLES = 1000
TOPICS = {"propulsion_wrench": WrenchStamped, "propulsion_wrench/estimate": WrenchEstimate,
          "wind/force/estimate": ForceEstimate, "rotor1/airflow": RotorAirflow}


def write_log(path: Path) -> None:
    """One second of the hexarotor at F1 with the wind blowing from the start."""
    values = {**load_params_file(FILES, "/propeller_sim"), "duration": SAMPLES * 1e-3,
              "wind.speed.times": [0.0], "wind.speed.values": [10.0]}
    config, _ = sim_config(values)
    samples = Simulator(config).run()
    n = len(config.rotors)
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time"] + [f"{c}_{i}" for i in range(1, n + 1)
                               for c in ("current", "omega", "angle")])
        for s in samples:
            w.writerow([repr(s.time)] + [repr(x) for r in s.rotors
                                         for x in (r.current, r.angular_velocity, r.angle)])


def stamp(msg) -> int:
    return msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec


def test_wrench_status_codes_are_the_messages():
    for s in WrenchStatus:
        assert getattr(WrenchEstimate, f"STATUS_{s.name}") == s.value


@pytest.fixture(scope="module")
def log(tmp_path_factory):
    path = tmp_path_factory.mktemp("wrench") / "log.csv"
    write_log(path)
    return path


def test_graph_wrench_force_and_thrust_equal_wind_replay(graph, probe, log, tmp_path):
    # Six rotors at 1 kHz on one executor of a loaded 2-core machine fall behind by more
    # than the default stale_timeout (STALE is then correct, but not what is compared).
    relaxed = tmp_path / "relaxed.yaml"
    relaxed.write_text("/**/fusion:\n  ros__parameters:\n    stale_timeout: 30.0\n"
                       "    max_pending: 5000\n")
    files = [*FILES, relaxed]
    for topic, kind in TOPICS.items():
        probe.subscribe(topic, kind)
    graph.start("stack", "wind_stack", "--no-sim", "--mode", "single",
                *(a for f in files for a in ("--params-file", str(f))))
    for topic in TOPICS:
        probe.wait_for_publishers(topic, timeout=60)
    player = graph.start("player", "wind_player", params_file=FILES[0],
                         ros_args=("-p", f"input:={log}", "-p", "rate_factor:=0.25",
                                   "-p", "wait_for_subscribers:=1"))
    assert player.wait(timeout=60) == 0, player.stderr()
    wrench = probe.wait_for("propulsion_wrench/estimate", SAMPLES, timeout=60)
    force = probe.wait_for("wind/force/estimate", SAMPLES, timeout=30)
    airflow = probe.wait_for("rotor1/airflow", SAMPLES, timeout=30)
    plain = probe.wait_for("propulsion_wrench", SAMPLES, timeout=30)
    graph.shutdown()

    est = tmp_path / "replay.csv"
    replay([str(f) for f in files], str(log), str(est))
    r = read_table(est)
    stamps = np.rint(r["time"] * 1e9).astype(np.int64)
    assert [stamp(m) for m in wrench] == stamps.tolist()
    assert [stamp(m) for m in force] == stamps.tolist()
    assert [stamp(m) for m in airflow] == stamps.tolist()

    def close(graph_values, name, rtol=1e-9):
        np.testing.assert_allclose(np.array(graph_values), r[name], rtol=rtol, atol=1e-9,
                                   err_msg=name)

    close([m.thrust for m in airflow], "thrust_1")
    close([m.thrust_variance for m in airflow], "thrust_variance_1", rtol=1e-6)
    for k, c in enumerate("xyz"):
        close([getattr(m.wrench.force, c) for m in wrench], f"propulsion_force_{c}")
        close([getattr(m.wrench.torque, c) for m in wrench], f"propulsion_torque_{c}")
        close([getattr(m.wrench.force, c) for m in plain], f"propulsion_force_{c}")
        close([m.covariance[7 * k] for m in wrench], f"propulsion_force_variance_{c}",
              rtol=1e-6)
        close([m.covariance[7 * (k + 3)] for m in wrench], f"propulsion_torque_variance_{c}",
              rtol=1e-6)
        close([getattr(m.force, c) for m in force], f"wind_force_{c}")
    for name, index in (("xx", 0), ("xy", 1), ("yz", 5), ("zz", 8)):
        close([m.force_covariance[index] for m in force], f"wind_force_covariance_{name}",
              rtol=1e-6)
    assert [m.status for m in wrench] == r["propulsion_status"].astype(int).tolist()
    # the wind blows from the start: once the observers converged, the wrench is a number
    # the rotors' statuses allow (OK or a flagged rotor), never held or unavailable
    late = [m.status for m in wrench[700:]]   # the angle observer settles in 5/8 s
    assert set(late) <= {WrenchStatus.OK, WrenchStatus.DEGRADED}
    assert all(np.isfinite(m.covariance).all() for m in wrench)
