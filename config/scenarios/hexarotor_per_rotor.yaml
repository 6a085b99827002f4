# Overlay for config/vehicles/hexarotor.yaml: the wind of hexarotor_partial.yaml (10 m/s
# from 1 s, azimuth 30 deg, elevation 15 deg) with per-rotor speeds, as an allocation
# of a multi-directional vehicle may choose them: each rotor with the air from ahead
# of its disc runs at J = 0.7 (rpm = 60 V_p / (0.7 D)): rotors 1, 2 (V_p 7.0 m/s) at
# 3000 rpm, rotors 4, 5 (V_p 2.0 m/s) at 880 rpm; rotors 3, 6 (air from behind) keep
# the common 3000 rpm. The map predicts FULL (rotors 1, 2, 4, 5 usable, the set of F1,
# condition number 13) where a common rpm gives rank 2.
#
#   wind_stack --params-file config/vehicles/hexarotor.yaml \
#              --params-file config/scenarios/hexarotor_per_rotor.yaml --output out/hex_per_rotor
/**/propeller_sim:
  ros__parameters:
    duration: 6.0
    wind:
      speed: {times: [0.0, 1.0], values: [0.0, 10.0], interpolation: "step"}   # [m/s]
      angle: {times: [0.0], values: [0.5235987755982988]}                       # 30 deg
      elevation: {times: [0.0], values: [0.2617993877991494]}                   # 15 deg
    speed_command: {times: [0.0], values: [3000.0]}     # [rpm], rotors without their own
    rotor4:
      speed_command: {times: [0.0], values: [880.0]}    # [rpm]
    rotor5:
      speed_command: {times: [0.0], values: [880.0]}
