# Overlay: 2500 rpm, then 4800 rpm from 4 s (the paper's failing case at 15 deg,
# "saturation of C_Q"): the rotors' estimates turn SATURATED and the wind DEGRADED.
/**/propeller_sim:
  ros__parameters:
    duration: 8.0
    current_limit: 20.0
    wind:
      angle: {times: [0.0], values: [0.2617993877991494], interpolation: "step"}
    speed_command: {times: [0.0, 4.0, 5.0], values: [2500.0, 2500.0, 4800.0],
                    interpolation: "linear"}
