# windvec rig: the TU Delft Open Jet Facility wind-tunnel log of one 8-inch propeller
# with its motor and ESC (the Cyclone tailsitter's), ../shared/data/tudelft (read its
# README; data: E. Ntouros, P. Kelley, E. Smeur, 4TU.ResearchData 2025,
# doi:10.4121/8bcecbac-5478-4595-b629-4378feac6dcb, CC-BY 4.0). One rotor, 500 Hz ESC
# telemetry: battery-side current and voltage and the ESC's rpm; no encoder angle.
# How every number below was found: docs/validation.md. Units SI, angles in rad.
#
#   wind_calibrate --params-file config/tudelft.yaml --input LOG.csv.gz --output-dir CAL
#   wind_replay --params-file config/tudelft.yaml --params-file CAL/calibrated.yaml \
#               --input LOG.csv --output EST.csv
#
# The C_Q table below is a placeholder (another propeller): calibrate first, the overlay
# CAL/calibrated.yaml points at the fitted table.

/**:
  ros__parameters:
    sample_period: 0.002            # T [s]: the log's 500 Hz
    forgetting_factor: 0.99         # lambda: a memory of ~0.2 s at 500 Hz (the paper's 0.995 at 1 kHz)
    air_density: 1.225              # rho [kg/m^3] (the authors' value)
    body_frame: "base_link"
    rotor_names: ["rotor1"]
    rotor1:
      axis: [1.0, 0.0, 0.0]         # the tailsitter's propeller, along body x in forward flight
      # J_w [kg m^2]: from the 15 powered spin-up steps of the log (torque-balance regression
      # around each step with the motor-model drive torque; median 2.17e-5, +-10 %).
      inertia: 2.17e-5
      # B_w, T_c: not identifiable from this log (the steady balance gives aero + friction
      # only; the spin-downs are braked); they end up in the calibrated C_Q.
      viscous_friction: 0.0
      coulomb_friction: 0.0
      # Drive torque from the ESC's electrical input power with a DC motor model:
      # K_e = 8.06e-3 N m/A (Kv ~ 1185 rpm/V) and R = 0.173 Ohm from the log's throttle
      # steps (r = R / K_e^2 = 2650 W/(N m)^2, +-5 %); the ESC's efficiency is not
      # identifiable (it only scales C_Q) and is taken as 1.
      torque_input: "electrical_power"
      torque_constant: 8.06e-3      # K_e [N m/A]
      winding_resistance: 0.173     # R [Ohm]
      efficiency: 1.0               # eta_e [-]
      diameter: 0.2032              # D_p [m]: 8 in
      torque_coefficient_table: "package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv"
      torque_coefficient_smoothing: "none"
      # The ESC's rpm is period-based, on a 10 rpm grid, jittering by 30-170 rpm: the
      # noise of a 128-count encoder's speed at 500 Hz (~10 rad/s), for the variances.
      encoder_counts_per_revolution: 128
      current_noise_std: 0.03       # [A] (the telemetry's 0.01 A grid, ~0.03 A at steady state)

/**/observer:
  ros__parameters:
    measurement: "auto"             # no angle column: the speed measurement
    poles: [15.0, 30.0]             # [rad/s] (the paper's 12/105 is too noisy on this telemetry)

/**/fusion:
  ros__parameters:
    rotors: ["rotor1"]              # one rotor: the axial airspeed; its angle is unobservable
    dead_zone: 0.5                  # [m/s]

/**/wind_calibrate:
  ros__parameters:
    min_shaft_power: 20.0           # [W] as the authors (below ~10 W the current sits near its 0 A floor)
    max_speed: 1047.1975511965977   # [rad/s] = 10 000 rpm: above it the motor heats and C_Q drifts
