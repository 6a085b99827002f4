import math

import numpy as np
import pytest
from rosbags.rosbag2 import Reader

from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE
from wind_vector_estimator.core.timebase import seconds
from wind_vector_estimator.io.bag import (
    MOTOR_STATE,
    ROTOR_AIRFLOW,
    TWIST,
    WIND_ESTIMATE,
    BagError,
    BagWriter,
    read_motor_bag,
    stamp,
    typestore,
    write_estimate_bag,
)

ROTORS = ["front", "back"]


def motor_state(store, ns, frame, seq, current, omega, angle):
    fields = store.types[MOTOR_STATE].__dataclass_fields__
    extra = {"voltage": 11.1 + seq * 1e-3} if "voltage" in fields else {}
    return store.types[MOTOR_STATE](header=stamp(store, ns, frame), sequence=seq,
                                    current=current, angular_velocity=omega, angle=angle,
                                    **extra)


def synthetic_bag(path, namespace="/veh", n=50):
    """Two rotors at 1 kHz from t = 1.5 s; rotor 'back' misses sample 10 and sends sample
    20 twice; the streams interleave as two publishers' would."""
    store = typestore()
    rng = np.random.default_rng(1)
    truth = {r: rng.normal(size=(n, 3)) for r in ROTORS}
    with BagWriter(path) as bag:
        for k in range(n):
            ns = 1_500_000_000 + k * 1_000_000
            for r in ROTORS:
                if r == "back" and k == 10:
                    continue
                c, w, a = truth[r][k]
                for _ in range(2 if (r == "back" and k == 20) else 1):
                    bag.write(f"{namespace}/{r}/motor_state", MOTOR_STATE, ns + 1000,
                              motor_state(store, ns, f"{r}_link", 100 + k, c, w, a))
        bag.write(f"{namespace}/other/motor_state", WIND_ESTIMATE, 0, store.types[WIND_ESTIMATE](
            header=stamp(store, 0, "x"), status=0, speed=0.0, angle=0.0,
            velocity=store.types["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0),
            velocity_covariance=np.zeros(9), speed_variance=0.0, angle_variance=0.0,
            azimuth=0.0, elevation=0.0, azimuth_variance=0.0, elevation_variance=0.0,
            rotors_used=0))
    return truth


@pytest.mark.parametrize("suffix", [".mcap", ".db3"])
def test_motor_samples_come_back_exactly_one_row_per_stamp(tmp_path, suffix):
    path = tmp_path / f"run{suffix}"
    truth = synthetic_bag(path)
    bag = read_motor_bag(path, ROTORS, namespace="veh")
    n = 50
    assert bag.stamps.tolist() == [1_500_000_000 + k * 1_000_000 for k in range(n)]
    assert bag.columns["time"].tolist() == [seconds(1, 500_000_000 + k * 1_000_000)
                                            for k in range(n)]
    for i, r in enumerate(ROTORS, start=1):
        got = np.column_stack([bag.columns[f"{c}_{i}"] for c in ("current", "omega",
                                                                  "angle")])
        if r == "back":
            assert np.all(np.isnan(got[10])) and bag.sequence[r][10] == -1
            got, want = np.delete(got, 10, axis=0), np.delete(truth[r], 10, axis=0)
        else:
            want = truth[r]
        assert np.array_equal(got, want)  # bit-exact doubles
        assert bag.frame_id[r] == f"{r}_link"
    assert bag.sequence["front"].tolist() == list(range(100, 150))
    assert bag.missing == 1 and bag.duplicates == 1
    if "voltage_1" in bag.columns:  # MotorState with a voltage field
        assert bag.columns["voltage_1"][3] == 11.1 + 103e-3


def test_a_stamp_that_goes_back_makes_a_row_that_goes_back(tmp_path):
    store = typestore()
    path = tmp_path / "late.mcap"
    order = [0, 1, 3, 2, 4]
    with BagWriter(path) as bag:
        for j, k in enumerate(order):
            bag.write("/r/motor_state", MOTOR_STATE, j, motor_state(
                store, k * 1_000_000, "r", k, 0.1, 2.0, 0.0))
    bag = read_motor_bag(path, ["r"])
    assert bag.stamps.tolist() == [k * 1_000_000 for k in order]
    assert np.any(np.diff(bag.columns["time"]) < 0)


def test_unusable_bags_are_clear_errors(tmp_path):
    synthetic_bag(tmp_path / "run.mcap")
    with pytest.raises(BagError, match=r"no topic /front/motor_state.*namespace '/'.*"
                       r"/veh/front/motor_state"):
        read_motor_bag(tmp_path / "run.mcap", ROTORS)
    with pytest.raises(BagError, match="/veh/other/motor_state is wind_msgs/msg/WindEstimate"):
        read_motor_bag(tmp_path / "run.mcap", ["other"], namespace="/veh")
    with pytest.raises(BagError, match="input file not found"):
        read_motor_bag(tmp_path / "none.mcap", ROTORS)
    (tmp_path / "junk.mcap").write_bytes(b"not a bag")
    with pytest.raises(BagError, match="cannot read the bag"):
        read_motor_bag(tmp_path / "junk.mcap", ROTORS)
    with pytest.raises(BagError, match="a bag file is .mcap or .db3"):
        BagWriter(tmp_path / "est.bag")


def test_an_aborted_write_leaves_no_file(tmp_path):
    with pytest.raises(RuntimeError), BagWriter(tmp_path / "est.mcap"):
        raise RuntimeError("stop")
    assert list(tmp_path.iterdir()) == []


def estimates(n=20, seed=0):
    rng = np.random.default_rng(seed)
    store = typestore()
    fields = [f for f in store.types[ROTOR_AIRFLOW].__dataclass_fields__
              if f not in ("header", "sequence", "__msgtype__") and not f.isupper()]
    rotors = {}
    for r in ROTORS:
        est = {f: rng.normal(size=n) for f in fields}
        est["status"] = rng.integers(0, 7, n).astype(np.uint8)
        if "thrust_available" in est:
            est["thrust_available"] = rng.random(n) < 0.5
        est["sequence"] = np.arange(n, dtype=np.int64)
        est["frame_id"] = r
        rotors[r] = est
    rotors["back"]["sequence"][5] = -1  # no input sample: no airflow message
    wind = {f: rng.normal(size=n) for f in ("speed", "angle", "speed_variance",
                                            "angle_variance", "azimuth", "elevation",
                                            "azimuth_variance", "elevation_variance")}
    wind["status"] = rng.integers(0, 6, n).astype(np.uint8)
    wind["rotors_used"] = rng.integers(0, 4, n).astype(np.uint32)
    wind["velocity"] = rng.normal(size=(n, 3))
    wind["velocity_covariance"] = rng.normal(size=(n, 9))
    return rotors, wind


def test_estimates_are_written_as_the_nodes_publish_them(tmp_path):
    rotors, wind = estimates()
    stamps = np.arange(20, dtype=np.int64) * 1_000_000 + 3 * 10**9
    counts = write_estimate_bag(tmp_path / "est.mcap", stamps, rotors, wind, "base_link",
                                namespace="/veh")
    assert counts == {"/veh/front/airflow": 20, "/veh/back/airflow": 19, "/veh/wind": 20,
                      "/veh/wind/twist": 20}
    store = typestore()
    got: dict[str, list] = {}
    with Reader(tmp_path / "est.mcap") as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        assert types["/veh/wind"] == WIND_ESTIMATE and types["/veh/wind/twist"] == TWIST
        for conn, t, raw in reader.messages():
            got.setdefault(conn.topic, []).append((t, store.deserialize_cdr(raw,
                                                                            conn.msgtype)))
    back = got["/veh/back/airflow"]
    assert [m.sequence for _, m in back] == [k for k in range(20) if k != 5]
    for _, m in back:
        k = m.sequence
        assert m.header.frame_id == "back" and m.status == rotors["back"]["status"][k]
        assert m.inflow_velocity == rotors["back"]["inflow_velocity"][k]
        assert m.counter_torque == rotors["back"]["counter_torque"][k]
    for k, ((t, w), (t2, tw)) in enumerate(zip(got["/veh/wind"], got["/veh/wind/twist"],
                                               strict=True)):
        assert t == t2 == stamps[k]
        assert (w.header.stamp.sec, w.header.stamp.nanosec) == (3, k * 1_000_000)
        assert w.header.frame_id == tw.header.frame_id == "base_link"
        assert w.speed == wind["speed"][k] and w.rotors_used == wind["rotors_used"][k]
        assert [w.velocity.x, w.velocity.y, w.velocity.z] == wind["velocity"][k].tolist()
        assert np.array_equal(w.velocity_covariance, wind["velocity_covariance"][k])
        assert tw.twist.twist.linear.x == wind["velocity"][k][0]
        cov = tw.twist.covariance.reshape(6, 6)
        assert np.array_equal(cov[:3, :3], wind["velocity_covariance"][k].reshape(3, 3))
        assert np.array_equal(np.diag(cov)[3:], [UNOBSERVED_VARIANCE] * 3)
        assert not math.isnan(cov.sum())


def test_any_layout_decodes_as_rosbags_does(tmp_path):
    """Messages are read in blocks of one length (frames of different lengths give
    different layouts); big-endian CDR goes through rosbags message by message."""
    store = typestore()
    path = tmp_path / "mixed.mcap"
    rng = np.random.default_rng(5)
    sent = []
    with BagWriter(path) as bag:
        for k in range(30):
            frame = ["r", "rotor_with_a_long_frame", "ab"][k % 3]
            msg = motor_state(store, k * 1_000_000, frame, k, *rng.normal(size=3))
            raw = store.serialize_cdr(msg, MOTOR_STATE, little_endian=k % 4 != 0)
            bag.write_raw("/r/motor_state", MOTOR_STATE, k, bytes(raw))
            sent.append(msg)
    bag = read_motor_bag(path, ["r"])
    assert bag.sequence["r"].tolist() == list(range(30))
    assert bag.columns["current_1"].tolist() == [m.current for m in sent]
    assert bag.columns["omega_1"].tolist() == [m.angular_velocity for m in sent]
    assert bag.columns["angle_1"].tolist() == [m.angle for m in sent]
    assert bag.frame_id["r"] == "r"


def test_a_bag_is_read_with_its_own_message_definitions(tmp_path):
    """A bag recorded with an older MotorState (before the voltage field) reads with
    that definition: its samples, no voltage column."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    old = get_typestore(Stores.ROS2_JAZZY)
    old.register(get_types_from_msg(
        "std_msgs/Header header\nuint64 sequence\nfloat64 current\n"
        "float64 angular_velocity\nfloat64 angle\n", MOTOR_STATE))
    make = old.types[MOTOR_STATE]
    with BagWriter(tmp_path / "old.mcap", old) as bag:
        for k in range(5):
            bag.write("/r/motor_state", MOTOR_STATE, k, make(
                header=stamp(old, k * 1_000_000, "r"), sequence=k, current=0.1 * k,
                angular_velocity=260.0 + k, angle=0.25 * k))
    got = read_motor_bag(tmp_path / "old.mcap", ["r"])
    assert "voltage_1" not in got.columns
    assert got.columns["current_1"].tolist() == [0.1 * k for k in range(5)]
    assert got.columns["omega_1"].tolist() == [260.0 + k for k in range(5)]
    assert got.columns["angle_1"].tolist() == [0.25 * k for k in range(5)]
