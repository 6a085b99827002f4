# Fused airflow estimate relative to the vehicle, published by fusion_node on
# "wind", one per set of paired rotor samples. All numbers are finite; when
# status is not STATUS_OK read the status first.

uint8 STATUS_OK = 0           # estimate valid
uint8 STATUS_NO_AIRFLOW = 1   # |eta| <= delta (RLS dead zone): too little airflow, the angle is
                              #   not updated; speed from the held angle
uint8 STATUS_DEGRADED = 2     # a fused rotor's V_p is no measurement (saturated, out of range,
                              #   reverse flow): the estimate is not updated; the numbers are the
                              #   last ones, held, with variances 1e6
uint8 STATUS_STALE = 3        # a rotor's samples are missing (stopped publishing, or a gap): the
                              #   numbers are the last estimate, held, not fresh
uint8 STATUS_INVALID = 4      # no estimate possible (a rotor stalled, invalid input, or its
                              #   observer still converging); numbers are 0 or held, variances
                              #   are large

# stamp: the sample time of the rotor samples fused here.
# frame_id: the body frame (REP-103: x forward, y left, z up), e.g. "base_link".
std_msgs/Header header

uint8 status

# Airflow speed V [m/s] (eq. 29).
float64 speed

# Airflow angle alpha [rad] (eq. 28): the angle, in the plane of the two rotor axes
# a1 and a2, between the bisector of the axes and the direction the air comes
# from, positive about n = a1 x a2 / |a1 x a2| (rotor 1 sees sigma/2 + alpha).
float64 angle

# Airflow velocity relative to the body, in the body frame [m/s]: the velocity of
# the air (where it goes), so a head wind on a forward-facing rotor is -x.
geometry_msgs/Vector3 velocity

# Covariance of velocity, row-major 3x3 [m^2/s^2]. The direction normal to the
# rotor-axes plane is not observed by two rotors: its component is 0 and its
# variance is 1e6 m^2/s^2.
float64[9] velocity_covariance

# Variance of speed [m^2/s^2].
float64 speed_variance

# Variance of angle [rad^2].
float64 angle_variance
