# windvec vehicle: a tilted-rotor hexarotor (fully actuated), six APC 9x7.5E rotors.
# Hubs on a 0.30 m circle at azimuths 0, 60, ..., 300 deg (rotor1 on body +x); each
# axis tilted +-30 deg (alternating) about its arm and canted 20 deg outwards. The
# common alternating +-30 deg hexarotor has parallel opposite axes, so four usable
# rotors can span only a plane; the outward cant makes all six axes distinct (chosen
# with the observability map: docs/observability.md). Hub positions [m] and spin
# directions are given as comments (the wind estimate does not need them).
# Motors: the paper's rotor 1 (Table 1). Units SI, angles in rad.
#
#   wind_stack --params-file config/vehicles/hexarotor.yaml       (simulate + estimate)
#   wind_replay --params-file config/vehicles/hexarotor.yaml --input LOG.csv --output EST.csv

/**:
  ros__parameters:
    sample_period: 0.001            # T [s]
    forgetting_factor: 0.995        # lambda of the fusion
    air_density: 1.2                # rho [kg/m^3]
    body_frame: "base_link"
    mass: 0.45                      # vehicle mass [kg] (tools/separation.py)
    rotor_names: ["rotor1", "rotor2", "rotor3", "rotor4", "rotor5", "rotor6"]
    rotor1:
      position: [0.3, 0.0, 0.0]   # hub r_i [m]
      spin: -1   # clockwise about +axis
      axis: [0.296198132726, 0.500000000000, 0.813797681349]
      inertia: 7.2e-5
      viscous_friction: 6.0e-6
      coulomb_friction: 1.5e-3
      torque_constant: 30.2e-3
      diameter: 0.2
      torque_coefficient_table: "package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv"
      encoder_counts_per_revolution: 4096
      current_noise_std: 0.005
    rotor2:
      position: [0.15, 0.259808, 0.0]   # hub r_i [m]
      spin: 1   # counter-clockwise about +axis
      axis: [0.581111768255, 0.006515107494, 0.813797681349]
      inertia: 7.2e-5
      viscous_friction: 6.0e-6
      coulomb_friction: 1.5e-3
      torque_constant: 30.2e-3
      diameter: 0.2
      torque_coefficient_table: "package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv"
      encoder_counts_per_revolution: 4096
      current_noise_std: 0.005
    rotor3:
      position: [-0.15, 0.259808, 0.0]   # hub r_i [m]
      spin: -1   # clockwise about +axis
      axis: [-0.581111768255, 0.006515107494, 0.813797681349]
      inertia: 7.2e-5
      viscous_friction: 6.0e-6
      coulomb_friction: 1.5e-3
      torque_constant: 30.2e-3
      diameter: 0.2
      torque_coefficient_table: "package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv"
      encoder_counts_per_revolution: 4096
      current_noise_std: 0.005
    rotor4:
      position: [-0.3, 0.0, 0.0]   # hub r_i [m]
      spin: 1   # counter-clockwise about +axis
      axis: [-0.296198132726, 0.500000000000, 0.813797681349]
      inertia: 7.2e-5
      viscous_friction: 6.0e-6
      coulomb_friction: 1.5e-3
      torque_constant: 30.2e-3
      diameter: 0.2
      torque_coefficient_table: "package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv"
      encoder_counts_per_revolution: 4096
      current_noise_std: 0.005
    rotor5:
      position: [-0.15, -0.259808, 0.0]   # hub r_i [m]
      spin: -1   # clockwise about +axis
      axis: [0.284913635529, -0.506515107494, 0.813797681349]
      inertia: 7.2e-5
      viscous_friction: 6.0e-6
      coulomb_friction: 1.5e-3
      torque_constant: 30.2e-3
      diameter: 0.2
      torque_coefficient_table: "package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv"
      encoder_counts_per_revolution: 4096
      current_noise_std: 0.005
    rotor6:
      position: [0.15, -0.259808, 0.0]   # hub r_i [m]
      spin: 1   # counter-clockwise about +axis
      axis: [-0.284913635529, -0.506515107494, 0.813797681349]
      inertia: 7.2e-5
      viscous_friction: 6.0e-6
      coulomb_friction: 1.5e-3
      torque_constant: 30.2e-3
      diameter: 0.2
      torque_coefficient_table: "package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv"
      encoder_counts_per_revolution: 4096
      current_noise_std: 0.005

# The fusion fuses every rotor of rotor_names (fusion 'rotors' not set). Drag model of
# the body for wind/force: (C_d A) along body x, y, z [m^2].
/**/fusion:
  ros__parameters:
    drag_areas: [0.02, 0.02, 0.04]

# A default scenario the map calls fully observable (more in config/scenarios/). The
# body's true drag (wind/force_truth, contact_force_truth) is the fusion's drag model.
/**/propeller_sim:
  ros__parameters:
    plant: {drag_areas: [0.02, 0.02, 0.04]}                # (C_d A) x, y, z [m^2]
    duration: 6.0
    wind:
      speed: {times: [0.0, 1.0], values: [0.0, 10.0], interpolation: "step"}   # [m/s]
      angle: {times: [0.0], values: [0.5235987755982988]}   # azimuth 30 deg
      elevation: {times: [0.0], values: [0.7853981633974483]}   # 45 deg
    speed_command: {times: [0.0], values: [3200.0]}   # [rpm], every rotor
