# Overlay for config/vehicles/octorotor.yaml: the wind of octorotor_f3.yaml (10 m/s
# head wind from 1 s, 3500 rpm) with Dryden turbulence on the speed (sigma 1 m/s,
# length scale 20 m: correlation time L / V = 2 s). The map predicts FULL for 9-11 m/s
# at this direction (rotors 1, 2, 8 stay above the knee of C_Q and below the end of the
# table); the estimate lags the gusts by the fusion's memory of about 0.2 s.
#
#   wind_stack --params-file config/vehicles/octorotor.yaml \
#              --params-file config/scenarios/octorotor_gusts.yaml --output out/octo_gusts
/**/propeller_sim:
  ros__parameters:
    duration: 15.0
    wind:
      speed: {times: [0.0, 1.0], values: [0.0, 10.0], interpolation: "step"}   # [m/s]
      angle: {times: [0.0], values: [0.0]}
      elevation: {times: [0.0], values: [0.0]}
      gust: {type: "dryden", amplitude: 1.0, length_scale: 20.0, seed: 7}
    speed_command: {times: [0.0], values: [3500.0]}                             # [rpm]
