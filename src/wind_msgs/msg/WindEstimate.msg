# Fused airflow estimate relative to the vehicle, published by fusion_node on
# "wind", one per set of rotor samples with equal stamps. All numbers are finite;
# when status is not STATUS_OK read the status first. A direction nobody observes
# has the variance 1e6 (in its unit squared), never a confident number. STATUS_OK
# means every direction the fused rotors' axes can observe is observed: all of 3D
# for axes that span it (a fully actuated vehicle), the plane of the axes for two
# rotors (then velocity_covariance has 1e6 along the plane's normal, always).

uint8 STATUS_OK = 0           # estimate valid
uint8 STATUS_NO_AIRFLOW = 1   # too little airflow for a direction (paper_rls: |eta| <= delta, the
                              #   angle held, speed from it; vector: speed <= dead_zone, velocity
                              #   fresh): angle, azimuth, elevation variances are 1e6
uint8 STATUS_DEGRADED = 2     # no measurement to update with (paper_rls: a fused rotor's V_p is
                              #   none, i.e. saturated, out of range or reverse flow; vector: no
                              #   fused rotor's is): the last numbers, held, with variances 1e6
uint8 STATUS_STALE = 3        # a rotor's samples are missing (stopped publishing, or a gap): the
                              #   numbers are the last estimate, held, not fresh
uint8 STATUS_INVALID = 4      # no estimate possible (a rotor stalled, invalid input, or its
                              #   observer still converging); numbers are 0 or held, variances
                              #   are large
uint8 STATUS_PARTIAL = 5      # fusion 'vector': the rotors usable at this sample (some give no
                              #   measurement) observe fewer directions than the fused rotors
                              #   can; the observed components are fresh, the others are 0 with
                              #   variance 1e6 in velocity_covariance (read it first); the
                              #   speed is not observed (variance 1e6)

# stamp: the sample time of the rotor samples fused here.
# frame_id: the body frame (REP-103: x forward, y left, z up), e.g. "base_link".
std_msgs/Header header

uint8 status

# Airflow speed V [m/s] (eq. 29; fusion 'vector': |velocity|).
float64 speed

# Airflow angle alpha [rad] (eq. 28): the angle, in the plane of the axes a1 and a2
# of the first two fused rotors, between the bisector of the axes and the direction
# the air comes from, positive about n = a1 x a2 / |a1 x a2| (rotor 1 sees
# sigma/2 + alpha). 0 with variance 1e6 when fewer than two rotors are fused.
float64 angle

# Airflow velocity relative to the body, in the body frame [m/s]: the velocity of
# the air (where it goes), so a head wind on a forward-facing rotor is -x.
geometry_msgs/Vector3 velocity

# Covariance of velocity, row-major 3x3 [m^2/s^2]. A direction that the rotors
# used do not observe (with two rotors: the normal to their axes' plane) has the
# variance 1e6 m^2/s^2, and its component is 0.
float64[9] velocity_covariance

# Variance of speed [m^2/s^2].
float64 speed_variance

# Variance of angle [rad^2].
float64 angle_variance

# Direction the air comes from, u = -velocity / |velocity|, in the body frame.
# azimuth [rad]: about body z from body x (towards y), in [-pi, pi]; a head wind on a
# vehicle flying forward has azimuth 0.
float64 azimuth

# elevation [rad]: from the body x-y plane towards body z, in [-pi/2, pi/2].
float64 elevation

# Variance of azimuth [rad^2], first order from velocity_covariance; 1e6 when
# undefined (NO_AIRFLOW, air along body z, or the direction is not observed).
float64 azimuth_variance

# Variance of elevation [rad^2], as azimuth_variance.
float64 elevation_variance

# Rotors whose V_p was used at this sample [bit mask]: bit i set for the i-th fused
# rotor (in the order of the fusion's 'rotors' parameter, or of 'rotor_names' when
# empty).
uint32 rotors_used
