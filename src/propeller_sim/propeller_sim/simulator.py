"""The test stand: rotors with speed loops and sensors in a scheduled airflow.

Each sample k (t = k T): the encoder is read at the rotor's angle, the speed loop
computes the current from the encoder speed, the current sensor adds its noise,
the truth (Q, V_p, F at t) is recorded, then the plant is integrated over
[t, t + T) with that current held. Every rotor starts in steady state at its
commanded speed (integrator preloaded), so there is no spin-up transient.

In the vehicle motion mode (``SimConfig.motion``, :mod:`propeller_sim.motion`) the
scenario's wind is the wind over the ground in the world frame and the airflow below is
the air velocity relative to the moving, turning body.

Inflow (eq. 18 with the plant's own, true sensitivity w, psi): rotor i with thrust
axis a_i sees V_p,i = V cos(w angle(u, a_i) + psi), u the direction the air comes
from; airflow from behind gives V_p < 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numpy as np

from propeller_sim.motion import MotionIntegrator, VehicleMotion, VehicleState
from propeller_sim.plant import PropellerModel, RotorPlant
from propeller_sim.scenario import GustProcess, Scenario, airflow_direction
from propeller_sim.sensors import CurrentSensor, IncrementalEncoder
from propeller_sim.speed_loop import SpeedController
from wind_vector_estimator.core import validation as v
from wind_vector_estimator.core.rotor.observer import MotorParameters

RPM_TO_RAD_S = 2.0 * math.pi / 60.0


@dataclass(frozen=True)
class SimRotor:
    """One rotor of the stand.

    ``axis``: unit thrust axis, body frame; ``counts_per_revolution``: encoder
    resolution; ``current_noise_std`` [A]; ``speed_loop_bandwidth`` [rad/s];
    ``current_limit`` [A].
    """

    name: str
    axis: tuple[float, float, float]
    motor: MotorParameters
    propeller: PropellerModel
    counts_per_revolution: int = 4096
    current_noise_std: float = 0.005
    speed_loop_bandwidth: float = 20.0
    current_limit: float = 10.0

    RANGES: ClassVar[dict[str, tuple[v.Interval, str]]] = {
        "speed_loop_bandwidth": (v.Interval(0.0, 1e4, low_open=True), "rad/s"),
        "current_limit": (v.Interval(0.0, 1e3, low_open=True), "A"),
    }

    def __post_init__(self):
        object.__setattr__(self, "axis", v.unit_vector(f"{self.name}.axis", self.axis))
        v.check_ranges(self, self.RANGES)


@dataclass(frozen=True)
class SimConfig:
    rotors: tuple[SimRotor, ...]
    scenario: Scenario
    period: float = 1e-3
    sensitivity_gain: float = 1.0   # the plant's true w of eq. 18
    sensitivity_phase: float = 0.0  # the plant's true psi [rad]
    substeps: int = 2
    seed: int = 0
    motion: VehicleMotion | None = None  # None: the stand at rest (wind in the body frame)

    RANGES: ClassVar[dict[str, tuple[v.Interval, str]]] = {
        "period": (v.POSITIVE, "s"),
        "sensitivity_gain": (v.Interval(0.0, 10.0), ""),
        "sensitivity_phase": (v.Interval(-math.pi / 2, math.pi / 2), "rad"),
        "substeps": (v.Interval(1, 1000), ""),
    }

    def __post_init__(self):
        v.check_ranges(self, self.RANGES)
        if len(self.scenario.speed_command) != len(self.rotors):
            raise v.ConfigError(f"{len(self.scenario.speed_command)} speed commands for "
                                f"{len(self.rotors)} rotors")

    @property
    def samples(self) -> int:
        return int(round(self.scenario.duration / self.period))


class RotorSample(NamedTuple):
    current: float           # measured [A]
    angular_velocity: float  # encoder-derived [rad/s]
    angle: float             # encoder angle [rad]
    true_torque: float       # Q [N m]
    true_inflow: float       # V_p [m/s]
    true_thrust: float       # F [N]
    true_angular_velocity: float  # [rad/s]
    true_advance_ratio: float     # [-]


class Sample(NamedTuple):
    index: int
    time: float                                # [s]
    rotors: tuple[RotorSample, ...]
    wind_speed: float                          # V [m/s]
    wind_azimuth: float                        # [rad]
    wind_elevation: float                      # [rad]
    wind_velocity: tuple[float, float, float]  # air velocity, body frame [m/s]
    vehicle: VehicleState | None = None        # motion mode: the vehicle and the wind


class Simulator:
    """Deterministic (seeded) sample-by-sample simulation of the stand."""

    def __init__(self, config: SimConfig):
        self.config = config
        sc = config.scenario
        rng = np.random.default_rng(config.seed)
        self.gust = GustProcess(sc.gust, config.period)
        self.plants, self.encoders, self.sensors, self.loops = [], [], [], []
        self._gust_now = 0.0
        self.motion = MotionIntegrator(config.motion) if config.motion is not None else None
        self._relative: dict[float, tuple[float, float, float]] = {}
        self._inflow: dict[tuple[int, float], float] = {}
        self._boundary: dict[int, np.ndarray] = {}
        self.index = 0
        for i, r in enumerate(config.rotors):
            omega0 = sc.speed_command[i](0.0) * RPM_TO_RAD_S
            plant = RotorPlant(r.motor, r.propeller, omega0, config.substeps)
            enc = IncrementalEncoder(r.counts_per_revolution, config.period)
            enc.count = math.floor(-omega0 * config.period / enc.resolution)  # running already
            loop = SpeedController.design(r.motor.inertia, r.motor.torque_constant,
                                          r.speed_loop_bandwidth, r.current_limit,
                                          config.period)
            m = r.motor
            load = r.propeller.torque(omega0, self.inflow(i, 0.0))
            loop.integral = (load + m.viscous_friction * omega0
                             + math.copysign(m.coulomb_friction, omega0)) / m.torque_constant
            self.plants.append(plant)
            self.encoders.append(enc)
            self.sensors.append(CurrentSensor(r.current_noise_std, rng))
            self.loops.append(loop)
        self.index = 0

    def wind(self, t: float) -> tuple[float, float, float]:
        """(speed [m/s] with the gust, azimuth [rad], elevation [rad]) at t of the airflow
        relative to the body (body frame)."""
        if self.motion is None:
            if t not in self._relative:  # the same times for every rotor's RK stages
                self._relative[t] = self.scheduled_wind(t)
            return self._relative[t]
        if t not in self._relative:
            va = self.air_velocity(t)
            speed = math.sqrt(float(va @ va))
            ux, uy, uz = (-va / speed) if speed > 0.0 else (1.0, 0.0, 0.0)
            self._relative[t] = (speed, math.atan2(uy, ux), math.atan2(uz, math.hypot(ux, uy)))
        return self._relative[t]

    def air_velocity(self, t: float) -> np.ndarray:
        """Motion mode: the air velocity relative to the body, body frame, at t [m/s]:
        exact at the sample times, linear in between (the plant's integration steps; over
        one period the airflow turns by omega T, 0.02 deg at 20 deg/s and 1 ms)."""
        T = self.config.period
        k = min(math.floor(t / T + 1e-9), self.index)  # t in [kT, (k + 1) T] of this step
        ends = []
        for j in (k, k + 1):
            if j not in self._boundary:
                self._boundary[j] = self.motion.air_velocity(j * T, self.wind_world(j * T))
            ends.append(self._boundary[j])
        f = t / T - k
        return ends[0] if f <= 1e-9 else (1.0 - f) * ends[0] + f * ends[1]

    def scheduled_wind(self, t: float) -> tuple[float, float, float]:
        """The scenario's (speed with the gust, azimuth, elevation) at t: the airflow in the
        body frame, or in the motion mode the wind over the ground in the world frame."""
        sc = self.config.scenario
        return max(sc.speed(t) + self._gust_now, 0.0), sc.azimuth(t), sc.elevation(t)

    def wind_world(self, t: float) -> np.ndarray:
        """The wind over the ground (where the air goes), world frame, at t [m/s]; at rest
        (no motion mode) the world is the body frame."""
        speed, az, el = self.scheduled_wind(t)
        return -speed * np.asarray(airflow_direction(az, el))

    def inflow(self, rotor: int, t: float) -> float:
        """V_p of ``rotor`` at t [m/s] (eq. 18 with the plant's w, psi); each (rotor, t)
        once per step (an RK stage's end is the next one's start)."""
        key = (rotor, t)
        if key not in self._inflow:
            self._inflow[key] = self._inflow_at(rotor, t)
        return self._inflow[key]

    def _inflow_at(self, rotor: int, t: float) -> float:
        speed, az, el = self.wind(t)
        if speed == 0.0:
            return 0.0
        u = airflow_direction(az, el)
        axis = self.config.rotors[rotor].axis
        a = math.acos(max(-1.0, min(1.0, sum(x * y for x, y in zip(u, axis, strict=True)))))
        return speed * math.cos(self.config.sensitivity_gain * a + self.config.sensitivity_phase)

    def step(self) -> Sample:
        cfg = self.config
        T = cfg.period
        t = self.index * T
        self._gust_now = self.gust.sample(t, cfg.scenario.speed(t))
        self._relative.clear()
        self._inflow.clear()
        self._boundary.clear()  # (the gust of this step)
        rotors = []
        for i, (plant, enc, sensor, loop) in enumerate(zip(
                self.plants, self.encoders, self.sensors, self.loops, strict=True)):
            angle, speed = enc.read(plant.angle)
            reference = cfg.scenario.speed_command[i](t) * RPM_TO_RAD_S
            current = loop.update(reference, speed)
            vp = self.inflow(i, t)
            q, thrust, J = plant.propeller.loads(plant.omega, vp)
            rotors.append(RotorSample(sensor.read(current), speed, angle, q, vp, thrust,
                                      plant.omega, J))
            plant.step(current, lambda s, _i=i, _t=t: self.inflow(_i, _t + s), T)
        speed, az, el = self.wind(t)
        u = airflow_direction(az, el)
        vehicle = None if self.motion is None else \
            self.motion.state(t, tuple(float(x) for x in self.wind_world(t)))
        sample = Sample(self.index, t, tuple(rotors), speed, az, el,
                        tuple(-speed * x for x in u), vehicle)
        self.index += 1
        return sample

    def run(self, n: int | None = None) -> list[Sample]:
        n = self.config.samples - self.index if n is None else n
        return [self.step() for _ in range(n)]
