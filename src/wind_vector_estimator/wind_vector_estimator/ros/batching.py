"""Motor samples into wind_msgs/MotorStateBatch messages (``batch_size`` of the
simulator and the log player).

A real motor driver on a small computer often sends several samples per message (a
10 ms batch of 1 kHz samples): :class:`MotorBatcher` does what such a driver does,
collecting ``size`` consecutive samples per rotor and giving one batch message per
rotor when full (or when asked to flush, e.g. after the last sample of a run).
"""

from __future__ import annotations

from array import array
from collections.abc import Sequence

from wind_msgs.msg import MotorStateBatch
from wind_vector_estimator.ros.conversions import set_stamp


class MotorBatcher:
    """Per rotor: the pending samples' currents [A], speeds [rad/s], encoder angles [rad]
    and (``voltage=True``) bus voltages [V], with their stamps [ns]."""

    def __init__(self, names: list[str], size: int, voltage: bool = False):
        if size < 1:
            raise ValueError(f"batch_size must be >= 1, got {size}")
        self.names = names
        self.size = size
        self.voltage = voltage
        self._clear()

    def _clear(self) -> None:
        self.first_ns: int | None = None
        self.first_sequence = 0
        self.offsets = array("q")
        self.columns = {n: tuple(array("d") for _ in range(4 if self.voltage else 3))
                        for n in self.names}

    def __len__(self) -> int:
        return len(self.offsets)

    def add(self, ns: int, sequence: int, samples: Sequence[Sequence[float]]) -> bool:
        """One sample of every rotor, in the order of ``names``: (current, angular
        velocity, angle[, voltage]) each; True when the batch is full."""
        if self.first_ns is None:
            self.first_ns, self.first_sequence = ns, sequence
        self.offsets.append(ns - self.first_ns)
        for name, sample in zip(self.names, samples, strict=True):
            for column, value in zip(self.columns[name], sample, strict=False):
                column.append(value)
        return len(self.offsets) >= self.size

    def flush(self) -> dict[str, MotorStateBatch]:
        """The pending samples as one message per rotor (empty if none pending)."""
        if self.first_ns is None:
            return {}
        out = {}
        for name in self.names:
            current, omega, angle, *volts = self.columns[name]
            msg = MotorStateBatch(sequence=self.first_sequence, stamp_offset=self.offsets,
                                  current=current, angular_velocity=omega, angle=angle)
            if volts:
                msg.voltage = volts[0]
            set_stamp(msg.header, self.first_ns)
            msg.header.frame_id = name
            out[name] = msg
        self._clear()
        return out
