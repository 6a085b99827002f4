# Per-rotor estimate of the aerodynamic load and the axial inflow velocity,
# published by observer_node on rotor<i>/airflow, one per MotorState sample.
# All numbers are finite; when status is not STATUS_OK read the status first.

# Status codes, one per sample. When several apply, the first in this order is
# reported: INVALID_INPUT, STALLED, CONVERGING, REVERSE_FLOW, OUT_OF_RANGE, SATURATED.
uint8 STATUS_OK = 0             # estimate valid
uint8 STATUS_SATURATED = 1      # |dC_Q/dJ| below the threshold: C_Q flat, V_p poorly observable
                                #   (the paper's 4800 rpm failure); value given, variance large
uint8 STATUS_OUT_OF_RANGE = 2   # C_Q outside the table's invertible range: J clamped to the edge
uint8 STATUS_STALLED = 3        # rotor speed below the minimum: V_p unobservable, reported as 0
uint8 STATUS_INVALID_INPUT = 4  # non-finite or out-of-limit sample: observer not updated,
                                #   the numbers are its prediction from earlier samples
uint8 STATUS_REVERSE_FLOW = 5   # C_Q above the table's value at J = 0: airflow from behind
                                #   the propeller (V_p < 0), not handled; V_p clamped to 0
uint8 STATUS_CONVERGING = 6     # the observer has not yet run five time constants of its
                                #   slowest pole since start or reset

# stamp and frame_id copied from the MotorState sample this estimate comes from.
std_msgs/Header header

# sequence copied from the MotorState sample [-].
uint64 sequence

uint8 status

# Estimated aerodynamic counter-torque Q_hat [N m] (observer state, method eqs. 13-15).
float64 counter_torque

# Observer estimate of the angular velocity omega_hat [rad/s].
float64 angular_velocity

# Estimated axial inflow velocity V_p_hat [m/s] (eqs. 16-17), positive for air
# entering the propeller from the front (as in forward flight).
float64 inflow_velocity

# Variance of inflow_velocity [m^2/s^2]: inflow_velocity_noise_variance +
# inflow_velocity_model_error^2. Large where C_Q is flat.
float64 inflow_velocity_variance

# The part of that variance due to the observer's estimation error (encoder quantisation,
# current noise) [m^2/s^2]. Short memory: consecutive errors are correlated with
# inflow_velocity_correlation, and a fusion averages them.
float64 inflow_velocity_noise_variance

# The part due to the C_Q model's error, as a signed 1-sigma error of inflow_velocity
# [m/s] (dV_p/dC_Q times the model's standard deviation). Persistent: no averaging
# reduces it; its sign tells how two rotors' errors combine.
float64 inflow_velocity_model_error

# Effective AR(1) coefficient of the noise part from one sample to the next, as the
# fusion's forgetting factor averages it [-], in (-1, 1).
float64 inflow_velocity_correlation

# Advance ratio J = V_p / (n D) at the estimate [-].
float64 advance_ratio

# Torque coefficient C_Q = Q_hat / (rho n^2 D^5) [-] (eq. 3).
float64 torque_coefficient

# Local sensitivity dC_Q/dJ of the characteristic at advance_ratio [-].
float64 torque_coefficient_slope

# Thrust of the rotor F = C_F(J, rpm) rho n^2 D^4 [N] (eq. 2) at advance_ratio and the
# estimated speed, from the propeller table's thrust coefficient, along the rotor's axis.
# A stalled rotor: the static thrust C_F(0) rho n^2 D^4. 0 when thrust_available is false.
float64 thrust

# Variance of thrust [N^2]: (dF/dV_p)^2 inflow_velocity_variance + (rho n^2 D^4 sigma_CF)^2
# with dF/dV_p = (dC_F/dJ) rho n D^3 (sigma_CF: parameter thrust_coefficient_std); a
# stalled rotor: thrust^2; OUT_OF_RANGE or REVERSE_FLOW (J clamped at the table's edge):
# at least the static thrust squared; 1e6 when thrust_available is false. Read status
# first: a flagged V_p gives a thrust from a clamped or poorly observed J.
float64 thrust_variance

# Thrust coefficient C_F at (advance_ratio, rpm) [-] (0 when thrust_available is false).
float64 thrust_coefficient

# False when the rotor's propeller table has no thrust coefficient: thrust is then not
# known (0, variance 1e6), never a made-up number [-].
bool thrust_available

# Variance of counter_torque [N^2 m^2]: the observer's steady-state error variance of
# Q_hat (its reaction on the body enters the propulsion wrench).
float64 counter_torque_variance
