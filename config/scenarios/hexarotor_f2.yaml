# Overlay for config/vehicles/hexarotor.yaml: 10 m/s from 1 s, from azimuth 30 deg,
# elevation 75 deg (air mostly from above: a descent), every rotor at 3500 rpm
# (operating point F2 of the observability study). The map predicts FULL: all six
# rotors above the knee (J 0.56-0.79), condition number 4.1, 2-sigma of the vector
# 0.13 m/s on its weakest axis (0.08 m/s along the airflow).
#
#   wind_stack --params-file config/vehicles/hexarotor.yaml \
#              --params-file config/scenarios/hexarotor_f2.yaml --output out/hex_f2
/**/propeller_sim:
  ros__parameters:
    duration: 6.0
    wind:
      speed: {times: [0.0, 1.0], values: [0.0, 10.0], interpolation: "step"}   # [m/s]
      angle: {times: [0.0], values: [0.5235987755982988]}                       # 30 deg
      elevation: {times: [0.0], values: [1.3089969389957472]}                   # 75 deg
    speed_command: {times: [0.0], values: [3500.0]}                             # [rpm]
