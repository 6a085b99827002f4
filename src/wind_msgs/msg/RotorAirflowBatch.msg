# The observer's estimates of one wind_msgs/MotorStateBatch: the fields of
# wind_msgs/RotorAirflow as arrays, one element per sample, oldest first (same units,
# statuses and meaning as there). Published by observer_node on <rotor>/airflow/batch
# for every MotorStateBatch it receives (a per-sample MotorState gives a per-sample
# RotorAirflow on <rotor>/airflow). The fusion node takes both.

# stamp and frame_id of the MotorStateBatch (stamp: its first sample's).
std_msgs/Header header

# sequence of the MotorStateBatch: the first sample's [-]; sample k has sequence + k.
uint64 sequence

# Stamp of sample k minus header.stamp [ns] (copied from the MotorStateBatch).
int64[] stamp_offset

# RotorAirflow.status of each sample (STATUS_* constants of RotorAirflow) [-].
uint8[] status

# Q_hat [N m].
float64[] counter_torque

# omega_hat [rad/s].
float64[] angular_velocity

# V_p_hat [m/s].
float64[] inflow_velocity

# Var V_p_hat [m^2/s^2] (noise + model).
float64[] inflow_velocity_variance

# The observer noise's part of the variance [m^2/s^2].
float64[] inflow_velocity_noise_variance

# The C_Q model's part, signed 1 sigma [m/s].
float64[] inflow_velocity_model_error

# AR(1) coefficient of the noise part from one sample to the next [-].
float64[] inflow_velocity_correlation

# J [-].
float64[] advance_ratio

# c = Q_hat / (rho n^2 D^5) [-].
float64[] torque_coefficient

# dC_Q/dJ at J [-].
float64[] torque_coefficient_slope

# Rotor thrust F = C_F rho n^2 D^4 [N] (0 without a thrust coefficient).
float64[] thrust

# Var F [N^2] (1e6 without a thrust coefficient).
float64[] thrust_variance

# C_F at (J, rpm) [-].
float64[] thrust_coefficient

# False: the rotor's propeller table has no thrust coefficient (thrust is not estimated) [-].
bool thrust_available

# Var Q_hat [N^2 m^2].
float64[] counter_torque_variance
