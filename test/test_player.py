"""wind_player publishes a log as motor_state topics, stamped with the log's times."""

from pathlib import Path

from wind_msgs.msg import MotorState

ROOT = Path(__file__).resolve().parents[1]


def play(graph, probe, tmp_path, rows, topic, msg_type, parameter):
    """Write ``rows`` as a log, subscribe both rotors' ``topic``, run wind_player on it
    (with one more ``parameter``) to its exit 0; the player's process."""
    log = tmp_path / "log.csv"
    log.write_text("\n".join(rows) + "\n")
    for r in ("rotor1", "rotor2"):
        probe.subscribe(f"{r}/{topic}", msg_type)
    player = graph.start("player", "wind_player", params_file=ROOT / "config" / "paper.yaml",
                         ros_args=("-p", f"input:={log}", "-p", parameter,
                                   "-p", "wait_for_subscribers:=1"))
    assert player.wait(timeout=30) == 0, player.stderr()
    return player


def test_player_publishes_every_good_row_in_order_and_exits(graph, probe, tmp_path):
    rows = ["time,current_1,omega_1,angle_1,current_2,omega_2,angle_2"]
    for k in range(300):
        bad = "x" if k == 150 else "0.31"
        rows.append(f"{100 + k * 0.002},{bad},262.0,{k * 0.5},0.32,261.0,{k * 0.4}")
    player = play(graph, probe, tmp_path, rows, "motor_state", MotorState, "rate_factor:=4.0")
    msgs = probe.wait_for("rotor2/motor_state", 299, timeout=10)
    assert len(msgs) == 299 and len(probe.messages("rotor1/motor_state")) == 299
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in msgs]
    assert stamps == sorted(stamps) and stamps[0] == 100 * 10**9
    assert stamps[150] == round((100 + 151 * 0.002) * 1e9)   # row 150 was skipped
    assert msgs[0].angle == 0.0 and msgs[1].angle == 0.4 and msgs[1].current == 0.32
    assert "1 rows with bad cells skipped" in player.stderr()
    player.assert_clean_exit()


def test_player_batches_rows_with_their_stamps(graph, probe, tmp_path):
    """batch_size 8: 8 rows per MotorStateBatch, each sample with its own stamp, the last
    batch shorter; the samples are the per-row messages' numbers."""
    from wind_msgs.msg import MotorStateBatch
    from wind_vector_estimator.ros.conversions import batch_samples

    rows = ["time,current_1,omega_1,current_2,omega_2,voltage_2"]
    rows += [f"{1 + k * 0.001},{0.3 + k * 1e-3},262.0,0.32,{261.0 + k},15.0" for k in range(20)]
    player = play(graph, probe, tmp_path, rows, "motor_state/batch", MotorStateBatch,
                  "batch_size:=8")
    msgs = probe.wait_for("rotor2/motor_state/batch", 3, timeout=10)
    assert [len(m.stamp_offset) for m in msgs] == [8, 8, 4]
    assert [m.sequence for m in msgs] == [0, 8, 16]
    samples = [s for m in msgs for s in batch_samples(m)]
    assert [s[0] for s in samples] == [round((1 + k * 0.001) * 1e9) for k in range(20)]
    assert [s[3] for s in samples] == [261.0 + k for k in range(20)]
    assert all(s[5] == 15.0 for s in samples)
    rotor1 = [s for m in probe.wait_for("rotor1/motor_state/batch", 3, timeout=10)
              for s in batch_samples(m)]
    assert [s[2] for s in rotor1] == [0.3 + k * 1e-3 for k in range(20)]
    assert all(s[4] != s[4] and s[5] != s[5] for s in rotor1)  # no angle, no voltage: NaN
    player.assert_clean_exit()
