"""A synthetic wind-tunnel log of one propeller on an ESC-driven motor, for tests.

Independent of the estimator's models: a DC-equivalent motor behind a lossless ESC of
duty d (phase current I_m = (d U - K_e omega) / R, battery current I = d I_m), a battery
that sags (U = U_0 - R_b I), and the load Q = C_Q(J) rho n^2 D^5 of a known C_Q curve,
integrated by RK4 at ``SUBSTEPS`` per sample. The log holds throttle steps at a few
tunnel airspeeds, sampled like ESC telemetry (speed noise, current and voltage on 0.01
grids), in wind_calibrate's columns: ``time, current_1, voltage_1, omega_1, airspeed``
(and ``airflow_angle`` when the flow is not axial).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

SUBSTEPS = 4


@dataclass(frozen=True)
class TunnelRig:
    """The synthetic rig (SI units; defaults near the TU Delft 8-inch propeller)."""

    inertia: float = 2.2e-5          # J_w [kg m^2]
    torque_constant: float = 8.0e-3  # K_e [N m/A]
    resistance: float = 0.17         # R [Ohm]
    battery_voltage: float = 16.8    # U_0 [V]
    battery_resistance: float = 0.1  # R_b [Ohm]
    diameter: float = 0.2032         # D [m]
    air_density: float = 1.225       # rho [kg/m^3]
    cq0: float = 0.0117              # C_Q(0) [-]
    cq_curvature: float = 1.2        # ln C_Q = ln cq0 - a J^2 [-]
    sample_period: float = 0.002     # T [s]
    speed_noise: float = 3.0         # [rad/s], white
    sensitivity_gain: float = 1.0    # w of eq. 18 (V_p = V cos(w a + psi))
    sensitivity_phase: float = 0.0   # psi [rad]

    def torque_coefficient(self, J):
        return self.cq0 * np.exp(-self.cq_curvature * np.asarray(J, dtype=float) ** 2)

    def load(self, omega: float, inflow: float) -> float:
        n = max(omega, 1.0) / (2.0 * math.pi)
        J = inflow / (n * self.diameter)
        return float(self.torque_coefficient(J)) * self.air_density * n * n \
            * self.diameter ** 5

    def drive(self, duty: float, omega: float) -> tuple[float, float, float]:
        """(torque [N m], battery current [A], bus voltage [V]) at a duty and speed."""
        # U = U0 - Rb d I_m and d U = K_e w + R I_m: solve for I_m
        phase = (duty * self.battery_voltage - self.torque_constant * omega) / \
            (self.resistance + self.battery_resistance * duty * duty)
        current = duty * phase
        return self.torque_constant * phase, current, \
            self.battery_voltage - self.battery_resistance * current


def tunnel_log(rig: TunnelRig = TunnelRig(), airspeeds=(10.0, 15.0, 18.0),
               duties=(0.45, 0.6, 0.75, 0.9, 1.0), step_time: float = 4.0,
               angles=None, seed: int = 0) -> dict[str, np.ndarray]:
    """Columns of a log: for each airspeed (and angle [rad], default 0), the duties in
    turn, ``step_time`` each; the first step starts from the steady speed of the first
    duty."""
    rng = np.random.default_rng(seed)
    angles = [0.0] * len(airspeeds) if angles is None else list(angles)
    per_step = int(round(step_time / rig.sample_period))
    T = rig.sample_period
    h = T / SUBSTEPS
    rows = []
    omega = None
    for V, a in zip(airspeeds, angles, strict=True):
        inflow = V * math.cos(rig.sensitivity_gain * abs(a) + rig.sensitivity_phase)
        for d in duties:
            if omega is None:
                omega = _steady(rig, d, inflow)

            def f(w, d=d, inflow=inflow):
                return (rig.drive(d, w)[0] - rig.load(w, inflow)) / rig.inertia
            for _ in range(per_step):
                _, current, voltage = rig.drive(d, omega)
                rows.append((omega, current, voltage, V, a))
                for _ in range(SUBSTEPS):
                    k1 = f(omega)
                    k2 = f(omega + 0.5 * h * k1)
                    k3 = f(omega + 0.5 * h * k2)
                    k4 = f(omega + h * k3)
                    omega += h * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0
    data = np.array(rows)
    n = len(data)
    out = {"time": 100.0 + T * np.arange(n),
           "current_1": np.round(data[:, 1], 2),
           "voltage_1": np.round(data[:, 2], 2),
           "omega_1": data[:, 0] + rng.normal(0.0, rig.speed_noise, n),
           "airspeed": data[:, 3]}
    if any(a != 0.0 for a in angles):
        out["airflow_angle"] = data[:, 4]
    return out


def _steady(rig: TunnelRig, duty: float, inflow: float) -> float:
    lo, hi = 1.0, duty * rig.battery_voltage / rig.torque_constant
    for _ in range(100):  # bisection on drive - load
        mid = 0.5 * (lo + hi)
        if rig.drive(duty, mid)[0] > rig.load(mid, inflow):
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def write_log(path: Path, columns: dict[str, np.ndarray], drop=()) -> Path:
    """The columns as CSV (without those in ``drop``)."""
    names = [c for c in columns if c not in drop]
    with Path(path).open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(names)
        w.writerows(zip(*(np.asarray(columns[c]).tolist() for c in names), strict=True))
    return Path(path)


def tunnel_params(path: Path, rig: TunnelRig = TunnelRig(), table: str | None = None,
                  extra: str = "") -> Path:
    """A params file of the rig (electrical power input; ``table``: the C_Q CSV, default
    the package's APC table as a placeholder) plus ``extra`` YAML blocks."""
    table = table or "package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv"
    Path(path).write_text(f"""\
/**:
  ros__parameters:
    sample_period: {rig.sample_period!r}
    air_density: {rig.air_density!r}
    forgetting_factor: 0.99
    rotor_names: ["rotor1"]
    rotor1:
      axis: [1.0, 0.0, 0.0]
      inertia: 3.0e-5
      viscous_friction: 0.0
      coulomb_friction: 0.0
      torque_input: "electrical_power"
      torque_constant: {rig.torque_constant!r}
      winding_resistance: {rig.resistance!r}
      diameter: {rig.diameter!r}
      torque_coefficient_table: "{table}"
      encoder_counts_per_revolution: 128
      current_noise_std: 0.01
/**/observer:
  ros__parameters:
    poles: [15.0, 30.0]
{extra}""")
    return Path(path)
