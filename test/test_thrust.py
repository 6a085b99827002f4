"""Each rotor's thrust (RotorAirflow.thrust, wind_replay's thrust_i) against the simulator's
truth (its plant's F = C_F(J, rpm) rho n|n| D^4 at the true inflow), on the paper's stand
and on the hexarotor at operating point F1, with the 2-sigma coverage of thrust_variance.

Steady state only (from 1 s after each change of the wind; the observer lags a step of
the wind by about 0.1 s, which no thrust model can undo), samples whose V_p is OK."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from propeller_sim.params import sim_config
from propeller_sim.simulator import Simulator
from wind_vector_estimator.config.build import rotor_setup
from wind_vector_estimator.config.loading import load_params_file
from wind_vector_estimator.core.rotor.thrust import ThrustModel
from wind_vector_estimator.core.status import RotorStatus

ROOT = Path(__file__).resolve().parents[1]
PAPER = [ROOT / "config" / "paper.yaml"]
HEXAROTOR = [ROOT / "config" / "vehicles" / "hexarotor.yaml",
             ROOT / "config" / "scenarios" / "hexarotor_f1.yaml"]


def thrust_errors(files, windows, overrides=None):
    """Per rotor: (true thrust, estimated thrust, its variance) on OK steady samples."""
    config, _ = sim_config(load_params_file(files, "/propeller_sim"))
    samples = Simulator(config).run()
    t = np.array([s.time for s in samples])
    steady = np.zeros(len(t), bool)
    for lo, hi in windows:
        steady |= (t >= lo) & (t < hi)
    out = {}
    for i, rotor in enumerate(config.rotors):
        setup = rotor_setup({**load_params_file(files, f"/{rotor.name}/observer"),
                             **(overrides or {})}, rotor.name)
        cols = np.array([(s.rotors[i].current, s.rotors[i].angular_velocity, s.rotors[i].angle,
                          s.rotors[i].true_thrust) for s in samples])
        est = setup.estimator().process_batch(t, cols[:, 0], cols[:, 1], cols[:, 2])
        loads = ThrustModel(setup.thrust).loads_batch(
            est["angular_velocity"], est["advance_ratio"], est["inflow_velocity_variance"],
            est["status"])
        ok = steady & (est["status"] == RotorStatus.OK)
        out[rotor.name] = (cols[ok, 3], loads["thrust"][ok], loads["thrust_variance"][ok])
    return out


@pytest.fixture(scope="module")
def paper():
    return thrust_errors(PAPER, [(3.0, 6.0), (7.0, 10.0)])


@pytest.fixture(scope="module")
def hexarotor():
    return thrust_errors(HEXAROTOR, [(2.0, 6.0)])


def check_accuracy(runs, min_rotors):
    scored = 0
    for name, (truth, est, var) in runs.items():
        if len(truth) < 500:   # V_p not OK here (e.g. the hexarotor's rotors 3 and 6 in
            continue           # the flat part of C_Q for most of the run)
        scored += 1
        rel = np.abs(est - truth) / truth
        assert np.max(rel) < 0.02, name                 # every sample within 2 %
        assert abs(np.mean(est - truth)) < 0.005 * np.mean(truth), name   # bias < 0.5 %
        assert np.all(np.isfinite(var)) and np.all(var > 0.0)
        coverage = np.mean(np.abs(est - truth) <= 2.0 * np.sqrt(var))
        assert coverage > 0.9, (name, coverage)
    assert scored >= min_rotors


def test_thrust_within_2_percent_on_the_paper_stand(paper):
    check_accuracy(paper, 2)


def test_thrust_within_2_percent_on_the_hexarotor(hexarotor):
    check_accuracy(hexarotor, 4)


@pytest.mark.parametrize("files, windows", [(PAPER, [(3.0, 6.0), (7.0, 10.0)]),
                                            (HEXAROTOR, [(2.0, 6.0)])], ids=["paper", "hex"])
def test_the_noise_part_of_the_variance_alone_is_honest(files, windows):
    """The simulator's C_Q and C_F are the table's (no model error): with both model
    standard deviations 0 the variance is the observer noise's through V_p, and 2 sigma
    covers about 95 % of the errors (measured 95-100 %), without being loose."""
    runs = thrust_errors(files, windows, {"thrust_coefficient_std": 0.0,
                                          "torque_coefficient_std": 0.0})
    for name, (truth, est, var) in runs.items():
        if len(truth) < 500:
            continue
        coverage = np.mean(np.abs(est - truth) <= 2.0 * np.sqrt(var))
        assert coverage > 0.9, (name, coverage)
        assert np.median(np.sqrt(var)) < 4.0 * np.sqrt(np.mean((est - truth) ** 2)), name
