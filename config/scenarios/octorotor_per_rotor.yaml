# Overlay for config/vehicles/octorotor.yaml: the wind of octorotor_partial.yaml (8.6
# m/s from 1 s, horizontal, from azimuth 22.5 deg) with per-rotor speeds, as an
# allocation of a multi-directional vehicle may choose them: rotors 3 and 8 (V_p 3.1
# m/s, SATURATED at 3000 rpm) slow down to 1330 rpm, J = 0.7 (rpm = 60 V_p / (0.7 D));
# the others keep the common 3000 rpm (rotors 1, 2 at J 0.75; rotors 4-7 have the air
# from behind). The map predicts FULL (rotors 1, 2, 3, 8 usable, condition number 2.2)
# where a common rpm gives rank 2.
#
#   wind_stack --params-file config/vehicles/octorotor.yaml \
#              --params-file config/scenarios/octorotor_per_rotor.yaml --output out/octo_per_rotor
/**/propeller_sim:
  ros__parameters:
    duration: 6.0
    wind:
      speed: {times: [0.0, 1.0], values: [0.0, 8.6], interpolation: "step"}    # [m/s]
      angle: {times: [0.0], values: [0.39269908169872414]}                      # 22.5 deg
      elevation: {times: [0.0], values: [0.0]}
    speed_command: {times: [0.0], values: [3000.0]}     # [rpm], rotors without their own
    rotor3:
      speed_command: {times: [0.0], values: [1330.0]}   # [rpm]
    rotor8:
      speed_command: {times: [0.0], values: [1330.0]}
