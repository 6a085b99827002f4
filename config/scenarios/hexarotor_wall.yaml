# Overlay for config/vehicles/hexarotor.yaml: the wall-contact mode (the separation test
# online). The hexarotor is held still and level against a wall on its left (body +y)
# and its hover-model controller asks for a push of 2 N with no torque (the six rotor
# speeds of eq. S2, propeller_sim.wall: rotors 1 and 4 near 5900 rpm, the others near
# 1700-2000 rpm). The air comes at 5 m/s from the open side (azimuth -90 deg: from the
# right, pressing the vehicle onto the wall) and from 45 deg above (flow deflected down
# along the facade), from t = 0. The simulator publishes the true contact force
# (contact_force_truth, eq. S1: C = -(F_prop + D + m g)) with the truth of the fusion's
# propulsion_wrench and wind/force; the hover model believes C = -P d = (0, -2, 0) N.
# Offline (docs/separation.md) this point gives C = (0.00, -2.42, +0.71) N, the hover
# model 0.83 N off, windvec 0.001 N; the four slow rotors' V_p is OK (their thrust within
# 2 % of the truth), the two fast ones are SATURATED. The map predicts FULL at these
# speeds (wind_observability --point 5,-90,45,5899,1730,1730,5899,1995,1995: rotors 2, 3,
# 5, 6 usable, 2-sigma 0.08 m/s in the worst direction).
#
#   wind_stack --params-file config/vehicles/hexarotor.yaml \
#              --params-file config/scenarios/hexarotor_wall.yaml --mode single \
#              --record-airflow --record-wrench --output out/hex_wall
/**/propeller_sim:
  ros__parameters:
    duration: 4.0
    wind:
      speed: {times: [0.0], values: [5.0]}                                     # [m/s]
      angle: {times: [0.0], values: [-1.5707963267948966]}                     # -90 deg
      elevation: {times: [0.0], values: [0.7853981633974483]}                  # 45 deg
    wall:
      enabled: true
      push: 2.0                                                                # P [N]
      direction: [0.0, 1.0, 0.0]                                               # d (body)
