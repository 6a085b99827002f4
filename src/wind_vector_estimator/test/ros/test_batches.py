"""The observer and fusion nodes take batches as they take single samples, and the
fusion's output_period publishes one estimate per period of stamp time."""

import math
from array import array

import numpy as np
import pytest
import rclpy

from wind_msgs.msg import MotorState, MotorStateBatch
from wind_vector_estimator.core.status import WindStatus
from wind_vector_estimator.ros.conversions import batch_estimates, set_stamp, stamp_ns

N = 1500


@pytest.fixture
def ros(ros_domain_id, paper_params, tmp_path):
    overlay = tmp_path / "period.yaml"
    overlay.write_text("/**:\n  ros__parameters:\n    output_period: 0.01\n")
    rclpy.init(domain_id=ros_domain_id, args=["test", "--ros-args", "--params-file",
                                              str(paper_params), "--params-file",
                                              str(overlay)])
    yield
    rclpy.try_shutdown()


def samples(rotor: int):
    """N samples of a rotor at a steady 2500 rpm in an airflow (current, speed, encoder
    angle; a small ripple on the current): the rotors converge and the wind is fused."""
    k = np.arange(N)
    omega = np.full(N, 2500 * math.pi / 30)
    return 0.2 + 0.02 * rotor + 0.002 * np.sin(0.05 * k), omega, np.cumsum(omega) * 1e-3


def per_sample_messages(rotor: int):
    current, omega, angle = samples(rotor)
    for k in range(N):
        m = MotorState(sequence=k, current=float(current[k]),
                       angular_velocity=float(omega[k]), angle=float(angle[k]))
        set_stamp(m.header, k * 1_000_000)
        yield m


def batch_messages(rotor: int, size: int):
    current, omega, angle = samples(rotor)
    for k in range(0, N, size):
        m = MotorStateBatch(sequence=k)
        set_stamp(m.header, k * 1_000_000)
        m.stamp_offset = array("q", [j * 1_000_000 for j in range(size)])
        m.current = array("d", current[k:k + size])
        m.angular_velocity = array("d", omega[k:k + size])
        m.angle = array("d", angle[k:k + size])
        yield m


class Captured:
    """Stands in for a publisher: keeps what would be published."""

    def __init__(self):
        self.messages = []

    def publish(self, msg):
        self.messages.append(msg)

    def get_subscription_count(self):
        return 0


def stack(ros, payload: bool = False):
    from wind_vector_estimator.ros.nodes.fusion import FusionNode
    from wind_vector_estimator.ros.nodes.observer import ObserverNode

    observers = {r: ObserverNode(direct=True, namespace=f"/{r}") for r in ("rotor1", "rotor2")}
    fusion = FusionNode(direct=True, namespace="/")
    fusion.pub = Captured()
    airflow = {r: [] for r in observers}
    for r, o in observers.items():
        o.outlet.connect(lambda m, _r=r: (airflow[_r].append(m), fusion.on_airflow(_r, m)))
        if payload:
            o.batch_outlet.connect(lambda numbers, _r=r: fusion.on_estimates(_r, numbers),
                                   payload=True)
        else:
            o.batch_outlet.connect(lambda m, _r=r: (airflow[_r].append(m),
                                                    fusion.on_airflow_batch(_r, m)))
    return observers, fusion, airflow


def test_batches_give_the_numbers_of_single_samples_and_the_period_decimates(ros):
    observers, fusion, airflow = stack(ros)
    for r, i in (("rotor1", 1), ("rotor2", 2)):
        for m in per_sample_messages(i):
            observers[r].on_sample(m)
    single_airflow = {r: [(stamp_ns(m.header), m.inflow_velocity, m.inflow_velocity_variance,
                           m.status, m.thrust) for m in ms] for r, ms in airflow.items()}
    single_wind = [(stamp_ns(m.header), m.speed, m.angle, m.speed_variance, m.status)
                   for m in fusion.pub.messages]
    for n in list(observers.values()) + [fusion]:
        n.destroy_node()

    observers, fusion, airflow = stack(ros)
    for r, i in (("rotor1", 1), ("rotor2", 2)):
        for m in batch_messages(i, 10):
            observers[r].on_batch(m)
    assert all(len(ms) == N // 10 for ms in airflow.values())  # one message per batch
    batch_airflow = {r: [(ns, e.inflow_velocity, e.inflow_velocity_variance, e.status,
                          loads[0]) for m in ms for ns, e, loads in batch_estimates(m)]
                     for r, ms in airflow.items()}
    batch_wind = [(stamp_ns(m.header), m.speed, m.angle, m.speed_variance, m.status)
                  for m in fusion.pub.messages]
    assert_rows_close(batch_airflow, single_airflow)  # the same core: equal to rounding
    assert_rows_close(batch_wind, single_wind)
    # output_period 10 ms: the estimates at 0, 10, 20, ... ms, all N stamps fused
    assert [w[0] for w in batch_wind] == [k * 10_000_000 for k in range(N // 10)]
    assert sum(fusion.counts.values()) == N
    for n in list(observers.values()) + [fusion]:
        n.destroy_node()

    # composed: the observers hand the fusion their numbers, no message is built
    observers, fusion, airflow = stack(ros, payload=True)
    for r, i in (("rotor1", 1), ("rotor2", 2)):
        for m in batch_messages(i, 10):
            observers[r].on_batch(m)
    assert all(ms == [] for ms in airflow.values())
    assert_rows_close(wind_rows(fusion), single_wind)
    for n in list(observers.values()) + [fusion]:
        n.destroy_node()

    # the rotors' batches in turn, as a vehicle's drivers send them: each set of batches
    # of the same stamps is fused as rows, the same estimates
    for payload in (False, True):
        observers, fusion, airflow = stack(ros, payload=payload)
        for m1, m2 in zip(batch_messages(1, 10), batch_messages(2, 10), strict=True):
            observers["rotor1"].on_batch(m1)
            observers["rotor2"].on_batch(m2)
        assert fusion.core.gate.aligned == 2 * N // 10 and fusion.core.gate.flushed == 0
        assert_rows_close(wind_rows(fusion), single_wind)
        assert sum(fusion.counts.values()) == N and fusion.received == {"rotor1": N,
                                                                        "rotor2": N}
        assert fusion.counts[WindStatus.OK] > N // 2   # fused numbers, not held ones
        for n in list(observers.values()) + [fusion]:
            n.destroy_node()


def wind_rows(fusion):
    return [(stamp_ns(m.header), m.speed, m.angle, m.speed_variance, m.status)
            for m in fusion.pub.messages]


def assert_rows_close(got, want):
    """Rows of (stamp, numbers...): stamps equal, the numbers to rounding (the batch and
    per-sample recursions sum in another order), so integers such as a status equal."""
    if isinstance(want, dict):
        assert list(got) == list(want)
        for r in want:
            assert_rows_close(got[r], want[r])
        return
    assert len(got) == len(want)
    a, b = np.array(got, dtype=float), np.array(want, dtype=float)
    np.testing.assert_array_equal(a[:, 0], b[:, 0])
    np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-12)


def test_a_malformed_batch_is_dropped_and_counted_not_a_crash(ros):
    observers, fusion, airflow = stack(ros)
    bad = next(batch_messages(1, 10))
    bad.angle = array("d", [0.0])
    observers["rotor1"].on_batch(bad)
    assert airflow["rotor1"] == [] and observers["rotor1"].malformed == 1
    assert "10 stamp offsets but 1 angle" in observers["rotor1"].last_error
    level, _, values = observers["rotor1"].report()
    assert values["malformed batches"] == "1"
    for n in list(observers.values()) + [fusion]:
        n.destroy_node()


def test_the_output_period_starts_again_when_the_stamps_go_back(ros):
    """After a restart (stamps jump back) the first estimate of the new run is published,
    not held back until the old run's next multiple of the period."""
    observers, fusion, _ = stack(ros)
    ms = 1_000_000
    assert [fusion.output.due(k * ms) for k in (0, 5, 10, 19, 20, 900, 0, 3, 10)] == \
        [True, False, True, False, True, True, True, False, True]
    for n in list(observers.values()) + [fusion]:
        n.destroy_node()
