# Overlay for config/vehicles/hexarotor.yaml: 10 m/s from 1 s, from azimuth 30 deg,
# elevation 45 deg (air from ahead-left and above), every rotor at 3200 rpm (operating
# point F1 of the observability study). The map predicts FULL: rotors 1, 2, 4, 5 above
# the knee of C_Q (J 0.88, 0.88, 0.54, 0.54; rotors 3, 6 at J 0.21), condition number
# 13, 2-sigma of the vector 0.23 m/s on its weakest axis (0.11 m/s along the airflow).
#
#   wind_stack --params-file config/vehicles/hexarotor.yaml \
#              --params-file config/scenarios/hexarotor_f1.yaml --output out/hex_f1
/**/propeller_sim:
  ros__parameters:
    duration: 6.0
    wind:
      speed: {times: [0.0, 1.0], values: [0.0, 10.0], interpolation: "step"}   # [m/s]
      angle: {times: [0.0], values: [0.5235987755982988]}                       # 30 deg
      elevation: {times: [0.0], values: [0.7853981633974483]}                   # 45 deg
    speed_command: {times: [0.0], values: [3200.0]}                             # [rpm]
