# Overlay for config/vehicles/octorotor.yaml: 10 m/s from 1 s, horizontal, its azimuth
# turning slowly once around the vehicle, 0 -> 360 deg from 2 s to 62 s (6 deg/s; the
# fusion's memory of about 0.2 s lags the truth by about 1.2 deg, 2 % of V), every
# rotor at 3000 rpm. The map predicts FULL for most azimuths (78 % of horizontal winds
# at this V/(nD) = 1) and PARTIAL where only two rotors are above the knee of C_Q; the
# estimate must say which, sample by sample (rotors_used).
#
#   wind_stack --params-file config/vehicles/octorotor.yaml \
#              --params-file config/scenarios/octorotor_rotation.yaml --output out/octo_rotation
/**/propeller_sim:
  ros__parameters:
    duration: 64.0
    wind:
      speed: {times: [0.0, 1.0], values: [0.0, 10.0], interpolation: "step"}   # [m/s]
      angle: {times: [0.0, 2.0, 62.0], values: [0.0, 0.0, 6.283185307179586],
              interpolation: "linear"}                                          # 0 -> 360 deg
      elevation: {times: [0.0], values: [0.0]}
    speed_command: {times: [0.0], values: [3000.0]}                             # [rpm]
