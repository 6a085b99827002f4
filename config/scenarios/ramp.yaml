# Overlay: airflow speed ramp 0 -> 10 m/s over 2..12 s at 10 deg, and a sinusoidal gust.
/**/propeller_sim:
  ros__parameters:
    duration: 14.0
    wind:
      speed: {times: [0.0, 2.0, 12.0], values: [0.0, 0.0, 10.0], interpolation: "linear"}
      angle: {times: [0.0], values: [0.17453292519943295], interpolation: "step"}
      gust: {type: "sinusoid", amplitude: 0.3, frequency: 0.5}
