"""Motor samples into wind_msgs/MotorStateBatch messages (the simulator's ``batch_size``).

A real motor driver on a small computer often sends several samples per message (a
10 ms batch of 1 kHz samples): :class:`MotorBatcher` does what such a driver does,
collecting ``size`` consecutive samples per rotor and giving one batch message per
rotor when full (or when asked to flush, e.g. after the last sample of a run).
"""

from __future__ import annotations

from array import array

from wind_msgs.msg import MotorStateBatch
from wind_vector_estimator.ros.conversions import set_stamp


class MotorBatcher:
    """Per rotor: the pending samples' stamps [ns], currents [A], speeds [rad/s] and
    encoder angles [rad]."""

    def __init__(self, names: list[str], size: int):
        if size < 1:
            raise ValueError(f"batch_size must be >= 1, got {size}")
        self.names = names
        self.size = size
        self._clear()

    def _clear(self) -> None:
        self.first_ns: int | None = None
        self.first_sequence = 0
        self.offsets = array("q")
        self.columns = {n: (array("d"), array("d"), array("d")) for n in self.names}

    def __len__(self) -> int:
        return len(self.offsets)

    def add(self, ns: int, sequence: int, rotors) -> bool:
        """One sample of every rotor (``rotors``: objects with ``current``,
        ``angular_velocity``, ``angle``, in the order of ``names``); True when full."""
        if self.first_ns is None:
            self.first_ns, self.first_sequence = ns, sequence
        self.offsets.append(ns - self.first_ns)
        for name, r in zip(self.names, rotors, strict=True):
            current, omega, angle = self.columns[name]
            current.append(r.current)
            omega.append(r.angular_velocity)
            angle.append(r.angle)
        return len(self.offsets) >= self.size

    def flush(self) -> dict[str, MotorStateBatch]:
        """The pending samples as one message per rotor (empty if none pending)."""
        if self.first_ns is None:
            return {}
        out = {}
        for name in self.names:
            current, omega, angle = self.columns[name]
            msg = MotorStateBatch(sequence=self.first_sequence, stamp_offset=self.offsets,
                                  current=current, angular_velocity=omega, angle=angle)
            set_stamp(msg.header, self.first_ns)
            msg.header.frame_id = name
            out[name] = msg
        self._clear()
        return out
