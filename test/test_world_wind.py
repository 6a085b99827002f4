"""The wind over the ground (wind/world) through the node graph: the octorotor flying at
3 m/s and yawing at 20 deg/s in a steady 10 m/s wind (config/scenarios/octorotor_moving
.yaml), its odometry stopping at 6 s.

One ``wind_stack --world-wind`` run (every node composed in one process) is shared by
the tests: wind/world against the simulator's wind over the ground, its STALE when odom
stops, and against ``wind_replay`` on the same samples and odometry.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml

from wind_vector_estimator.io.tables import read_table
from wind_vector_estimator.ros.runtime.processes import ProcessGraph, isolated_ros_env

ROOT = Path(__file__).resolve().parents[1]
FILES = [ROOT / "config" / "vehicles" / "octorotor.yaml",
         ROOT / "config" / "scenarios" / "octorotor_moving.yaml"]
DURATION = 8.0
ODOM_END = 6.0
SETTLED = 2.0          # the observers converge and the fusion fills its memory by then
LAG = 0.127            # the overlay's estimate_lag
MAX_EXTRAPOLATION = 0.02
TIMEOUT = 0.25
TRIANGLE = ("xx", "xy", "xz", "yy", "yz", "zz")


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    short = tmp_path_factory.mktemp("world") / "short.yaml"
    short.write_text(yaml.safe_dump({"/**/propeller_sim": {"ros__parameters": {
        "duration": DURATION, "odometry": {"end_time": ODOM_END}}}}))
    return [str(f) for f in (*FILES, short)]


@pytest.fixture(scope="module")
def run(ros_domain_id, files, tmp_path_factory):
    out = tmp_path_factory.mktemp("world_run")
    graph = ProcessGraph(isolated_ros_env(ros_domain_id), out / "proc")
    try:
        stack = graph.start("wind_stack", "wind_stack",
                            *[a for f in files for a in ("--params-file", f)],
                            "--world-wind", "--mode", "single", "--output", str(out))
        code = stack.wait(timeout=240)
    finally:
        graph.shutdown()
    assert code == 0, stack.stdout()[-3000:] + stack.stderr()[-3000:]
    world = read_table(out / "wind_world.csv")
    n = len(world["time"])
    wind = read_table(out / "wind.csv")
    log = read_table(out / "motor_log.csv")
    assert np.array_equal(world["time"], wind["time"][:n])   # one per wind sample, in order
    return out, world, wind, log, stack


def vectors(table, prefix, n=None):
    return np.c_[tuple(table[f"{prefix}{c}"][:n] for c in "xyz")]


def stale(world):
    return (world["world_velocity_covariance_xx"] == 1e6) & \
        (world["world_velocity_covariance_yy"] == 1e6) & \
        (world["world_velocity_covariance_zz"] == 1e6)


def test_wind_world_is_the_wind_over_the_ground_within_3_percent(run):
    """Where the estimate is OK (status of the wind; 74 % of the settled samples, the
    rest PARTIAL where the turning airflow meets the strips the octorotor cannot fully
    observe), |w_hat - w| / |w| after the estimator settled, until odom stops. Measured:
    mean 0.61 %, p95 1.86 %, max 3.3 %, 99.7 % within 3 %; within 2 sigma per
    horizontal component: x 99 %, y 91 %."""
    out, world, wind, log, stack = run
    n = len(world["time"])
    t = world["time"]
    est, truth = vectors(world, "world_velocity_"), vectors(log, "true_wind_world_", n)
    np.testing.assert_allclose(truth, np.tile([10.0, 0.0, 0.0], (n, 1)), atol=1e-12)
    window = (t >= SETTLED) & (t < ODOM_END)
    ok = window & (wind["status"][:n] == 0)
    assert ok.sum() / window.sum() > 0.65
    err = np.linalg.norm(est - truth, axis=1)[ok] / 10.0
    summary = (f"OK {ok.sum() / window.sum():.1%}, mean {err.mean():.2%}, "
               f"p95 {np.percentile(err, 95):.2%}, max {err.max():.2%}, "
               f"within 3 % {np.mean(err <= 0.03):.1%}")
    print(summary)
    assert err.mean() < 0.015, summary
    assert np.percentile(err, 95) < 0.03, summary
    assert np.mean(err <= 0.03) > 0.98, summary
    assert not stale(world)[ok].any()
    for k, c in enumerate("xy"):
        sigma = np.sqrt(world[f"world_velocity_covariance_{c * 2}"][ok])
        share = np.mean(np.abs(est[ok, k] - truth[ok, k]) <= 2 * sigma)
        assert share > 0.8, (c, share)


def test_wind_world_goes_stale_when_odom_stops(run):
    """odom stops at 6 s: the odometry at tau = t - estimate_lag is extrapolated up to
    20 ms past the last sample, then STALE (held numbers, variances 1e6), decided in
    stamp time (250 ms of newer wind); the last 250 ms of the run wait, unpublished."""
    out, world, wind, log, stack = run
    t = world["time"]
    last_fresh = ODOM_END + MAX_EXTRAPOLATION + LAG   # tau = t - LAG, 20 ms past 6 s
    after = t > last_fresh + 1e-9
    assert stale(world)[after].all()
    assert not stale(world)[(t > 1.0) & (t <= last_fresh - 1e-9)].any()
    held = vectors(world, "world_velocity_")[after]
    assert np.all(held == held[0])                         # held, not fresh
    fresh = vectors(world, "world_velocity_")[~after][-1]
    np.testing.assert_array_equal(held[0], fresh)
    # decided once a wind sample more than the timeout newer came (the last at 7.999 s)
    assert t[-1] == pytest.approx(DURATION - 0.002 - TIMEOUT, abs=1e-9)
    # and at the start: no odometry before tau = 0 - 20 ms
    assert stale(world)[t < LAG - MAX_EXTRAPOLATION - 1e-9].all()
    assert "[wind_world]: received {'wind': 8000, 'odom': 601}" in stack.stderr() + \
        stack.stdout()


def test_graph_equals_wind_replay_with_the_logged_odometry(run, files, tmp_path):
    out, world, wind, log, stack = run
    est = tmp_path / "replay.csv"
    result = subprocess.run(["wind_replay", *[a for f in files for a in ("--params-file", f)],
                             "--input", str(out / "motor_log.csv"), "--output", str(est)],
                            capture_output=True, text=True, timeout=180)
    assert result.returncode == 0, result.stderr
    replay = read_table(est)
    n = len(world["time"])
    np.testing.assert_array_equal(replay["time"][:n], world["time"])
    np.testing.assert_allclose(vectors(world, "world_velocity_"),
                               vectors(replay, "world_velocity_", n), rtol=0, atol=1e-9)
    # covariances: the body covariance's per-sample vs over-the-log rounding (see
    # test_vehicles), rotated; measured 1.5e-8 relative
    for c in TRIANGLE:
        name = f"world_velocity_covariance_{c}"
        np.testing.assert_allclose(world[name], replay[name][:n], rtol=1e-6, atol=1e-12,
                                   err_msg=name)
    assert np.array_equal(stale(world), replay["world_status"][:n] == 3)
    # the replay decides the last samples too (end of the data): STALE
    assert set(replay["world_status"][n:].tolist()) == {3}


def test_wind_world_node_drops_bad_odometry_and_exits_0_on_sigint(graph, probe, tmp_path):
    """A quaternion that is no rotation or a NaN velocity is dropped (counted in the
    diagnostics), never a crash or a NaN on wind/world; the good samples around it are
    used."""
    import math
    import sys
    import time

    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import TwistWithCovarianceStamped
    from nav_msgs.msg import Odometry

    from wind_msgs.msg import WindEstimate

    probe.subscribe("wind/world", TwistWithCovarianceStamped)
    probe.subscribe("/diagnostics", DiagnosticArray)
    node = graph.start("wind_world", sys.executable, "-m",
                       "wind_vector_estimator.ros.nodes.wind_world",
                       params_file=FILES[0], ros_args=("-p", "estimate_lag:=0.0"))
    odom = probe.publisher("odom", Odometry)
    wind = probe.publisher("wind", WindEstimate)
    probe.wait_for_subscribers("odom", timeout=30)
    probe.wait_for_subscribers("wind", timeout=30)
    for k in range(0, 60):
        if k % 10 == 0:
            o = Odometry()
            o.header.stamp.nanosec = k * 1_000_000
            o.header.frame_id, o.child_frame_id = "odom", "base_link"
            o.pose.pose.orientation.w = 0.0 if k == 20 else 1.0     # 20 ms: no rotation
            o.twist.twist.linear.x = math.nan if k == 30 else 3.0   # 30 ms: not finite
            odom.publish(o)
        w = WindEstimate(status=WindEstimate.STATUS_OK)
        w.header.stamp.nanosec = k * 1_000_000
        w.velocity.x = -1.0
        wind.publish(w)
        time.sleep(0.002)
    out = probe.wait_for("wind/world", count=41, timeout=20)
    assert [m.header.stamp.nanosec // 1_000_000 for m in out[:41]] == list(range(41))
    for m in out:
        assert m.header.frame_id == "odom"
        v = m.twist.twist.linear
        assert all(math.isfinite(x) for x in (v.x, v.y, v.z, *m.twist.covariance))
    # 0-40 ms with the samples at 0, 10 and 40 (20, 30 dropped): 10 -> 40 is interpolated
    # (30 ms <= max_interpolation_gap); w = R v_air + R v_body = (-1 + 3, 0, 0)
    assert all(abs(m.twist.twist.linear.x - 2.0) < 1e-12 for m in out[:41])
    deadline = time.monotonic() + 5
    found = []
    while time.monotonic() < deadline and not found:
        found = [s for a in probe.messages("/diagnostics") for s in a.status
                 if s.name == "/wind_world" and
                 {kv.key: kv.value for kv in s.values}.get("bad odometry") == "2"]
        time.sleep(0.2)
    assert found, "diagnostics do not count the 2 bad odometry samples"
    graph.shutdown()
    node.assert_clean_exit()
