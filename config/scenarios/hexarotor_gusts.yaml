# Overlay for config/vehicles/hexarotor.yaml: the wind of hexarotor_f1.yaml (10 m/s
# from 1 s, azimuth 30 deg, elevation 45 deg, 3200 rpm) with Dryden turbulence on the
# speed (sigma 1 m/s, length scale 20 m: correlation time L / V = 2 s). The map
# predicts FULL for 9-11 m/s at this direction (rotors 1, 2, 4, 5 stay above the knee
# of C_Q and below the end of the table); the estimate lags the gusts by the fusion's
# memory of about 0.2 s.
#
#   wind_stack --params-file config/vehicles/hexarotor.yaml \
#              --params-file config/scenarios/hexarotor_gusts.yaml --output out/hex_gusts
/**/propeller_sim:
  ros__parameters:
    duration: 15.0
    wind:
      speed: {times: [0.0, 1.0], values: [0.0, 10.0], interpolation: "step"}   # [m/s]
      angle: {times: [0.0], values: [0.5235987755982988]}                       # 30 deg
      elevation: {times: [0.0], values: [0.7853981633974483]}                   # 45 deg
      gust: {type: "dryden", amplitude: 1.0, length_scale: 20.0, seed: 7}
    speed_command: {times: [0.0], values: [3200.0]}                             # [rpm]
