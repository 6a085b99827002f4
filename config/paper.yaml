# windvec: the paper's two-rotor test stand and its simulation (method.md, Table 1, Fig. 7).
# One file for simulator and estimator, so the two cannot disagree by accident.
# Units: SI, angles in rad. Every parameter, its unit and default: README "Parameters".
#
#   wind_stack --params-file config/paper.yaml               (simulate + estimate)
#   wind_replay --params-file config/paper.yaml --input LOG.csv --output EST.csv
#
# The observer and the fusion are the stack's defaults (the encoder angle as the
# observer's measurement; the air velocity vector from both rotors, weighted by their
# V_p variances; see README "Accuracy"); config/paper_method.yaml is the paper's exact
# form (the driver's speed, poles 12 and 105 rad/s, the two-rotor RLS), to reproduce
# the paper.

/**:
  ros__parameters:
    sample_period: 0.001            # T [s]: 1 ms sampling
    forgetting_factor: 0.995        # lambda of the fusion (Table 1, 1 ms sampling)
    air_density: 1.2                # rho [kg/m^3]
    body_frame: "base_link"
    rotor_names: ["rotor1", "rotor2"]
    # Axes in the body x-y plane at -/+ sigma/2 from body x, sigma = 51.3 deg: the
    # bisector is body x; rotor 1 sees sigma/2 + alpha, rotor 2 sigma/2 - alpha.
    rotor1:
      axis: [0.9014551171122457, -0.4328725815204139, 0.0]
      inertia: 7.2e-5               # J_w [kg m^2]
      viscous_friction: 6.0e-6      # B_w [N m s/rad]
      coulomb_friction: 1.5e-3      # T_c [N m]
      torque_constant: 30.2e-3      # K [N m/A]
      diameter: 0.2                 # D_p [m]
      # Measured APC 9x7.5E data (UIUC Propeller Data Site, Brandt, Deters, Ananda,
      # Dantsker and Selig, UIUC; see src/wind_vector_estimator/data/README.md).
      torque_coefficient_table: "package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv"
      encoder_counts_per_revolution: 4096   # 10-bit encoder x 4 (quadrature)
      current_noise_std: 0.005      # [A]
    rotor2:
      axis: [0.9014551171122457, 0.4328725815204139, 0.0]
      inertia: 1.0e-4
      viscous_friction: 1.7e-6
      coulomb_friction: 3.8e-3
      torque_constant: 30.2e-3
      diameter: 0.2
      torque_coefficient_table: "package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv"
      encoder_counts_per_revolution: 4096
      current_noise_std: 0.005

/**/fusion:
  ros__parameters:
    rotors: ["rotor1", "rotor2"]
    dead_zone: 0.5                  # delta [m/s]
    sensitivity_gain: 1.0           # w: the paper does not publish its fitted values
    sensitivity_phase: 0.0          # psi [rad]
    initial_covariance: 100.0
    notch_enabled: false

/**/propeller_sim:
  ros__parameters:
    duration: 10.0                  # [s]
    rate_factor: 1.0                # real time
    seed: 0
    wind:
      speed: {times: [0.0, 2.0], values: [0.0, 5.0], interpolation: "step"}       # [m/s]
      angle: {times: [0.0, 6.0], values: [0.17453292519943295, 0.2617993877991494],
              interpolation: "step"}                                             # 10, 15 deg
    speed_command: {times: [0.0], values: [2500.0], interpolation: "step"}       # [rpm]
