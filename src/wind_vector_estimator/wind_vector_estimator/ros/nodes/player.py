"""wind_player: publish a logged run into the graph as ``<rotor>/motor_state`` topics.

    wind_player --ros-args --params-file P.yaml -p input:=LOG.csv [-p rate_factor:=2.0]

Reads a log in wind_replay's input format (``time``, ``current_i``, ``omega_i``,
optionally ``angle_i`` and ``voltage_i``; rotor i is the i-th of ``rotor_names``; CSV or
CSV.gz) and publishes each row
as one MotorState per rotor (with ``batch_size`` N > 1: N rows as one MotorStateBatch per
rotor on ``<rotor>/motor_state/batch``), stamped with the row's time, paced by
``rate_factor`` (samples are never dropped or reordered). Rows with a bad cell are skipped and
counted. Exits 0 after the last row once subscribers acknowledged everything.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from wind_msgs.msg import MotorState, MotorStateBatch
from wind_vector_estimator.config.build import rig_values
from wind_vector_estimator.config.schema import player_parameters
from wind_vector_estimator.core.validation import ConfigError
from wind_vector_estimator.io.motor_log import LogError, read_motor_log
from wind_vector_estimator.ros.batching import MotorBatcher
from wind_vector_estimator.ros.conversions import set_stamp
from wind_vector_estimator.ros.parameters import declare
from wind_vector_estimator.ros.runtime.pacing import Pacer
from wind_vector_estimator.ros.runtime.runner import run


class PlayerNode(Node):
    def __init__(self, **kwargs):
        super().__init__("wind_player", **kwargs)
        values = declare(self, player_parameters(None))
        self.names = rig_values(values)["rotor_names"]
        if not values["input"]:
            raise ConfigError("parameter 'input' is empty: give the log CSV to play")
        try:
            columns, bad = read_motor_log(Path(values["input"]), len(self.names),
                                          need_angle=False)
        except LogError as exc:
            raise ConfigError(f"parameter 'input': {exc}") from None
        self.rows = self._rows(columns)
        self.skipped = len(columns["time"]) - len(self.rows)
        self.settings = values
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=values["qos_depth"],
                         reliability=ReliabilityPolicy.RELIABLE)
        batch = values["batch_size"]
        self.batcher = MotorBatcher(self.names, batch, voltage=True) if batch > 1 else None
        self.pubs = [self.create_publisher(MotorState, f"{n}/motor_state", qos) if batch == 1
                     else self.create_publisher(MotorStateBatch, f"{n}/motor_state/batch", qos)
                     for n in self.names]
        self.pacer = Pacer(values["rate_factor"], times=[r[0] for r in self.rows] or [0.0],
                           max_burst=values["max_burst"])
        self.published = 0
        self.start_wall: float | None = None
        self.finished = not self.rows
        self.timer = self.create_timer(0.001, self.tick)
        self.get_logger().info(f"playing {len(self.rows)} rows of {values['input']}"
                               + (f" ({self.skipped} rows with bad cells skipped)"
                                  if self.skipped else ""))

    def _rows(self, columns):
        n = len(self.names)
        rows = []
        for k, t in enumerate(columns["time"]):
            values = [columns[f"{c}_{i}"][k] for i in range(1, n + 1)
                      for c in ("current", "omega")]
            # a log without angle columns has no encoder angle: NaN (see MotorState.angle)
            logged = [columns[f"angle_{i}"][k] for i in range(1, n + 1) if f"angle_{i}" in columns]
            angles = logged if len(logged) == n else [math.nan] * n
            # ... and one without voltage columns no bus voltage: 0 (unknown)
            volts = [columns[f"voltage_{i}"][k] if f"voltage_{i}" in columns else 0.0
                     for i in range(1, n + 1)]
            if all(math.isfinite(x) for x in [t, *values, *logged, *volts]):
                rows.append((t, values, angles, volts))
        return rows

    def tick(self) -> None:
        if self.start_wall is None:
            need = self.settings["wait_for_subscribers"]
            if need and any(p.get_subscription_count() < need for p in self.pubs):
                return
            self.start_wall = time.monotonic()
        for _ in range(self.pacer.due(time.monotonic() - self.start_wall, self.published,
                                      len(self.rows))):
            t, values, angles, volts = self.rows[self.published]
            ns = int(round(t * 1e9))
            self.published += 1
            if self.batcher is not None:
                rows = [(values[2 * i], values[2 * i + 1], angles[i], volts[i])
                        for i in range(len(self.names))]
                if self.batcher.add(ns, self.published - 1, rows) or \
                        self.published >= len(self.rows):
                    batch = self.batcher.flush()
                    for name, pub in zip(self.names, self.pubs, strict=True):
                        pub.publish(batch[name])
                continue
            for i, (name, pub) in enumerate(zip(self.names, self.pubs, strict=True)):
                msg = MotorState(sequence=self.published - 1, current=values[2 * i],
                                 angular_velocity=values[2 * i + 1], angle=angles[i],
                                 voltage=volts[i])
                set_stamp(msg.header, ns)
                msg.header.frame_id = name
                pub.publish(msg)
        if self.published >= len(self.rows):
            self.timer.cancel()
            self.finished = True

    def on_finished(self) -> None:
        for pub in self.pubs:
            pub.wait_for_all_acked(Duration(seconds=10.0))
        self.get_logger().info(f"played {self.published} rows")


def main(argv: list[str] | None = None) -> int:
    return run(PlayerNode, argv)


if __name__ == "__main__":
    sys.exit(main())
