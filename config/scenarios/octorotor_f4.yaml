# Overlay for config/vehicles/octorotor.yaml: 10 m/s from 1 s, from azimuth 45 deg,
# elevation 15 deg, every rotor at 3500 rpm (operating point F4 of the observability
# study). The map predicts FULL: rotors 1, 2, 3 above the knee of C_Q (J 0.63, 0.70,
# 0.63), condition number 5.3, 2-sigma of the vector 0.25 m/s on its weakest axis
# (0.12 m/s along the airflow).
#
#   wind_stack --params-file config/vehicles/octorotor.yaml \
#              --params-file config/scenarios/octorotor_f4.yaml --output out/octo_f4
/**/propeller_sim:
  ros__parameters:
    duration: 6.0
    wind:
      speed: {times: [0.0, 1.0], values: [0.0, 10.0], interpolation: "step"}   # [m/s]
      angle: {times: [0.0], values: [0.7853981633974483]}                       # 45 deg
      elevation: {times: [0.0], values: [0.2617993877991494]}                   # 15 deg
    speed_command: {times: [0.0], values: [3500.0]}                             # [rpm]
