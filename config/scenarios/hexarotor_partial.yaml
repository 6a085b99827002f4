# Overlay for config/vehicles/hexarotor.yaml: 10 m/s from 1 s, from azimuth 30 deg,
# elevation 15 deg, every rotor at 3000 rpm (operating point P3 of the observability
# study, at 3000 instead of 3500 rpm). The map predicts PARTIAL (rank 2): only rotors 1
# and 2 are above the knee of C_Q (J 0.70); rotors 4 and 5 see V_p = 2.0 m/s, J 0.20, on
# the flat part of C_Q (SATURATED); rotors 3 and 6 have the air from behind. (At 3500
# rpm J 0.18 falls on a steep strip of the table's interpolation below its first
# measured point, where the estimator measures: not partial there.) The direction no
# usable rotor sees is the normal of the plane of axes 1 and 2, (0.74, 0.42, -0.53):
# the estimate must say PARTIAL with variance 1e6 there. hexarotor_per_rotor.yaml is
# the same wind with per-rotor speeds that make it fully observable.
#
#   wind_stack --params-file config/vehicles/hexarotor.yaml \
#              --params-file config/scenarios/hexarotor_partial.yaml --output out/hex_partial
/**/propeller_sim:
  ros__parameters:
    duration: 6.0
    wind:
      speed: {times: [0.0, 1.0], values: [0.0, 10.0], interpolation: "step"}   # [m/s]
      angle: {times: [0.0], values: [0.5235987755982988]}                       # 30 deg
      elevation: {times: [0.0], values: [0.2617993877991494]}                   # 15 deg
    speed_command: {times: [0.0], values: [3000.0]}                             # [rpm]
