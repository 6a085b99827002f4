# windvec vehicle: one rotor (a tailsitter's propeller, or a test stand): the paper's
# rotor 1 (Table 1) with the APC 9x7.5E, axis along body x. One rotor observes only the
# axial component of the air velocity: the fusion publishes it (speed = |V_p| once the
# RLS settles) with STATUS_OK, while every direction across the axis, the airflow angle,
# the azimuth and the elevation carry the unobserved variance 1e6. Units SI, angles in rad.
#
#   wind_stack --params-file config/vehicles/single_rotor.yaml       (simulate + estimate)
#   wind_replay --params-file config/vehicles/single_rotor.yaml --input LOG.csv --output EST.csv
#
# For ESC telemetry (battery-side current and bus voltage) instead of the phase current,
# see config/tudelft.yaml (torque_input: electrical_power).

/**:
  ros__parameters:
    sample_period: 0.001            # T [s]
    forgetting_factor: 0.995        # lambda of the fusion
    air_density: 1.2                # rho [kg/m^3]
    body_frame: "base_link"
    rotor_names: ["rotor1"]
    rotor1:
      axis: [1.0, 0.0, 0.0]
      inertia: 7.2e-5
      viscous_friction: 6.0e-6
      coulomb_friction: 1.5e-3
      torque_constant: 30.2e-3
      diameter: 0.2
      torque_coefficient_table: "package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv"
      encoder_counts_per_revolution: 4096
      current_noise_std: 0.005

/**/fusion:
  ros__parameters:
    rotors: ["rotor1"]

# Head wind along the axis: 0 -> 6 m/s at 1 s, then 20 deg off the axis from 3 s (the
# rotor sees V cos(20 deg) = 5.64 m/s; the fusion cannot tell the angle).
/**/propeller_sim:
  ros__parameters:
    duration: 5.0
    wind:
      speed: {times: [0.0, 1.0], values: [0.0, 6.0], interpolation: "step"}      # [m/s]
      angle: {times: [0.0, 3.0], values: [0.0, 0.3490658503988659], interpolation: "step"}
    speed_command: {times: [0.0], values: [3000.0]}   # [rpm]
