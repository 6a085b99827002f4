# Real-time settings for six to eight rotors at 1 kHz on a small computer (issue 15,
# docs/benchmarks.md): use after a vehicle file, e.g.
#   wind_stack --params-file config/vehicles/octorotor.yaml \
#              --params-file config/scenarios/octorotor_f4.yaml \
#              --params-file config/realtime.yaml --sim-process
# The motor samples come in 10 ms batches (wind_msgs/MotorStateBatch; a real driver sends
# them itself, the simulator here), and the fusion publishes the wind, the propulsion
# wrench and the wind force at 100 Hz (every stamp is still fused: the same numbers at
# the published stamps as with every estimate published).
/**/propeller_sim:
  ros__parameters:
    batch_size: 10
/**/fusion:
  ros__parameters:
    output_period: 0.01
