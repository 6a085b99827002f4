# Overlay for config/vehicles/octorotor.yaml: the vehicle motion mode. A steady wind over
# the ground of 10 m/s towards world +x (coming from azimuth 180 deg); the vehicle flies
# at 3 m/s along world +x (downwind: the air relative to it is 7 m/s) while yawing at
# 20 deg/s, so the airflow turns round the body once every 18 s. Every rotor at
# 2100 rpm: V/(nD) = 7 / (35 * 0.2) = 1, the octorotor's most observable setting. The
# map predicts FULL for 82 % of the horizontal directions the turning airflow sweeps
# (docs/figures/observability/octorotor) and PARTIAL in strips about 15-27 deg from
# each rotor's azimuth (wind_observability --point 7,20,0,2100); the estimate must say
# which, sample by sample. The simulator publishes odom at 100 Hz with noise; run with
# --world-wind for wind/world.
#
# Turning at 20 deg/s, the estimate's lag matters: with the stack's defaults (observer
# poles 8/80/300 rad/s, lambda 0.995) the body-frame estimate is the airflow of about
# 0.34 s ago, turned by 7 deg: 8.5 % of the wind. Here the estimator is made faster
# (lambda 0.98: 49 ms of memory; slowest observer pole 16 rad/s) and wind_world takes
# the odometry at the stamp minus the remaining group delay, sum 1/p_i + lambda/(1 -
# lambda) T = 1/16 + 1/80 + 1/300 + 0.049 = 0.127 s (estimate_lag).
#
#   wind_stack --params-file config/vehicles/octorotor.yaml \
#              --params-file config/scenarios/octorotor_moving.yaml --world-wind \
#              --output out/octo_moving
/**:
  ros__parameters:
    forgetting_factor: 0.98
/**/observer:
  ros__parameters:
    angle_poles: [16.0, 80.0, 300.0]                                  # [rad/s]
/**/wind_world:
  ros__parameters:
    estimate_lag: 0.127                                               # [s]
/**/propeller_sim:
  ros__parameters:
    duration: 20.0
    wind:
      speed: {times: [0.0], values: [10.0]}                          # over the ground [m/s]
      angle: {times: [0.0], values: [3.141592653589793]}             # from world -x
      elevation: {times: [0.0], values: [0.0]}
    speed_command: {times: [0.0], values: [2100.0]}                  # [rpm]
    vehicle:
      motion: true
      velocity: [3.0, 0.0, 0.0]                                      # [m/s]
      velocity_frame: "world"
      angular_velocity: [0.0, 0.0, 0.3490658503988659]               # 20 deg/s yaw
      initial_attitude: [0.0, 0.0, 0.0]
    odometry:
      rate: 100.0                                                    # [Hz]
      velocity_noise_std: 0.02                                       # [m/s]
      attitude_noise_std: 0.002                                      # [rad]
