"""Compile (or load) the simulator's kernels once: the plant's step
(:mod:`propeller_sim.compiled_plant`).

``tools/bootstrap.py`` runs :func:`warm` after each build, so that the on-disk cache
exists; the simulator node runs it when it starts (loading the cached code, about 0.1 s),
so that its first sample does not wait for it and then go out in a burst with the ones
due meanwhile.
"""

from __future__ import annotations

import functools


@functools.cache
def warm() -> None:
    """Step a small plant once (once per process)."""
    from propeller_sim.plant import PropellerModel, RotorPlant
    from wind_vector_estimator.core.propeller.characteristic import CoefficientMap
    from wind_vector_estimator.core.rotor.observer import MotorParameters

    cq = CoefficientMap.from_arrays("torque_coefficient", [0.0, 0.3, 0.6, 0.9],
                                    [0.012, 0.011, 0.008, 0.004])
    plant = RotorPlant(MotorParameters(7.2e-5, 6.0e-6, 1.5e-3, 30.2e-3),
                       PropellerModel(0.2, 1.2, cq), omega0=300.0)
    plant.step(0.5, lambda s: 2.0, 1e-3)


if __name__ == "__main__":
    warm()
