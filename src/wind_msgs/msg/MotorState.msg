# One sample of one rotor's motor driver: current, speed, encoder angle and bus voltage.
# Published by the motor driver (or propeller_sim) on rotor<i>/motor_state at the
# sample rate (1 kHz by default). Speeds and angles are positive in the rotor's
# nominal spin direction (the direction in which it produces thrust along its axis).

# stamp: the instant the sample was taken (sample time, not publication time).
# frame_id: the rotor's frame, e.g. "rotor1".
std_msgs/Header header

# Sample sequence number of this rotor, +1 per sample starting at 0 [-].
# A jump reveals a lost sample; equal stamps across rotors pair samples for fusion.
uint64 sequence

# Motor current I [A]; the motor torque is T* = K I (method eq. 1). For an ESC that
# reports its battery-side (DC input) current instead (DShot/BLHeli telemetry, PX4
# esc_status), publish that current here together with voltage, and set the rotor's
# parameter torque_input to electrical_power.
float64 current

# Rotor angular velocity omega = 2 pi n [rad/s], as the driver derives it
# (typically the encoder count difference over one sample period).
float64 angular_velocity

# Accumulated encoder angle [rad], not wrapped to 2 pi; quantised to the encoder
# resolution. Lets an observer measure position instead of differentiated speed.
float64 angle

# Bus voltage U at the motor driver (ESC supply, battery side) [V], sampled with
# current; 0 or NaN: unknown (the default, e.g. a driver that reports the phase current).
# Needed only with torque_input electrical_power, where current * voltage is the
# electrical input power.
float64 voltage
