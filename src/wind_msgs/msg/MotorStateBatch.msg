# Consecutive samples of one rotor's motor driver in one message: the fields of
# wind_msgs/MotorState as arrays, one element per sample, oldest first. Published on
# <rotor>/motor_state/batch by a driver (or propeller_sim with batch_size > 1) that
# sends, e.g., 10 samples of 1 kHz every 10 ms: one message instead of ten costs the
# middleware and the estimator's callbacks a tenth as much, and costs the estimate no
# accuracy (the observer's bandwidth is a few Hz; the samples keep their own stamps).
# The observer node takes both this and the per-sample MotorState; the estimates are
# the same numbers either way.

# stamp: the instant the FIRST sample was taken; frame_id: the rotor's frame, e.g. "rotor1".
std_msgs/Header header

# Sequence number of the first sample [-]; sample k has sequence + k (as MotorState).
uint64 sequence

# Stamp of sample k minus header.stamp [ns], one per sample: 0 first, increasing
# (at 1 kHz: 0, 1000000, 2000000, ...).
int64[] stamp_offset

# Motor current I [A] of each sample (MotorState.current).
float64[] current

# Rotor angular velocity omega [rad/s] of each sample (MotorState.angular_velocity).
float64[] angular_velocity

# Accumulated encoder angle [rad] of each sample (MotorState.angle); empty: no encoder
# angle in this batch (NaN for every sample).
float64[] angle

# Bus voltage U [V] of each sample (MotorState.voltage); empty: unknown for every sample.
float64[] voltage
