# windvec vehicle: an omnidirectional octorotor, eight APC 9x7.5E rotors whose axes
# point along a square antiprism: azimuths 0, 45, ..., 315 deg, elevations alternating
# +20 / -20 deg, so the axes span 3D from every side (chosen with the observability
# map: docs/observability.md). Hubs on a 0.35 m ring, 90 deg from their axis'
# azimuth; hub positions [m] and spin directions
# are given per rotor (the propulsion wrench needs them, the wind estimate does not). Motors: the paper's rotor 1 (Table 1). Units SI,
# angles in rad.
#
#   wind_stack --params-file config/vehicles/octorotor.yaml       (simulate + estimate)
#   wind_replay --params-file config/vehicles/octorotor.yaml --input LOG.csv --output EST.csv

/**:
  ros__parameters:
    sample_period: 0.001            # T [s]
    forgetting_factor: 0.995        # lambda of the fusion
    air_density: 1.2                # rho [kg/m^3]
    body_frame: "base_link"
    rotor_names: ["rotor1", "rotor2", "rotor3", "rotor4", "rotor5", "rotor6", "rotor7", "rotor8"]
    rotor1:
      position: [0.0, 0.35, 0.0]   # hub r_i [m]
      spin: 1   # counter-clockwise about +axis
      axis: [0.939692620786, 0.000000000000, 0.342020143326]
      inertia: 7.2e-5
      viscous_friction: 6.0e-6
      coulomb_friction: 1.5e-3
      torque_constant: 30.2e-3
      diameter: 0.2
      torque_coefficient_table: "package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv"
      encoder_counts_per_revolution: 4096
      current_noise_std: 0.005
    rotor2:
      position: [0.247487, -0.247487, 0.0]   # hub r_i [m]
      spin: -1   # clockwise about +axis
      axis: [0.664463024389, 0.664463024389, -0.342020143326]
      inertia: 7.2e-5
      viscous_friction: 6.0e-6
      coulomb_friction: 1.5e-3
      torque_constant: 30.2e-3
      diameter: 0.2
      torque_coefficient_table: "package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv"
      encoder_counts_per_revolution: 4096
      current_noise_std: 0.005
    rotor3:
      position: [0.35, 0.0, 0.0]   # hub r_i [m]
      spin: -1   # clockwise about +axis
      axis: [0.000000000000, 0.939692620786, 0.342020143326]
      inertia: 7.2e-5
      viscous_friction: 6.0e-6
      coulomb_friction: 1.5e-3
      torque_constant: 30.2e-3
      diameter: 0.2
      torque_coefficient_table: "package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv"
      encoder_counts_per_revolution: 4096
      current_noise_std: 0.005
    rotor4:
      position: [-0.247487, -0.247487, 0.0]   # hub r_i [m]
      spin: 1   # counter-clockwise about +axis
      axis: [-0.664463024389, 0.664463024389, -0.342020143326]
      inertia: 7.2e-5
      viscous_friction: 6.0e-6
      coulomb_friction: 1.5e-3
      torque_constant: 30.2e-3
      diameter: 0.2
      torque_coefficient_table: "package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv"
      encoder_counts_per_revolution: 4096
      current_noise_std: 0.005
    rotor5:
      position: [0.0, -0.35, 0.0]   # hub r_i [m]
      spin: 1   # counter-clockwise about +axis
      axis: [-0.939692620786, 0.000000000000, 0.342020143326]
      inertia: 7.2e-5
      viscous_friction: 6.0e-6
      coulomb_friction: 1.5e-3
      torque_constant: 30.2e-3
      diameter: 0.2
      torque_coefficient_table: "package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv"
      encoder_counts_per_revolution: 4096
      current_noise_std: 0.005
    rotor6:
      position: [-0.247487, 0.247487, 0.0]   # hub r_i [m]
      spin: -1   # clockwise about +axis
      axis: [-0.664463024389, -0.664463024389, -0.342020143326]
      inertia: 7.2e-5
      viscous_friction: 6.0e-6
      coulomb_friction: 1.5e-3
      torque_constant: 30.2e-3
      diameter: 0.2
      torque_coefficient_table: "package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv"
      encoder_counts_per_revolution: 4096
      current_noise_std: 0.005
    rotor7:
      position: [-0.35, 0.0, 0.0]   # hub r_i [m]
      spin: -1   # clockwise about +axis
      axis: [-0.000000000000, -0.939692620786, 0.342020143326]
      inertia: 7.2e-5
      viscous_friction: 6.0e-6
      coulomb_friction: 1.5e-3
      torque_constant: 30.2e-3
      diameter: 0.2
      torque_coefficient_table: "package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv"
      encoder_counts_per_revolution: 4096
      current_noise_std: 0.005
    rotor8:
      position: [0.247487, 0.247487, 0.0]   # hub r_i [m]
      spin: 1   # counter-clockwise about +axis
      axis: [0.664463024389, -0.664463024389, -0.342020143326]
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
    drag_areas: [0.025, 0.025, 0.025]

# A default scenario the map calls fully observable (more in config/scenarios/).
/**/propeller_sim:
  ros__parameters:
    duration: 6.0
    wind:
      speed: {times: [0.0, 1.0], values: [0.0, 10.0], interpolation: "step"}   # [m/s]
      angle: {times: [0.0], values: [0.0]}   # azimuth 0 deg
      elevation: {times: [0.0], values: [0.0]}   # 0 deg
    speed_command: {times: [0.0], values: [3500.0]}   # [rpm], every rotor
