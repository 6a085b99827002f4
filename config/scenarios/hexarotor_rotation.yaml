# Overlay for config/vehicles/hexarotor.yaml: 10 m/s from 1 s at elevation 45 deg (air
# from above, as in a descent), its azimuth turning slowly once around the vehicle,
# 0 -> 360 deg from 2 s to 62 s (6 deg/s; the fusion's memory of about 0.2 s lags
# the truth by about 1.2 deg, 2 % of V), every rotor at 3200 rpm (F1's speed). The map
# predicts FULL at most azimuths (F1 is 30 deg) and PARTIAL where only two rotors are
# above the knee of C_Q; the estimate must say which, sample by sample (rotors_used).
#
#   wind_stack --params-file config/vehicles/hexarotor.yaml \
#              --params-file config/scenarios/hexarotor_rotation.yaml --output out/hex_rotation
/**/propeller_sim:
  ros__parameters:
    duration: 64.0
    wind:
      speed: {times: [0.0, 1.0], values: [0.0, 10.0], interpolation: "step"}   # [m/s]
      angle: {times: [0.0, 2.0, 62.0], values: [0.0, 0.0, 6.283185307179586],
              interpolation: "linear"}                                          # 0 -> 360 deg
      elevation: {times: [0.0], values: [0.7853981633974483]}                   # 45 deg
    speed_command: {times: [0.0], values: [3200.0]}                             # [rpm]
