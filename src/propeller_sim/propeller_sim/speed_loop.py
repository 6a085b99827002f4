"""Speed loop of a motor driver: PI on the measured speed, current limit, anti-windup.

    I = Kp e + Ki integral(e),   e = omega_ref - omega_meas

with Kp = J_w w_c / K and Ki = Kp w_c / 4 for a loop bandwidth w_c [rad/s] (a
rigid rotor J_w d(omega)/dt = K I). The output is clamped to [-I_max, I_max]; while it
is clamped the integrator is not advanced in the clamping direction (conditional
integration), so the loop recovers without overshoot from saturation.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class SpeedController:
    kp: float             # [A s/rad]
    ki: float             # [A/rad]
    current_limit: float  # [A]
    period: float         # [s]
    integral: float = 0.0

    @classmethod
    def design(cls, inertia: float, torque_constant: float, bandwidth: float,
               current_limit: float, period: float) -> SpeedController:
        kp = inertia * bandwidth / torque_constant
        return cls(kp, kp * bandwidth / 4.0, current_limit, period)

    def update(self, reference: float, measured: float, feedforward: float = 0.0) -> float:
        """Current command [A] for this sample."""
        error = reference - measured
        candidate = self.integral + self.ki * error * self.period
        raw = feedforward + self.kp * error + candidate
        limited = min(max(raw, -self.current_limit), self.current_limit)
        if raw == limited or (raw > limited) != (error > 0.0):
            self.integral = candidate
        return limited
