"""The separation test online: the hexarotor's wall scenario through the node graph.

``wind_stack --mode single`` runs config/scenarios/hexarotor_wall.yaml (the hexarotor held
against a wall on its left, its hover-model controller pushing 2 N; 5 m/s of wind from the
open side and 45 deg above) for 3 s at twice real time, recording the fusion's
``propulsion_wrench/estimate``, ``wind/force/estimate`` and every rotor's airflow, and the
simulator's truth topics (``--record-wrench --record-airflow``, and ``--bag``). The contact
force of eq. S1 from windvec's recorded outputs is compared with the simulator's
``contact_force_truth``, over 1.5-3 s, at the truth's stamps (every 10 ms).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from rosbags.rosbag2 import Reader

from propeller_sim.wall import contact_force
from wind_vector_estimator.core.status import RotorStatus, WindStatus
from wind_vector_estimator.io.tables import read_table
from wind_vector_estimator.ros.runtime.processes import ProcessGraph, isolated_ros_env

ROOT = Path(__file__).resolve().parents[1]
FILES = [ROOT / "config" / "vehicles" / "hexarotor.yaml",
         ROOT / "config" / "scenarios" / "hexarotor_wall.yaml"]
DURATION = 3.0
WINDOW = 1.5      # [s]: the observers converge in 5/8 s, the fusion's memory is 0.2 s
MASS = 0.45
BELIEVED = np.array([0.0, -2.0, 0.0])   # the hover model's contact force -P d [N]


@pytest.fixture(scope="module")
def run(ros_domain_id, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("wall")
    short = tmp / "short.yaml"
    short.write_text(yaml.safe_dump({"/**/propeller_sim": {"ros__parameters": {
        "duration": DURATION}}}))
    out, bag = tmp / "run", tmp / "run.mcap"
    graph = ProcessGraph(isolated_ros_env(ros_domain_id), tmp / "proc")
    try:
        stack = graph.start("wind_stack", "wind_stack",
                            *[a for f in [*FILES, short] for a in ("--params-file", str(f))],
                            "--mode", "single", "--rate-factor", "2.0", "--record-airflow",
                            "--record-wrench", "--output", str(out), "--bag", str(bag))
        code = stack.wait(timeout=300)
    finally:
        graph.shutdown()
    assert code == 0, stack.stdout()[-3000:] + stack.stderr()[-3000:]
    tables = {name: read_table(out / f"{name}.csv")
              for name in ("truth", "wrench", "wind_force", "airflow")}
    truth = tables["truth"]
    steady = truth["time"] >= WINDOW
    stamps = np.rint(truth["time"][steady] * 1e9).astype(np.int64)
    rows = {}
    for name in ("wrench", "wind_force", "airflow"):
        own = np.rint(tables[name]["time"] * 1e9).astype(np.int64)
        index = np.searchsorted(own, stamps)
        assert np.array_equal(own[np.minimum(index, len(own) - 1)], stamps), name
        rows[name] = {k: v[index] for k, v in tables[name].items()}
    return {"truth": {k: v[steady] for k, v in truth.items()}, **rows, "bag": bag,
            "all": tables}


def xyz(table, prefix):
    return np.column_stack([table[f"{prefix}_{c}"] for c in "xyz"])


def test_every_sample_and_truth_stamp_was_recorded(run):
    n = round(DURATION * 1000)
    for name in ("wrench", "wind_force", "airflow"):
        assert len(run["all"][name]["time"]) == n, name
    assert len(run["all"]["truth"]["time"]) == n // 10       # every truth_period (10 ms)
    assert np.all(np.isfinite(xyz(run["all"]["truth"], "true_contact_force")))


def test_contact_force_error_with_windvec_is_at_most_a_fifth_of_the_hover_models(run):
    truth, wrench, force = run["truth"], run["wrench"], run["wind_force"]
    assert np.all(wrench["propulsion_status"] <= 1)              # OK or DEGRADED (SATURATED)
    assert np.all(force["wind_force_status"] == WindStatus.OK)
    true_c = xyz(truth, "true_contact_force").mean(axis=0)
    windvec_c = contact_force(xyz(wrench, "propulsion_force"), xyz(force, "wind_force"),
                              MASS).mean(axis=0)
    windvec_error = np.linalg.norm(windvec_c - true_c)
    naive_error = np.linalg.norm(BELIEVED - true_c)
    assert true_c[1] < -2.2 and naive_error > 0.5       # the wind presses it onto the wall
    assert windvec_error <= 0.2 * naive_error           # measured 0.0010 N vs 0.83 N
    # the truth is eq. S1 of the truth's own propulsion wrench and wind force
    np.testing.assert_allclose(
        xyz(truth, "true_contact_force"),
        contact_force(xyz(truth, "true_propulsion_force"), xyz(truth, "true_wind_force"),
                      MASS), atol=1e-9)


def test_each_rotors_thrust_is_within_2_percent_of_the_truth_where_its_vp_is_ok(run):
    truth, airflow = run["truth"], run["airflow"]
    scored = 0
    for i in range(1, 7):
        ok = airflow[f"status_{i}"] == RotorStatus.OK
        if not ok.any():            # rotors 1 and 4 (5900 rpm) are SATURATED throughout
            continue
        scored += 1
        true_f = truth[f"true_thrust_{i}"][ok]
        error = np.abs(airflow[f"thrust_{i}"][ok] - true_f)
        assert np.max(error / true_f) < 0.02, i             # measured worst 1.6 %
        assert np.all(error <= 2.0 * np.sqrt(airflow[f"thrust_variance_{i}"][ok])), i
    assert scored == 4


def test_the_bag_holds_the_vehicle_outputs_and_their_truth(run):
    with Reader(run["bag"]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    n = round(DURATION * 1000)
    for topic in ("/propulsion_wrench/estimate", "/wind/force/estimate", "/wind"):
        assert counts[topic] == n, topic
    for topic in ("/propulsion_wrench_truth", "/wind/force_truth", "/contact_force_truth",
                  "/wind/world_truth", "/rotor1/airflow_truth"):
        assert counts[topic] == n // 10, topic
