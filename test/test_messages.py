"""wind_msgs: the interface package builds, is documented, and round-trips between processes."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from geometry_msgs.msg import Vector3

from wind_msgs.msg import MotorState, RotorAirflow, WindEstimate

MSG_DIR = Path(__file__).resolve().parents[1] / "src" / "wind_msgs" / "msg"
UNIT = re.compile(r"\[[^\]]+\]")


def sample_messages():
    motor = MotorState(sequence=123456789, current=1.25, angular_velocity=261.799, angle=-1e6)
    airflow = RotorAirflow(sequence=42, status=RotorAirflow.STATUS_SATURATED,
                           counter_torque=0.0213, angular_velocity=262.0,
                           inflow_velocity=4.06, inflow_velocity_variance=0.01,
                           advance_ratio=0.487, torque_coefficient=0.0114,
                           torque_coefficient_slope=-0.018)
    wind = WindEstimate(status=WindEstimate.STATUS_DEGRADED, speed=5.0, angle=0.1745,
                        velocity=Vector3(x=-4.92, y=-0.87, z=0.0),
                        velocity_covariance=[float(i) for i in range(9)],
                        speed_variance=0.02, angle_variance=3e-4)
    for i, msg in enumerate((motor, airflow, wind)):
        msg.header.stamp.sec = 1700000000 + i
        msg.header.stamp.nanosec = 999_000_001
        msg.header.frame_id = f"rotor{i}"
    return [motor, airflow, wind]


def test_interface_package_is_built_with_status_constants():
    assert RotorAirflow.STATUS_OK == 0
    assert WindEstimate.STATUS_OK == 0
    codes = [getattr(RotorAirflow, n) for n in dir(RotorAirflow) if n.startswith("STATUS_")]
    assert len(codes) == len(set(codes)) >= 7


@pytest.mark.parametrize("path", sorted(MSG_DIR.glob("*.msg")), ids=lambda p: p.stem)
def test_every_field_is_documented_with_a_unit(path):
    lines = path.read_text().splitlines()
    for i, line in enumerate(lines):
        code = line.split("#")[0].strip()
        if not code or "=" in code or code.startswith("std_msgs/Header") or code == "uint8 status":
            continue
        comment = []
        j = i - 1
        while j >= 0 and lines[j].strip().startswith("#"):
            comment.append(lines[j])
            j -= 1
        assert comment, f"{path.name}: field '{code}' has no comment above it"
        assert UNIT.search(" ".join(comment)), f"{path.name}: field '{code}' names no [unit]"


@pytest.mark.parametrize("index", [0, 1, 2], ids=["MotorState", "RotorAirflow", "WindEstimate"])
def test_message_round_trips_between_processes(graph, probe, index):
    msg = sample_messages()[index]
    type_name = f"wind_msgs/msg/{type(msg).__name__}"
    probe.subscribe("roundtrip/out", type(msg))
    pub = probe.publisher("roundtrip/in", type(msg))
    echo = graph.start("echo", "windvec_ping", "--echo", "--type", type_name,
                       "--in", "roundtrip/in", "--out", "roundtrip/out")
    probe.wait_for_subscribers("roundtrip/in", timeout=20)
    probe.wait_for_publishers("roundtrip/out", timeout=20)
    pub.publish(msg)
    received = probe.wait_for("roundtrip/out", 1, timeout=10)[0]
    assert received == msg
    assert received is not msg
    graph.shutdown()
    echo.assert_clean_exit()
