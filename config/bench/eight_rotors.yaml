# Benchmark vehicle: eight rotors (use after config/paper.yaml). Rotors 1 and 2 are the
# paper's pair (fused by the two-rotor RLS); rotors 3-8 are tilted 30 deg from body z
# around the body, as on a fully actuated drone; all have Table 1's rotor-1 constants.
# Every rotor runs its own observer: 8 x 1 kHz motor samples in, 8 airflow topics out.
/**:
  ros__parameters:
    rotor_names:
    - rotor1
    - rotor2
    - rotor3
    - rotor4
    - rotor5
    - rotor6
    - rotor7
    - rotor8
    rotor1:
      axis:
      - 0.901455117112
      - -0.43287258152
      - 0.0
      inertia: 7.2e-05
      viscous_friction: 6.0e-06
      coulomb_friction: 0.0015
      torque_constant: 0.0302
      diameter: 0.2
      torque_coefficient_table: package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv
    rotor2:
      axis:
      - 0.901455117112
      - 0.43287258152
      - 0.0
      inertia: 7.2e-05
      viscous_friction: 6.0e-06
      coulomb_friction: 0.0015
      torque_constant: 0.0302
      diameter: 0.2
      torque_coefficient_table: package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv
    rotor3:
      axis:
      - 0.433012701892
      - 0.25
      - 0.866025403784
      inertia: 7.2e-05
      viscous_friction: 6.0e-06
      coulomb_friction: 0.0015
      torque_constant: 0.0302
      diameter: 0.2
      torque_coefficient_table: package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv
    rotor4:
      axis:
      - 0.0
      - 0.5
      - 0.866025403784
      inertia: 7.2e-05
      viscous_friction: 6.0e-06
      coulomb_friction: 0.0015
      torque_constant: 0.0302
      diameter: 0.2
      torque_coefficient_table: package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv
    rotor5:
      axis:
      - -0.433012701892
      - 0.25
      - 0.866025403784
      inertia: 7.2e-05
      viscous_friction: 6.0e-06
      coulomb_friction: 0.0015
      torque_constant: 0.0302
      diameter: 0.2
      torque_coefficient_table: package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv
    rotor6:
      axis:
      - -0.433012701892
      - -0.25
      - 0.866025403784
      inertia: 7.2e-05
      viscous_friction: 6.0e-06
      coulomb_friction: 0.0015
      torque_constant: 0.0302
      diameter: 0.2
      torque_coefficient_table: package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv
    rotor7:
      axis:
      - -0.0
      - -0.5
      - 0.866025403784
      inertia: 7.2e-05
      viscous_friction: 6.0e-06
      coulomb_friction: 0.0015
      torque_constant: 0.0302
      diameter: 0.2
      torque_coefficient_table: package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv
    rotor8:
      axis:
      - 0.433012701892
      - -0.25
      - 0.866025403784
      inertia: 7.2e-05
      viscous_friction: 6.0e-06
      coulomb_friction: 0.0015
      torque_constant: 0.0302
      diameter: 0.2
      torque_coefficient_table: package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv
/**/fusion:
  ros__parameters:
    rotors:
    - rotor1
    - rotor2
