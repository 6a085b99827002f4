# Overlay for config/vehicles/octorotor.yaml: 10 m/s head wind from 1 s (azimuth 0,
# elevation 0: air from body +x), every rotor at 3500 rpm (operating point F3 of the
# observability study). The map predicts FULL: rotors 1, 2, 8 above the knee of C_Q
# (J 0.81, 0.57, 0.57), condition number 5.6, 2-sigma of the vector 0.22 m/s on its
# weakest axis (0.10 m/s along the airflow).
#
#   wind_stack --params-file config/vehicles/octorotor.yaml \
#              --params-file config/scenarios/octorotor_f3.yaml --output out/octo_f3
/**/propeller_sim:
  ros__parameters:
    duration: 6.0
    wind:
      speed: {times: [0.0, 1.0], values: [0.0, 10.0], interpolation: "step"}   # [m/s]
      angle: {times: [0.0], values: [0.0]}
      elevation: {times: [0.0], values: [0.0]}
    speed_command: {times: [0.0], values: [3500.0]}                             # [rpm]
