"""Steady segments of a calibration log, and which of them a C_Q fit may use.

A wind-tunnel (or test-stand) log holds speed steps at a few tunnel airspeeds. A C_Q
table is calibrated from the *steady* parts: the speed settled, the motor doing real
work, a label (the tunnel airspeed) that is constant and makes sense. Decisions are
taken per segment, on its means, and then apply to the whole segment: a threshold on
single samples cuts through the noise of a borderline segment and keeps a biased part
of it (e.g. the transient tail right after a step).

Segments. The measured speed is low-passed without phase (2nd-order Butterworth,
``SPEED_FILTER`` Hz, forwards and backwards: this is offline selection, not
estimation); a sample is in a speed step where that speed changes faster than
``step_rate``. A segment is a run of samples outside steps, with a valid, constant
label and regular stamps, from ``settle_time`` after the step before it to ``TAIL``
before the step after it, at least ``min_duration`` long.

Selection. A segment is used when (each failed test is reported by name):

* ``steady``: the low-passed speed spans at most ``max_speed_span`` of its mean;
* ``power``: its mean shaft power (drive torque times speed) is at least
  ``min_shaft_power``: no windmilling, and a current well above the telemetry's floor;
* ``speed``: its mean speed is at most ``max_speed`` (e.g. a motor that heats up);
* ``label``: the airspeed label is finite, >= 0, and the advance ratio it gives is at
  most ``max_advance_ratio`` (a propeller doing work cannot be far beyond its
  windmilling point).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from wind_vector_estimator.core import validation as v

#: Corner frequency of the zero-phase speed filter of the step detection [Hz].
SPEED_FILTER = 2.0
#: A segment ends this long before the next step's detected start [s].
TAIL = 0.1
#: Relative change of the label that starts a new segment [-].
LABEL_TOLERANCE = 1e-6


@dataclass(frozen=True)
class SelectionConfig:
    """Thresholds of the segment selection (see the module docstring).

    Attributes
    ----------
    min_shaft_power : float
        Least mean shaft power of a used segment [W]; in [0, 1e6]. Default 20.
    max_speed : float
        Largest mean speed of a used segment [rad/s]; in (0, 1e5]. Default 1e4.
    settle_time : float
        A segment starts this long after a speed step [s]; in [0, 100]. Default 0.5.
    min_duration : float
        Shortest segment [s]; in (0, 1e4]. Default 1.
    max_speed_span : float
        Largest (max - min) / mean of the low-passed speed in a segment [-]; in (0, 1].
        Default 0.02.
    step_rate : float
        The low-passed speed changing faster than this is a speed step [rad/s^2];
        in (0, 1e6]. Default 150 (about 1400 rpm/s).
    max_advance_ratio : float
        Largest advance ratio of a used segment [-]; in (0, 10]. Default 1.5.
    """

    min_shaft_power: float = 20.0
    max_speed: float = 1e4
    settle_time: float = 0.5
    min_duration: float = 1.0
    max_speed_span: float = 0.02
    step_rate: float = 150.0
    max_advance_ratio: float = 1.5

    RANGES: ClassVar[dict[str, tuple[v.Interval, str]]] = {
        "min_shaft_power": (v.Interval(0.0, 1e6), "W"),
        "max_speed": (v.Interval(0.0, 1e5, low_open=True), "rad/s"),
        "settle_time": (v.Interval(0.0, 100.0), "s"),
        "min_duration": (v.Interval(0.0, 1e4, low_open=True), "s"),
        "max_speed_span": (v.Interval(0.0, 1.0, low_open=True), ""),
        "step_rate": (v.Interval(0.0, 1e6, low_open=True), "rad/s^2"),
        "max_advance_ratio": (v.Interval(0.0, 10.0, low_open=True), ""),
    }

    def __post_init__(self):
        v.check_ranges(self, self.RANGES)


@dataclass(frozen=True)
class Segment:
    """One steady segment: samples ``start:stop`` and its means.

    ``rejected`` names the failed tests (empty: used).
    """

    start: int
    stop: int
    time: tuple[float, float]     # first and last stamp [s]
    airspeed: float               # the label [m/s]
    angular_velocity: float       # mean measured speed [rad/s]
    shaft_power: float            # mean drive torque x speed [W]
    speed_span: float             # (max - min) / mean of the low-passed speed [-]
    advance_ratio: float          # label / (n D) [-]
    rejected: tuple[str, ...]

    @property
    def used(self) -> bool:
        return not self.rejected

    @property
    def samples(self) -> int:
        return self.stop - self.start


def lowpass(x: np.ndarray, period: float, corner: float) -> np.ndarray:
    """Zero-phase 2nd-order Butterworth low-pass of ``x`` (NaNs bridged linearly)."""
    x = np.asarray(x, dtype=float)
    good = np.isfinite(x)
    if not good.any():
        return np.full_like(x, np.nan)
    idx = np.arange(len(x))
    filled = np.interp(idx, idx[good], x[good])
    nyquist = 0.5 / period
    if corner >= nyquist or len(x) < 16:
        return filled
    from scipy.signal import butter, filtfilt  # here: its import costs 0.3 s

    b, a = butter(2, corner / nyquist)
    return filtfilt(b, a, filled, padlen=min(len(x) - 1, 3 * max(len(a), len(b))))


def speed_steps(angular_velocity: np.ndarray, period: float, step_rate: float) -> np.ndarray:
    """Per sample: is the (zero-phase low-passed) speed in a step?"""
    w = lowpass(angular_velocity, period, SPEED_FILTER)
    return np.abs(np.gradient(w, period)) > step_rate if len(w) > 1 else np.zeros(len(w), bool)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """[start, stop) of each run of True."""
    edges = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    return list(zip(np.flatnonzero(edges == 1).tolist(), np.flatnonzero(edges == -1).tolist(),
                    strict=True))


def find_segments(t, angular_velocity, shaft_power, airspeed, diameter: float,
                  period: float, config: SelectionConfig,
                  valid=None) -> tuple[list[Segment], np.ndarray]:
    """The steady segments of a log, each tested (see the module docstring).

    Parameters
    ----------
    t, angular_velocity, shaft_power, airspeed : arrays
        Stamps [s], measured speed [rad/s], drive torque x speed [W], label [m/s].
    diameter, period : float
        D [m] and the sample period T [s].
    valid : bool array, optional
        Samples that may be in a segment (e.g. the observer's estimate is usable).

    Returns
    -------
    (segments, in_step)
        The segments in time order, and the per-sample speed-step mask.
    """
    t = np.asarray(t, dtype=float)
    w = np.asarray(angular_velocity, dtype=float)
    power = np.asarray(shaft_power, dtype=float)
    label = np.asarray(airspeed, dtype=float)
    n = len(t)
    ok = np.ones(n, bool) if valid is None else np.asarray(valid, bool).copy()
    with np.errstate(invalid="ignore"):
        ok &= np.isfinite(t) & np.isfinite(w) & np.isfinite(power) & np.isfinite(label)
    in_step = speed_steps(w, period, config.step_rate)
    w_lp = lowpass(w, period, SPEED_FILTER)
    # Breaks: steps, label changes, irregular stamps (a gap or a jump back).
    brk = np.zeros(n, bool)
    if n > 1:
        with np.errstate(invalid="ignore"):
            dt = np.diff(t)
            jump = np.abs(np.diff(label)) > LABEL_TOLERANCE * np.maximum(np.abs(label[1:]), 1.0)
            brk[1:] = (np.abs(dt - period) > 0.5 * period) | jump
    head = int(round(config.settle_time / period))
    tail = int(round(TAIL / period))
    shortest = max(int(math.ceil(config.min_duration / period)), 2)
    segments = []
    for a, b in _runs(~in_step):
        # split at breaks; only the first piece follows a step (the others a break)
        cuts = [a] + [int(k) for k in np.flatnonzero(brk[a + 1:b]) + a + 1] + [b]
        for i, (s, e) in enumerate(zip(cuts[:-1], cuts[1:], strict=True)):
            s = s + (head if (i > 0 or a > 0) else 0)
            e = e - (tail if e == b and b < n else 0)
            for s2, e2 in _runs(ok[s:e]) if e > s else []:
                s2, e2 = s2 + s, e2 + s
                if e2 - s2 < shortest:
                    continue
                segments.append(_segment(s2, e2, t, w, w_lp, power, label, diameter, config))
    return segments, in_step


def _segment(s, e, t, w, w_lp, power, label, diameter, config) -> Segment:
    mean_w = float(np.mean(w[s:e]))
    lp = w_lp[s:e]
    span = float((lp.max() - lp.min()) / mean_w) if mean_w > 0.0 else math.inf
    p = float(np.mean(power[s:e]))
    V = float(np.mean(label[s:e]))
    n = mean_w / (2.0 * math.pi)
    J = V / (n * diameter) if n > 0.0 else math.inf
    rejected = []
    if not span <= config.max_speed_span:
        rejected.append("steady")
    if not p >= config.min_shaft_power:
        rejected.append("power")
    if not mean_w <= config.max_speed:
        rejected.append("speed")
    if not (V >= 0.0 and J <= config.max_advance_ratio):
        rejected.append("label")
    return Segment(s, e, (float(t[s]), float(t[e - 1])), V, mean_w, p, span, J,
                   tuple(rejected))


def segment_mask(segments: list[Segment], n: int, used_only: bool = True) -> np.ndarray:
    """Per sample: in a (used) segment?"""
    mask = np.zeros(n, bool)
    for seg in segments:
        if seg.used or not used_only:
            mask[seg.start:seg.stop] = True
    return mask
