"""The fusion's per-stamp vehicle outputs: the wrench of all rotors at a stamp, held STALE."""

import numpy as np

from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE, RotorStatus
from wind_vector_estimator.core.vehicle.drag import DragConfig
from wind_vector_estimator.core.vehicle.outputs import VehicleOutputs
from wind_vector_estimator.core.vehicle.wrench import RotorGeometry, WrenchStatus

GEOMETRY = RotorGeometry(((0.2, 0.0, 0.0), (-0.2, 0.0, 0.0)), ((0.0, 0.0, 1.0),) * 2, (1, -1),
                         ("a", "b"))


def add(out, rotor, stamp, thrust, status=RotorStatus.OK):
    out.add(rotor, stamp, status, thrust, 0.01, 0.02, 1e-6, True)


def test_the_wrench_of_a_stamp_uses_that_stamps_loads_and_equals_the_batch():
    out = VehicleOutputs(GEOMETRY, None)
    add(out, "a", 1000, 1.0)
    add(out, "b", 1000, 3.0)
    add(out, "a", 2000, 5.0)
    status, w, cov = out.wrench_at(1000)
    assert status == WrenchStatus.OK
    np.testing.assert_allclose(w, [0.0, 0.0, 4.0, 0.0, 0.2 * 3.0 - 0.2 * 1.0, 0.0], atol=1e-15)
    s2, w2, c2 = out.wrench_batch(np.zeros((1, 2), int), [[1.0, 3.0]], [[0.01, 0.01]],
                                  [[0.02, 0.02]], [[1e-6, 1e-6]], np.ones((1, 2), bool))
    assert s2[0] == status
    np.testing.assert_allclose(w2[0], w, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(c2[0], cov, rtol=1e-14, atol=1e-18)


def test_a_missing_rotor_gives_the_last_wrench_held_stale():
    out = VehicleOutputs(GEOMETRY, None)
    add(out, "a", 1000, 1.0)
    add(out, "b", 1000, 3.0)
    _, w, _ = out.wrench_at(1000)
    add(out, "a", 2000, 9.0)
    status, held, cov = out.wrench_at(2000)
    assert status == WrenchStatus.STALE and np.array_equal(held, w)
    assert np.all(np.diag(cov) == UNOBSERVED_VARIANCE)
    status, _, _ = out.wrench_at(3000, stale=True)
    assert status == WrenchStatus.STALE


def test_old_stamps_are_dropped_and_a_restart_clears_the_buffer():
    out = VehicleOutputs(GEOMETRY, None, restart_jump_ns=10_000)
    for stamp in (1000, 2000, 3000):
        add(out, "a", stamp, 1.0)
    add(out, "b", 3000, 1.0)
    out.wrench_at(3000)
    assert out._pending == {}
    add(out, "a", 100_000, 1.0)
    add(out, "a", 50, 2.0)  # jumped back: a new run
    add(out, "b", 50, 2.0)
    assert list(out._pending) == [50]
    assert out.wrench_at(50)[1][2] == 4.0


def test_rotor_not_in_the_geometry_is_ignored_and_force_follows_the_wind_status():
    out = VehicleOutputs(GEOMETRY, DragConfig((0.1, 0.1, 0.1)))
    add(out, "c", 1000, 1.0)
    assert out._pending == {}
    status, f, _ = out.force_of((-5.0, 0.0, 0.0), [0.0] * 9, 2)
    assert status == 2 and f[0] < 0.0


def test_non_finite_loads_from_a_message_give_an_invalid_finite_wrench():
    out = VehicleOutputs(GEOMETRY, None)
    out.add("a", 1000, RotorStatus.OK, float("nan"), 0.01, 0.02, 1e-6, True)
    out.add("b", 1000, RotorStatus.OK, 1.0, -1.0, 0.02, 1e-6, True)
    status, w, cov = out.wrench_at(1000)
    assert status == WrenchStatus.INVALID
    assert np.all(np.isfinite(w)) and np.all(np.isfinite(cov))
    assert cov[2, 2] == UNOBSERVED_VARIANCE


def test_a_rotor_lagging_beyond_restart_jump_is_no_new_run():
    """Defect: the buffer restarted when any rotor's stamp was restart_jump behind the
    newest of all rotors (the fusion restarts only on a rotor's own jump back): with rotor
    a 0.7 s ahead the wrench stayed STALE while the wind fused those stamps."""
    out = VehicleOutputs(GEOMETRY, None, restart_jump_ns=500_000_000)
    ms = 1_000_000
    for k in range(1000):
        add(out, "a", k * ms, 1.0)
        if k >= 700:
            add(out, "b", (k - 700) * ms, 1.0)
    status, w, _ = out.wrench_at(0)
    assert status == WrenchStatus.OK and w[2] == 2.0


def test_a_held_wind_sample_reuses_the_last_force():
    out = VehicleOutputs(None, DragConfig((0.1, 0.1, 0.1)))
    v, cov = (3.0, 0.0, 0.0), tuple(1e6 * np.eye(3).ravel())
    first = out.force_of(v, cov, 3)
    again = out.force_of(v, cov, 3)
    np.testing.assert_array_equal(first[1], again[1])
    np.testing.assert_array_equal(first[2], again[2])
    f, c = out.drag.force_one(v, cov)
    np.testing.assert_array_equal(again[1], f)
    np.testing.assert_array_equal(again[2], c)


def test_a_batch_with_held_rows_gives_each_rows_own_force():
    """force_batch computes a repeated (held) row once: the numbers of each row alone."""
    out = VehicleOutputs(None, DragConfig((0.1, 0.2, 0.3)))
    rng = np.random.default_rng(3)
    vel = rng.normal(0.0, 3.0, (40, 3))
    S = np.array([np.diag(d).ravel() for d in rng.uniform(0.01, 2.0, (40, 3))])
    for k in (5, 6, 7, 20, 39):   # held: the row before again
        vel[k], S[k] = vel[k - 1], S[k - 1]
    status, f, cov = out.force_batch({"status": np.full(40, 2), "velocity": vel,
                                      "velocity_covariance": S})
    assert status.dtype == np.uint8 and np.all(status == 2)
    for k in range(40):
        f1, c1 = out.drag.force_one(vel[k], S[k])
        assert np.array_equal(f[k], f1) and np.array_equal(cov[k], c1)


def test_aligned_rows_give_the_wrench_of_each_stamp_and_check_the_numbers():
    """wrench_aligned (every rotor's loads at every stamp, the fusion's aligned batches)
    equals add() of each sample then wrench_at() of the rows asked for, non-finite loads
    and a negative variance included (INVALID, no load, unobserved)."""
    rng = np.random.default_rng(3)
    stamps = np.arange(1, 11, dtype=np.int64) * 1000
    rotors = {r: {"status": np.full(10, RotorStatus.OK, dtype=np.uint8),
                  "thrust": rng.uniform(1.0, 3.0, 10), "thrust_variance": np.full(10, 0.01),
                  "counter_torque": rng.uniform(0.01, 0.03, 10),
                  "counter_torque_variance": np.full(10, 1e-6),
                  "thrust_available": np.ones(10, bool)} for r in ("a", "b")}
    rotors["b"]["thrust"][3] = np.nan
    rotors["a"]["counter_torque_variance"][6] = -1.0
    rotors["b"]["status"][8] = RotorStatus.SATURATED
    per_sample = VehicleOutputs(GEOMETRY, None)
    add(per_sample, "a", 500, 9.0)  # an older stamp still buffered: dropped by both
    rows = [0, 3, 6, 8, 9]
    want = []
    for k, s in enumerate(stamps.tolist()):
        for r in ("a", "b"):
            x = rotors[r]
            per_sample.add(r, s, int(x["status"][k]), x["thrust"][k], x["thrust_variance"][k],
                           x["counter_torque"][k], x["counter_torque_variance"][k], True)
        if k in rows:
            want.append(per_sample.wrench_at(s))
    aligned = VehicleOutputs(GEOMETRY, None)
    add(aligned, "a", 500, 9.0)
    got = aligned.wrench_aligned(stamps, rotors, rows)
    status = [s for s, _, _ in got]
    assert status == [s for s, _, _ in want]
    assert status[1] == status[2] == WrenchStatus.INVALID and status[3] == WrenchStatus.DEGRADED
    for (_, w, cov), (_, w0, cov0) in zip(got, want, strict=True):
        assert np.array_equal(w, w0) and np.array_equal(cov, cov0) and np.isfinite(w).all()
    assert aligned.last_wrench[0] == want[-1][0]
    assert aligned._pending == {}  # noqa: SLF001 - nothing left buffered
