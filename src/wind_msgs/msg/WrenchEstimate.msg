# Propulsion wrench of the rotors on the body, with its covariance, published by
# fusion_node on "propulsion_wrench/estimate" beside the geometry_msgs/WrenchStamped
# "propulsion_wrench" (same numbers, same stamp), one per set of rotor samples with
# equal stamps. All numbers are finite; when status is not STATUS_OK read it first.
#   force  F   = sum_i F_i a_i                    (F_i: rotor i's thrust, a_i its axis)
#   torque tau = sum_i (r_i x a_i) F_i - s_i Q_i a_i   about the body origin
# (r_i: hub position, s_i: spin, +1 counter-clockwise about +a_i; Q_i: counter-torque).

uint8 STATUS_OK = 0           # every rotor's estimate OK
uint8 STATUS_DEGRADED = 1     # a rotor's V_p is flagged (saturated, out of range, reverse
                              #   flow): its thrust is from a clamped or poorly observed J
uint8 STATUS_UNAVAILABLE = 2  # a rotor's table has no thrust coefficient: its thrust is not
                              #   known (0, variance 1e6)
uint8 STATUS_STALE = 3        # a rotor's samples are missing: the last numbers, held
uint8 STATUS_INVALID = 4      # a rotor stalled, has invalid input, or its observer converges

# stamp: the sample time of the rotor samples; frame_id: the body frame (REP-103).
std_msgs/Header header

uint8 status

# force [N] and torque [N m] of the rotors on the body, body frame.
geometry_msgs/Wrench wrench

# Covariance of (force x, y, z, torque x, y, z), row-major 6x6 [N^2, N^2 m, N^2 m^2]
# (rotors independent; each rotor's thrust and counter-torque errors independent).
# Each variance is at most 1e6 (unobserved), correlations kept.
float64[36] covariance
