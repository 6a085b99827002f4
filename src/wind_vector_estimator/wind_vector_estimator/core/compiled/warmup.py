"""Compile every kernel once on tiny inputs, so that its on-disk cache exists.

``tools/bootstrap.py`` runs :func:`warm` after each build; every process after it (nodes,
wind_replay, tests) loads the compiled code from the cache instead of compiling it
(several seconds). The nodes call :func:`warm` when they start (once per process, about
0.3 s), so that the loading does not fall on their first samples. The inputs have the
types of the real calls (float64 C arrays, int64 offsets, a bool, floats and ints), so the
cached specialisations are the ones used.
"""

from __future__ import annotations

import functools

import numpy as np


@functools.cache
def warm() -> None:
    """Call each kernel of :mod:`wind_vector_estimator.core.compiled` once (once per
    process)."""
    from wind_vector_estimator.core.propeller.characteristic import CoefficientMap
    from wind_vector_estimator.core.rotor.estimator import RotorEstimator
    from wind_vector_estimator.core.rotor.inflow import InflowConfig, InflowModel
    from wind_vector_estimator.core.rotor.observer import (
        CounterTorqueObserver,
        MotorParameters,
        ObserverConfig,
    )
    from wind_vector_estimator.core.rotor.thrust import ThrustConfig, ThrustModel

    J = [0.0, 0.2, 0.4, 0.6, 0.8] * 2
    cq = CoefficientMap.from_arrays("torque_coefficient", J,
                                    [0.013, 0.0125, 0.0115, 0.009, 0.0058,
                                     0.0131, 0.0126, 0.0116, 0.0091, 0.0059],
                                    rpm=[3000.0] * 5 + [5000.0] * 5)
    cq.invert(np.array([0.012, 0.008]), np.array([3500.0, 4000.0]))
    InflowModel(InflowConfig(cq)).inflow_batch(np.array([400.0, 10.0]), np.array([0.02, 0.0]))
    motor = MotorParameters(7.2e-5, 6.0e-6, 1.5e-3, 30.2e-3)
    for measurement in ("speed", "angle"):
        observer = CounterTorqueObserver(ObserverConfig(motor, measurement=measurement))
        observer.run_batch(np.array([0.85, 0.85]), np.array([261.8, 261.8]),
                           np.array([0.0, 0.26]))
    cf = CoefficientMap.from_arrays("thrust_coefficient", J[:5], [0.12, 0.11, 0.09, 0.06, 0.02],
                                    invertible=False)
    thrust = ThrustModel(ThrustConfig(cf))
    thrust.loads_batch(np.array([400.0, 10.0]), np.array([0.3, 0.0]), np.zeros(2),
                       np.array([0, 2], dtype=np.uint8))
    thrust.loads_batch(np.array([400.0]), np.array([0.3]), np.zeros(1))
    estimator = RotorEstimator(ObserverConfig(motor), InflowConfig(cq))
    t = 1e-3 * np.arange(3)
    estimator.process_batch(t, np.full(3, 0.85), np.full(3, 261.8), 261.8 * t)
    warm_fusion()
    warm_drag()


def warm_fusion() -> None:
    """The vector fusion's recursion (:mod:`.vector`), one sample, and the check of its
    inputs' arrays (:mod:`.fusion_input`)."""
    from wind_vector_estimator.core.fusion.base import COMPILED_CHECK_ROWS, checked_batches
    from wind_vector_estimator.core.fusion.vector import VectorConfig, VectorFusion
    from wind_vector_estimator.core.rotor.estimator import RotorEstimate

    fusion = VectorFusion(VectorConfig(((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)), ("a", "b")))
    estimate = RotorEstimate(0, 0.01, 400.0, 3.0, 1e-3, 0.3, 0.005, -0.01, 1e-3, 0.0, 0.5)
    fusion.update([estimate] * 2)
    rows = COMPILED_CHECK_ROWS   # long enough for the compiled check
    checked_batches([{k: np.full(rows, x) for k, x in estimate._asdict().items()}])


def warm_drag() -> None:
    """The drag force (:mod:`.drag`): a batch with both branches (eqs. D2, D3), one
    sample, and a batch of wind samples with a held one (the check for repeated rows)."""
    from wind_vector_estimator.core.vehicle.drag import DragConfig, DragModel
    from wind_vector_estimator.core.vehicle.outputs import VehicleOutputs

    config = DragConfig((0.02, 0.03, 0.05))
    drag = DragModel(config)
    S = np.tile(0.01 * np.eye(3).ravel(), (2, 1))
    drag.force(np.array([[5.0, 0.0, 0.0], [0.1, 0.0, 0.0]]), S)
    drag.force_one((0.1, 0.0, 0.0), tuple(S[0]))
    VehicleOutputs(None, config).force_batch({"status": np.zeros(2, np.uint8),
                                              "velocity": np.ones((2, 3)),
                                              "velocity_covariance": S})


if __name__ == "__main__":
    warm()
