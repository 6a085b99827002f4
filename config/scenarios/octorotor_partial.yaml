# Overlay for config/vehicles/octorotor.yaml: 8.6 m/s from 1 s, horizontal, from
# azimuth 22.5 deg (between the axes of rotors 1 and 2), every rotor at 3000 rpm. The
# map predicts PARTIAL (rank 2): only rotors 1 and 2 are above the knee of C_Q (J 0.75);
# rotors 3 and 8 see V_p = 3.1 m/s, J 0.31, on the flat part of C_Q (SATURATED); rotors
# 4-7 have the air from behind. (The study's P2, 15 deg at 4000 rpm, puts rotor 3 at J
# 0.18 on a steep strip of the table's interpolation below its first measured point,
# where the estimator measures: it comes out full.) The direction no usable rotor sees
# is the normal of the plane of axes 1 and 2, (-0.26, 0.64, 0.73): the estimate must
# say PARTIAL with variance 1e6 there. octorotor_per_rotor.yaml is the same wind with
# per-rotor speeds that make it fully observable.
#
#   wind_stack --params-file config/vehicles/octorotor.yaml \
#              --params-file config/scenarios/octorotor_partial.yaml --output out/octo_partial
/**/propeller_sim:
  ros__parameters:
    duration: 6.0
    wind:
      speed: {times: [0.0, 1.0], values: [0.0, 8.6], interpolation: "step"}    # [m/s]
      angle: {times: [0.0], values: [0.39269908169872414]}                      # 22.5 deg
      elevation: {times: [0.0], values: [0.0]}
    speed_command: {times: [0.0], values: [3000.0]}                             # [rpm]
