"""Faults injected into the paper's scenario, through the nodes' callback cores.

Clean samples come from the simulator (config/paper.yaml, wind from t = 0.5 s so the
run is short); faults are injected into the sample stream; the two observer cores
(RotorEstimator.process) and the fusion core (WindPipeline.on_estimate) run per sample
exactly as in the nodes, with arrival times simulated (one sample per ms unless a
fault delays them). For every fault: the status codes, that every published number is
finite, and that the estimate is back within tolerance within a stated time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from propeller_sim.params import sim_config
from propeller_sim.simulator import Simulator
from wind_vector_estimator.config.build import pipeline_config, rotor_setup
from wind_vector_estimator.config.loading import load_params_file
from wind_vector_estimator.core.fusion.pipeline import WindPipeline
from wind_vector_estimator.core.status import RotorStatus, WindStatus

PAPER = Path(__file__).resolve().parents[1] / "config" / "paper.yaml"
#: The paper's method (speed measurement, two-rotor RLS), for the faults of the speed field.
SPEED = (PAPER, PAPER.parent / "paper_method.yaml")
ROTORS = ("rotor1", "rotor2")
MS = 1_000_000
ALPHA = math.radians(10)


def simulate(**overrides):
    values = {**load_params_file(PAPER, "/propeller_sim"), "duration": 3.0,
              "wind.speed.times": [0.0, 0.5], "wind.speed.values": [0.0, 5.0],
              "wind.angle.times": [0.0], "wind.angle.values": [ALPHA], **overrides}
    return Simulator(sim_config(values)[0]).run()


@pytest.fixture(scope="module")
def clean():
    return simulate()


@dataclass
class Graph:
    """The observer cores and the fusion core, as the nodes run them."""

    rotors: dict = field(default_factory=dict)
    fusion: WindPipeline | None = None
    rotor_out: dict = field(default_factory=lambda: {r: [] for r in ROTORS})
    wind: list = field(default_factory=list)  # (stamp [ns], WindSample)

    @classmethod
    def build(cls, files=(PAPER,)):
        g = cls()
        for r in ROTORS:
            s = rotor_setup(load_params_file(files, f"/{r}/observer"), r)
            g.rotors[r] = s.estimator()
        g.fusion = WindPipeline(pipeline_config(load_params_file(files, "/fusion")))
        return g

    def feed(self, rotor: str, stamp_ns: int, current, omega, angle, now: float):
        est = self.rotors[rotor].process(stamp_ns * 1e-9, current, omega, angle)
        assert all(math.isfinite(x) for x in est), est
        self.rotor_out[rotor].append((stamp_ns, est))
        for stamp, sample in self.fusion.on_estimate(rotor, stamp_ns, est, now):
            numbers = [sample.speed, sample.angle, sample.speed_variance,
                       sample.angle_variance, *sample.velocity, *sample.velocity_covariance]
            assert all(math.isfinite(x) for x in numbers), sample
            self.wind.append((stamp, sample))

    def wind_at(self, t0: float, t1: float):
        return [(s * 1e-9, w) for s, w in self.wind if t0 <= s * 1e-9 < t1]


def run(samples, inject=None, files=(PAPER,)):
    """Feed ``samples``; ``inject(k, rotor, row)`` may return a list of
    (stamp_ns, current, omega, angle, now) to send instead (empty list: drop)."""
    g = Graph.build(files)
    for k, s in enumerate(samples):
        for i, r in enumerate(ROTORS):
            x = s.rotors[i]
            row = [(k * MS, x.current, x.angular_velocity, x.angle, k * 1e-3)]
            if inject is not None:
                row = inject(k, r, row[0]) or []
            for stamp, cur, om, ang, now in row:
                g.feed(r, stamp, cur, om, ang, now)
    return g


def assert_good(g: Graph, t0: float, t1: float, speed_tol=0.03, angle_tol_deg=1.0):
    """OK and close to the truth (5 m/s, 10 deg) on average over [t0, t1)."""
    window = g.wind_at(t0, t1)
    assert window, f"no estimate in [{t0}, {t1})"
    assert all(w.status in (WindStatus.OK, WindStatus.DEGRADED) for _, w in window)
    speed = np.mean([w.speed for _, w in window])
    angle = np.mean([w.angle for _, w in window])
    assert abs(speed - 5.0) < speed_tol * 5.0, speed
    assert abs(math.degrees(angle - ALPHA)) < angle_tol_deg, math.degrees(angle)


def test_baseline_without_faults(clean):
    g = run(clean)
    assert len(g.wind) == len(clean)
    assert_good(g, 1.5, 3.0)


def test_nan_and_absurd_values_are_flagged_and_the_estimate_recovers(clean):
    def inject(k, rotor, row):
        stamp, cur, om, ang, now = row
        if rotor == "rotor1" and 1500 <= k < 1600:
            cur = math.nan if k % 2 else 1e4          # NaN, or far beyond the motor's limit
        if rotor == "rotor2" and k == 1700:
            om = om + 500.0                           # speed jump (encoder glitch)
        return [(stamp, cur, om, ang, now)]
    g = run(clean, inject, SPEED)
    status1 = {k: e.status for k, (_, e) in enumerate(g.rotor_out["rotor1"])}
    assert all(status1[k] == RotorStatus.INVALID_INPUT for k in range(1500, 1600))
    assert g.rotor_out["rotor2"][1700][1].status == RotorStatus.INVALID_INPUT
    bad = [w for s, w in g.wind if 1.5 <= s * 1e-9 < 1.6]
    # the paper's RLS needs both rotors: INVALID, held (the vector fusion would go on
    # with rotor 2 alone, PARTIAL: test_a_zero_speed_rotor_...)
    assert all(w.status == WindStatus.INVALID and w.speed_variance == 1e6 for w in bad)
    assert_good(g, 1.6 + 0.7, 3.0)  # 0.1 s of bad input restarted the observer: 0.7 s


def test_angle_faults_are_flagged_in_the_angle_measurement(clean):
    """The default observer measures the encoder angle: a NaN angle or an angle glitch
    is invalid input there; a glitch in the (unused) speed field changes nothing."""
    def inject(k, rotor, row):
        stamp, cur, om, ang, now = row
        if rotor == "rotor1" and 1500 <= k < 1510:
            ang = math.nan
        if rotor == "rotor2" and k == 1700:
            ang = ang + 2.0                           # 2 rad in 1 ms: a glitch
        if rotor == "rotor2" and 1800 <= k < 1810:
            om = om + 500.0                           # the speed field is not used
        return [(stamp, cur, om, ang, now)]
    g = run(clean, inject)
    status1 = {k: e.status for k, (_, e) in enumerate(g.rotor_out["rotor1"])}
    assert all(status1[k] == RotorStatus.INVALID_INPUT for k in range(1500, 1510))
    assert g.rotor_out["rotor2"][1700][1].status == RotorStatus.INVALID_INPUT
    assert all(g.rotor_out["rotor2"][k][1].status == RotorStatus.OK for k in range(1800, 1810))
    assert_good(g, 1.9, 3.0)


@pytest.mark.parametrize("fusion", ["paper_rls", "vector"])
def test_a_zero_speed_rotor_is_stalled_and_leaves_the_other_rotor_s_component(clean, fusion,
                                                                            tmp_path):
    overlay = tmp_path / "fusion.yaml"
    overlay.write_text(f"/**/fusion:\n  ros__parameters: {{method: {fusion}}}\n")
    files = (*SPEED, overlay)

    def inject(k, rotor, row):
        stamp, cur, om, ang, now = row
        return [(stamp, cur, 0.0 if (rotor == "rotor2" and 1200 <= k < 1300) else om, ang,
                 now)]
    g = run(clean, inject, files)
    stalled = [e.status for s, e in g.rotor_out["rotor2"] if 1.2 <= s * 1e-9 < 1.3]
    assert all(s in (RotorStatus.STALLED, RotorStatus.INVALID_INPUT) for s in stalled)
    assert RotorStatus.STALLED in stalled or RotorStatus.INVALID_INPUT in stalled
    if fusion == "paper_rls":  # the paper's RLS needs both rotors
        assert all(w.status == WindStatus.INVALID for _, w in g.wind_at(1.2, 1.3))
    else:  # rotor 1 alone: PARTIAL, its axis's component fresh, the rest unobserved
        bad = [w for _, w in g.wind_at(1.2, 1.3)]
        assert bad and all(w.status == WindStatus.PARTIAL and w.rotors_used == 0b01
                           for w in bad)
        for w in bad:
            eig = np.linalg.eigvalsh(np.reshape(w.velocity_covariance, (3, 3)))
            assert eig[0] < 1e-2 and eig[1] == pytest.approx(1e6) == eig[2]
    assert_good(g, 1.3 + 0.5, 3.0)


def test_duplicated_late_out_of_order_and_missing_samples(clean):
    def inject(k, rotor, row):
        stamp, cur, om, ang, now = row
        if rotor == "rotor1" and k == 1000:
            return [row, row]                                  # duplicated
        if rotor == "rotor2" and k == 1100:
            return []                                          # missing (held back ...)
        if rotor == "rotor2" and k == 1101:
            x = clean[1100].rotors[1]                          # ... and delivered late
            return [row, (1100 * MS, x.current, x.angular_velocity, x.angle, now)]
        if rotor == "rotor1" and 1200 <= k < 1230:
            return []                                          # a 30 ms gap
        return [row]
    g = run(clean, inject)
    assert g.fusion.pairer.late["rotor1"] >= 1 and g.fusion.pairer.late["rotor2"] >= 1
    assert g.fusion.pairer.unpaired["rotor2"] >= 30           # partners of the gap
    stamps = [s for s, _ in g.wind]
    assert stamps == sorted(stamps) and len(stamps) == len(set(stamps))
    # one estimate per stamp: where a rotor's sample is missing (rotor 2's held-back 1100,
    # delivered after 1101; rotor 1's 30 ms gap), STALE with the last numbers held
    assert [round(s * 1e-6) for s in stamps] == list(range(len(clean)))
    stale = {round(s * 1e-6) for s, w in g.wind if w.status == WindStatus.STALE}
    assert stale == {1100, *range(1200, 1230)}
    assert_good(g, 1.23 + 0.7, 3.0)  # the gap > max_gap restarted rotor 1: back in 0.7 s


def test_a_rotor_that_stops_publishing_gives_stale_estimates_then_recovers(clean):
    def inject(k, rotor, row):
        if rotor == "rotor2" and 1000 <= k < 1400:
            return []                                          # silent for 0.4 s
        return [row]
    g = run(clean, inject)
    silent = g.wind_at(1.0, 1.4)
    assert silent and all(w.status == WindStatus.STALE for _, w in silent)
    assert silent[0][0] <= 1.0 + 0.002                          # from the first missing
    assert all(w.speed_variance == 1e6 for _, w in silent)    # not presented as fresh
    assert "rotor2" in g.fusion.last_error
    resumed = g.wind_at(1.4, 1.8)
    # rotor 2's observer converges again: rotor 1 alone meanwhile
    assert {w.status for _, w in resumed[:300]} <= {WindStatus.PARTIAL, WindStatus.STALE}
    assert_good(g, 1.4 + 0.7, 3.0)                             # 0.7 s after it resumed


def test_the_clock_jumping_back_restarts_and_recovers(clean):
    def inject(k, rotor, row):
        stamp, cur, om, ang, now = row
        if k >= 1500:
            stamp -= 1400 * MS                                 # the simulator restarted
        return [(stamp, cur, om, ang, now)]
    g = run(clean, inject)
    assert g.fusion.restarts == 1
    after = [(s, w) for s, w in g.wind[-1500:]]
    assert after[0][0] == 100 * MS                             # the new run's first pair
    statuses = [w.status for _, w in after]
    assert WindStatus.INVALID in statuses[:400]                # observers converging again
    tail = [w for _, w in after[-500:]]
    assert all(w.status in (WindStatus.OK, WindStatus.DEGRADED) for w in tail)
    assert abs(np.mean([w.speed for w in tail]) - 5.0) < 0.15   # back within 1 s


def test_airflow_from_behind_is_reverse_flow_never_nan():
    g = run(simulate(**{"wind.angle.values": [math.pi]}))  # wind from behind the rotors
    late = [e.status for s, e in g.rotor_out["rotor1"] if s * 1e-9 > 1.5]
    assert RotorStatus.REVERSE_FLOW in late
    tail = [w for s, w in g.wind if s * 1e-9 > 1.5]
    assert all(w.status != WindStatus.OK for w in tail)       # never reported as valid


def test_the_paper_saturation_case_is_flagged(clean):
    g = run(simulate(**{"duration": 2.5, "current_limit": 20.0,
                        "wind.angle.values": [math.radians(15)],
                        "speed_command.times": [0.0, 0.7, 1.2],
                        "speed_command.values": [2500.0, 2500.0, 4800.0],
                        "speed_command.interpolation": "linear"}))
    late = [(a.status, b.status) for (s, a), (_, b) in zip(g.rotor_out["rotor1"],
                                                            g.rotor_out["rotor2"], strict=True)
            if s * 1e-9 > 2.0]
    assert sum(RotorStatus.SATURATED in pair for pair in late) > 0.9 * len(late)
    assert all(w.status != WindStatus.OK for s, w in g.wind if s * 1e-9 > 2.0)


def test_a_long_dead_zone_holds_the_angle_and_stays_finite():
    g = run(simulate(**{"wind.speed.values": [0.0, 0.0]}))  # no airflow at all
    # after the observers converged (0.63 s with the default poles)
    statuses = [w.status for s, w in g.wind if s * 1e-9 > 1.0]
    # the rotors' torque noise crosses the static torque (REVERSE_FLOW: no measurement,
    # and the next 74 samples wait for it to settle): held with unobserved variances,
    # else no airflow; never a confident wind
    assert set(statuses) <= {WindStatus.NO_AIRFLOW, WindStatus.DEGRADED}
    assert all(abs(w.speed) < 0.5 for s, w in g.wind if s * 1e-9 > 1.0)
