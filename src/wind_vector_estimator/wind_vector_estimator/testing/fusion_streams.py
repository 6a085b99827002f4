"""Two rotors' estimate streams for fusion tests: a steady airflow with noise, a rotation
ripple, a short INVALID_INPUT and a SATURATED stretch; and the fusion node's way of
feeding a pipeline one estimate at a time."""

from __future__ import annotations

import math

import numpy as np

from wind_vector_estimator.core.fusion.notch import NotchConfig
from wind_vector_estimator.core.fusion.paper_rls import PaperRlsConfig, TwoRotorGeometry
from wind_vector_estimator.core.fusion.pipeline import PipelineConfig
from wind_vector_estimator.core.fusion.vector import VectorConfig
from wind_vector_estimator.core.rotor.estimator import RotorEstimate
from wind_vector_estimator.core.status import RotorStatus
from wind_vector_estimator.testing.estimates import inflow_arrays

S = math.radians(51.3)
GEOMETRY = TwoRotorGeometry((math.cos(S / 2), -math.sin(S / 2), 0.0),
                            (math.cos(S / 2), math.sin(S / 2), 0.0))
MS = 1_000_000
FIELDS = ("status", "speed", "angle", "speed_variance", "angle_variance", "velocity",
          "velocity_covariance", "azimuth", "elevation", "azimuth_variance",
          "elevation_variance", "rotors_used")
METHODS = {"paper_rls": PaperRlsConfig(GEOMETRY),
           "vector": VectorConfig((GEOMETRY.axis_1, GEOMETRY.axis_2), ("rotor1", "rotor2"))}


def config(notch: bool, method: str = "paper_rls") -> PipelineConfig:
    return PipelineConfig(("rotor1", "rotor2"), METHODS[method],
                          NotchConfig(1e-3) if notch else None, stale_timeout=0.1)


def rotor_streams(n=6000, seed=0):
    rng = np.random.default_rng(seed)
    k = np.arange(n)
    omega = 2 * math.pi * 2500 / 60 * np.ones(n)
    ripple = 0.2 * np.sin(2 * math.pi * 2500 / 60 * k * 1e-3)  # rotation harmonic
    out = []
    for angle in (S / 2 + 0.17, S / 2 - 0.17):
        vp = 5 * math.cos(angle) + ripple + rng.normal(0, 0.02, n)
        status = np.full(n, RotorStatus.OK, dtype=np.uint8)
        status[3000:3005] = RotorStatus.INVALID_INPUT
        status[3500:3520] = RotorStatus.SATURATED
        stream = inflow_arrays(vp, 4e-4, status, noise_variance=3e-4, model_error=0.01,
                               correlation=0.9)
        stream["angular_velocity"] = omega
        out.append(stream)
    return out


def estimate(stream, k) -> RotorEstimate:
    return RotorEstimate(*(stream[f][k].item() for f in RotorEstimate._fields))


def as_published(pipeline, stamps, streams):
    """What the fusion node publishes: the rotors' estimates arrive one by one."""
    out = {}
    for k, stamp in enumerate(stamps.tolist()):
        for name, stream in zip(("rotor1", "rotor2"), streams, strict=True):
            for s, sample in pipeline.on_estimate(name, stamp, estimate(stream, k), now=0.0):
                out[(k, s)] = sample
    return out
